/* wmr-rig: the plant as a real-time process for hardware-in-the-loop tests. The firmware under test
 * sends torque commands over LCM (wmr.command_t) or SocketCAN (ODrive CAN Simple, rig/wmr.dbc);
 * the rig steps the plant at a fixed rate and publishes its state (wmr.state_t) and its own health
 * (wmr.rig_status_t). Clocks: realtime (absolute-deadline sleeps) or lockstep (one period per LCM
 * command or per CAN SYNC frame, so closed-loop runs are bit-reproducible on a loaded machine).
 *
 * Every torque passes the command gate (rig/gate.h): non-finite or out-of-range commands are
 * rejected and counted, the watchdog zeroes the torques when the controller goes silent.
 * A plant error is published and the rig keeps answering with the last valid state.
 * Exit status: 0 ok (including SIGINT/SIGTERM), 1 the plant stopped with an error, 2 bad input,
 * 3 an output could not be created or written (the run ends at the first failed log write).
 * With --out DIR: trajectory.csv (every step, wmr-sim's format), commands.csv (the torques held
 * over each step: wmr-sim --commands replays it), can.log (candump -L format), summary.json; all
 * flushed at exit, whatever ends the run, in whole rows. */
#define _DEFAULT_SOURCE /* M_PI */
#include <errno.h>
#include <fcntl.h>
#include <lcm/lcm.h>
#include <linux/can.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include "can_socket.h"
#include "gate.h"
#include "latency.h"
#include "odrive_can.h"
#include "scenario.h"
#include "setup.h"
#include "trajlog.h"
#include "wmr.h"
#include "wmr_command_t.h"
#include "wmr_rig_status_t.h"
#include "wmr_state_t.h"

#define SUMMARY_RESERVE 16384 /* bytes: the summary is ~1 kB */

static volatile sig_atomic_t running = 1;
static void on_signal(int sig) {
  (void)sig;
  running = 0;
}

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-rig SCENARIO [options]\n"
          "  Runs the plant of SCENARIO (a robot scenario, see README) as a real-time process.\n"
          "  --lcm URL          LCM provider (default: LCM's default, $LCM_DEFAULT_URL or udpm)\n"
          "  --prefix P         channel prefix (default WMR_): PCOMMAND in, PSTATE and PSTATUS out\n"
          "  --can IFACE        torque commands over SocketCAN (ODrive CAN Simple) on IFACE; off by default\n"
          "  --nodes A,B,C      CAN node ids of theta_1, theta_2, phi_3 (default 0,1,2)\n"
          "  --odrive-protocol 0.5|0.6  ODrive firmware the CAN frames follow (default 0.6)\n"
          "  --axis-dir A,B,C   direction of each axis, +1 or -1 (default -1,-1,1: positive velocity on\n"
          "                     both drive axes drives forward)\n"
          "  --calibration S    how long an emulated calibration state lasts (default 1 s)\n"
          "  --torque-constant KT  N m/A: Get_Iq reports torque / KT, Set_Limits' current limit x KT (default 0.5)\n"
          "  --bus-voltage V    Get_Bus_Voltage_Current (default 24)\n"
          "  --clock realtime|lockstep   (default realtime)\n"
          "  --rate HZ          plant step rate, dt = 1/HZ (default 1000)\n"
          "  --state-rate HZ    LCM state publishing in realtime mode (default 100; lockstep: every step)\n"
          "  --encoder-rate HZ  CAN Get_Encoder_Estimates (default 100, or --rate if lower; at most --rate)\n"
          "  --heartbeat-rate HZ  CAN Heartbeat (default 10, or --rate if lower; at most --rate)\n"
          "  --duration S       plant time to run (default the scenario's solver.duration; 0: until SIGINT)\n"
          "  --watchdog MS      zero torque after MS without a valid command (default 100); over CAN\n"
          "                     per axis, as ODrive's axis.config.watchdog_timeout (0: off)\n"
          "  --torque-limit NM  commands with |tau| above this are rejected (default 5)\n"
          "  --set KEY=VALUE    override a scenario key\n"
          "  --out DIR          write trajectory.csv, commands.csv, can.log, summary.json\n"
          "  --no-rt            do not try SCHED_FIFO and mlockall\n"
          "  --quiet            no start/exit summary on stdout\n");
}

typedef struct {
  /* options */
  const char *scenario, *lcm_url, *can_iface, *outdir;
  char prefix[64];
  wmr_odrv_config ocfg;
  int lockstep;
  double rate, state_rate, encoder_rate, heartbeat_rate, duration, watchdog_ms, torque_limit;
  int no_rt, quiet;
  /* plant */
  wmr_setup su;
  wmr_data d;
  int plant_status;      /* first error, or WMR_OK */
  int row_written;       /* the trajectory row of the current state is out */
  long long cycles;      /* cycles run (steps attempted, or answered while halted) */
  long long max_cycles;  /* 0: unbounded */
  double step_max_us;
  long long missed;      /* real time: control periods skipped because the rig fell behind */
  long long cmd_seq;     /* last applied command seq (LCM) */
  /* I/O */
  lcm_t *lcm;
  char ch_cmd[96], ch_state[96], ch_status[96];
  int can_fd;
  wmr_odrv_bus bus;
  long long can_tx, can_tx_err;
  wmr_out traj, cmds, canlog; /* open when fd >= 0 */
  int io_failed;         /* a log write failed: the run ends (exit 3) */
  /* control */
  wmr_gate gate;
  wmr_latency lat;
  int pending;           /* lockstep: a command arrived, run one cycle */
  double t_start;        /* host monotonic at start [s] */
} rig;

