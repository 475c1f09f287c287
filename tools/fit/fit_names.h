/* The names of wmr-fit's methods and of NLopt's results: the search (fit_drive) and the report
 * (fit_report) both print them, and neither includes the other for that. */
#ifndef WMR_TOOLS_FIT_NAMES_H
#define WMR_TOOLS_FIT_NAMES_H

#include <nlopt.h>

#ifdef __cplusplus
extern "C" {
#endif

extern const char *const fit_algo_names[3]; /* fit_opts.algo: "bobyqa", "sbplx", "isres+bobyqa" */
const char *fit_result_name(nlopt_result r); /* "NLOPT_XTOL_REACHED", ...; "NLOPT_UNKNOWN" */

#ifdef __cplusplus
}
#endif
#endif
