/* wmr-demo-controller: an example of the motor-controller firmware under test. It sees only what
 * real firmware sees, the three joints (theta_1, theta_2 drive encoders and the phi_3 steering
 * encoder), and commands the three torques, either over SocketCAN as ODrive CAN Simple frames or
 * over LCM (wmr.command_t / wmr.state_t). Velocity PI loops on the drive wheels, a PD position loop
 * on the steering, following a path given as a speed and steering profile (a lane change, or a
 * weave of alternating turns). At the end it prints the tracking error.
 *
 * Lockstep: over LCM every command advances the plant one period and the controller waits for the
 * state that echoes its seq; over CAN it sends the torques and then one SYNC per plant period, and
 * waits for the encoder estimates the plant sends after them. So a closed loop is reproducible.
 *
 * --fault KIND@T[+D] injects a fault the rig must survive (its tests, make soak) from T for D
 * seconds (default: to the end): silent stops sending; nan sends NaN torques; garbage sends what
 * is not a command (LCM: bytes that are no wmr.command_t; CAN: short, unknown and infinite-torque
 * frames); overlimit sends finite torques far above any limit; estop sends an emergency stop (LCM:
 * MODE_ESTOP commands; CAN: ODrive Estop frames). When the fault ends, the controller recovers as
 * firmware would: over LCM a MODE_IDLE clears the estop latch; over CAN every axis is brought up
 * again (Clear_Errors, torque control, closed loop), since a watchdog trip or an estop leaves an
 * ODrive axis in IDLE with an error. The summary then gives the tracking error after the fault.
 * Exit: 0 ok, 1 lost contact with the plant, 2 bad usage. */
#define _DEFAULT_SOURCE /* M_PI */
#include <errno.h>
#include <lcm/lcm.h>
#include <linux/can.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "can_socket.h"
#include "cli.h"
#include "odrive_can.h"
#include "state_msg.h"
#include "wmr_command_t.h"

/* the robot's inputs, in the order of its model (tools/model/model_robot.py): tau_1, tau_2 drive the
   rear wheels, tau_3 steers; the firmware's axes and plant view follow it */
enum { NU = WMR_GEN_ROBOT_NU, DRIVE_1 = WMR_GEN_ROBOT_U_TAU_1, DRIVE_2 = WMR_GEN_ROBOT_U_TAU_2, STEER = WMR_GEN_ROBOT_U_TAU_3 };

static volatile sig_atomic_t running = 1;
static void on_signal(int sig) {
  (void)sig;
  running = 0;
}

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-demo-controller [--lcm URL] [--prefix P] [--can IFACE] [--nodes A,B,C] [--axis-dir A,B,C] [--lockstep]\n"
          "         [--rate HZ] [--plant-rate HZ] [--duration S] [--path lane|weave|straight] [--speed M/S]\n"
          "         [--fault KIND@T[+D]] [--pace S] [--quiet]\n"
          "  Closes the loop around wmr-rig: PI on the drive wheel rates, PD on the steering angle.\n"
          "  --rate: control rate (default 100 Hz); --plant-rate: the rig's --rate (default 1000), in\n"
          "  lockstep the controller advances plant-rate/rate periods per control tick; --pace S (lockstep\n"
          "  over LCM): at most one plant period per S seconds of wall time (default 0: as fast as it can),\n"
          "  for recorders such as lcm-logger that drop messages when they fall a few ms behind.\n"
          "  With --can the commands go out as ODrive torque frames (nodes of theta_1, theta_2, phi_3), else\n"
          "  on LCM; --axis-dir: the rig's axis directions (default -1,-1,1), motor = dir * joint.\n"
          "  --fault KIND@T[+D]: from T for D s (default: to the end) KIND = silent, nan, garbage,\n"
          "  overlimit or estop; then the controller recovers (estop cleared, axes re-armed).\n"
          "  A run that ends cleanly leaves the plant safe: IDLE on every axis (CAN), a MODE_IDLE command\n"
          "  (LCM, real time).\n");
}

enum { FAULT_NONE, FAULT_SILENT, FAULT_NAN, FAULT_GARBAGE, FAULT_OVERLIMIT, FAULT_ESTOP, FAULT_COUNT };
static const char *const kFaultNames[FAULT_COUNT] = {"none", "silent", "nan", "garbage", "overlimit", "estop"};
/* finite and far above any torque limit the rig takes (its default is 5 N m) */
static const double kOverLimit = 1e3;
/* the tracking error after a fault is taken from this long after its end (the loops settle) */
static const double kSettle = 2.0;
/* After arming an axis, how long its heartbeats may still show it disarmed (one heartbeat period
   of 100 ms, the firmware's default, and the state change) before a re-arm is due; also the least
   time between two re-arms of one axis, so that a plant that keeps tripping is not flooded. */
