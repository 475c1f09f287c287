/* wmr-rig's trajectory.csv and commands.csv, written off the real-time thread.
 *
 * Why: formatting a trajectory row (91 doubles for the robot) and writing it costs as much as the
 * plant step; at 10 kHz the loop cannot afford either, nor a write(2) that stalls on the disk. The
 * loop instead copies the row's doubles (trajlog.h's wmr_traj_pack, the same values wmr-sim
 * formats) into a ring of fixed-size slots allocated once at open; a writer thread (normal
 * priority) formats them with the same functions and writes both files. One producer, one
 * consumer, two C11 atomic indices (lcm_log.h's pattern, with slots of one size).
 *
 * A full ring: in real time the row is dropped and counted, never waited for; the writer marks the
 * gap in both files with a comment line ("# gap: ...", which csv.h's reader skips) and says on
 * stderr, at most once a second, how many rows are lost. In lockstep (wait = 1) the loop waits
 * for room instead: a lockstep log is whole, and bit-identical to wmr-sim --commands.
 * A write that fails (a full disk) is kept in the wmr_out (its rule: whole rows only) and flagged
 * in `failed`, which the loop reads to end the run as before. */
#ifndef WMR_RIG_ROWLOG_H
#define WMR_RIG_ROWLOG_H

#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>

#include "trajlog.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  wmr_out *traj, *cmds;          /* the files (either may be unopened, fd < 0) */
  int width, nu;                 /* doubles per trajectory row (wmr_traj_width); inputs, its last */
  double *slots;                 /* (cap x (1 + width)): the step, then the packed row */
  size_t cap;
  _Atomic size_t head, tail;     /* rows put (producer) and taken (consumer), both monotonic */
  int wait;                      /* a full ring waits (lockstep) instead of dropping (real time) */
  pthread_t writer;
  atomic_int stop, failed;       /* close asks the writer to drain and end; a write failed */
  atomic_int hold;               /* the writer takes nothing while set (a stalled disk, for tests) */
  _Atomic long long dropped;     /* rows the loop could not put */
  long long gaps;                /* gap marks written (writer) */
  long long next_step;           /* writer: the step it expects (-1 before the first) */
  int started;
} wmr_rowlog;

/* Starts the writer for traj and cmds (opened, headers written) with a ring of `rows` slots
   (at least 1024). 0, or -1 with a one-line message. */
int wmr_rowlog_open(wmr_rowlog *l, wmr_out *traj, wmr_out *cmds, const wmr_model *m, size_t rows, int wait, char *err,
                    size_t errlen);
/* Copies the row of step d->step (its state and the inputs d->u held over it) into the ring.
   Real-time safe unless l->wait: no lock, no allocation, no system call. 0, or -1 when the row
   was dropped (counted) or the log is not open. */
int wmr_rowlog_put(wmr_rowlog *l, const wmr_model *m, const wmr_data *d);
/* A write failed (the run should end; the wmr_out keeps the reason). */
int wmr_rowlog_failed(wmr_rowlog *l);
/* Drains the ring to the files, stops the writer (the files stay open for the caller to close).
   Safe on a log that never opened, and twice. */
void wmr_rowlog_close(wmr_rowlog *l);

#ifdef __cplusplus
}
#endif
#endif
