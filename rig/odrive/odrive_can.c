/* ODrive "CAN Simple" emulation (0.5.x and 0.6.x), the plant's side: see odrive_can.h and
 * docs/can.md. This file: the frame table, the bus' set-up, the axis state machine and one plant
 * period; received frames are in odrive_rx.c, the frames the plant sends in odrive_tx.c, the
 * configuration keys in odrive_keys.c, the controller in odrive_ctrl.c, the host's frame builders
 * and parsers in odrive_client.c. */
#include "odrive_can_int.h"

#include <stddef.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

/* serial numbers (48 bit) of the three emulated boards: fixed, so scripts can address them */
#define SERIAL_BASE 0x203A5F4D3100ull

/* ------------------------------------------------------------------ the frame table */

static const wmr_odrv_frame kFrames[] = {
#define WMR_ODRV_FRAME_ROW(cmd, versions, name, kind, min_dlc, answered, data_request) \
  {cmd, versions, name, kind, min_dlc, answered, data_request},
    WMR_ODRV_FRAMES(WMR_ODRV_FRAME_ROW)
#undef WMR_ODRV_FRAME_ROW
};
#define NFRAMES ((int)(sizeof kFrames / sizeof kFrames[0]))

const wmr_odrv_frame *wmr_odrv_frame_at(int i) { return i >= 0 && i < NFRAMES ? &kFrames[i] : NULL; }

const wmr_odrv_frame *wmr_odrv_frame_of(int protocol, int cmd) {
  const int in = protocol == WMR_ODRV_PROTO_05 ? WMR_ODRV_IN_05 : protocol == WMR_ODRV_PROTO_06 ? WMR_ODRV_IN_06 : 0;
  for (int i = 0; i < NFRAMES; i++)
    if (kFrames[i].cmd == cmd && (kFrames[i].versions & in)) return &kFrames[i];
  return NULL;
}

int wmr_odrv_board_of(int protocol, int axis) {
  if (protocol == WMR_ODRV_PROTO_05) return axis < 2 ? 0 : 1;
  return axis;
}

/* ------------------------------------------------------------------ set-up */

static int axis_config_ok(const wmr_odrv_axis_config *a) {
  wmr_odrv_axis_config t = *a;
  int i = 0;
  for (const wmr_odrv_key *k; (k = wmr_odrv_key_at(i)) != NULL; i++)
    if (wmr_odrv_key_set(&t, k, wmr_odrv_key_get(a, k)) != 0) return 0;
  return 1;
}

static int config_ok(const wmr_odrv_config *c) {
  if (c->protocol != WMR_ODRV_PROTO_05 && c->protocol != WMR_ODRV_PROTO_06) return 0;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    if (!node_ok(c->axis[k].node_id) || (c->dir[k] != 1 && c->dir[k] != -1) || !axis_config_ok(&c->axis[k])) return 0;
    for (int j = 0; j < k; j++)
      if (c->axis[j].node_id == c->axis[k].node_id) return 0;
  }
  if (!(c->torque_limit > 0) || !f32_ok(c->torque_limit)) return 0;
  if (!(c->torque_constant > 0) || !isfinite(c->torque_constant)) return 0;
  if (!(c->calib_s >= 0) || !isfinite(c->calib_s)) return 0;
  if (!(c->bus_voltage > 0) || !isfinite(c->bus_voltage)) return 0;
  if (!f32_ok(c->ambient_c)) return 0;
  return 1;
}

/* power-on of axis k from the saved configuration (init and Reboot) */
static void boot_axis(wmr_odrv_bus *b, int k, double now) {
  wmr_odrv_axis *a = &b->axis[k];
  a->conf = b->cfg.axis[k];
  a->node_id = a->conf.node_id;
  a->axis_state = WMR_ODRV_STATE_IDLE;
  a->chain[0] = WMR_ODRV_STATE_UNDEFINED;
  a->faults &= WMR_ODRV_FAULT_PLANT; /* the plant does not come back */
  a->disarm_reason = 0;
  a->procedure_result = WMR_ODRV_PROC_SUCCESS;
  a->state_since = a->last_feed = now; /* apply_config feeds the watchdog */
  wmr_odrv_ctrl_init(&a->ctrl);
}

int wmr_odrv_bus_init(wmr_odrv_bus *b, const wmr_odrv_config *c, double now) {
  wmr_odrv_config def;
  if (!b) return -1;
  memset(b, 0, sizeof *b);
  if (!c) {
    wmr_odrv_config_default(&def);
    c = &def;
  }
  if (!config_ok(c) || !isfinite(now)) return -1;
  b->cfg = *c;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis *a = &b->axis[k];
    a->dir = c->dir[k];
    a->serial = SERIAL_BASE + (uint64_t)k;
    boot_axis(b, k, now);
  }
  return 0;
}

/* ------------------------------------------------------------------ the axis state machine */

static void enter_state(wmr_odrv_axis *a, uint32_t s, double now) {
  a->axis_state = s;
  a->state_since = now;
}

