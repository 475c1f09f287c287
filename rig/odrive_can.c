/* ODrive "CAN Simple" emulation (0.5.x and 0.6.x), the plant's side: see odrive_can.h. The
 * controller is in odrive_ctrl.c, the host's frame builders and parsers in odrive_client.c. */
#include "odrive_can.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

#define TWO_PI 6.283185307179586476925286766559

/* what Get_Version answers (0.6): protocol 2, ODrive Pro hardware 4.4-58, firmware 0.6.10 */
static const uint8_t kVersion[8] = {2, 4, 4, 58, 0, 6, 10, 0};

/* a double as a float32 the plant may put on the bus: never inf or NaN (saturated; NaN -> 0) */
static float f32_sat(double x) {
  if (isnan(x)) return 0.0f;
  if (x > (double)FLT_MAX) return FLT_MAX;
  if (x < -(double)FLT_MAX) return -FLT_MAX;
  return (float)x;
}

/* x fits a float32 without overflowing to inf */
static int f32_ok(double x) { return isfinite(x) && !isinf((float)x); }

static int axis_ok(const wmr_odrv_bus *b, int axis) { return b && axis >= 0 && axis < WMR_ODRV_NAXES; }

static int is_calibration(uint32_t s) {
  return s == WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE || s == WMR_ODRV_STATE_MOTOR_CALIBRATION ||
         s == WMR_ODRV_STATE_ENCODER_INDEX_SEARCH || s == WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION;
}

/* the Get_* requests of a protocol version (Heartbeat is not one: it is only sent) */
static int is_request(int protocol, int cmd) {
  switch (cmd) {
  case WMR_ODRV_CMD_GET_ERROR:
  case WMR_ODRV_CMD_GET_ENCODER_ESTIMATES:
  case WMR_ODRV_CMD_GET_IQ:
  case WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT: return 1;
  case WMR_ODRV_CMD_GET_VERSION:
  case WMR_ODRV_CMD_GET_TORQUES: return protocol == WMR_ODRV_PROTO_06;
  case WMR_ODRV_CMD_GET_ENCODER_ERROR:
  case WMR_ODRV_CMD_GET_CONTROLLER_ERROR: return protocol == WMR_ODRV_PROTO_05;
  default: return 0;
  }
}

/* ------------------------------------------------------------------ set-up */

void wmr_odrv_config_default(wmr_odrv_config *c) {
  static const int dir[WMR_ODRV_NAXES] = WMR_ODRV_DIR_DEFAULT;
  _Static_assert(sizeof dir / sizeof dir[0] == WMR_ODRV_NAXES && sizeof (int[])WMR_ODRV_DIR_DEFAULT == sizeof dir,
                 "WMR_ODRV_DIR_DEFAULT: one direction per axis");
  memset(c, 0, sizeof *c);
  c->protocol = WMR_ODRV_PROTO_06;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    c->node_ids[k] = k;
    c->dir[k] = dir[k];
  }
  c->torque_limit = 5.0;
  c->watchdog_s = 0.1;
  c->calib_s = 1.0;
  c->torque_constant = 0.5;
  c->bus_voltage = 24.0;
}

static int config_ok(const wmr_odrv_config *c) {
  if (c->protocol != WMR_ODRV_PROTO_05 && c->protocol != WMR_ODRV_PROTO_06) return 0;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    if (!node_ok(c->node_ids[k]) || (c->dir[k] != 1 && c->dir[k] != -1)) return 0;
    for (int j = 0; j < k; j++)
      if (c->node_ids[j] == c->node_ids[k]) return 0;
  }
  if (!(c->torque_limit > 0) || !f32_ok(c->torque_limit)) return 0;
  if (!(c->torque_constant > 0) || !isfinite(c->torque_constant)) return 0;
  if (!f32_ok(c->torque_limit / c->torque_constant)) return 0; /* the default current limit */
  if (!(c->watchdog_s >= 0) || !isfinite(c->watchdog_s)) return 0;
  if (!(c->calib_s >= 0) || !isfinite(c->calib_s)) return 0;
  if (!(c->bus_voltage > 0) || !isfinite(c->bus_voltage)) return 0;
  return 1;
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
    a->node_id = c->node_ids[k];
    a->dir = c->dir[k];
    a->axis_state = WMR_ODRV_STATE_IDLE;
    a->procedure_result = WMR_ODRV_PROC_SUCCESS;
    a->state_since = a->last_feed = now;
    wmr_odrv_ctrl_default(&a->ctrl, c);
  }
  return 0;
}