static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the watchdog's clock: the plant's in lockstep (deterministic), the host's in real time */
static double gate_clock(const rig *r) { return r->lockstep ? r->d.t : mono_s() - r->t_start; }

static int parse_double(const char *opt, const char *s, double lo, double hi, double *out) {
  char *e;
  errno = 0;
  double v = strtod(s, &e);
  if (e == s || *e || errno || !isfinite(v) || v < lo || v > hi) {
    fprintf(stderr, "wmr-rig: option %s: '%s' is not a number in [%g, %g]\n", opt, s, lo, hi);
    return -1;
  }
  *out = v;
  return 0;
}

/* ---------- CAN ---------- */

static void can_log(rig *r, const struct can_frame *f) {
  if (r->canlog.fd < 0) return;
  struct timeval tv;
  gettimeofday(&tv, NULL);
  char line[128];
  if (wmr_can_log_format(line, sizeof line, (long long)tv.tv_sec, (long)tv.tv_usec, r->can_iface, f) >= 0) {
    wmr_out_printf(&r->canlog, "%s\n", line);
    if (wmr_out_row(&r->canlog) != 0) r->io_failed = 1;
  }
}

static void can_send(rig *r, const struct can_frame *f) {
  ssize_t n = send(r->can_fd, f, sizeof *f, MSG_DONTWAIT);
  if (n != (ssize_t)sizeof *f) {
    r->can_tx_err++; /* ENOBUFS when nobody drains the bus: counted, never fatal */
    return;
  }
  r->can_tx++;
  can_log(r, f);
}

/* the plant coordinates behind the three CAN axes: theta_1, theta_2, phi_3 */
static const int kAxisCoord[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};

static void send_encoder(rig *r, int axis) {
  struct can_frame f;
  if (wmr_odrv_encoder(&r->bus, axis, &f) == 0) can_send(r, &f);
}

static void send_encoders(rig *r) {
  for (int i = 0; i < 3; i++) send_encoder(r, i);
}

static void send_heartbeats(rig *r) {
  for (int i = 0; i < 3; i++) {
    struct can_frame f;
    if (wmr_odrv_heartbeat(&r->bus, i, &f) == 0) can_send(r, &f);
  }
}

/* Reads every frame waiting on the socket. Returns the number of SYNC frames seen (lockstep:
   the caller runs one cycle per SYNC, in order, so frames after a SYNC apply to the next one). */
static int can_read_one(rig *r, int *sync) {
  struct can_frame f;
  ssize_t n = recv(r->can_fd, &f, sizeof f, MSG_DONTWAIT);
  if (n < 0) return 0;
  if (n != (ssize_t)sizeof f) return 1; /* CAN FD or truncated: not ours */
  can_log(r, &f);
  wmr_odrv_event ev;
  wmr_odrv_handle(&r->bus, gate_clock(r), &f, &ev);
  if (ev.result == WMR_ODRV_ACCEPTED) {
    struct can_frame a;
    if (ev.reply >= 0 && wmr_odrv_reply(&r->bus, ev.axis, ev.reply, &a) == 0) can_send(r, &a);
    if (ev.sync) *sync = 1;
  }
  return 1;
}

/* ---------- LCM ---------- */

/* Raw subscription, so that a message that does not decode as wmr.command_t (wrong type,
   truncated, corrupt) is counted as rejected instead of silently dropped by the typed wrapper. */
static void on_command(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  rig *r = user;
  if (r->can_fd >= 0) return; /* with --can the torques come from CAN only */
  wmr_command_t msg;
  int res;
  long long seq = -1;
  if (rbuf->data_size > INT32_MAX || wmr_command_t_decode(rbuf->data, 0, (int)rbuf->data_size, &msg) < 0) {
    r->gate.rejected++;
    res = WMR_GATE_REJECTED;
  } else {
    seq = msg.seq;
    res = wmr_gate_command(&r->gate, gate_clock(r), msg.seq, msg.tau, msg.mode);
    wmr_command_t_decode_cleanup(&msg);
  }
  if (res == WMR_GATE_ACCEPTED) r->cmd_seq = seq;
  if (r->lockstep) {
    /* every command gets an answer: an accepted one after one period, a rejected or late one at
       once with the state unchanged (step and cmd_seq tell the controller it was not applied) */
    r->pending = res == WMR_GATE_ACCEPTED ? 1 : 2;
  }
}

