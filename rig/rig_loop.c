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
#include "odrive_config.h"
#include "rig_can.h"
#include "rig_lcm.h"

void wmr_rig_defaults(wmr_rig *r) {
  memset(r, 0, sizeof *r);
  r->rate = 1000;
  r->state_rate = 100;
  wmr_odrv_config_default(&r->ocfg);
  r->duration = -1;
  r->watchdog_ms = 100;
  r->torque_limit = 5;
  r->can_fd = -1;
  r->cmd_seq = -1;
  r->traj.fd = r->cmds.fd = r->canlog.fd = -1;
  snprintf(r->prefix, sizeof r->prefix, "WMR_");
}

int wmr_rig_odrive_setup(wmr_rig *r, char *err, size_t errlen) {
  wmr_odrv_config *c = &r->ocfg;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) wmr_odrv_axis_config_stock(&c->axis[k], c->protocol, k);
  if (r->odrive_config && wmr_odrv_config_load(r->odrive_config, c, NULL, err, errlen) != 0) {
    char why[512];
    snprintf(why, sizeof why, "option --odrive-config: %s", err);
    snprintf(err, errlen, "%s", why);
    return -1;
  }
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis_config *a = &c->axis[k];
    if (r->nodes_set) a->node_id = r->nodes[k];
    if (r->watchdog_set) { /* --watchdog MS: as axis.config.watchdog_timeout with enable_watchdog */
      a->enable_watchdog = r->watchdog_ms > 0;
      a->watchdog_timeout = (float)(r->watchdog_ms * 1e-3);
    }
    if (r->encoder_rate > 0) a->msg_rate_ms[WMR_ODRV_MSG_ENCODER] = (uint32_t)fmax(1.0, round(1000.0 / r->encoder_rate));
    if (r->heartbeat_rate > 0) a->msg_rate_ms[WMR_ODRV_MSG_HEARTBEAT] = (uint32_t)fmax(1.0, round(1000.0 / r->heartbeat_rate));
  }
  return 0;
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
  r->ocfg.torque_limit = r->torque_limit;
  if (wmr_rig_odrive_setup(r, err, errlen) != 0) {
    wmr_rig_free(r);
    return -1;
  }
  /* the LCM gate's watchdog cannot be off: --watchdog 0 turns off the CAN axes' only */
  if (wmr_gate_init(&r->gate, r->su.model.nu, r->torque_limit, r->watchdog_ms > 0 ? r->watchdog_ms * 1e-3 : 1e9) != 0 ||
      wmr_odrv_bus_init(&r->bus, &r->ocfg, 0.0) != 0) {
    snprintf(err, errlen, "the CAN axes' node ids (--nodes, --odrive-config) must be distinct, in 0..63");
    wmr_rig_free(r);
    return -1;
  }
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

void wmr_rig_cycle(wmr_rig *r) {
  const wmr_model *m = &r->su.model;
  double tau[WMR_MAX_NU];
  wmr_gate_output(&r->gate, wmr_rig_clock(r), tau);
  if (r->can_fd >= 0) wmr_rig_can_control(r, tau);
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
      if (r->can_fd >= 0) wmr_odrv_plant_fault(&r->bus);
      fprintf(stderr, "wmr-rig: plant stopped at t = %.6f s: %s (answering with the last valid state)\n", r->d.t,
              wmr_status_name(st));
    } else {
      r->row_written = 0;
    }
  }
  if (r->can_fd >= 0) wmr_rig_can_cyclic(r);
}

/* a failed log write ends the run: a HIL run whose log stopped cannot be replayed or reviewed */
int wmr_rig_done(const wmr_rig *r) { return r->io_failed || (r->max_cycles > 0 && r->cycles >= r->max_cycles); }

/* ---------- the loops ---------- */

void wmr_rig_try_realtime(wmr_rig *r) {
  if (r->no_rt) return;
  struct sched_param sp = {.sched_priority = 80};
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    fprintf(stderr, "wmr-rig: warning: SCHED_FIFO not permitted (%s); running at normal priority\n", strerror(errno));
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    fprintf(stderr, "wmr-rig: warning: mlockall not permitted (%s); page faults may add latency\n", strerror(errno));
}

/* the LCM descriptor, then the CAN socket when there is one; returns how many */
static int poll_fds(const wmr_rig *r, struct pollfd p[2]) {
  int np = 0;
  p[np++] = (struct pollfd){.fd = lcm_get_fileno(r->lcm), .events = POLLIN};
  if (r->can_fd >= 0) p[np++] = (struct pollfd){.fd = r->can_fd, .events = POLLIN};
  return np;
}