/* ------------------------------------------------------------------ the axis state machine */

static void enter_state(wmr_odrv_axis *a, uint32_t s, double now) {
  a->axis_state = s;
  a->state_since = now;
}

/* leaves CLOSED_LOOP_CONTROL or a calibration state for IDLE; cause = the faults that caused it
   (0 for a requested exit) */
static void disarm(wmr_odrv_axis *a, double now, uint32_t cause) {
  if (a->axis_state == WMR_ODRV_STATE_IDLE) return;
  if (cause) {
    a->disarm_reason = cause;
    a->procedure_result = WMR_ODRV_PROC_DISARMED;
  } else if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
    a->disarm_reason = 0;
  }
  wmr_odrv_ctrl_disarm(&a->ctrl);
  enter_state(a, WMR_ODRV_STATE_IDLE, now);
}

static void latch(wmr_odrv_axis *a, double now, uint32_t fault) {
  a->faults |= fault;
  disarm(a, now, a->faults);
}

/* Set_Axis_State s (already checked to be emulated) */
static void request_state(wmr_odrv_axis *a, double now, uint32_t s) {
  if (is_calibration(a->axis_state)) { /* any request cancels a running calibration */
    a->procedure_result = WMR_ODRV_PROC_CANCELLED;
    enter_state(a, WMR_ODRV_STATE_IDLE, now);
  }
  if (s == WMR_ODRV_STATE_IDLE) {
    disarm(a, now, 0);
    return;
  }
  if (a->faults) return; /* refuses to arm or calibrate with an error latched: stays IDLE */
  if (s == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
    if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) return; /* already armed */
    wmr_odrv_ctrl_arm(&a->ctrl, a->pos_rev);
    a->procedure_result = WMR_ODRV_PROC_SUCCESS;
    a->last_feed = now;
    enter_state(a, s, now);
    return;
  }
  disarm(a, now, 0); /* calibration from closed loop */
  a->procedure_result = WMR_ODRV_PROC_BUSY;
  enter_state(a, s, now);
}