static void publish_state(rig *r) {
  const wmr_model *m = &r->su.model;
  const wmr_data *d = &r->d;
  wmr_state_t s;
  memset(&s, 0, sizeof s);
  s.utime = llround(d->t * 1e6);
  s.t = d->t;
  s.step = d->step;
  s.cmd_seq = r->cmd_seq;
  s.status = (int8_t)r->plant_status;
  s.status_name = (char *)wmr_status_name(r->plant_status);
  for (int i = 0; i < 3; i++) s.tau[i] = d->u[i];
  for (int i = 0; i < 27 && i < m->nq; i++) {
    s.q[i] = d->q[i];
    s.qd[i] = d->qd[i];
  }
  for (int i = 0; i < 3; i++) {
    s.platform_xyz[i] = d->q[WMR_ROBOT_XC + i];
    s.platform_abg[i] = d->q[WMR_ROBOT_ALPHA + i];
    s.slip_speed[i] = sqrt(d->slip[i][0] * d->slip[i][0] + d->slip[i][1] * d->slip[i][1] + d->slip[i][2] * d->slip[i][2]);
    for (int k = 0; k < 3; k++) {
      s.wheel_centre[3 * i + k] = d->center[i][k];
      s.contact[3 * i + k] = d->contact[i][k];
    }
  }
  s.residual_holonomic = d->residual_holonomic;
  s.residual_velocity = d->residual_velocity;
  s.kinetic_energy = d->ke;
  s.potential_energy = d->pe;
  s.work = d->work;
  wmr_state_t_publish(r->lcm, r->ch_state, &s);
}

/* Over CAN the safety state is the axes' own (per-axis watchdog, estop, plant fault): the status
   reports it in the gate's terms, so that one channel reads the same whichever transport runs. */
static long long can_trips(const rig *r) {
  long long n = 0;
  for (int i = 0; i < WMR_ODRV_NAXES; i++) n += r->bus.axis[i].watchdog_trips;
  return n;
}

static int can_fault(const rig *r, uint32_t fault) {
  for (int i = 0; i < WMR_ODRV_NAXES; i++)
    if (r->bus.axis[i].faults & fault) return 1;
  return 0;
}

static long long trips(const rig *r) { return r->can_fd >= 0 ? can_trips(r) : r->gate.trips; }

/* commands: LCM command_t messages through the gate, or CAN setpoint frames (Set_Input_*) */
static long long cmd_accepted(const rig *r) {
  if (r->can_fd < 0) return r->gate.accepted;
  long long n = 0;
  for (int i = 0; i < WMR_ODRV_NAXES; i++) n += r->bus.axis[i].torque_updates;
  return n;
}
static long long cmd_rejected(const rig *r) { return r->can_fd >= 0 ? r->bus.rejected : r->gate.rejected; }

static void publish_status(rig *r, int final) {
  wmr_rig_status_t s;
  memset(&s, 0, sizeof s);
  s.utime = llround((mono_s() - r->t_start) * 1e6);
  s.t = r->d.t;
  s.step = r->d.step;
  s.clock_mode = r->lockstep ? WMR_RIG_STATUS_T_CLOCK_LOCKSTEP : WMR_RIG_STATUS_T_CLOCK_REALTIME;
  s.plant_status = (int8_t)r->plant_status;
  s.plant_status_name = (char *)wmr_status_name(r->plant_status);
  s.watchdog = (int8_t)r->gate.watchdog;
  s.watchdog_trips = r->gate.trips;
  s.estop = (int8_t)r->gate.estop;
  s.running = (int8_t)!final;
  s.cmd_accepted = r->gate.accepted;
  s.cmd_rejected = r->gate.rejected;
  s.cmd_late = r->gate.late;
  if (r->can_fd >= 0) {
    s.watchdog = can_fault(r, WMR_ODRV_FAULT_WATCHDOG) ? WMR_WATCHDOG_TRIPPED : WMR_WATCHDOG_OK;
    s.watchdog_trips = can_trips(r);
    s.estop = (int8_t)can_fault(r, WMR_ODRV_FAULT_ESTOP);
    s.cmd_accepted = cmd_accepted(r);
    s.cmd_rejected = cmd_rejected(r);
    s.can_rx = r->bus.rx;
    s.can_rejected = r->bus.rejected;
    for (int i = 0; i < WMR_ODRV_NAXES; i++) {
      s.axis_state[i] = (int8_t)r->bus.axis[i].axis_state;
      s.axis_error[i] = (int64_t)wmr_odrv_axis_error(&r->bus, i);
    }
  }
  s.iterations_missed = r->missed;
  s.can_tx = r->can_tx;
  s.can_tx_errors = r->can_tx_err;
  s.cycles = r->cycles;
  if (!r->lockstep && r->lat.n > 0) {
    s.late_min_us = r->lat.min;
    s.late_p50_us = wmr_latency_hist_percentile(&r->lat, 0.5);
    s.late_p99_us = wmr_latency_hist_percentile(&r->lat, 0.99);
    s.late_p999_us = wmr_latency_hist_percentile(&r->lat, 0.999);
    s.late_max_us = r->lat.max;
    s.overruns = r->lat.overruns;
  }
  s.step_max_us = r->step_max_us;
  wmr_rig_status_t_publish(r->lcm, r->ch_status, &s);
}

/* ---------- the cycle ---------- */

