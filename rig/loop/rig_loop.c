/* wmr-rig's core (rig_loop.h): the rig's setup, one cycle, the real-time and lockstep loops,
 * the summary. */
#define _DEFAULT_SOURCE /* mlockall, open_memstream */
#include "rig_loop.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "json.h"

void wmr_rig_defaults(wmr_rig *r) {
  memset(r, 0, sizeof *r);
  r->rate = 1000;
  r->state_rate = 100;
  r->duration = -1;
  r->watchdog_ms = 100;
  r->torque_limit = 5;
  r->traj.fd = r->cmds.fd = -1;
}

int wmr_rig_setup(wmr_rig *r, const char *const *sets, int nsets, char *err, size_t errlen) {
  /* the plant period is 1/--rate: a --set solver.dt would run the plant faster or slower than
     the wall clock it is paced by (the file's solver.dt is replaced, as documented) */
  char dt[32], why[160];
  snprintf(dt, sizeof dt, "%.17g", 1.0 / r->rate);
  snprintf(why, sizeof why, "the rig's step is 1/--rate (%.17g s at %g Hz); give --rate instead", 1.0 / r->rate, r->rate);
  const wmr_plant_opts po = {.scenario = r->scenario, .sets = sets, .nsets = nsets, .force_key = "solver.dt",
                             .force_value = dt, .force_why = why, .robot_only = "the rig runs the robot"};
  long every; /* read (a scenario of wmr-sim's runs here as it is), unused: the rig logs every step */
  if (wmr_plant_open(&r->scn, &r->su, &po, &every, err, errlen) != 0) {
    wmr_rig_free(r);
    return -1;
  }
  if (r->duration < 0) r->duration = r->su.duration;
  r->max_cycles = llround(r->duration * r->rate);
  r->d = r->su.data0;
  wmr_metrics_init(&r->metrics, &r->d);
  long long cap = r->max_cycles > 0 && r->max_cycles < 10000000 ? r->max_cycles + 1 : 600000;
  if (wmr_latency_init(&r->lat, cap, 1e6 / r->rate) != 0) {
    snprintf(err, errlen, "out of memory for %lld latency samples", cap);
    wmr_rig_free(r);
    return -1;
  }
  return 0;
}

void wmr_rig_free(wmr_rig *r) {
  wmr_latency_free(&r->lat);
  wmr_plant_close(&r->scn, &r->su);
}

double wmr_rig_mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double wmr_rig_clock(const wmr_rig *r) { return r->lockstep ? r->d.t : wmr_rig_mono_s() - r->t_start; }

/* ---------- the cycle ---------- */

wmr_rig_view wmr_rig_view_of(const wmr_rig *r, wmr_rig_cmd_health *cmd) {
  if (cmd) r->in.vt->health(r->in.self, cmd);
  const double host = wmr_rig_mono_s() - r->t_start; /* one clock read: the clock and the status' */
  return (wmr_rig_view){.model = &r->su.model, .d = &r->d, .now = r->lockstep ? r->d.t : host, .rate = r->rate,
                        .host_s = host, .lockstep = r->lockstep, .plant_status = r->plant_status,
                        .cycles = r->cycles, .missed = r->missed, .step_max_us = r->step_max_us,
                        .lat = &r->lat, .cmd = cmd};
}

/* the output port, then the input port when it is another transport */
static int ports(const wmr_rig *r, const wmr_rig_port *p[2]) {
  int n = 0;
  p[n++] = &r->out;
  if (r->in.self != r->out.self) p[n++] = &r->in;
  return n;
}