static void plant_fault(wmr_odrv_bus *b, double now) {
  b->plant_failed = 1;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    b->axis[k].vel_rev_s = 0.0;
    latch(&b->axis[k], now, WMR_ODRV_FAULT_PLANT);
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

/* ------------------------------------------------------------------ received frames */

/* a float payload field: WMR_ODRV_R_NONE, or why it is refused */
static int f32_field(const uint8_t *p, float *out) {
  *out = get_f32(p);
  return isfinite(*out) ? WMR_ODRV_R_NONE : WMR_ODRV_R_NONFINITE;
}

/* a torque input: finite and within the bus' cap */
static int torque_field(const wmr_odrv_bus *b, float t) {
  return fabs((double)t) > b->cfg.torque_limit ? WMR_ODRV_R_RANGE : WMR_ODRV_R_NONE;
}

/* Checks one frame for axis k and applies it only if it is accepted; returns WMR_ODRV_R_NONE or
   the reason. *reply gets the cmd_id of a request. */
static int apply(wmr_odrv_bus *b, int k, double now, const struct can_frame *f, int cmd, int *reply) {
  wmr_odrv_axis *a = &b->axis[k];
  wmr_odrv_ctrl *c = &a->ctrl;
  const int len = frame_len(f), rtr = (f->can_id & CAN_RTR_FLAG) != 0;
  const uint8_t *d = f->data;
  int r;
  if (is_request(b->cfg.protocol, cmd)) {
    if (!rtr && len > 0) return WMR_ODRV_R_IMPERSONATION; /* an answer: only we send those */
    *reply = cmd;
    return WMR_ODRV_R_NONE;
  }
  if (cmd == WMR_ODRV_CMD_HEARTBEAT) return rtr ? WMR_ODRV_R_UNKNOWN : WMR_ODRV_R_IMPERSONATION;
  if (rtr) return WMR_ODRV_R_UNKNOWN;
  switch (cmd) {
  case WMR_ODRV_CMD_ESTOP:
    latch(a, now, WMR_ODRV_FAULT_ESTOP);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_CLEAR_ERRORS:
    a->faults &= WMR_ODRV_FAULT_PLANT; /* the plant fault is for good */
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_AXIS_STATE: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    uint32_t s = get_u32(d);
    if (s != WMR_ODRV_STATE_IDLE && s != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL && !is_calibration(s))
      return WMR_ODRV_R_STATE;
    request_state(a, now, s);
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_CONTROLLER_MODE: {
    if (len < 8) return WMR_ODRV_R_SHORT;
    uint32_t cm = get_u32(d), im = get_u32(d + 4);
    if (cm != WMR_ODRV_CONTROL_TORQUE && cm != WMR_ODRV_CONTROL_VELOCITY && cm != WMR_ODRV_CONTROL_POSITION)
      return WMR_ODRV_R_MODE;
    if (im != WMR_ODRV_INPUT_PASSTHROUGH && im != WMR_ODRV_INPUT_VEL_RAMP && im != WMR_ODRV_INPUT_TORQUE_RAMP)
      return WMR_ODRV_R_MODE;
    c->control_mode = cm;
    c->input_mode = im;
    if (cm == WMR_ODRV_CONTROL_POSITION) { /* the firmware's control_mode_updated: hold here */
      c->input_pos = (float)a->pos_rev;
      c->pos_setpoint = a->pos_rev;
    }
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_INPUT_POS: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    float pos;
    if ((r = f32_field(d, &pos)) != WMR_ODRV_R_NONE) return r;
    float vff = len >= 6 ? (float)(get_i16(d + 4) / 1000.0) : 0.0f; /* correctly rounded */
    float tff = len >= 8 ? (float)(get_i16(d + 6) / 1000.0) : 0.0f;
    if ((r = torque_field(b, tff)) != WMR_ODRV_R_NONE) return r;
    c->input_pos = pos;
    c->input_vel = vff;
    c->input_torque = tff;
    a->torque_updates++;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_INPUT_VEL: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    float vel, tff = 0.0f;
    if ((r = f32_field(d, &vel)) != WMR_ODRV_R_NONE) return r;
    if (len >= 8 && (r = f32_field(d + 4, &tff)) != WMR_ODRV_R_NONE) return r;
    if ((r = torque_field(b, tff)) != WMR_ODRV_R_NONE) return r;
    c->input_vel = vel;
    c->input_torque = tff;
    a->torque_updates++;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_INPUT_TORQUE: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    float t;
    if ((r = f32_field(d, &t)) != WMR_ODRV_R_NONE) return r;
    if ((r = torque_field(b, t)) != WMR_ODRV_R_NONE) return r;
    c->input_torque = t;
    a->torque_updates++;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_LIMITS: {
    if (len < 8) return WMR_ODRV_R_SHORT;
    float vl, cl;
    if ((r = f32_field(d, &vl)) != WMR_ODRV_R_NONE || (r = f32_field(d + 4, &cl)) != WMR_ODRV_R_NONE) return r;
    if (!(vl > 0) || !(cl >= 0)) return WMR_ODRV_R_RANGE;
    c->vel_limit = vl;
    c->current_limit = cl;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_POS_GAIN: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    float g;
    if ((r = f32_field(d, &g)) != WMR_ODRV_R_NONE) return r;
    if (!(g >= 0)) return WMR_ODRV_R_RANGE;
    c->pos_gain = g;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_VEL_GAINS: {
    if (len < 8) return WMR_ODRV_R_SHORT;
    float g, gi;
    if ((r = f32_field(d, &g)) != WMR_ODRV_R_NONE || (r = f32_field(d + 4, &gi)) != WMR_ODRV_R_NONE) return r;
    if (!(g >= 0) || !(gi >= 0)) return WMR_ODRV_R_RANGE;
    c->vel_gain = g;
    c->vel_integrator_gain = gi;
    return WMR_ODRV_R_NONE;
  }
  default:
    return WMR_ODRV_R_UNKNOWN;
  }
}

void wmr_odrv_handle(wmr_odrv_bus *b, double now, const struct can_frame *f, wmr_odrv_event *ev) {
  wmr_odrv_event e = {WMR_ODRV_IGNORED, WMR_ODRV_R_NONE, -1, -1, 0, -1};
  b->rx++;
  canid_t id = f->can_id;
  if (!(id & (CAN_ERR_FLAG | CAN_EFF_FLAG))) {
    canid_t sid = id & CAN_SFF_MASK;
    if (sid == WMR_ODRV_SYNC_ID) {
      if (!(id & CAN_RTR_FLAG)) {
        e.result = WMR_ODRV_ACCEPTED;
        e.sync = 1;
      }
    } else {
      int node = (int)(sid >> 5), cmd = (int)(sid & 0x1Fu);
      e.cmd = cmd;
      for (int k = 0; k < WMR_ODRV_NAXES; k++)
        if (b->axis[k].node_id == node) e.axis = k;
      if (e.axis >= 0) {
        int reply = -1;
        e.reason = apply(b, e.axis, now, f, cmd, &reply);
        if (e.reason == WMR_ODRV_R_NONE) {
          e.result = WMR_ODRV_ACCEPTED;
          e.reply = reply;
          b->axis[e.axis].last_feed = now; /* every accepted frame feeds the watchdog */
        } else {
          e.result = WMR_ODRV_REJECTED;
        }
      }
    }
  }
  if (e.result == WMR_ODRV_ACCEPTED)
    b->accepted++;
  else if (e.result == WMR_ODRV_REJECTED) {
    b->rejected++;
    b->rej[e.reason]++;
  } else
    b->ignored++;
  if (ev) *ev = e;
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
      p[k] = b->axis[k].dir * q[k] / TWO_PI;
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
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis *a = &b->axis[k];
    if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL && b->cfg.watchdog_s > 0 &&
        !(now - a->last_feed <= b->cfg.watchdog_s)) {
      latch(a, now, WMR_ODRV_FAULT_WATCHDOG);
      a->watchdog_trips++;
      trips++;
    }
    if (is_calibration(a->axis_state) && !(now - a->state_since < b->cfg.calib_s)) {
      a->procedure_result = WMR_ODRV_PROC_SUCCESS;
      enter_state(a, WMR_ODRV_STATE_IDLE, now);
    }
    if (a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
      double t = wmr_odrv_ctrl_update(&a->ctrl, a->pos_rev, a->vel_rev_s, dt,
                                      wmr_odrv_ctrl_torque_limit(&a->ctrl, &b->cfg));
      tau[k] = a->dir * t;
    }
  }
  return trips;
}

uint32_t wmr_odrv_axis_error(const wmr_odrv_bus *b, int axis) {
  if (!axis_ok(b, axis)) return 0;
  uint32_t f = b->axis[axis].faults, e = 0;
  if (b->cfg.protocol == WMR_ODRV_PROTO_05) {
    if (f & WMR_ODRV_FAULT_WATCHDOG) e |= WMR_ODRV05_AXIS_ERR_WATCHDOG_TIMER_EXPIRED;
    if (f & WMR_ODRV_FAULT_ESTOP) e |= WMR_ODRV05_AXIS_ERR_ESTOP_REQUESTED;
    if (f & WMR_ODRV_FAULT_PLANT) e |= WMR_ODRV05_AXIS_ERR_ENCODER_FAILED;
  } else {
    if (f & WMR_ODRV_FAULT_WATCHDOG) e |= WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED;
    if (f & WMR_ODRV_FAULT_ESTOP) e |= WMR_ODRV06_ERR_ESTOP_REQUESTED;
    if (f & WMR_ODRV_FAULT_PLANT) e |= WMR_ODRV06_ERR_MISSING_ESTIMATE;
  }
  return e;
}

/* the 0.6 error code of a set of faults (Disarm_Reason) */
static uint32_t err06(uint32_t f) {
  return (f & WMR_ODRV_FAULT_WATCHDOG ? WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED : 0u) |
         (f & WMR_ODRV_FAULT_ESTOP ? WMR_ODRV06_ERR_ESTOP_REQUESTED : 0u) |
         (f & WMR_ODRV_FAULT_PLANT ? WMR_ODRV06_ERR_MISSING_ESTIMATE : 0u);
}

/* ------------------------------------------------------------------ frames the plant sends */

int wmr_odrv_heartbeat(const wmr_odrv_bus *b, int axis, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out) return -1;
  const wmr_odrv_axis *a = &b->axis[axis];
  frame_start(out, odrv_id(a->node_id, WMR_ODRV_CMD_HEARTBEAT), 8);
  put_u32(out->data, wmr_odrv_axis_error(b, axis));
  out->data[4] = (uint8_t)a->axis_state;
  if (b->cfg.protocol == WMR_ODRV_PROTO_05) {
    out->data[5] = 0;                                            /* Motor_Error_Flag */
    out->data[6] = (a->faults & WMR_ODRV_FAULT_PLANT) ? 1 : 0;   /* Encoder_Error_Flag */
    out->data[7] = 0x80;                                         /* Traj_Done, no controller error */
  } else {
    out->data[5] = (uint8_t)a->procedure_result;
    out->data[6] = 1; /* Trajectory_Done: the plant has no trajectory planner */
  }
  return 0;
}

