/* wmr-rig's core: the rig's state (options, plant, clock, logs), one plant cycle, the real-time
 * and lockstep loops, and the summary. The loop owns the plant and the clock and sees its
 * transports only as an input port (the torques) and an output port (the state and the status),
 * rig_port.h; rig_lcm.h and rig_can.h implement them, and rig/main_rig.c wires them, opens the
 * outputs and runs one of the loops.
 *
 * Every function takes the rig; the only state outside it is the caller's stop flag, passed to
 * the loops (a signal handler clears it). Nothing here prints except the loops' and the cycle's
 * one-line warnings on stderr, the same ones wmr-rig has always printed.
 *
 * Use (see main_rig.c, and tests/loop/test_rig_loop.c for an in-process lockstep rig on memq://):
 *   wmr_rig_defaults(r); set options; wmr_rig_setup(r, sets, n, err, len);
 *   r->in = an input port, r->out = an output port (the same transport may be both);
 *   wmr_rig_run_lockstep(r, &running) or wmr_rig_run_realtime(r, &running)
 *   (or wmr_rig_lockstep_begin once, then wmr_rig_lockstep_once as often as wanted);
 *   wmr_rig_free(r). */
#ifndef WMR_RIG_RIG_LOOP_H
#define WMR_RIG_RIG_LOOP_H

#include <signal.h>
#include <stddef.h>

#include "latency.h"
#include "plant.h"
#include "rig_port.h"
#include "rowlog.h"
#include "scenario.h"
#include "setup.h"
#include "trajlog.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  /* options (wmr_rig_defaults sets wmr-rig's defaults) */
  const char *scenario, *outdir;
  int lockstep;
  double rate, state_rate, duration, watchdog_ms, torque_limit;
  int no_rt, quiet;
  const char *summary_path; /* --summary FILE, or NULL (then DIR/summary.json with --out) */
  /* plant */
  wmr_scn scn;
  wmr_setup su;
  wmr_data d;
  wmr_metrics metrics;   /* slip, residuals, energy balance since the start (not in the summary) */
  int plant_status;      /* first error, or WMR_OK */
  int row_written;       /* the trajectory row of the current state is out */
  long long cycles;      /* cycles run (steps attempted, or answered while halted) */
  long long max_cycles;  /* 0: unbounded */
  double step_max_us;
  long long missed;      /* real time: control periods skipped because the rig fell behind */
  /* transports */
  wmr_rig_port in, out;  /* the torques; the state and the status */
  wmr_out traj, cmds;    /* open when fd >= 0 */
  wmr_rowlog rows;       /* traj and cmds are written through it, by its thread (rowlog.h) */
  int io_failed;         /* a log write failed: the run ends (exit 3) */
  /* clock */
  wmr_latency lat;
  double t_start;        /* host monotonic at start [s] */
  double last_status;    /* lockstep: host monotonic of the last status publication [s] */
} wmr_rig;

/* The stop flag of the loops: they run while it is non-zero. */
typedef volatile sig_atomic_t wmr_rig_flag;

/* Zeroes *r and sets wmr-rig's defaults (rate 1000 Hz, watchdog 100 ms, limit 5 N m, prefix
   WMR_, no CAN, no outputs, ...). */
void wmr_rig_defaults(wmr_rig *r);
/* Opens the plant through the plant runner (rig/runtime/plant.h: r->scenario, the overrides
   sets[0..nsets), then solver.dt = 1 / r->rate, which a --set may not give; a robot) and the
   latency buffer. 0, or -1 with a one-line message in err (wmr-rig exits 2 with it). */
int wmr_rig_setup(wmr_rig *r, const char *const *sets, int nsets, char *err, size_t errlen);
/* Frees what wmr_rig_setup allocated (not the transports, not the logs);
   safe after a failed wmr_rig_setup, which has freed it already, and twice. */
void wmr_rig_free(wmr_rig *r);

/* Host monotonic time [s]. */
double wmr_rig_mono_s(void);
/* The gate's and the CAN axes' clock: the plant's in lockstep (deterministic), the host's since
   t_start in real time. */
double wmr_rig_clock(const wmr_rig *r);

/* What the ports see of r now; with cmd (storage), the input port's counters too. */
wmr_rig_view wmr_rig_view_of(const wmr_rig *r, wmr_rig_cmd_health *cmd);

/* One plant period: the input port's torques, the log rows, one wmr_step unless the plant has
   stopped, then the ports' after-cycle work (the CAN cyclic frames). */
void wmr_rig_cycle(wmr_rig *r);
/* The run is over: a log write failed, or max_cycles cycles ran. */
int wmr_rig_done(const wmr_rig *r);

/* SCHED_FIFO and mlockall unless --no-rt (warnings on stderr when not permitted). */
void wmr_rig_try_realtime(wmr_rig *r);
/* Absolute-deadline loop at r->rate until *running is 0 or wmr_rig_done. */
void wmr_rig_run_realtime(wmr_rig *r, const wmr_rig_flag *running);
/* Lockstep: publishes the initial state. Then each wmr_rig_lockstep_once waits up to timeout_ms
   for input and reads each readable port (a message; or the frames waiting, up to the port's
   burst): what a read asks for, a cycle and an answer or an answer only, is done before the next
   read. Then the 10 Hz status.
   Returns 0, or -1 when poll failed (message on stderr: the loop ends). */
void wmr_rig_lockstep_begin(wmr_rig *r);
int wmr_rig_lockstep_once(wmr_rig *r, int timeout_ms, const wmr_rig_flag *running);
/* begin, then once (100 ms) until *running is 0, wmr_rig_done, or a poll error. */
void wmr_rig_run_lockstep(wmr_rig *r, const wmr_rig_flag *running);

/* The output port's state and status (final: the run is over). */
void wmr_rig_publish_state(wmr_rig *r);
void wmr_rig_publish_status(wmr_rig *r, int final);

/* Counters whichever transport carries the commands (LCM: the gate's; CAN: the axes'). */
long long wmr_rig_trips(const wmr_rig *r);
long long wmr_rig_cmd_accepted(const wmr_rig *r);
long long wmr_rig_cmd_rejected(const wmr_rig *r);

/* summary.json at path (written over the space wmr_reserve took); pct: lateness min, p50, p99,
   p99.9, max [us] when have_pct. 0, or -1 with errno. */
int wmr_rig_write_summary(wmr_rig *r, const char *path, const double *pct, int have_pct);

#ifdef __cplusplus
}
#endif
#endif