void wmr_rig_cycle(wmr_rig *r) {
  const wmr_model *m = &r->su.model;
  double tau[WMR_MAX_NU];
  wmr_rig_view v = wmr_rig_view_of(r, NULL);
  r->in.vt->torques(r->in.self, &v, tau);
  r->cycles++;
  if (r->plant_status == WMR_OK) {
    for (int i = 0; i < m->nu; i++) r->d.u[i] = tau[i];
    /* the row is copied, not formatted or written, here: a dropped one is counted and marked */
    wmr_rowlog_put(&r->rows, m, &r->d); /* -1 without --out, or dropped */
    if (wmr_rowlog_failed(&r->rows)) r->io_failed = 1;
    r->row_written = 1;
    double t0 = wmr_rig_mono_s();
    wmr_status st = wmr_plant_step(m, &r->d, &r->metrics); /* on failure d keeps the last valid state */
    double us = (wmr_rig_mono_s() - t0) * 1e6;
    if (us > r->step_max_us) r->step_max_us = us;
    if (st != WMR_OK) {
      r->plant_status = st;
      if (r->in.vt->plant_fault) r->in.vt->plant_fault(r->in.self);
      fprintf(stderr, "wmr-rig: plant stopped at t = %.6f s: %s (answering with the last valid state)\n", r->d.t,
              wmr_status_name(st));
    } else {
      r->row_written = 0;
    }
  }
  const wmr_rig_port *p[2];
  const int np = ports(r, p);
  v = wmr_rig_view_of(r, NULL);
  for (int k = np - 1; k >= 0; k--) /* the input port's first (the CAN frames of this cycle) */
    if (p[k]->vt->cycled) p[k]->vt->cycled(p[k]->self, &v);
}

static int port_failed(const wmr_rig_port *p, int *err, const char **what) {
  return p->vt->failed && p->vt->failed(p->self, err, what);
}

void wmr_rig_publish_state(wmr_rig *r) {
  const wmr_rig_view v = wmr_rig_view_of(r, NULL);
  r->out.vt->state(r->out.self, &v);
}

void wmr_rig_publish_status(wmr_rig *r, int final) {
  wmr_rig_cmd_health h;
  const wmr_rig_view v = wmr_rig_view_of(r, &h);
  r->out.vt->status(r->out.self, &v, final);
}

/* a failed log write ends the run: a HIL run whose log stopped cannot be replayed or reviewed */
int wmr_rig_done(const wmr_rig *r) {
  int e;
  const char *what;
  return r->io_failed || port_failed(&r->in, &e, &what) || port_failed(&r->out, &e, &what) ||
         (r->max_cycles > 0 && r->cycles >= r->max_cycles);
}

/* ---------- the loops ---------- */

void wmr_rig_try_realtime(wmr_rig *r) {
  if (r->no_rt) return;
  struct sched_param sp = {.sched_priority = 80};
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    fprintf(stderr, "wmr-rig: warning: SCHED_FIFO not permitted (%s); running at normal priority\n", strerror(errno));
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    fprintf(stderr, "wmr-rig: warning: mlockall not permitted (%s); page faults may add latency\n", strerror(errno));
}

/* the ports' descriptors, in ports()' order; returns how many */
static int poll_fds(const wmr_rig *r, const wmr_rig_port *p[2], struct pollfd fds[2]) {
  const int np = ports(r, p);
  for (int k = 0; k < np; k++) fds[k] = (struct pollfd){.fd = p[k]->vt->fd(p[k]->self), .events = POLLIN};
  return np;
}

/* real time: whatever waits, one read per port and poll (a SYNC means nothing here) */
static void drain_io(wmr_rig *r) {
  const wmr_rig_port *p[2];
  struct pollfd fds[2];
  const int np = poll_fds(r, p, fds);
  for (int guard = 0; guard < 10000; guard++) {
    if (poll(fds, (nfds_t)np, 0) <= 0) return;
    for (int k = 0; k < np; k++)
      if (fds[k].revents & POLLIN) {
        int ask;
        const wmr_rig_view v = wmr_rig_view_of(r, NULL);
        p[k]->vt->read(p[k]->self, &v, &ask);
      }
  }
}

static void add_ns(struct timespec *t, long long ns) {
  t->tv_sec += (time_t)(ns / 1000000000LL);
  t->tv_nsec += (long)(ns % 1000000000LL);
  while (t->tv_nsec >= 1000000000L) {
    t->tv_nsec -= 1000000000L;
    t->tv_sec++;
  }
}