/* leaves CLOSED_LOOP_CONTROL or a calibration for IDLE; cause = the faults that caused it (0 for
   a requested exit) */
static void disarm(wmr_odrv_axis *a, double now, uint32_t cause) {
  a->chain[0] = WMR_ODRV_STATE_UNDEFINED;
  if (a->axis_state == WMR_ODRV_STATE_IDLE) return;
  if (cause) {
    a->disarm_reason = cause;
    a->procedure_result = WMR_ODRV_PROC_DISARMED;
  } else if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
    a->disarm_reason = 0;
  }
  wmr_odrv_ctrl_reset(&a->ctrl);
  enter_state(a, WMR_ODRV_STATE_IDLE, now);
}

void wmr_odrv_latch(wmr_odrv_axis *a, double now, uint32_t fault) {
  a->faults |= fault;
  disarm(a, now, a->faults);
}

static void arm(wmr_odrv_axis *a, double now) {
  wmr_odrv_ctrl_arm(&a->ctrl, &a->conf, a->pos_rev);
  a->procedure_result = WMR_ODRV_PROC_SUCCESS;
  a->last_feed = now; /* entering closed loop feeds the watchdog */
  enter_state(a, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, now);
}

/* runs the head of the task chain (after the current state ended) */
static void next_in_chain(wmr_odrv_axis *a, double now) {
  uint32_t s = a->chain[0];
  memmove(a->chain, a->chain + 1, sizeof a->chain - sizeof a->chain[0]);
  a->chain[3] = WMR_ODRV_STATE_UNDEFINED;
  if (s == WMR_ODRV_STATE_UNDEFINED || s == WMR_ODRV_STATE_IDLE) {
    if (a->axis_state != WMR_ODRV_STATE_IDLE) enter_state(a, WMR_ODRV_STATE_IDLE, now);
    a->chain[0] = WMR_ODRV_STATE_UNDEFINED;
    return;
  }
  enter_state(a, s, now);
}

/* Set_Axis_State s: the firmware loads a task chain and ends the running state, whatever it is
   (CLOSED_LOOP_CONTROL in CLOSED_LOOP_CONTROL re-arms) */
void wmr_odrv_request_state(wmr_odrv_bus *b, wmr_odrv_axis *a, double now, uint32_t s) {
  if (s == WMR_ODRV_STATE_UNDEFINED) return; /* requested_state UNDEFINED: nothing pending */
  a->faults &= ~WMR_ODRV_FAULT_INVALID_STATE; /* auto-cleared by any new request (axis.cpp) */
  if (is_calibration(a->axis_state)) a->procedure_result = WMR_ODRV_PROC_CANCELLED;
  const int valid = s == WMR_ODRV_STATE_IDLE || s == WMR_ODRV_STATE_STARTUP_SEQUENCE ||
                    s == WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE || s == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL ||
                    is_calibration(s);
  if (!valid) {
    /* INVALID_STATE: the axis goes IDLE; 0.5 latches the AxisError bit, 0.6 says it in
       Procedure_Result */
    if (a->axis_state != WMR_ODRV_STATE_IDLE) {
      wmr_odrv_ctrl_reset(&a->ctrl);
      enter_state(a, WMR_ODRV_STATE_IDLE, now);
    }
    a->chain[0] = WMR_ODRV_STATE_UNDEFINED;
    if (b->cfg.protocol == WMR_ODRV_PROTO_05) a->faults |= WMR_ODRV_FAULT_INVALID_STATE;
    else a->procedure_result = WMR_ODRV_PROC_INVALID_STATE;
    return;
  }
  if (s == WMR_ODRV_STATE_IDLE || s == WMR_ODRV_STATE_STARTUP_SEQUENCE) { /* no startup_* flags */
    disarm(a, now, 0);
    return;
  }
  if (a->faults) { /* an error latched: the axis cannot arm or calibrate; it stays IDLE */
    disarm(a, now, a->faults);
    return;
  }
  if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) wmr_odrv_ctrl_reset(&a->ctrl); /* leaves it */
  a->chain[0] = WMR_ODRV_STATE_UNDEFINED;
  if (s == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
    arm(a, now);
    return;
  }
  if (s == WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE) { /* axis.cpp: motor, (index), offset, idle */
    a->chain[0] = WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION;
    a->chain[1] = WMR_ODRV_STATE_IDLE;
    a->chain[2] = WMR_ODRV_STATE_UNDEFINED;
    s = WMR_ODRV_STATE_MOTOR_CALIBRATION;
  } else {
    a->chain[0] = WMR_ODRV_STATE_IDLE;
    a->chain[1] = WMR_ODRV_STATE_UNDEFINED;
  }
  a->procedure_result = WMR_ODRV_PROC_BUSY;
  enter_state(a, s, now);
}

