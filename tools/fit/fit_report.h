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
/* fit.json's text: 0, or -1 when it is no JSON document (a bug of its writer). */
int fit_write_json(FILE *js, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx);
/* DIR/fit.json, DIR/fit_channels.csv, DIR/scenario_fitted.toml, in this order: 0, or 3 with a
   one-line message on stderr saying what was written (each file is whole, or keeps whole rows,
   or is not there). */
int fit_write_outputs(const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx);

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