void wmr_rig_run_realtime(wmr_rig *r, const wmr_rig_flag *running) {
  double period = 1.0 / r->rate;
  long long state_every = llround(r->rate / r->state_rate);
  if (state_every < 1) state_every = 1;
  long long status_every = llround(r->rate / 10.0);
  if (status_every < 1) status_every = 1;
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  long long period_ns = llround(period * 1e9);
  /* A rig that falls more than kBacklog periods behind its deadlines drops them (counted, as
     ODrive counts CONTROL_ITERATION_MISSED) instead of running them back to back: a burst of
     catch-up steps is worse for the controller under test than a plant that lags, and under
     SCHED_FIFO it would starve the machine. Said on stderr at most once a second. */
  const long long kBacklog = 10;
  long long missed_said = 0;
  double said_at = wmr_rig_mono_s();
  while (*running && !wmr_rig_done(r)) {
    add_ns(&next, period_ns);
    int rc;
    do {
      rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    } while (rc == EINTR && *running);
    if (!*running) break;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    double late_us = (double)(now.tv_sec - next.tv_sec) * 1e6 + (double)(now.tv_nsec - next.tv_nsec) * 1e-3;
    wmr_latency_add(&r->lat, late_us);
    long long behind = (long long)(late_us * 1e3 / (double)period_ns);
    if (behind > kBacklog) {
      r->missed += behind;
      add_ns(&next, behind * period_ns);
    }
    if (r->missed > missed_said && wmr_rig_mono_s() - said_at >= 1.0) {
      fprintf(stderr, "wmr-rig: warning: %lld control periods missed so far (%lld in the last %.1f s): the plant cannot keep %g Hz here; plant time lags the wall clock\n",
              r->missed, r->missed - missed_said, wmr_rig_mono_s() - said_at, r->rate);
      missed_said = r->missed;
      said_at = wmr_rig_mono_s();
    }
    drain_io(r);
    wmr_rig_cycle(r);
    if (r->cycles % state_every == 0) wmr_rig_publish_state(r);
    if (r->cycles % status_every == 0) wmr_rig_publish_status(r, 0);
  }
}

void wmr_rig_lockstep_begin(wmr_rig *r) {
  r->last_status = wmr_rig_mono_s();
  wmr_rig_publish_state(r); /* the initial state: the controller's first command answers it */
}

int wmr_rig_lockstep_once(wmr_rig *r, int timeout_ms, const wmr_rig_flag *running) {
  const wmr_rig_port *p[2];
  struct pollfd fds[2];
  const int np = poll_fds(r, p, fds);
  int n = poll(fds, (nfds_t)np, timeout_ms);
  if (n < 0 && errno != EINTR) {
    fprintf(stderr, "wmr-rig: poll: %s\n", strerror(errno));
    return -1;
  }
  for (int k = 0; n > 0 && k < np; k++) {
    if (!(fds[k].revents & POLLIN)) continue;
    /* one read at a time: a SYNC runs its cycle before the frames behind it are read; a burst
       stops when the run does */
    for (int b = 0; b < p[k]->vt->burst; b++) {
      if (p[k]->vt->burst > 1 && !(*running && !wmr_rig_done(r))) break;
      int ask = WMR_RIG_ASK_NONE;
      const wmr_rig_view v = wmr_rig_view_of(r, NULL);
      if (!p[k]->vt->read(p[k]->self, &v, &ask)) break;
      if (ask == WMR_RIG_ASK_CYCLE) wmr_rig_cycle(r);
      if (ask != WMR_RIG_ASK_NONE) wmr_rig_publish_state(r);
    }
  }
  if (wmr_rig_mono_s() - r->last_status >= 0.1) {
    /* until the first command, repeat the initial state: a controller that subscribed after
       the first publication still gets its starting point */
    if (r->cycles == 0) wmr_rig_publish_state(r);
    wmr_rig_publish_status(r, 0);
    r->last_status = wmr_rig_mono_s();
  }
  return 0;
}

void wmr_rig_run_lockstep(wmr_rig *r, const wmr_rig_flag *running) {
  wmr_rig_lockstep_begin(r);
  while (*running && !wmr_rig_done(r))
    if (wmr_rig_lockstep_once(r, 100, running) != 0) break;
}

/* ---------- counters and the summary ---------- */