int wmr_odrv_encoder(const wmr_odrv_bus *b, int axis, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out) return -1;
  const wmr_odrv_axis *a = &b->axis[axis];
  frame_start(out, odrv_id(a->node_id, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES), 8);
  put_f32(out->data, f32_sat(a->pos_rev));
  put_f32(out->data + 4, b->plant_failed ? 0.0f : f32_sat(a->vel_rev_s));
  return 0;
}

static void put_f32x2(struct can_frame *out, double x, double y) {
  put_f32(out->data, f32_sat(x));
  put_f32(out->data + 4, f32_sat(y));
}

int wmr_odrv_reply(const wmr_odrv_bus *b, int axis, int cmd, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out || !is_request(b->cfg.protocol, cmd)) return -1;
  if (cmd == WMR_ODRV_CMD_GET_ENCODER_ESTIMATES) return wmr_odrv_encoder(b, axis, out);
  const wmr_odrv_axis *a = &b->axis[axis];
  const double torque = a->ctrl.torque, kt = b->cfg.torque_constant;
  frame_start(out, odrv_id(a->node_id, cmd), 8);
  switch (cmd) {
  case WMR_ODRV_CMD_GET_VERSION:
    memcpy(out->data, kVersion, 8);
    break;
  case WMR_ODRV_CMD_GET_ERROR:
    if (b->cfg.protocol == WMR_ODRV_PROTO_06) {
      put_u32(out->data, wmr_odrv_axis_error(b, axis));
      put_u32(out->data + 4, err06(a->disarm_reason));
    } /* 0.5 Get_Motor_Error: 0, the emulated motor never fails */
    break;
  case WMR_ODRV_CMD_GET_ENCODER_ERROR:
    put_u32(out->data, (a->faults & WMR_ODRV_FAULT_PLANT) ? WMR_ODRV05_ENCODER_ERR_NO_RESPONSE : 0u);
    break;
  case WMR_ODRV_CMD_GET_IQ: /* ideal current control: measured = setpoint */
    put_f32x2(out, torque / kt, torque / kt);
    break;
  case WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT: /* lossless: this axis' mechanical power / voltage */
    put_f32x2(out, b->cfg.bus_voltage, torque * a->vel_rev_s * TWO_PI / b->cfg.bus_voltage);
    break;
  case WMR_ODRV_CMD_GET_TORQUES:
    put_f32x2(out, a->ctrl.torque_target, torque);
    break;
  default: /* Get_Controller_Error (0.5): 0 */
    break;
  }
  return 0;
}

const char *wmr_odrv_reason_str(int reason) {
  switch (reason) {
  case WMR_ODRV_R_NONE: return "none";
  case WMR_ODRV_R_SHORT: return "too short";
  case WMR_ODRV_R_UNKNOWN: return "unknown command";
  case WMR_ODRV_R_NONFINITE: return "non-finite";
  case WMR_ODRV_R_RANGE: return "out of range";
  case WMR_ODRV_R_STATE: return "unsupported state";
  case WMR_ODRV_R_IMPERSONATION: return "impersonation";
  case WMR_ODRV_R_MODE: return "unsupported mode";
  default: return "?";
  }
}