/* One plant period: torques through the gate, log, step, CAN cyclic frames. */
static void cycle(rig *r) {
  const wmr_model *m = &r->su.model;
  double tau[3];
  wmr_gate_output(&r->gate, gate_clock(r), tau);
  if (r->can_fd >= 0) {
    /* the axes' controllers close their loops on the joint estimates at the start of the step */
    double q[WMR_ODRV_NAXES], qd[WMR_ODRV_NAXES];
    for (int i = 0; i < WMR_ODRV_NAXES; i++) {
      q[i] = r->d.q[kAxisCoord[i]];
      qd[i] = r->d.qd[kAxisCoord[i]];
    }
    if (wmr_odrv_update(&r->bus, gate_clock(r), 1.0 / r->rate, q, qd, tau) > 0)
      fprintf(stderr, "wmr-rig: t = %.6f s: CAN watchdog expired on an axis (heartbeat shows it; Clear_Errors re-arms)\n", r->d.t);
  }
  r->cycles++;
  if (r->plant_status == WMR_OK) {
    for (int i = 0; i < m->nu; i++) r->d.u[i] = tau[i];
    if (r->traj.fd >= 0 && wmr_traj_row(&r->traj, m, &r->d) != 0) r->io_failed = 1;
    if (r->cmds.fd >= 0 && wmr_cmds_row(&r->cmds, r->d.step, m->nu, r->d.u) != 0) r->io_failed = 1;
    /* the logs are written together, the small ones first: when the disk fills on the trajectory,
       commands.csv and can.log still hold the same steps */
    if (r->traj.fd >= 0 && r->traj.done >= WMR_OUT_BATCH &&
        (wmr_out_flush(&r->cmds) != 0 || (r->canlog.fd >= 0 && wmr_out_flush(&r->canlog) != 0) || wmr_out_flush(&r->traj) != 0))
      r->io_failed = 1;
    r->row_written = 1;
    double t0 = mono_s();
    wmr_status st = wmr_step(m, &r->d); /* on failure d keeps the last valid state */
    double us = (mono_s() - t0) * 1e6;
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
  if (r->can_fd >= 0) {
    long long enc_every = llround(r->rate / r->encoder_rate), hb_every = llround(r->rate / r->heartbeat_rate);
    if (enc_every < 1) enc_every = 1;
    if (hb_every < 1) hb_every = 1;
    if (r->cycles % enc_every == 0) send_encoders(r);
    if (r->cycles % hb_every == 0) send_heartbeats(r);
  }
}

/* a failed log write ends the run: a HIL run whose log stopped cannot be replayed or reviewed */
static int done(const rig *r) { return r->io_failed || (r->max_cycles > 0 && r->cycles >= r->max_cycles); }

static void try_realtime(rig *r) {
  if (r->no_rt) return;
  struct sched_param sp = {.sched_priority = 80};
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    fprintf(stderr, "wmr-rig: warning: SCHED_FIFO not permitted (%s); running at normal priority\n", strerror(errno));
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    fprintf(stderr, "wmr-rig: warning: mlockall not permitted (%s); page faults may add latency\n", strerror(errno));
}

static void drain_io(rig *r, int *sync) {
  struct pollfd p[2];
  int np = 0;
  p[np++] = (struct pollfd){.fd = lcm_get_fileno(r->lcm), .events = POLLIN};
  if (r->can_fd >= 0) p[np++] = (struct pollfd){.fd = r->can_fd, .events = POLLIN};
  for (int guard = 0; guard < 10000; guard++) {
    if (poll(p, (nfds_t)np, 0) <= 0) return;
    if (p[0].revents & POLLIN) lcm_handle(r->lcm);
    if (np > 1 && (p[1].revents & POLLIN)) can_read_one(r, sync);
  }
}

static void run_realtime(rig *r) {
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
  double said_at = mono_s();
  while (running && !done(r)) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      next.tv_sec++;
    }
    int rc;
    do {
      rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    } while (rc == EINTR && running);
    if (!running) break;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    double late_us = (double)(now.tv_sec - next.tv_sec) * 1e6 + (double)(now.tv_nsec - next.tv_nsec) * 1e-3;
    wmr_latency_add(&r->lat, late_us);
    long long behind = (long long)(late_us * 1e3 / (double)period_ns);
    if (behind > kBacklog) {
      r->missed += behind;
      long long skip_ns = behind * period_ns;
      next.tv_sec += (time_t)(skip_ns / 1000000000LL);
      next.tv_nsec += (long)(skip_ns % 1000000000LL);
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        next.tv_sec++;
      }
    }
    if (r->missed > missed_said && mono_s() - said_at >= 1.0) {
      fprintf(stderr, "wmr-rig: warning: %lld control periods missed so far (%lld in the last %.1f s): the plant cannot keep %g Hz here; plant time lags the wall clock\n",
              r->missed, r->missed - missed_said, mono_s() - said_at, r->rate);
      missed_said = r->missed;
      said_at = mono_s();
    }
    int sync = 0;
    drain_io(r, &sync); /* SYNC frames mean nothing in real time */
    cycle(r);
    if (r->cycles % state_every == 0) publish_state(r);
    if (r->cycles % status_every == 0) publish_status(r, 0);
  }
}

