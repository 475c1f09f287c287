/* wmr-fit's report: the table on stdout, DIR/fit.json (deterministic: no timings),
 * DIR/fit_channels.csv (t, then NAME_measured, NAME_fitted per channel: the log and the replay at
 * the optimum) and DIR/scenario_fitted.toml (the scenario's text with the fitted values written
 * under [robot] / [wheel]). fit.json goes through rig/runtime/json.h. */
#ifndef WMR_TOOLS_FIT_REPORT_H
#define WMR_TOOLS_FIT_REPORT_H

#include <nlopt.h>
#include <stdio.h>

#include "fit_problem.h"
#include "fit_drive.h"
#include "fit_names.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef struct {
  const char *scenario;    /* the scenario file as given */
  const char *input;       /* the log as given */
  int lcm;                 /* the log is an LCM log (else a CSV) */
  const char *prefix;      /* its channel prefix (LCM) */
  const char *outdir;      /* DIR */
  const char *section;     /* "robot" or "wheel": the table of the fitted parameters */
  const char *terrain_abs; /* a relative terrain.file made absolute, or NULL */
  int nsets;               /* the --set options (named in the fitted scenario's header) */
  char **sets;
} fit_report_ctx;

/* The table: parameters, cost, standard errors, the schedule, totals. */
void fit_print(FILE *out, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx);
/* fit.json's text (fit_json.c): 0, or -1 when it is no JSON document (a bug of its writer). */
int fit_write_json(FILE *js, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx);
/* DIR/fit.json, DIR/fit_channels.csv, DIR/scenario_fitted.toml (fit_fitted.h), in this order: 0, or 3 with a
   one-line message on stderr saying what was written (each file is whole, or keeps whole rows,
   or is not there). */
int fit_write_outputs(const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx);

#ifdef __cplusplus
}
#endif
#endif