static const double kRearmGap = 0.5;

enum { O_LCM = 256, O_PREFIX, O_CAN, O_NODES, O_AXIS_DIR, O_LOCKSTEP, O_RATE, O_PLANT_RATE, O_DURATION, O_PATH, O_SPEED,
       O_FAULT, O_PACE, O_QUIET };
static const struct option kOptions[] = {
    {"help", no_argument, NULL, 'h'},
    {"lcm", required_argument, NULL, O_LCM},
    {"prefix", required_argument, NULL, O_PREFIX},
    {"can", required_argument, NULL, O_CAN},
    {"nodes", required_argument, NULL, O_NODES},
    {"axis-dir", required_argument, NULL, O_AXIS_DIR},
    {"lockstep", no_argument, NULL, O_LOCKSTEP},
    {"rate", required_argument, NULL, O_RATE},
    {"plant-rate", required_argument, NULL, O_PLANT_RATE},
    {"duration", required_argument, NULL, O_DURATION},
    {"path", required_argument, NULL, O_PATH},
    {"speed", required_argument, NULL, O_SPEED},
    {"fault", required_argument, NULL, O_FAULT},
    {"pace", required_argument, NULL, O_PACE},
    {"quiet", no_argument, NULL, O_QUIET},
    {NULL, 0, NULL, 0},
};

typedef struct {
  const char *lcm_url, *can_iface, *path;
  char prefix[64], ch_cmd[96], ch_state[96];
  int nodes[NU], dir[NU], lockstep, quiet, fault;
  double rate, plant_rate, duration, speed, fault_t, fault_d, pace;
  long long fault_sent;     /* messages (LCM) or frames (CAN) that carried the fault; silent: ticks */
  /* plant view */
  double pos[NU], vel[NU]; /* theta_1, theta_2, phi_3 [rad], rates [rad/s] */
  int have[NU];
  wmr_terrain flat;         /* the model whose states the plant sends (its sizes, names) */
  wmr_model model;
  long long bad_states;     /* state-channel messages that are not the robot's wmr.state_t */
  long long state_seq, state_step;
  int got_state;
  double plant_t, x_c, y_c, gamma;
  /* I/O */
  lcm_t *lcm;
  int can_fd;
  long long session, seq; /* this process' boot id (wmr.command_t.session) and the next seq */
  /* control */
  double integ[2];
  double sum_e2[NU], max_e[NU];
  long long n_e;
  double after_e2[NU];      /* squared tracking error from kSettle after the fault's end */
  long long n_after;
  double armed_t[NU];       /* control time of the last arming of each axis (CAN) [s] */
  long long rearms;         /* axes re-armed after a trip this controller did not cause (CAN) */
} ctl;

/* geometry the firmware is configured with (the plant's defaults, docs/design.md §4.8) */
static const double kWheelRadius = 0.30; /* rim + tube radius [m] */
static const double kTrack = 1.0;        /* rear wheel separation [m] */
static const double kBase = 1.0;         /* rear axle to the front wheel [m] */
static const double kTauMax = 4.5;       /* [N m], inside the rig's default limit of 5 */

static double clampd(double x, double l) { return x > l ? l : (x < -l ? -l : x); }

/* the path as a speed and a steering angle over time */
static void reference(const ctl *c, double t, double *v, double *phi) {
  *v = c->speed * (t < 1.0 ? t : 1.0);
  *phi = 0.0;
  if (strcmp(c->path, "lane") == 0) {
    if (t > 2.0 && t < 6.0) *phi = 0.25 * sin(2 * M_PI * (t - 2.0) / 4.0); /* left, then right: one lane over */
  } else if (strcmp(c->path, "weave") == 0) {
    if (t > 1.0) *phi = 0.3 * sin(2 * M_PI * (t - 1.0) / 6.0);
  }
}

/* One control tick: torques from the joint readings. Forward motion is negative theta (the
   wheels turn about +x_p, the robot drives along +y_p). Wheel 1 is on the +x_p (right) side, so a
   left turn (phi > 0) needs it faster. applied: the torques reach the plant this tick; while a fault
   keeps them from it, the integrators hold (they would wind up against a plant that coasts, and
   the recovery would start at full torque). */