static wmr_rig_cmd_health health(const wmr_rig *r) {
  wmr_rig_cmd_health h;
  r->in.vt->health(r->in.self, &h);
  return h;
}
long long wmr_rig_trips(const wmr_rig *r) { return health(r).trips; }
/* commands: LCM command_t messages through the gate, or CAN setpoint frames (Set_Input_*) */
long long wmr_rig_cmd_accepted(const wmr_rig *r) { return health(r).accepted; }
long long wmr_rig_cmd_rejected(const wmr_rig *r) { return health(r).rejected; }

int wmr_rig_write_summary(wmr_rig *r, const char *path, const double *pct, int have_pct) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return -1;
  wmr_json j;
  wmr_json_begin(&j, f);
  wmr_json_str(&j, "plant_status", wmr_status_name(r->plant_status));
  int perr = 0;
  const char *pwhat = NULL;
  const int pfail = port_failed(&r->in, &perr, &pwhat) || port_failed(&r->out, &perr, &pwhat);
  const char *bad = r->traj.err ? "trajectory.csv" : r->cmds.err ? "commands.csv" : pfail && perr ? pwhat : NULL;
  if (bad) {
    char why[300];
    snprintf(why, sizeof why, "writing %s: %s", bad, strerror(r->traj.err ? r->traj.err : r->cmds.err ? r->cmds.err : perr));
    wmr_json_str(&j, "io_error", why);
  }
  const wmr_rig_cmd_health h = health(r);
  wmr_json_int(&j, "trajectory_rows", wmr_out_data_rows(&r->traj));
  wmr_json_int(&j, "command_rows", wmr_out_data_rows(&r->cmds));
  wmr_json_int(&j, "rows_dropped", (long long)r->rows.dropped); /* the ring was full: marked gaps */
  wmr_json_int(&j, "row_gaps", r->rows.gaps);
  wmr_json_str(&j, "clock", r->lockstep ? "lockstep" : "realtime");
  wmr_json_num(&j, "rate_hz", "%.17g", r->rate);
  wmr_json_num(&j, "t", "%.17g", r->d.t);
  wmr_json_int(&j, "steps", r->d.step);
  wmr_json_int(&j, "cycles", r->cycles);
  wmr_json_int(&j, "cmd_accepted", h.accepted);
  wmr_json_int(&j, "cmd_rejected", h.rejected);
  wmr_json_int(&j, "cmd_late", h.late);
  wmr_json_int(&j, "cmd_restarts", h.restarts);
  if (h.by_reason) { /* over CAN the frames' reasons are can_rejected_by_reason */
    wmr_json_object(&j, "cmd_rejected_by_reason", 1);
    for (int k = 0; k < WMR_GATE_R_COUNT; k++) wmr_json_int(&j, wmr_gate_reason_str(k), h.rejected_by_reason[k]);
    wmr_json_end(&j);
    wmr_json_int(&j, "estops", h.estops);
  }
  if (r->out.vt->summary) r->out.vt->summary(r->out.self, &j, WMR_RIG_SUM_LOGS);
  wmr_json_int(&j, "watchdog_trips", h.trips);
  if (r->in.vt->summary) r->in.vt->summary(r->in.self, &j, WMR_RIG_SUM_BUS);
  wmr_json_int(&j, "can_tx", h.can_tx);
  wmr_json_int(&j, "can_tx_errors", h.can_tx_err);
  if (have_pct) {
    static const char *const kPct[5] = {"min", "p50", "p99", "p999", "max"};
    wmr_json_object(&j, "late_us", 1);
    for (int k = 0; k < 5; k++) wmr_json_num(&j, kPct[k], "%.3f", pct[k]);
    wmr_json_end(&j);
    wmr_json_int(&j, "overruns", r->lat.overruns);
    wmr_json_int(&j, "iterations_missed", r->missed);
  }
  wmr_json_num(&j, "step_max_us", "%.3f", r->step_max_us);
  const int doc = wmr_json_finish(&j);
  if (fclose(f) != 0 || doc != 0) {
    free(text);
    if (doc != 0) errno = EINVAL; /* not a document (a bug here): kept out of the file */
    return -1;
  }
  const int rc = wmr_write_reserved(path, text, len), e = errno;
  free(text);
  errno = e; /* for the caller's message */
  return rc;
}