static void drain_io(wmr_rig *r, int *sync) {
  struct pollfd p[2];
  const int np = poll_fds(r, p);
  for (int guard = 0; guard < 10000; guard++) {
    if (poll(p, (nfds_t)np, 0) <= 0) return;
    if (p[0].revents & POLLIN) lcm_handle(r->lcm);
    if (np > 1 && (p[1].revents & POLLIN)) wmr_rig_can_read_one(r, sync);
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
    int sync = 0;
    drain_io(r, &sync); /* SYNC frames mean nothing in real time */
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
  struct pollfd p[2];
  const int np = poll_fds(r, p);
  int n = poll(p, (nfds_t)np, timeout_ms);
  if (n < 0 && errno != EINTR) {
    fprintf(stderr, "wmr-rig: poll: %s\n", strerror(errno));
    return -1;
  }
  if (n > 0 && (p[0].revents & POLLIN)) {
    lcm_handle(r->lcm);
    if (r->pending == 1) wmr_rig_cycle(r);
    if (r->pending) wmr_rig_publish_state(r);
    r->pending = 0;
  }
  if (n > 0 && np > 1 && (p[1].revents & POLLIN)) {
    /* one frame at a time: a SYNC runs its cycle before the frames behind it are read */
    for (int k = 0; k < 256 && *running && !wmr_rig_done(r); k++) {
      int sync = 0;
      if (!wmr_rig_can_read_one(r, &sync)) break;
      if (sync) {
        wmr_rig_cycle(r);
        wmr_rig_publish_state(r);
      }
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

long long wmr_rig_trips(const wmr_rig *r) { return r->can_fd >= 0 ? wmr_rig_can_trips(r) : r->gate.trips; }

/* commands: LCM command_t messages through the gate, or CAN setpoint frames (Set_Input_*) */
long long wmr_rig_cmd_accepted(const wmr_rig *r) { return r->can_fd >= 0 ? wmr_rig_can_torque_updates(r) : r->gate.accepted; }
long long wmr_rig_cmd_rejected(const wmr_rig *r) { return r->can_fd >= 0 ? r->bus.rejected : r->gate.rejected; }

int wmr_rig_write_summary(wmr_rig *r, const char *path, const double *pct, int have_pct) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return -1;
  wmr_json j;
  wmr_json_begin(&j, f);
  wmr_json_str(&j, "plant_status", wmr_status_name(r->plant_status));
  const wmr_out *bad = r->traj.err ? &r->traj : r->cmds.err ? &r->cmds : r->canlog.err ? &r->canlog : NULL;
  if (bad) {
    char why[300];
    snprintf(why, sizeof why, "writing %s: %s", bad == &r->traj ? "trajectory.csv" : bad == &r->cmds ? "commands.csv" : "can.log",
             strerror(bad->err));
    wmr_json_str(&j, "io_error", why);
  }
  wmr_json_int(&j, "trajectory_rows", wmr_out_data_rows(&r->traj));
  wmr_json_int(&j, "command_rows", wmr_out_data_rows(&r->cmds));
  wmr_json_int(&j, "rows_dropped", (long long)r->rows.dropped); /* the ring was full: marked gaps */
  wmr_json_int(&j, "row_gaps", r->rows.gaps);
  wmr_json_str(&j, "clock", r->lockstep ? "lockstep" : "realtime");
  wmr_json_num(&j, "rate_hz", "%.17g", r->rate);
  wmr_json_num(&j, "t", "%.17g", r->d.t);
  wmr_json_int(&j, "steps", r->d.step);
  wmr_json_int(&j, "cycles", r->cycles);
  wmr_json_int(&j, "cmd_accepted", wmr_rig_cmd_accepted(r));
  wmr_json_int(&j, "cmd_rejected", wmr_rig_cmd_rejected(r));
  wmr_json_int(&j, "cmd_late", r->gate.late);
  wmr_json_int(&j, "cmd_restarts", r->gate.restarts);
  if (r->can_fd < 0) { /* over CAN the frames' reasons are can_rejected_by_reason */
    wmr_json_object(&j, "cmd_rejected_by_reason", 1);
    for (int k = 0; k < WMR_GATE_R_COUNT; k++) wmr_json_int(&j, wmr_gate_reason_str(k), r->gate.rej[k]);
    wmr_json_end(&j);
    wmr_json_int(&j, "estops", r->gate.estops);
  }
  if (r->lcm_log_path) {
    wmr_json_object(&j, "lcm_log", 1);
    wmr_json_int(&j, "written", (long long)r->lcmlog.written);
    wmr_json_int(&j, "dropped", (long long)r->lcmlog.dropped);
    wmr_json_int(&j, "write_errors", (long long)r->lcmlog.write_errors);
    wmr_json_end(&j);
  }
  wmr_json_int(&j, "watchdog_trips", wmr_rig_trips(r));
  if (r->can_fd >= 0) {
    wmr_json_int(&j, "can_rx", r->bus.rx);
    wmr_json_int(&j, "can_accepted", r->bus.accepted);
    wmr_json_int(&j, "can_rejected", r->bus.rejected);
    wmr_json_int(&j, "can_ignored", r->bus.ignored);
    wmr_json_object(&j, "can_rejected_by_reason", 1);
    for (int k = 1; k < WMR_ODRV_R_COUNT; k++) wmr_json_int(&j, wmr_odrv_reason_str(k), r->bus.rej[k]);
    wmr_json_end(&j);
    wmr_json_str(&j, "odrive_protocol", r->ocfg.protocol == WMR_ODRV_PROTO_05 ? "0.5" : "0.6");
    wmr_json_array(&j, "axes", 0);
    for (int i = 0; i < WMR_ODRV_NAXES; i++) {
      const wmr_odrv_axis *a = &r->bus.axis[i];
      wmr_json_object(&j, NULL, 1);
      wmr_json_int(&j, "node", a->node_id);
      wmr_json_int(&j, "dir", a->dir);
      wmr_json_int(&j, "axis_state", (unsigned)a->axis_state);
      wmr_json_int(&j, "axis_error", (unsigned)wmr_odrv_axis_error(&r->bus, i));
      wmr_json_int(&j, "control_mode", (unsigned)a->conf.control_mode);
      wmr_json_int(&j, "input_mode", (unsigned)a->conf.input_mode);
      wmr_json_int(&j, "reboots", a->reboots);
      wmr_json_int(&j, "watchdog_trips", a->watchdog_trips);
      wmr_json_end(&j);
    }
    wmr_json_end(&j);
  }
  wmr_json_int(&j, "can_tx", r->can_tx);
  wmr_json_int(&j, "can_tx_errors", r->can_tx_err);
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
