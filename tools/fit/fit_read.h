/* wmr-fit's readers of a logged run. Both fill the same log in a problem (t, q, qd, u, obs,
 * nsteps, nrows; malloc'd, the caller frees them) whose model (m0, nq, nu) and channels (nch,
 * chname, chidx) are set, so that the same run read from either gives the same fit bit for bit.
 * On a refused input they return -1 with a one-line message in err naming the file and the line
 * (FILE:LINE: ..., CSV) or the byte / event (LCM). */
#ifndef WMR_TOOLS_FIT_READ_H
#define WMR_TOOLS_FIT_READ_H

#include <stddef.h>

#include "csv.h"
#include "fit_problem.h"

#define MAX_COLS WMR_CSV_MAX_COLS /* CSV columns */

#ifdef __cplusplus
extern "C" {
#endif

/* A finite number filling the whole of s: 0 and *out, or -1. */
int fit_parse_num(const char *s, double *out);

/* The name of state index ix of m (a coordinate NAME for 0..nq-1, a rate NAME_dot for nq..2 nq-1),
   as the log's columns, --channel and init.NAME spell it, into buf; returns buf. */
const char *fit_state_name(const wmr_model *m, int ix, char *buf, size_t n);

/* Splits line (modified in place) at commas into f[0..max-1]; returns the field count (all of
   them, also beyond max). */
int fit_split_csv(char *line, char **f, int max);

/* A trajectory.csv of wmr-sim or wmr-rig --out: a header naming t, every coordinate and rate (the
   initial state), tau_1..tau_nu and the channels (in any order, each once), then rows of finite
   numbers, t increasing by whole steps of dt. 0, or -1 with err. */
int fit_read_csv(problem *P, const char *path, double dt, char *err, size_t errlen);

/* The rig's wmr.state_t messages on channel PREFIX"STATE" of an lcm-logger log (the robot only):
   one row per plant step (a state repeated with the same step, as the rig does before the first
   command, after a late command and at exit, counts once), the torques of row k those of the
   state of step k + 1 (state_t.tau: held over the step that ended there). Needs consecutive
   steps, plant status ok and t advancing by dt per step. Also sets P's lcm_* counts. 0, or -1. */
int fit_read_lcm(problem *P, const char *path, const char *prefix, double dt, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