static void control(ctl *c, double t, double dt, double *tau, int applied) {
  double v, phi;
  reference(c, t, &v, &phi);
  double kappa = tan(phi) / kBase;
  double w_ref[2] = {-v * (1 + 0.5 * kTrack * kappa) / kWheelRadius, -v * (1 - 0.5 * kTrack * kappa) / kWheelRadius};
  const double kp = 4.0, ki = 8.0, kps = 8.0, kds = 1.5;
  double e[NU];
  _Static_assert(DRIVE_1 == 0 && DRIVE_2 == 1, "the drive loops are inputs 0 and 1");
  for (int i = DRIVE_1; i <= DRIVE_2; i++) {
    e[i] = w_ref[i] - c->vel[i];
    double u = kp * e[i] + ki * c->integ[i];
    if (applied && (fabs(u) < kTauMax || u * e[i] < 0)) c->integ[i] += e[i] * dt; /* anti-windup */
    tau[i] = clampd(kp * e[i] + ki * c->integ[i], kTauMax);
  }
  /* the steering joint turns freely: the error is taken modulo a turn, so a steering spun round
     (a torque fault over CAN is clamped, not refused) comes back the short way */
  e[STEER] = remainder(phi - c->pos[STEER], 2 * M_PI);
  tau[STEER] = clampd(kps * e[STEER] - kds * c->vel[STEER], kTauMax);
  if (t > 1.5) { /* tracking error after the start-up transient */
    for (int i = 0; i < NU; i++) {
      c->sum_e2[i] += e[i] * e[i];
      if (fabs(e[i]) > c->max_e[i]) c->max_e[i] = fabs(e[i]);
    }
    c->n_e++;
    if (c->fault != FAULT_NONE && t >= c->fault_t + c->fault_d + kSettle) {
      for (int i = 0; i < NU; i++) c->after_e2[i] += e[i] * e[i];
      c->n_after++;
    }
  }
}

/* ---------- LCM ---------- */

/* Raw subscription: the lengths are checked before lcm-gen's decoder allocates by them, and a
   state of another model is ignored (said once) instead of read out of its bounds. */
static void on_state(const lcm_recv_buf_t *rb, const char *ch, void *user) {
  ctl *c = user;
  const wmr_model *m = &c->model;
  char why[160] = "";
  static wmr_data d;
  wmr_state_msg_meta meta;
  if (wmr_state_msg_read(m, rb->data, rb->data_size, &d, &meta, why, sizeof why) != 0) {
    if (c->bad_states++ == 0) fprintf(stderr, "wmr-demo-controller: %s: ignoring a message that is not the robot's wmr.state_t (%s)\n", ch, why);
    return;
  }
  c->state_seq = meta.cmd_seq;
  c->x_c = d.q[WMR_ROBOT_XC];
  c->y_c = d.q[WMR_ROBOT_YC];
  c->gamma = d.q[WMR_ROBOT_GAMMA];
  for (int i = 0; i < NU; i++) {
    const int k = wmr_input_coord(m, i);
    c->pos[i] = d.q[k];
    c->vel[i] = d.qd[k];
    c->have[i] = 1;
  }
  c->state_step = d.step;
  c->plant_t = d.t;
  c->got_state = 1;
}