static void plant_fault(wmr_odrv_bus *b, double now) {
  b->plant_failed = 1;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    b->axis[k].vel_rev_s = 0.0;
    wmr_odrv_latch(&b->axis[k], now, WMR_ODRV_FAULT_PLANT);
  }
}

void wmr_odrv_plant_fault(wmr_odrv_bus *b) {
  if (!b) return;
  /* the clock of the last event: the axes' latest, so state_since does not go back */
  double now = -INFINITY;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    if (b->axis[k].state_since > now) now = b->axis[k].state_since;
    if (b->axis[k].last_feed > now) now = b->axis[k].last_feed;
  }
  plant_fault(b, now);
}

/* clear_errors: 0.5 the whole board, 0.6 the axis' board (one axis) and its disarm_reason */
void wmr_odrv_clear_errors(wmr_odrv_bus *b, int k) {
  for (int j = 0; j < WMR_ODRV_NAXES; j++) {
    if (wmr_odrv_board_of(b->cfg.protocol, j) != wmr_odrv_board_of(b->cfg.protocol, k)) continue;
    b->axis[j].faults &= WMR_ODRV_FAULT_PLANT; /* the plant fault is for good */
    if (b->cfg.protocol == WMR_ODRV_PROTO_06) b->axis[j].disarm_reason = 0;
  }
}

/* Reboot of axis k's board (0.5: both axes of a v3.6) */
void wmr_odrv_reboot(wmr_odrv_bus *b, int k, double now) {
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (wmr_odrv_board_of(b->cfg.protocol, j) == wmr_odrv_board_of(b->cfg.protocol, k)) {
      boot_axis(b, j, now);
      b->axis[j].reboots++;
    }
}

/* ------------------------------------------------------------------ one plant period */

int wmr_odrv_update(wmr_odrv_bus *b, double now, double dt, const double q[WMR_ODRV_NAXES],
                    const double qd[WMR_ODRV_NAXES], double tau[WMR_ODRV_NAXES]) {
  if (tau)
    for (int k = 0; k < WMR_ODRV_NAXES; k++) tau[k] = 0.0;
  if (!b || !tau || !q || !qd || !isfinite(now) || !(dt > 0) || !(dt <= WMR_ODRV_MAX_DT)) return -1;
  if (!b->plant_failed) {
    double p[WMR_ODRV_NAXES], v[WMR_ODRV_NAXES];
    int ok = 1;
    for (int k = 0; k < WMR_ODRV_NAXES; k++) {
      p[k] = b->axis[k].dir * q[k] / TWO_PI + b->axis[k].pos_offset;
      v[k] = b->axis[k].dir * qd[k] / TWO_PI;
      if (!f32_ok(p[k]) || !f32_ok(v[k])) ok = 0;
    }
    if (ok) {
      for (int k = 0; k < WMR_ODRV_NAXES; k++) {
        b->axis[k].pos_rev = p[k];
        b->axis[k].vel_rev_s = v[k];
      }
    } else {
      plant_fault(b, now); /* the last valid estimates stay, with zero velocity */
    }
  }
  int trips = 0;
  double out[WMR_ODRV_NAXES]; /* this period's torque outputs, for MIRROR (the firmware's order) */
  for (int k = 0; k < WMR_ODRV_NAXES; k++) out[k] = b->axis[k].ctrl.torque;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis *a = &b->axis[k];
    /* the watchdog, in every state (main.cpp); a trip counts once until it is cleared */
    if (a->conf.enable_watchdog && !(now - a->last_feed <= (double)a->conf.watchdog_timeout) &&
        !(a->faults & WMR_ODRV_FAULT_WATCHDOG)) {
      wmr_odrv_latch(a, now, WMR_ODRV_FAULT_WATCHDOG);
      a->watchdog_trips++;
      trips++;
    }
    if (is_calibration(a->axis_state) && !(now - a->state_since < b->cfg.calib_s)) {
      next_in_chain(a, now);
      if (a->axis_state == WMR_ODRV_STATE_IDLE) a->procedure_result = WMR_ODRV_PROC_SUCCESS;
    }
    if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
      wmr_odrv_mirror_src m, *mp = NULL;
      const int mk = a->conf.axis_to_mirror;
      if (b->cfg.protocol == WMR_ODRV_PROTO_05 && mk >= 0 && mk < WMR_ODRV_NAXES && mk != k &&
          wmr_odrv_board_of(b->cfg.protocol, mk) == wmr_odrv_board_of(b->cfg.protocol, k)) {
        m.pos = b->axis[mk].pos_rev, m.vel = b->axis[mk].vel_rev_s, m.torque = out[mk];
        mp = &m;
      }
      uint32_t fault = wmr_odrv_ctrl_update(&a->ctrl, &a->conf, a->pos_rev, a->vel_rev_s, dt,
                                            wmr_odrv_ctrl_torque_limit(&a->conf, &b->cfg), mp);
      if (fault) wmr_odrv_latch(a, now, fault);
      else tau[k] = a->dir * a->ctrl.torque;
    }
  }
  return trips;
}