static void run_lockstep(rig *r) {
  double last_status = mono_s();
  publish_state(r); /* the initial state: the controller's first command answers it */
  while (running && !done(r)) {
    struct pollfd p[2];
    int np = 0;
    p[np++] = (struct pollfd){.fd = lcm_get_fileno(r->lcm), .events = POLLIN};
    if (r->can_fd >= 0) p[np++] = (struct pollfd){.fd = r->can_fd, .events = POLLIN};
    int n = poll(p, (nfds_t)np, 100);
    if (n < 0 && errno != EINTR) {
      fprintf(stderr, "wmr-rig: poll: %s\n", strerror(errno));
      break;
    }
    if (n > 0 && (p[0].revents & POLLIN)) {
      lcm_handle(r->lcm);
      if (r->pending == 1) cycle(r);
      if (r->pending) publish_state(r);
      r->pending = 0;
    }
    if (n > 0 && np > 1 && (p[1].revents & POLLIN)) {
      /* one frame at a time: a SYNC runs its cycle before the frames behind it are read */
      for (int k = 0; k < 256 && running && !done(r); k++) {
        int sync = 0;
        if (!can_read_one(r, &sync)) break;
        if (sync) {
          cycle(r);
          publish_state(r);
        }
      }
    }
    if (mono_s() - last_status >= 0.1) {
      /* until the first command, repeat the initial state: a controller that subscribed after
         the first publication still gets its starting point */
      if (r->cycles == 0) publish_state(r);
      publish_status(r, 0);
      last_status = mono_s();
    }
  }
}

/* "A,B,C" of integers */
static int parse_triple(const char *s, int *out) {
  int a, b, c;
  char tail;
  if (sscanf(s, "%d,%d,%d%c", &a, &b, &c, &tail) != 3) return -1;
  out[0] = a;
  out[1] = b;
  out[2] = c;
  return 0;
}

static int write_summary(rig *r, const char *path, const double *pct, int have_pct) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f) return -1;
  fprintf(f, "{\n  \"plant_status\": \"%s\",\n", wmr_status_name(r->plant_status));
  const wmr_out *bad = r->traj.err ? &r->traj : r->cmds.err ? &r->cmds : r->canlog.err ? &r->canlog : NULL;
  if (bad)
    fprintf(f, "  \"io_error\": \"writing %s: %s\",\n", bad == &r->traj ? "trajectory.csv" : bad == &r->cmds ? "commands.csv" : "can.log",
            strerror(bad->err));
  fprintf(f, "  \"trajectory_rows\": %lld,\n  \"command_rows\": %lld,\n", wmr_out_data_rows(&r->traj), wmr_out_data_rows(&r->cmds));
  fprintf(f, "  \"clock\": \"%s\",\n  \"rate_hz\": %.17g,\n", r->lockstep ? "lockstep" : "realtime", r->rate);
  fprintf(f, "  \"t\": %.17g,\n  \"steps\": %lld,\n  \"cycles\": %lld,\n", r->d.t, r->d.step, r->cycles);
  fprintf(f, "  \"cmd_accepted\": %lld,\n  \"cmd_rejected\": %lld,\n  \"cmd_late\": %lld,\n", cmd_accepted(r),
          cmd_rejected(r), r->gate.late);
  fprintf(f, "  \"watchdog_trips\": %lld,\n", trips(r));
  if (r->can_fd >= 0) {
    fprintf(f, "  \"can_rx\": %lld,\n  \"can_accepted\": %lld,\n  \"can_rejected\": %lld,\n  \"can_ignored\": %lld,\n",
            r->bus.rx, r->bus.accepted, r->bus.rejected, r->bus.ignored);
    fprintf(f, "  \"can_rejected_by_reason\": {");
    for (int k = 1; k < WMR_ODRV_R_COUNT; k++)
      fprintf(f, "%s\"%s\": %lld", k > 1 ? ", " : "", wmr_odrv_reason_str(k), r->bus.rej[k]);
    fprintf(f, "},\n  \"odrive_protocol\": \"%s\",\n  \"axes\": [\n", r->ocfg.protocol == WMR_ODRV_PROTO_05 ? "0.5" : "0.6");
    for (int i = 0; i < WMR_ODRV_NAXES; i++) {
      const wmr_odrv_axis *a = &r->bus.axis[i];
      fprintf(f,
              "    {\"node\": %d, \"dir\": %d, \"axis_state\": %u, \"axis_error\": %u, \"control_mode\": %u, "
              "\"watchdog_trips\": %lld}%s\n",
              a->node_id, a->dir, (unsigned)a->axis_state, (unsigned)wmr_odrv_axis_error(&r->bus, i),
              (unsigned)a->ctrl.control_mode, a->watchdog_trips, i + 1 < WMR_ODRV_NAXES ? "," : "");
    }
    fprintf(f, "  ],\n");
  }
  fprintf(f, "  \"can_tx\": %lld,\n  \"can_tx_errors\": %lld,\n", r->can_tx, r->can_tx_err);
  if (have_pct)
    fprintf(f,
            "  \"late_us\": {\"min\": %.3f, \"p50\": %.3f, \"p99\": %.3f, \"p999\": %.3f, \"max\": %.3f},\n"
            "  \"overruns\": %lld,\n  \"iterations_missed\": %lld,\n",
            pct[0], pct[1], pct[2], pct[3], pct[4], r->lat.overruns, r->missed);
  fprintf(f, "  \"step_max_us\": %.3f\n}\n", r->step_max_us);
  if (fclose(f) != 0) {
    free(text);
    return -1;
  }
  const int rc = wmr_write_reserved(path, text, len), e = errno;
  free(text);
  errno = e; /* for the caller's message */
  return rc;
}