static void send_lcm(ctl *c, const double *tau, int mode) {
  wmr_command_t m;
  double store[NU];
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  wmr_command_to_msg(NU, (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000, c->session, c->seq++, tau, mode, store, &m);
  wmr_command_t_publish(c->lcm, c->ch_cmd, &m);
}

/* waits for a state with cmd_seq >= want (lockstep); 0 ok, -1 timeout */
static int wait_state_seq(ctl *c, long long want, int timeout_ms) {
  int waited = 0;
  while (running && (!c->got_state || c->state_seq < want)) {
    int rc = lcm_handle_timeout(c->lcm, 50);
    if (rc < 0) return -1;
    if (rc == 0 && (waited += 50) >= timeout_ms) return -1;
  }
  return running ? 0 : -1;
}

/* ---------- CAN ---------- */

static int can_tx(ctl *c, const struct can_frame *f) {
  /* blocking send: on a full queue the controller waits rather than drop a command */
  for (int tries = 0; tries < 1000; tries++) {
    if (send(c->can_fd, f, sizeof *f, 0) == (ssize_t)sizeof *f) return 0;
    if (errno != ENOBUFS && errno != EINTR) break;
    struct timespec ts = {0, 100000};
    nanosleep(&ts, NULL);
  }
  fprintf(stderr, "wmr-demo-controller: CAN send: %s\n", strerror(errno));
  return -1;
}

static int node_axis(const ctl *c, int node) {
  for (int i = 0; i < NU; i++)
    if (c->nodes[i] == node) return i;
  return -1;
}

/* An encoder frame of one of our nodes updates that joint's reading [rad, rad/s]. */
static void take_encoder(ctl *c, const struct can_frame *f) {
  int node;
  float pos, vel;
  if (wmr_odrv_parse_encoder(f, &node, &pos, &vel) != 0) return;
  int a = node_axis(c, node);
  if (a < 0) return;
  c->pos[a] = c->dir[a] * 2 * M_PI * (double)pos;
  c->vel[a] = c->dir[a] * 2 * M_PI * (double)vel;
  c->have[a] = 1;
}

/* Reads frames until timeout_ms passes with nothing or all three encoders are fresh. */
static int can_wait_encoders(ctl *c, int timeout_ms) {
  memset(c->have, 0, sizeof c->have);
  for (;;) {
    int all = 1;
    for (int i = 0; i < NU; i++) all &= c->have[i];
    if (!running || all) break;
    struct pollfd p = {.fd = c->can_fd, .events = POLLIN};
    int n = poll(&p, 1, timeout_ms);
    if (n <= 0) return -1;
    struct can_frame f;
    if (recv(c->can_fd, &f, sizeof f, 0) != (ssize_t)sizeof f) continue;
    take_encoder(c, &f);
  }
  return running ? 0 : -1;
}

/* Reads what the plant sent since the last tick: encoders, and heartbeats. A heartbeat that shows
   an axis out of closed-loop control while this controller has not disarmed it (a watchdog trip
   after a period the loop missed, an error) is answered as ODrive host code answers one: clear
   the errors and request closed-loop control again, once per kRearmGap an axis, counted. During
   a fault the controller is the cause (an estop) or hung (silent), so it does not re-arm then. */
static int can_drain(ctl *c, double t, int in_fault) {
  struct can_frame f;
  int lost = 0;
  while (!lost && recv(c->can_fd, &f, sizeof f, MSG_DONTWAIT) == (ssize_t)sizeof f) {
    take_encoder(c, &f);
    int node, a;
    uint32_t err;
    uint8_t state;
    if (in_fault || wmr_odrv_parse_heartbeat(&f, &node, &err, &state) != 0 || (a = node_axis(c, node)) < 0 ||
        state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL || t - c->armed_t[a] < kRearmGap)
      continue;
    fprintf(stderr, "wmr-demo-controller: t = %.3f s: node %d in state %u with error 0x%x: re-armed\n", t, node,
            (unsigned)state, (unsigned)err);
    wmr_odrv_cmd_clear_errors(node, &f);
    lost |= can_tx(c, &f);
    wmr_odrv_cmd_axis_state(node, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    lost |= can_tx(c, &f);
    c->armed_t[a] = t;
    c->rearms++;
  }
  return lost ? -1 : 0;
}

static int can_send_torques(ctl *c, const double *tau, int fault) {
  struct can_frame f;
  for (int i = 0; i < NU; i++) {
    if (fault == FAULT_ESTOP) { /* once, at the start of the window; then the axes are IDLE */
      wmr_odrv_cmd_estop(c->nodes[i], &f);
      if (can_tx(c, &f)) return -1;
      c->fault_sent++;
      continue;
    }
    if (fault == FAULT_GARBAGE) {
      c->fault_sent += 3;
      /* a frame too short for its payload, an unknown command, and an infinite torque (any
         finite one is clamped, as the firmware clamps it) */
      wmr_odrv_cmd_torque(c->nodes[i], (float)(c->dir[i] * tau[i]), 4, &f);
      f.can_dlc = 2;
      if (can_tx(c, &f)) return -1;
      f.can_id = (canid_t)(c->nodes[i] << 5 | 0x1F);
      f.can_dlc = 8;
      if (can_tx(c, &f)) return -1;
      wmr_odrv_cmd_torque(c->nodes[i], INFINITY, 8, &f);
      if (can_tx(c, &f)) return -1;
      continue;
    }
    float v = fault == FAULT_NAN ? NAN : fault == FAULT_OVERLIMIT ? (float)(c->dir[i] * kOverLimit) : (float)(c->dir[i] * tau[i]);
    if (fault != FAULT_NONE) c->fault_sent++;
    /* alternate the two lengths real host code uses: payload only, or the DBC's 8 bytes */
    wmr_odrv_cmd_torque(c->nodes[i], v, (i % 2) ? 8 : 4, &f);
    if (can_tx(c, &f)) return -1;
  }
  return 0;
}

/* KIND@T or KIND@T+D */
/* bring the axes up as ODrive host code does: clear errors, torque control (a stock ODrive starts
   in position control), closed-loop control; then ask for the encoders (the starting point). The
   same after a fault: a watchdog trip or an estop leaves an axis in IDLE with an error. */
static int can_bring_up(ctl *c, double t) {
  struct can_frame f;
  int lost = 0;
  for (int i = 0; i < NU && !lost; i++) {
    wmr_odrv_cmd_clear_errors(c->nodes[i], &f);
    lost |= can_tx(c, &f);
    wmr_odrv_cmd_controller_mode(c->nodes[i], WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH, &f);
    lost |= can_tx(c, &f);
    wmr_odrv_cmd_axis_state(c->nodes[i], WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    lost |= can_tx(c, &f);
    wmr_odrv_encoder_request(c->nodes[i], &f);
    lost |= can_tx(c, &f);
    c->armed_t[i] = t;
  }
  return lost ? -1 : 0;
}

static int parse_fault(const char *s, int *kind, double *t, double *d) {
  const char *at = strchr(s, '@');
  if (!at) return -1;
  size_t n = (size_t)(at - s);
  *kind = FAULT_NONE;
  for (int k = FAULT_SILENT; k < FAULT_COUNT; k++)
    if (n == strlen(kFaultNames[k]) && strncmp(s, kFaultNames[k], n) == 0) *kind = k;
  if (*kind == FAULT_NONE) return -1;
  char *e;
  *t = strtod(at + 1, &e);
  if (e == at + 1 || !isfinite(*t) || *t < 0) return -1;
  *d = INFINITY;
  if (*e == '+') {
    const char *ds = e + 1;
    *d = strtod(ds, &e);
    if (e == ds || !isfinite(*d) || *d <= 0) return -1;
  }
  return *e ? -1 : 0;
}

static void sleep_until(struct timespec *next, double period) {
  long long ns = llround(period * 1e9);
  next->tv_nsec += ns % 1000000000LL;
  next->tv_sec += ns / 1000000000LL;
  if (next->tv_nsec >= 1000000000L) {
    next->tv_nsec -= 1000000000L;
    next->tv_sec++;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, next, NULL) == EINTR && running) {
  }
}

static void ctl_defaults(ctl *c) {
  c->rate = 100;
  c->plant_rate = 1000;
  c->duration = 10;
  c->speed = 0.5;
  c->path = "lane";
  c->can_fd = -1;
  c->state_seq = -1;
  { /* a boot id: the wall clock's nanoseconds and the pid, so that every process has its own */
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    c->session = ((long long)now.tv_sec * 1000000000LL + now.tv_nsec) ^ ((long long)getpid() << 40);
  }
  c->nodes[0] = 0, c->nodes[1] = 1, c->nodes[2] = 2;
  c->dir[0] = -1, c->dir[1] = -1, c->dir[2] = 1; /* the rig's default --axis-dir */
  snprintf(c->prefix, sizeof c->prefix, "WMR_");
}

/* One option. -1 to go on, or the exit status (0 after --help, 2 for bad input). */
static int take_option(ctl *c, int o, const char *a, const char *v) {
  char *e = NULL;
  switch (o) {
  case 'h':
    usage();
    return 0;
  case O_LCM:
    c->lcm_url = v;
    return -1;
  case O_PREFIX:
    snprintf(c->prefix, sizeof c->prefix, "%s", v);
    return -1;
  case O_CAN:
    c->can_iface = v;
    return -1;
  case O_NODES: {
    char tail;
    if (sscanf(v, "%d,%d,%d%c", &c->nodes[0], &c->nodes[1], &c->nodes[2], &tail) != 3) {
      fprintf(stderr, "wmr-demo-controller: option --nodes: '%s' is not three comma-separated integers\n", v);
      return 2;
    }
    return -1;
  }
  case O_AXIS_DIR: {
    char tail;
    if (sscanf(v, "%d,%d,%d%c", &c->dir[0], &c->dir[1], &c->dir[2], &tail) != 3 || abs(c->dir[0]) != 1 ||
        abs(c->dir[1]) != 1 || abs(c->dir[2]) != 1) {
      fprintf(stderr, "wmr-demo-controller: option --axis-dir: '%s' is not three comma-separated values of 1 or -1\n", v);
      return 2;
    }
    return -1;
  }
  case O_LOCKSTEP:
    c->lockstep = 1;
    return -1;
  case O_QUIET:
    c->quiet = 1;
    return -1;
  case O_PATH:
    if (strcmp(v, "lane") && strcmp(v, "weave") && strcmp(v, "straight")) {
      fprintf(stderr, "wmr-demo-controller: option --path: '%s' is not lane, weave or straight\n", v);
      return 2;
    }
    c->path = v;
    return -1;
  case O_FAULT:
    if (parse_fault(v, &c->fault, &c->fault_t, &c->fault_d)) {
      fprintf(stderr, "wmr-demo-controller: option --fault: '%s' is not KIND@T or KIND@T+D (KIND silent, nan, garbage, "
                      "overlimit or estop; T >= 0, D > 0 seconds)\n", v);
      return 2;
    }
    return -1;
  case O_RATE:
  case O_PLANT_RATE:
  case O_DURATION:
  case O_SPEED:
  case O_PACE: {
    double x = strtod(v, &e);
    if (e == v || *e || !isfinite(x) || x <= 0 || x > 1e6) {
      fprintf(stderr, "wmr-demo-controller: option %s: '%s' is not a positive number\n", a, v);
      return 2;
    }
    if (o == O_RATE) c->rate = x;
    else if (o == O_PLANT_RATE) c->plant_rate = x;
    else if (o == O_PACE) c->pace = x;
    else if (o == O_DURATION) c->duration = x;
    else c->speed = x;
    return -1;
  }
  default: /* a positional argument, an unknown option, one not spelled exactly or without its value */
    fprintf(stderr, "wmr-demo-controller: unexpected argument '%s'\n", a);
    usage();
    return 2;
  }
}

/* Returns -1 to go on, or the exit status; *sub: plant periods per control tick. */
static int parse_options(int argc, char **argv, ctl *c, long long *sub) {
  int o, at;
  const char *v;
  while ((o = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    const int rc = take_option(c, o, argv[at], v);
    if (rc >= 0) return rc;
  }
  *sub = llround(c->plant_rate / c->rate);
  if (*sub < 1 || fabs((double)*sub * c->rate - c->plant_rate) > 1e-9 * c->plant_rate) {
    fprintf(stderr, "wmr-demo-controller: --plant-rate %g must be a whole multiple of --rate %g\n", c->plant_rate, c->rate);
    return 2;
  }
  return -1;
}

/* LCM, the model (for the state's names), the state subscription, the CAN socket. 0 or 2. */
static int open_io(ctl *c, lcm_subscription_t **ssub) {
  snprintf(c->ch_cmd, sizeof c->ch_cmd, "%sCOMMAND", c->prefix);
  snprintf(c->ch_state, sizeof c->ch_state, "%sSTATE", c->prefix);
  c->lcm = lcm_create(c->lcm_url);
  if (!c->lcm) {
    fprintf(stderr, "wmr-demo-controller: option --lcm: cannot create an LCM instance\n");
    return 2;
  }
  if (wmr_terrain_plane(&c->flat, 0, 0, 0) != WMR_OK || wmr_model_robot(&c->model, &c->flat, NULL) != WMR_OK ||
      c->model.nu != NU) {
    fprintf(stderr, "wmr-demo-controller: cannot build the robot model\n");
    return 2;
  }
  *ssub = lcm_subscribe(c->lcm, c->ch_state, on_state, c);
  if (c->can_iface) {
    char err[256];
    if ((c->can_fd = wmr_can_socket_open(c->can_iface, err, sizeof err)) < 0) {
      fprintf(stderr, "wmr-demo-controller: %s\n", err);
      return 2;
    }
  }
  return 0;
}

/* The plant's first answer: its encoders (CAN, after bringing the axes up) or its state. 1: none. */
static int connect_plant(ctl *c) {
  if (c->can_fd >= 0) {
    if (can_bring_up(c, 0.0) != 0) return 1;
    if (can_wait_encoders(c, 5000) != 0) {
      fprintf(stderr, "wmr-demo-controller: no encoder estimates from the plant on %s\n", c->can_iface);
      return 1;
    }
  } else if (wait_state_seq(c, -1, 5000) != 0) {
    fprintf(stderr, "wmr-demo-controller: no state from the plant on %s\n", c->ch_state);
    return 1;
  }
  return 0;
}

/* The loop's state across ticks. */
typedef struct {
  double dt;
  long long sub;                 /* plant periods per control tick */
  struct timespec next, paced;   /* the tick's deadline; lockstep --pace */
  int in_fault, fault_over, lost;
} run_state;

/* The fault is over: recover as firmware would. */
static void recover(ctl *c, run_state *rs, double t) {
  rs->fault_over = 1;
  if (c->can_fd >= 0) {
    rs->lost = can_bring_up(c, t) != 0;
  } else if (c->fault == FAULT_ESTOP) { /* MODE_IDLE releases the latch; the next command re-arms */
    const double zero[NU] = {0};
    send_lcm(c, zero, WMR_COMMAND_T_MODE_IDLE);
    if (c->lockstep && wait_state_seq(c, c->seq - 1, 5000) != 0) rs->lost = 1;
  }
}

static void tick_can(ctl *c, run_state *rs, double t, const double *tau, int fault, int fault_starts) {
  /* an estop is sent once; the axes are IDLE after it until the recovery */
  if ((fault != FAULT_ESTOP || fault_starts) && can_send_torques(c, tau, fault)) rs->lost = 1;
  if (!c->lockstep) return;
  struct can_frame f;
  for (long long j = 0; j < rs->sub && !rs->lost; j++) {
    wmr_odrv_cmd_sync(&f);
    rs->lost |= can_tx(c, &f);
  }
  /* the plant sends the encoders after the cycle that completes the tick (its encoder rate
     equals our control rate) */
  if (!rs->lost && can_wait_encoders(c, 5000) != 0) {
    fprintf(stderr, "wmr-demo-controller: plant stopped answering at t = %.3f s\n", t);
    rs->lost = 1;
  }
}

static void tick_lcm(ctl *c, run_state *rs, double t, double *tau, int fault) {
  if (fault == FAULT_NAN) tau[0] = NAN;
  if (fault == FAULT_OVERLIMIT) tau[1] = kOverLimit;
  /* an estop command is valid (it advances a lockstep plant); the others are rejected */
  const int rejected = fault != FAULT_NONE && fault != FAULT_ESTOP;
  for (long long j = 0; j < (c->lockstep ? rs->sub : 1) && !rs->lost; j++) {
    if (fault == FAULT_GARBAGE) {
      static const char kJunk[] = "not a wmr.command_t";
      lcm_publish(c->lcm, c->ch_cmd, kJunk, sizeof kJunk);
    } else {
      send_lcm(c, tau, fault == FAULT_ESTOP ? WMR_COMMAND_T_MODE_ESTOP : WMR_COMMAND_T_MODE_TORQUE);
    }
    if (fault != FAULT_NONE) c->fault_sent++;
    if (c->lockstep && wait_state_seq(c, rejected ? -1 : c->seq - 1, 5000) != 0) {
      fprintf(stderr, "wmr-demo-controller: plant stopped answering at t = %.3f s\n", t);
      rs->lost = 1;
    }
    if (c->lockstep && rejected) lcm_handle_timeout(c->lcm, 20); /* rejected: the answer is the old state */
    if (c->lockstep && c->pace > 0) sleep_until(&rs->paced, c->pace);
  }
}

/* Control tick k: read, control, the fault schedule, the commands, the period. */
static void tick(ctl *c, run_state *rs, long long k) {
  double t = (double)k * rs->dt, tau[NU];
  if (!c->lockstep && c->can_fd < 0) lcm_handle_timeout(c->lcm, 0);
  int fault = (c->fault != FAULT_NONE && t >= c->fault_t && t < c->fault_t + c->fault_d) ? c->fault : FAULT_NONE;
  if (!c->lockstep && c->can_fd >= 0 && can_drain(c, t, fault != FAULT_NONE || rs->in_fault)) rs->lost = 1;
  control(c, t, rs->dt, tau, fault == FAULT_NONE);
  const int fault_starts = fault != FAULT_NONE && !rs->in_fault;
  if (rs->in_fault && fault == FAULT_NONE) recover(c, rs, t);
  rs->in_fault = fault != FAULT_NONE;
  if (fault == FAULT_SILENT) {
    c->fault_sent++;
    /* stop talking but stay alive, like hung firmware; lockstep plants wait for us */
    if (!c->lockstep) sleep_until(&rs->next, rs->dt);
    else {
      struct timespec ts = {0, 10000000};
      nanosleep(&ts, NULL);
    }
    return;
  }
  if (c->can_fd >= 0) tick_can(c, rs, t, tau, fault, fault_starts);
  else tick_lcm(c, rs, t, tau, fault);
  if (!c->lockstep) sleep_until(&rs->next, rs->dt);
}

/* Leave the axes safe, as firmware shutting down would. */
static void shut_down(ctl *c, const run_state *rs) {
  if (c->can_fd >= 0 && !rs->lost) {
    struct can_frame f;
    for (int i = 0; i < NU; i++) {
      wmr_odrv_cmd_axis_state(c->nodes[i], WMR_ODRV_STATE_IDLE, &f);
      can_tx(c, &f);
    }
  } else if (!rs->lost && !c->lockstep && (c->fault == FAULT_NONE || rs->fault_over)) {
    /* the same over LCM: zero torque on purpose, so that the rig's watchdog takes the silence
       after it for no trip (rig/loop/gate.h); in lockstep a command would advance the plant, and its
       watchdog runs on plant time. A run that ends inside its fault ends as faulty firmware would,
       untidily. */
    double zero[NU] = {0};
    send_lcm(c, zero, WMR_COMMAND_T_MODE_IDLE);
  }
}

static void report(const ctl *c, long long k) {
  double n = c->n_e > 0 ? (double)c->n_e : 1.0;
  printf("wmr-demo-controller: %lld ticks at %g Hz over %s (%s%s), path %s\n", k, c->rate,
         c->can_fd >= 0 ? "CAN" : "LCM", c->lockstep ? "lockstep" : "realtime", c->fault ? ", with a fault" : "", c->path);
  printf("  tracking error (rms / max): wheel 1 %.4f / %.4f rad/s, wheel 2 %.4f / %.4f rad/s, steering %.4f / %.4f rad\n",
         sqrt(c->sum_e2[0] / n), c->max_e[0], sqrt(c->sum_e2[1] / n), c->max_e[1], sqrt(c->sum_e2[2] / n), c->max_e[2]);
  if (c->can_fd >= 0) printf("  axes re-armed after a trip this controller did not cause: %lld\n", c->rearms);
  if (c->got_state)
    printf("  plant at t = %.3f s: x_c %.4f m, y_c %.4f m, yaw %.4f rad\n", c->plant_t, c->x_c, c->y_c, c->gamma);
  if (c->fault != FAULT_NONE) {
    printf("  fault %s from t = %g s", kFaultNames[c->fault], c->fault_t);
    if (isfinite(c->fault_d)) printf(" for %g s", c->fault_d);
    printf(": %lld %s", c->fault_sent, c->fault == FAULT_SILENT ? "ticks silent" : c->can_fd >= 0 ? "frames" : "messages");
    if (c->n_after > 0)
      printf("; tracking error after it (rms, from t = %g s): wheel 1 %.4f rad/s, wheel 2 %.4f rad/s, steering %.4f rad",
             c->fault_t + c->fault_d + kSettle, sqrt(c->after_e2[0] / (double)c->n_after), sqrt(c->after_e2[1] / (double)c->n_after),
             sqrt(c->after_e2[2] / (double)c->n_after));
    printf("\n");
  }
}

/* parse, open, connect, run, shut down, report */
int main(int argc, char **argv) {
  static ctl c;
  ctl_defaults(&c);
  run_state rs = {0};
  int rc = parse_options(argc, argv, &c, &rs.sub);
  if (rc >= 0) return rc;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  lcm_subscription_t *ssub = NULL;
  if ((rc = open_io(&c, &ssub)) != 0) return rc;
  rs.dt = 1.0 / c.rate;
  const long long ticks = llround(c.duration * c.rate);
  rs.lost = connect_plant(&c);
  clock_gettime(CLOCK_MONOTONIC, &rs.next);
  rs.paced = rs.next;
  long long k = 0;
  for (; k < ticks && running && !rs.lost; k++) tick(&c, &rs, k);
  shut_down(&c, &rs);
  if (!c.quiet) report(&c, k);
  lcm_unsubscribe(c.lcm, ssub);
  lcm_destroy(c.lcm);
  if (c.can_fd >= 0) close(c.can_fd);
  return rs.lost ? 1 : 0;
}
