/* wmr-fit's DIR/scenario_fitted.toml: the scenario with the fitted values written in. */
#ifndef WMR_TOOLS_FIT_FITTED_H
#define WMR_TOOLS_FIT_FITTED_H

#include <stddef.h>

#include "fit_problem.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The scenario's text at path, the lines that define SECTION.NAME of a fitted parameter (in
   [SECTION] or as a dotted key) replaced with x, a relative terrain.file replaced with
   terrain_abs (when not NULL); the parameters not found inserted right after the [SECTION] header
   (or after the dotted keys that define SECTION), or the section appended. Where each key and
   header is comes from the scenario module (it reads the file again). Written whole or not at
   all: 0, -1 with errno (writing the copy), or -2 with a one-line message in err when the
   scenario cannot be read again, the text cannot be edited safely (a key inside an inline
   table) or the copy would not read back with the fitted values. */
int fit_write_fitted(const problem *P, const char *scenario, const char *section, const char *terrain_abs,
                     const double *x, int nsets, char **sets, const char *path, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