int main(int argc, char **argv) {
  static rig r; /* large (setup, latency histogram): not on the stack */
  static wmr_scn scn;
  const char *sets[256];
  int nsets = 0;
  const char *nodes_s = NULL, *dir_s = NULL;
  int encoder_rate_set = 0, heartbeat_rate_set = 0;
  r.rate = 1000;
  r.state_rate = 100;
  r.encoder_rate = 100;
  r.heartbeat_rate = 10;
  wmr_odrv_config_default(&r.ocfg);
  r.duration = -1;
  r.watchdog_ms = 100;
  r.torque_limit = 5;
  r.can_fd = -1;
  r.cmd_seq = -1;
  r.traj.fd = r.cmds.fd = r.canlog.fd = -1;
  snprintf(r.prefix, sizeof r.prefix, "WMR_");
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define OPT(name) (strcmp(a, name) == 0 && v && (i++, 1))
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return 0;
    } else if (OPT("--lcm")) {
      r.lcm_url = v;
    } else if (OPT("--prefix")) {
      if (strlen(v) >= sizeof r.prefix - 1 || strspn(v, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./") != strlen(v)) {
        fprintf(stderr, "wmr-rig: option --prefix: '%s' must be at most 62 characters of [A-Za-z0-9_-./]\n", v);
        return 2;
      }
      snprintf(r.prefix, sizeof r.prefix, "%s", v);
    } else if (OPT("--can")) {
      r.can_iface = v;
    } else if (OPT("--nodes")) {
      nodes_s = v;
    } else if (OPT("--axis-dir")) {
      dir_s = v;
    } else if (OPT("--odrive-protocol")) {
      if (strcmp(v, "0.5") == 0) r.ocfg.protocol = WMR_ODRV_PROTO_05;
      else if (strcmp(v, "0.6") == 0) r.ocfg.protocol = WMR_ODRV_PROTO_06;
      else {
        fprintf(stderr, "wmr-rig: option --odrive-protocol: '%s' is not 0.5 or 0.6\n", v);
        return 2;
      }
    } else if (OPT("--calibration")) {
      if (parse_double(a, v, 0, 3600, &r.ocfg.calib_s)) return 2;
    } else if (OPT("--torque-constant")) {
      if (parse_double(a, v, 1e-6, 1e3, &r.ocfg.torque_constant)) return 2;
    } else if (OPT("--bus-voltage")) {
      if (parse_double(a, v, 0.1, 1e4, &r.ocfg.bus_voltage)) return 2;
    } else if (OPT("--clock")) {
      if (strcmp(v, "realtime") == 0) r.lockstep = 0;
      else if (strcmp(v, "lockstep") == 0) r.lockstep = 1;
      else {
        fprintf(stderr, "wmr-rig: option --clock: '%s' is not realtime or lockstep\n", v);
        return 2;
      }
    } else if (OPT("--rate")) {
      if (parse_double(a, v, 1, 100000, &r.rate)) return 2;
    } else if (OPT("--state-rate")) {
      if (parse_double(a, v, 0.01, 100000, &r.state_rate)) return 2;
    } else if (OPT("--encoder-rate")) {
      if (parse_double(a, v, 0.01, 100000, &r.encoder_rate)) return 2;
      encoder_rate_set = 1;
    } else if (OPT("--heartbeat-rate")) {
      if (parse_double(a, v, 0.01, 100000, &r.heartbeat_rate)) return 2;
      heartbeat_rate_set = 1;
    } else if (OPT("--duration")) {
      if (parse_double(a, v, 0, 1e7, &r.duration)) return 2;
    } else if (OPT("--watchdog")) {
      if (parse_double(a, v, 0, 1e7, &r.watchdog_ms)) return 2;
    } else if (OPT("--torque-limit")) {
      if (parse_double(a, v, 1e-9, 1e6, &r.torque_limit)) return 2;
    } else if (OPT("--set")) {
      if (nsets == 256) {
        fprintf(stderr, "wmr-rig: too many --set options (max 256)\n");
        return 2;
      }
      sets[nsets++] = v;
    } else if (OPT("--out")) {
      r.outdir = v;
    } else if (strcmp(a, "--no-rt") == 0) {
      r.no_rt = 1;
    } else if (strcmp(a, "--quiet") == 0) {
      r.quiet = 1;
    } else if (a[0] == '-' || r.scenario) {
      fprintf(stderr, "wmr-rig: unexpected argument '%s'%s\n", a, a[0] == '-' && !v ? " (missing value?)" : "");
      usage();
      return 2;
    } else {
      r.scenario = a;
    }
#undef OPT
  }
  if (!r.scenario) {
    usage();
    return 2;
  }
  if (r.outdir && !r.outdir[0]) {
    fprintf(stderr, "wmr-rig: option --out: empty directory name\n");
    return 2;
  }
  if (nodes_s && (parse_triple(nodes_s, r.ocfg.node_ids) != 0)) {
    fprintf(stderr, "wmr-rig: option --nodes: '%s' is not three comma-separated integers\n", nodes_s);
    return 2;
  }
  if (dir_s && (parse_triple(dir_s, r.ocfg.dir) != 0 || abs(r.ocfg.dir[0]) != 1 || abs(r.ocfg.dir[1]) != 1 || abs(r.ocfg.dir[2]) != 1)) {
    fprintf(stderr, "wmr-rig: option --axis-dir: '%s' is not three comma-separated values of 1 or -1\n", dir_s);
    return 2;
  }
  /* the defaults follow a slow plant down; a rate asked for explicitly is checked */
  if (r.encoder_rate > r.rate && !encoder_rate_set) r.encoder_rate = r.rate;
  if (r.heartbeat_rate > r.rate && !heartbeat_rate_set) r.heartbeat_rate = r.rate;
  if (r.encoder_rate > r.rate || r.heartbeat_rate > r.rate) {
    fprintf(stderr, "wmr-rig: option --%s-rate: %g Hz is above the plant rate %g Hz\n", r.encoder_rate > r.rate ? "encoder" : "heartbeat",
            r.encoder_rate > r.rate ? r.encoder_rate : r.heartbeat_rate, r.rate);
    return 2;
  }

  char err[1024] = "";
  if (wmr_scn_load(&scn, r.scenario, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    return 2;
  }
  int rc = 0;
  for (int i = 0; rc == 0 && i < nsets; i++) rc = wmr_scn_set(&scn, sets[i], err, sizeof err);
  /* the plant period is 1/--rate: a --set solver.dt would run the plant faster or slower than
     the wall clock it is paced by (the file's solver.dt is replaced, as documented) */
  const wmr_scn_entry *dte = rc == 0 ? wmr_scn_find(&scn, "solver.dt") : NULL;
  if (dte && dte->line == 0) {
    snprintf(err, sizeof err, "--set: key 'solver.dt': the rig's step is 1/--rate (%.17g s at %g Hz); give --rate instead",
             1.0 / r.rate, r.rate);
    rc = -1;
  }
  char dtset[64];
  snprintf(dtset, sizeof dtset, "solver.dt=%.17g", 1.0 / r.rate);
  if (rc == 0) rc = wmr_scn_set(&scn, dtset, err, sizeof err);
  if (rc == 0) rc = wmr_setup_from_scenario(&scn, &r.su, err, sizeof err);
  long every = 1;
  if (rc == 0 && wmr_scn_int(&scn, "output.every", &every, 0, err, sizeof err) < 0) rc = -1; /* read, unused */
  if (rc == 0 && r.su.model.kind != WMR_MODEL_ROBOT) {
    snprintf(err, sizeof err, "%s: key 'model': the rig runs the robot (model = \"robot\")", r.scenario);
    rc = -1;
  }
  if (rc == 0 && wmr_scn_check_unused(&scn, err, sizeof err) != 0) rc = -1;
  if (rc != 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    wmr_setup_free(&r.su);
    wmr_scn_free(&scn);
    return 2;
  }
  if (r.duration < 0) r.duration = r.su.duration;
  r.max_cycles = llround(r.duration * r.rate);
  r.d = r.su.data0;
  r.ocfg.torque_limit = r.torque_limit;
  r.ocfg.watchdog_s = r.watchdog_ms * 1e-3;
  /* the LCM gate's watchdog cannot be off: --watchdog 0 turns off the CAN axes' only */
  if (wmr_gate_init(&r.gate, 3, r.torque_limit, r.watchdog_ms > 0 ? r.watchdog_ms * 1e-3 : 1e9) != 0 ||
      wmr_odrv_bus_init(&r.bus, &r.ocfg, 0.0) != 0) {
    fprintf(stderr, "wmr-rig: option --nodes: node ids must be distinct, in 0..63\n");
    return 2;
  }
  long long cap = r.max_cycles > 0 && r.max_cycles < 10000000 ? r.max_cycles + 1 : 600000;
  if (wmr_latency_init(&r.lat, cap, 1e6 / r.rate) != 0) {
    fprintf(stderr, "wmr-rig: out of memory for %lld latency samples\n", cap);
    return 2;
  }

  /* outputs first, so that nothing runs that could not be logged; exit 3: an output that cannot
     be created or written (README, "Executables") */
  char path[4200], tpath[4200], cpath[4200], lpath[4200];
  if (r.outdir) {
    if (wmr_mkdir_p(r.outdir) != 0) {
      fprintf(stderr, "wmr-rig: cannot create output directory '%s': %s\n", r.outdir, strerror(errno));
      return 3;
    }
    snprintf(path, sizeof path, "%s/summary.json", r.outdir);
    snprintf(tpath, sizeof tpath, "%s/trajectory.csv", r.outdir);
    snprintf(cpath, sizeof cpath, "%s/commands.csv", r.outdir);
    snprintf(lpath, sizeof lpath, "%s/can.log", r.outdir);
    /* the summary's space is taken first: a disk that fills during the run still gets it */
    const char *failed = wmr_reserve(path, SUMMARY_RESERVE) != 0 ? path
                         : wmr_out_open(&r.traj, tpath, 1) != 0 ? tpath
                         : wmr_out_open(&r.cmds, cpath, 1) != 0 ? cpath
                         : r.can_iface && wmr_out_open(&r.canlog, lpath, 0) != 0 ? lpath : NULL;
    if (failed) {
      fprintf(stderr, "wmr-rig: cannot write '%s': %s\n", failed, strerror(errno));
      return 3;
    }
    /* flushed together, in cycle(); the small logs also on their own when the trajectory stops
       growing (a halted plant still logs CAN frames) */
    r.traj.batch = SIZE_MAX;
    r.cmds.batch = r.canlog.batch = 4 * WMR_OUT_BATCH;
    if (wmr_traj_header(&r.traj, &r.su.model) != 0 || wmr_cmds_header(&r.cmds, r.su.model.nu) != 0) r.io_failed = 1;
  }

  r.lcm = lcm_create(r.lcm_url);
  if (!r.lcm) {
    fprintf(stderr, "wmr-rig: option --lcm: cannot create an LCM instance for '%s'\n", r.lcm_url ? r.lcm_url : "(default)");
    return 2;
  }
  snprintf(r.ch_cmd, sizeof r.ch_cmd, "%sCOMMAND", r.prefix);
  snprintf(r.ch_state, sizeof r.ch_state, "%sSTATE", r.prefix);
  snprintf(r.ch_status, sizeof r.ch_status, "%sSTATUS", r.prefix);
  lcm_subscription_t *sub = lcm_subscribe(r.lcm, r.ch_cmd, on_command, &r);
  if (r.can_iface && (r.can_fd = wmr_can_socket_open(r.can_iface, err, sizeof err)) < 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    return 2;
  }

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);

  if (!r.quiet)
    printf("wmr-rig: %s, %s clock at %g Hz, commands on %s%s, state on %s, status on %s\n", r.scenario,
           r.lockstep ? "lockstep" : "realtime", r.rate, r.can_fd >= 0 ? "CAN " : "", r.can_fd >= 0 ? r.can_iface : r.ch_cmd,
           r.ch_state, r.ch_status);
  fflush(stdout);
  if (!r.lockstep) try_realtime(&r);
  r.t_start = mono_s();
  if (r.lockstep) run_lockstep(&r);
  else run_realtime(&r);

  /* the end, whatever caused it: the last state row, the final status, flushed logs */
  if (r.traj.fd >= 0 && !r.io_failed && !r.row_written && wmr_traj_row(&r.traj, &r.su.model, &r.d) != 0) r.io_failed = 1;
  publish_state(&r);
  publish_status(&r, 1);
  double p[5] = {0, 0.5, 0.99, 0.999, 1.0}, pct[5] = {0};
  int have_pct = !r.lockstep && r.lat.n > 0;
  if (have_pct) wmr_latency_exact(&r.lat, p, 5, pct);
  int io_err = r.io_failed;
  if (r.outdir) {
    /* a log that failed keeps its whole rows; the others are closed where they are */
    if (wmr_out_close(&r.cmds) != 0) io_err = 1, wmr_out_report("wmr-rig", cpath, &r.cmds, "step");
    if (r.can_iface && wmr_out_close(&r.canlog) != 0) io_err = 1, wmr_out_report("wmr-rig", lpath, &r.canlog, "time");
    if (wmr_out_close(&r.traj) != 0) io_err = 1, wmr_out_report("wmr-rig", tpath, &r.traj, "t");
    if (write_summary(&r, path, pct, have_pct) != 0) {
      fprintf(stderr, "wmr-rig: error writing '%s': %s; it holds a placeholder, not the summary\n", path, strerror(errno));
      io_err = 1;
    }
    if (r.io_failed)
      fprintf(stderr, "wmr-rig: stopped at t = %.6f s (step %lld) at the failed write; %s has the summary\n", r.d.t, r.d.step, path);
  }
  if (!r.quiet) {
    printf("wmr-rig: t = %.3f s, %lld steps, plant %s; commands accepted %lld, rejected %lld, late %lld; watchdog trips %lld\n",
           r.d.t, r.d.step, wmr_status_name(r.plant_status), cmd_accepted(&r), cmd_rejected(&r), r.gate.late, trips(&r));
    if (r.can_fd >= 0)
      printf("  CAN: rx %lld (accepted %lld, rejected %lld, ignored %lld), tx %lld, tx errors %lld\n", r.bus.rx,
             r.bus.accepted, r.bus.rejected, r.bus.ignored, r.can_tx, r.can_tx_err);
    if (have_pct)
      printf("  lateness [us]: min %.1f  p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f; overruns %lld of %lld cycles; longest step %.1f us\n",
             pct[0], pct[1], pct[2], pct[3], pct[4], r.lat.overruns, r.lat.n, r.step_max_us);
  }
  lcm_unsubscribe(r.lcm, sub);
  lcm_destroy(r.lcm);
  if (r.can_fd >= 0) close(r.can_fd);
  wmr_latency_free(&r.lat);
  wmr_setup_free(&r.su);
  wmr_scn_free(&scn);
  if (io_err) return 3;
  return r.plant_status == WMR_OK ? 0 : 1;
}
