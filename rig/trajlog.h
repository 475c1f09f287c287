/* Files every plant executable writes: the trajectory CSV (one format, so the offline runner's and
 * the rig's trajectories can be compared byte for byte) and the per-step command sequence the rig
 * applied (so the offline runner can replay it, wmr-sim --commands). */
#ifndef WMR_RIG_TRAJLOG_H
#define WMR_RIG_TRAJLOG_H

#include <stddef.h>
#include <stdio.h>

#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Header row: t, coordinates, rates (<name>_dot), per contact wheel centre / contact / slip,
   ke, pe, energy, work, residuals, tau_1..tau_nu (the inputs held over the step from this row). */
void wmr_traj_header(FILE *f, const wmr_model *m);
/* One row at %.17g (round-trips every double). */
void wmr_traj_row(FILE *f, const wmr_model *m, const wmr_data *d);

/* commands.csv: "step,tau_1,..,tau_nu", row k = the inputs held over step k (t_k to t_k+1). */
void wmr_cmds_header(FILE *f, int nu);
void wmr_cmds_row(FILE *f, long long step, int nu, const double *u);
/* Reads a commands.csv written by wmr_cmds_row: rows must be numbered 0, 1, 2, ... with nu finite
   values each. On success *u is a malloc'd (n x nu) array, *n the row count, and 0 is returned;
   otherwise -1 and a one-line message naming the file and line. */
int wmr_cmds_read(const char *path, int nu, double **u, long long *n, char *err, size_t errlen);

/* mkdir -p; 0 ok. */
int wmr_mkdir_p(const char *path);
/* fclose that also reports an earlier write error (disk full shows up here, not at fprintf). */
int wmr_fclose_checked(FILE *f);

#ifdef __cplusplus
}
#endif
#endif
