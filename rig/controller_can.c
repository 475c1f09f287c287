/* wmr-demo-controller over CAN (see controller_can.h): the firmware's side of the ODrive protocol. */
#define _DEFAULT_SOURCE /* M_PI */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

#include "controller_can.h"
#include "odrive_can.h"

/* After arming an axis, how long its heartbeats may still show it disarmed (one heartbeat period
   of 100 ms, the firmware's default, and the state change) before a re-arm is due; also the least
   time between two re-arms of one axis, so that a plant that keeps tripping is not flooded. */
static const double kRearmGap = 0.5;

int ctl_can_tx(ctl *c, const struct can_frame *f) {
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
int ctl_can_wait_encoders(ctl *c, int timeout_ms) {
  memset(c->have, 0, sizeof c->have);
  for (;;) {
    int all = 1;
    for (int i = 0; i < NU; i++) all &= c->have[i];
    if (!ctl_running || all) break;
    struct pollfd p = {.fd = c->can_fd, .events = POLLIN};
    int n = poll(&p, 1, timeout_ms);
    if (n <= 0) return -1;
    struct can_frame f;
    if (recv(c->can_fd, &f, sizeof f, 0) != (ssize_t)sizeof f) continue;
    take_encoder(c, &f);
  }
  return ctl_running ? 0 : -1;
}

/* Reads what the plant sent since the last tick: encoders, and heartbeats. A heartbeat that shows
   an axis out of closed-loop control while this controller has not disarmed it (a watchdog trip
   after a period the loop missed, an error) is answered as ODrive host code answers one: clear
   the errors and request closed-loop control again, once per kRearmGap an axis, counted. During
   a fault the controller is the cause (an estop) or hung (silent), so it does not re-arm then. */
int ctl_can_drain(ctl *c, double t, int in_fault) {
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
    lost |= ctl_can_tx(c, &f);
    wmr_odrv_cmd_axis_state(node, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    lost |= ctl_can_tx(c, &f);
    c->armed_t[a] = t;
    c->rearms++;
  }
  return lost ? -1 : 0;
}

int ctl_can_send_torques(ctl *c, const double *tau, int fault) {
  struct can_frame f;
  for (int i = 0; i < NU; i++) {
    if (fault == FAULT_ESTOP) { /* once, at the start of the window; then the axes are IDLE */
      wmr_odrv_cmd_estop(c->nodes[i], &f);
      if (ctl_can_tx(c, &f)) return -1;
      c->fault_sent++;
      continue;
    }
    if (fault == FAULT_GARBAGE) {
      c->fault_sent += 3;
      /* a frame too short for its payload, an unknown command, and an infinite torque (any
         finite one is clamped, as the firmware clamps it) */
      wmr_odrv_cmd_torque(c->nodes[i], (float)(c->dir[i] * tau[i]), 4, &f);
      f.can_dlc = 2;
      if (ctl_can_tx(c, &f)) return -1;
      f.can_id = (canid_t)(c->nodes[i] << 5 | 0x1F);
      f.can_dlc = 8;
      if (ctl_can_tx(c, &f)) return -1;
      wmr_odrv_cmd_torque(c->nodes[i], INFINITY, 8, &f);
      if (ctl_can_tx(c, &f)) return -1;
      continue;
    }
    float v = fault == FAULT_NAN ? NAN : fault == FAULT_OVERLIMIT ? (float)(c->dir[i] * kOverLimit) : (float)(c->dir[i] * tau[i]);
    if (fault != FAULT_NONE) c->fault_sent++;
    /* alternate the two lengths real host code uses: payload only, or the DBC's 8 bytes */
    wmr_odrv_cmd_torque(c->nodes[i], v, (i % 2) ? 8 : 4, &f);
    if (ctl_can_tx(c, &f)) return -1;
  }
  return 0;
}

/* bring the axes up as ODrive host code does: clear errors, torque control (a stock ODrive starts
   in position control), closed-loop control; then ask for the encoders (the starting point). The
   same after a fault: a watchdog trip or an estop leaves an axis in IDLE with an error. */
int ctl_can_bring_up(ctl *c, double t) {
  struct can_frame f;
  int lost = 0;
  for (int i = 0; i < NU && !lost; i++) {
    wmr_odrv_cmd_clear_errors(c->nodes[i], &f);
    lost |= ctl_can_tx(c, &f);
    wmr_odrv_cmd_controller_mode(c->nodes[i], WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH, &f);
    lost |= ctl_can_tx(c, &f);
    wmr_odrv_cmd_axis_state(c->nodes[i], WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    lost |= ctl_can_tx(c, &f);
    wmr_odrv_encoder_request(c->nodes[i], &f);
    lost |= ctl_can_tx(c, &f);
    c->armed_t[i] = t;
  }
  return lost ? -1 : 0;
}
