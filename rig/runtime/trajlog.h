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

/* A log file written in whole rows (lines); a line that starts with '#' is a comment (the rig's
   mark of a gap, rowlog.h), not a row: it is not counted, and readers (csv.h) skip it. Rows are collected in memory and written with write(2)
   WMR_OUT_BATCH bytes at a time; when a write fails (a full disk) the file is cut back to its last
   whole row, the error is kept and every later row is dropped: a log that stops early is still
   valid, and says how far it got. */
#define WMR_OUT_BATCH 65536
typedef struct {
  int fd;              /* -1 when not open */
  int header;          /* the first row is a header (not counted in data_rows) */
  size_t batch;        /* wmr_out_row writes once this many bytes are pending (default WMR_OUT_BATCH;
                          SIZE_MAX: only wmr_out_flush and wmr_out_close write) */
  char *buf;           /* whole rows not yet written, then the row being formatted */
  size_t len, cap, done; /* bytes in buf; of them whole rows: done */
  long long bytes;     /* on disk: whole rows only */
  long long rows;      /* rows on disk, the header included */
  char last[48];       /* first field of the last row on disk ("" when none) */
  int err;             /* errno of the first failure, 0 while none */
} wmr_out;

/* 0, or -1 with errno (the file is created or truncated). */
int wmr_out_open(wmr_out *o, const char *path, int header);
/* Appends to the current row (nothing once an error is kept). */
void wmr_out_printf(wmr_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Appends n doubles in their shortest round-trip form (fmt.h), comma-separated, with a comma
   before the first when comma is non-zero (nothing once an error is kept). */
void wmr_out_doubles(wmr_out *o, const double *v, int n, int comma);
/* Ends the current row (its text must end with '\n'); writes a batch when full. 0, or -1 once
   an error is kept (o->err). */
int wmr_out_row(wmr_out *o);
/* Writes the whole rows pending. 0, or -1 (o->err). */
int wmr_out_flush(wmr_out *o);
/* Writes what is pending, then closes. 0, or -1 (o->err). Safe on an unopened wmr_out. */
int wmr_out_close(wmr_out *o);
/* Data rows on disk (rows without the header). */
long long wmr_out_data_rows(const wmr_out *o);
/* "PROG: error writing 'PATH': REASON; kept N whole rows (the last at KEY = VALUE)" on stderr. */
void wmr_out_report(const char *prog, const char *path, const wmr_out *o, const char *key);
/* Writes the whole text or none of it (a failed write leaves an empty file): 0, or -1 with errno. */
int wmr_write_whole(const char *path, const char *text, size_t len);
/* Space for a file written at the end of a run (summary.json): creates path holding a small
   valid placeholder padded to bytes, so that the final text, written over it in place by
   wmr_write_reserved, needs no new space on a full disk. 0, or -1 with errno. */
int wmr_reserve(const char *path, size_t bytes);
int wmr_write_reserved(const char *path, const char *text, size_t len);

/* Header row: t, coordinates, rates (<name>_dot), per contact wheel centre / contact / slip,
   ke, pe, energy, work, residuals, tau_1..tau_nu (the inputs held over the step from this row). */
int wmr_traj_header(wmr_out *o, const wmr_model *m);
/* One row, each double in its shortest round-trip form (fmt.h). 0, or -1 once a write failed. */
int wmr_traj_row(wmr_out *o, const wmr_model *m, const wmr_data *d);
/* The same row in two halves, for a writer off the real-time thread (rowlog.h): the row's doubles
   (wmr_traj_width of them, at most WMR_TRAJ_MAX_WIDTH; the inputs u last), then their text. */
#define WMR_TRAJ_MAX_WIDTH (1 + 2 * WMR_MAX_NQ + 9 * WMR_MAX_CONTACTS + WMR_NOBS + WMR_MAX_NU)
int wmr_traj_width(const wmr_model *m);
void wmr_traj_pack(const wmr_model *m, const wmr_data *d, double *v);
int wmr_traj_row_packed(wmr_out *o, const double *v, int n);

/* commands.csv: "step,tau_1,..,tau_nu", row k = the inputs held over step k (t_k to t_k+1). */
int wmr_cmds_header(wmr_out *o, int nu);
int wmr_cmds_row(wmr_out *o, long long step, int nu, const double *u);
/* Reads a commands.csv written by wmr_cmds_row: rows must be numbered 0, 1, 2, ... with nu finite
   values each. On success *u is a malloc'd (n x nu) array, *n the row count, and 0 is returned;
   otherwise -1 and a one-line message naming the file and line. */
int wmr_cmds_read(const char *path, int nu, double **u, long long *n, char *err, size_t errlen);

/* mkdir -p; 0 ok. */
int wmr_mkdir_p(const char *path);

#ifdef __cplusplus
}
#endif
#endif
