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
 * Exit: 0 ok, 1 lost contact with the plant, 2 bad usage.
 *
 * This file is its loop: open, connect, the ticks, the recovery, the shutdown, the summary (its
 * other parts: controller.h). */
#include <errno.h>
#include <lcm/lcm.h>
#include <linux/can.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "can_socket.h"
#include "controller.h"
#include "controller_args.h"
#include "controller_can.h"
#include "controller_law.h"
#include "controller_lcm.h"
#include "odrive_can.h"
#include "wmr_command_t.h"

volatile sig_atomic_t ctl_running = 1;
static void on_signal(int sig) {
  (void)sig;
  ctl_running = 0;
}

static void sleep_until(struct timespec *next, double period) {
  long long ns = llround(period * 1e9);
  next->tv_nsec += ns % 1000000000LL;
  next->tv_sec += ns / 1000000000LL;
  if (next->tv_nsec >= 1000000000L) {
    next->tv_nsec -= 1000000000L;
    next->tv_sec++;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, next, NULL) == EINTR && ctl_running) {
  }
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
  *ssub = ctl_lcm_subscribe(c);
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
    if (ctl_can_bring_up(c, 0.0) != 0) return 1;
    if (ctl_can_wait_encoders(c, 5000) != 0) {
      fprintf(stderr, "wmr-demo-controller: no encoder estimates from the plant on %s\n", c->can_iface);
      return 1;
    }
  } else if (ctl_wait_state_seq(c, -1, 5000) != 0) {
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
    rs->lost = ctl_can_bring_up(c, t) != 0;
  } else if (c->fault == FAULT_ESTOP) { /* MODE_IDLE releases the latch; the next command re-arms */
    const double zero[NU] = {0};
    ctl_send_lcm(c, zero, WMR_COMMAND_T_MODE_IDLE);
    if (c->lockstep && ctl_wait_state_seq(c, c->seq - 1, 5000) != 0) rs->lost = 1;
  }
}

static void tick_can(ctl *c, run_state *rs, double t, const double *tau, int fault, int fault_starts) {
  /* an estop is sent once; the axes are IDLE after it until the recovery */
  if ((fault != FAULT_ESTOP || fault_starts) && ctl_can_send_torques(c, tau, fault)) rs->lost = 1;
  if (!c->lockstep) return;
  struct can_frame f;
  for (long long j = 0; j < rs->sub && !rs->lost; j++) {
    wmr_odrv_cmd_sync(&f);
    rs->lost |= ctl_can_tx(c, &f);
  }
  /* the plant sends the encoders after the cycle that completes the tick (its encoder rate
     equals our control rate) */
  if (!rs->lost && ctl_can_wait_encoders(c, 5000) != 0) {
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
      ctl_send_lcm(c, tau, fault == FAULT_ESTOP ? WMR_COMMAND_T_MODE_ESTOP : WMR_COMMAND_T_MODE_TORQUE);
    }
    if (fault != FAULT_NONE) c->fault_sent++;
    if (c->lockstep && ctl_wait_state_seq(c, rejected ? -1 : c->seq - 1, 5000) != 0) {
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
  if (!c->lockstep && c->can_fd >= 0 && ctl_can_drain(c, t, fault != FAULT_NONE || rs->in_fault)) rs->lost = 1;
  ctl_control(c, t, rs->dt, tau, fault == FAULT_NONE);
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
      ctl_can_tx(c, &f);
    }
  } else if (!rs->lost && !c->lockstep && (c->fault == FAULT_NONE || rs->fault_over)) {
    /* the same over LCM: zero torque on purpose, so that the rig's watchdog takes the silence
       after it for no trip (rig/loop/gate.h); in lockstep a command would advance the plant, and its
       watchdog runs on plant time. A run that ends inside its fault ends as faulty firmware would,
       untidily. */
    double zero[NU] = {0};
    ctl_send_lcm(c, zero, WMR_COMMAND_T_MODE_IDLE);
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
  int rc = ctl_parse_options(argc, argv, &c, &rs.sub);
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
  for (; k < ticks && ctl_running && !rs.lost; k++) tick(&c, &rs, k);
  shut_down(&c, &rs);
  if (!c.quiet) report(&c, k);
  lcm_unsubscribe(c.lcm, ssub);
  lcm_destroy(c.lcm);
  if (c.can_fd >= 0) close(c.can_fd);
  return rs.lost ? 1 : 0;
}
