/* ODrive "CAN Simple" emulation (0.5.x and 0.6.x) and the candump log format: see odrive_can.h.
 * The controller itself is in odrive_ctrl.c. */
#include "odrive_can.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "odrive_ctrl.h"

#define TWO_PI 6.283185307179586476925286766559

/* what Get_Version answers (0.6): protocol 2, ODrive Pro hardware 4.4-58, firmware 0.6.10 */
static const uint8_t kVersion[8] = {2, 4, 4, 58, 0, 6, 10, 0};

/* ------------------------------------------------------------------ byte-wise LE helpers */

static void put_u32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)((v >> 24) & 0xFFu);
}

static uint32_t get_u32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_i16(uint8_t *p, int16_t v) {
  uint16_t u = (uint16_t)v;
  p[0] = (uint8_t)(u & 0xFFu);
  p[1] = (uint8_t)(u >> 8);
}

static int16_t get_i16(const uint8_t *p) {
  uint16_t u = (uint16_t)(p[0] | p[1] << 8);
  return (int16_t)(u >= 0x8000u ? (int)u - 0x10000 : (int)u);
}

/* float32 <-> its IEEE 754 bit pattern (memcpy between same-size objects: no aliasing issue) */
static void put_f32(uint8_t *p, float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  put_u32(p, u);
}

static float get_f32(const uint8_t *p) {
  uint32_t u = get_u32(p);
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

_Static_assert(sizeof(float) == 4, "float must be IEEE 754 binary32");

/* a double as a float32 the plant may put on the bus: never inf or NaN (saturated; NaN -> 0) */
static float f32_sat(double x) {
  if (isnan(x)) return 0.0f;
  if (x > (double)FLT_MAX) return FLT_MAX;
  if (x < -(double)FLT_MAX) return -FLT_MAX;
  return (float)x;
}

/* x fits a float32 without overflowing to inf */
static int f32_ok(double x) { return isfinite(x) && !isinf((float)x); }

static int node_ok(int node_id) { return node_id >= 0 && node_id <= WMR_ODRV_MAX_NODE; }
static int axis_ok(const wmr_odrv_bus *b, int axis) { return b && axis >= 0 && axis < WMR_ODRV_NAXES; }

/* payload length of a received frame: classic CAN DLC 9..15 means 8 bytes */
static int frame_len(const struct can_frame *f) {
  return f->len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f->len;
}

static void frame_start(struct can_frame *out, canid_t id, int len) {
  memset(out, 0, sizeof *out);
  out->can_id = id;
  out->len = (uint8_t)len;
}

static canid_t odrv_id(int node_id, int cmd) {
  return (canid_t)((unsigned)node_id << 5 | (unsigned)cmd);
}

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

/* ------------------------------------------------------------------ client side */

int wmr_odrv_cmd_torque(int node_id, float tau, int dlc, struct can_frame *out) {
  if (!node_ok(node_id) || dlc < 4 || dlc > CAN_MAX_DLEN || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_INPUT_TORQUE), dlc);
  put_f32(out->data, tau);
  return 0;
}

static int cmd_f32x2(int node_id, int cmd, float x, float y, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, cmd), 8);
  put_f32(out->data, x);
  put_f32(out->data + 4, y);
  return 0;
}

int wmr_odrv_cmd_input_vel(int node_id, float vel, float torque_ff, struct can_frame *out) {
  return cmd_f32x2(node_id, WMR_ODRV_CMD_SET_INPUT_VEL, vel, torque_ff, out);
}

/* a feed-forward in the wire's 0.001 steps, rounded to nearest and saturated to int16; NaN -> 0 */
static int16_t milli_i16(float x) {
  double m = (double)x * 1000.0;
  if (!(m == m)) return 0;
  if (m >= 32767.0) return INT16_MAX;
  if (m <= -32768.0) return INT16_MIN;
  return (int16_t)lround(m);
}

int wmr_odrv_cmd_input_pos(int node_id, float pos, float vel_ff, float torque_ff, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_INPUT_POS), 8);
  put_f32(out->data, pos);
  put_i16(out->data + 4, milli_i16(vel_ff));
  put_i16(out->data + 6, milli_i16(torque_ff));
  return 0;
}

static int cmd_u32x2(int node_id, int cmd, uint32_t x, uint32_t y, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, cmd), 8);
  put_u32(out->data, x);
  put_u32(out->data + 4, y);
  return 0;
}

int wmr_odrv_cmd_controller_mode(int node_id, uint32_t control_mode, uint32_t input_mode, struct can_frame *out) {
  return cmd_u32x2(node_id, WMR_ODRV_CMD_SET_CONTROLLER_MODE, control_mode, input_mode, out);
}

int wmr_odrv_cmd_limits(int node_id, float vel_limit, float current_limit, struct can_frame *out) {
  return cmd_f32x2(node_id, WMR_ODRV_CMD_SET_LIMITS, vel_limit, current_limit, out);
}

int wmr_odrv_cmd_pos_gain(int node_id, float pos_gain, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_POS_GAIN), 4);
  put_f32(out->data, pos_gain);
  return 0;
}

int wmr_odrv_cmd_vel_gains(int node_id, float vel_gain, float vel_integrator_gain, struct can_frame *out) {
  return cmd_f32x2(node_id, WMR_ODRV_CMD_SET_VEL_GAINS, vel_gain, vel_integrator_gain, out);
}

int wmr_odrv_cmd_axis_state(int node_id, uint32_t state, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_AXIS_STATE), 4);
  put_u32(out->data, state);
  return 0;
}

int wmr_odrv_cmd_estop(int node_id, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_ESTOP), 0);
  return 0;
}

int wmr_odrv_cmd_clear_errors(int node_id, struct can_frame *out) {
  if (!node_ok(node_id) || !out) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_CLEAR_ERRORS), 1);
  return 0;
}

int wmr_odrv_cmd_sync(struct can_frame *out) {
  frame_start(out, WMR_ODRV_SYNC_ID, 0);
  return 0;
}

int wmr_odrv_request(int node_id, int cmd, struct can_frame *out) {
  if (!node_ok(node_id) || cmd < 0 || cmd > 31 || !out) return -1;
  frame_start(out, odrv_id(node_id, cmd) | CAN_RTR_FLAG, 0);
  return 0;
}

int wmr_odrv_encoder_request(int node_id, struct can_frame *out) {
  return wmr_odrv_request(node_id, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES, out);
}

/* a standard-id data frame with this cmd_id and DLC 8; *node gets its node id */
static int is_data8(const struct can_frame *f, int cmd, int *node) {
  if (!f || (f->can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG | CAN_RTR_FLAG))) return 0;
  if (f->len != 8 || (int)(f->can_id & 0x1Fu) != cmd) return 0;
  if (node) *node = (int)((f->can_id & CAN_SFF_MASK) >> 5);
  return 1;
}

int wmr_odrv_parse_heartbeat(const struct can_frame *f, int *node, uint32_t *axis_error,
                             uint8_t *axis_state) {
  if (!is_data8(f, WMR_ODRV_CMD_HEARTBEAT, node)) return -1;
  if (axis_error) *axis_error = get_u32(f->data);
  if (axis_state) *axis_state = f->data[4];
  return 0;
}

int wmr_odrv_parse_encoder(const struct can_frame *f, int *node, float *pos_rev,
                           float *vel_rev_s) {
  return wmr_odrv_parse_f32x2(f, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES, node, pos_rev, vel_rev_s);
}

int wmr_odrv_parse_f32x2(const struct can_frame *f, int cmd, int *node, float *a, float *b) {
  if (cmd < 0 || cmd > 31 || !is_data8(f, cmd, node)) return -1;
  if (a) *a = get_f32(f->data);
  if (b) *b = get_f32(f->data + 4);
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

/* ------------------------------------------------------------------ candump -L log lines */

#define IFACE_MAX 15 /* IFNAMSIZ - 1 */

static const char hexdig[] = "0123456789ABCDEF";

static int iface_ok(const char *s, size_t len) {
  if (len == 0 || len > IFACE_MAX) return 0;
  for (size_t i = 0; i < len; i++)
    if ((unsigned char)s[i] <= ' ' || (unsigned char)s[i] == 0x7F) return 0;
  return 1;
}

/* appends to buf[*pos], keeping room for the NUL; 0 if it does not fit */
static int put_ch(char *buf, size_t n, size_t *pos, char c) {
  if (*pos + 1 >= n) return 0;
  buf[(*pos)++] = c;
  return 1;
}

static int put_hex(char *buf, size_t n, size_t *pos, unsigned long long v, int digits) {
  for (int i = digits - 1; i >= 0; i--)
    if (!put_ch(buf, n, pos, hexdig[(v >> (4 * i)) & 0xFu])) return 0;
  return 1;
}

/* decimal, at least min digits (zero padded) */
static int put_dec(char *buf, size_t n, size_t *pos, unsigned long long v, int min) {
  char tmp[24];
  int k = 0;
  do {
    tmp[k++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  while (k < min) tmp[k++] = '0';
  while (k > 0)
    if (!put_ch(buf, n, pos, tmp[--k])) return 0;
  return 1;
}

int wmr_can_log_format(char *buf, size_t n, long long sec, long usec, const char *iface,
                       const struct can_frame *f) {
  if (!buf || n == 0) return -1;
  buf[0] = '\0';
  if (!iface || !f || sec < 0 || usec < 0 || usec > 999999) return -1;
  size_t ilen = strlen(iface);
  if (!iface_ok(iface, ilen) || f->len > CAN_MAX_DLEN) return -1;
  canid_t id = f->can_id;
  int rtr = (id & CAN_RTR_FLAG) != 0;
  size_t pos = 0;
  int ok = put_ch(buf, n, &pos, '(') && put_dec(buf, n, &pos, (unsigned long long)sec, 10) &&
           put_ch(buf, n, &pos, '.') && put_dec(buf, n, &pos, (unsigned long long)usec, 6) &&
           put_ch(buf, n, &pos, ')') && put_ch(buf, n, &pos, ' ');
  for (size_t i = 0; ok && i < ilen; i++) ok = put_ch(buf, n, &pos, iface[i]);
  ok = ok && put_ch(buf, n, &pos, ' ');
  if (id & CAN_ERR_FLAG) {
    if (rtr || (id & CAN_EFF_FLAG)) ok = 0;
    ok = ok && put_hex(buf, n, &pos, id & (CAN_ERR_MASK | CAN_ERR_FLAG), 8);
  } else if (id & CAN_EFF_FLAG) {
    ok = ok && put_hex(buf, n, &pos, id & CAN_EFF_MASK, 8);
  } else {
    if ((id & ~CAN_RTR_FLAG) > CAN_SFF_MASK) ok = 0;
    ok = ok && put_hex(buf, n, &pos, id & CAN_SFF_MASK, 3);
  }
  ok = ok && put_ch(buf, n, &pos, '#');
  if (rtr) {
    ok = ok && put_ch(buf, n, &pos, 'R');
    if (f->len) ok = ok && put_ch(buf, n, &pos, (char)('0' + f->len));
  } else {
    for (int i = 0; ok && i < f->len; i++) ok = put_hex(buf, n, &pos, f->data[i], 2);
  }
  if (!ok) {
    buf[0] = '\0';
    return -1;
  }
  buf[pos] = '\0';
  return (int)pos;
}

static int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

int wmr_can_log_parse(const char *line, long long *sec, long *usec, char *iface, size_t ifn,
                      struct can_frame *f) {
  if (!line || !sec || !usec || !iface || !f) return -1;
  const char *p = line;
  /* (SEC.USEC) */
  if (*p++ != '(') return -1;
  long long s = 0;
  int nd = 0;
  while (is_digit(*p)) {
    if (++nd > 18) return -1; /* keeps s below LLONG_MAX */
    s = s * 10 + (*p++ - '0');
  }
  if (nd == 0 || *p++ != '.') return -1;
  long u = 0;
  for (int i = 0; i < 6; i++) {
    if (!is_digit(*p)) return -1;
    u = u * 10 + (*p++ - '0');
  }
  if (*p++ != ')' || *p++ != ' ') return -1;
  /* IFACE */
  const char *is = p;
  while (*p && *p != ' ') p++;
  size_t ilen = (size_t)(p - is);
  if (!iface_ok(is, ilen) || ilen + 1 > ifn || *p++ != ' ') return -1;
  /* FRAME */
  struct can_frame fr;
  memset(&fr, 0, sizeof fr);
  int idd = 0;
  unsigned long v = 0;
  while (hexval(p[idd]) >= 0 && idd < 9) v = v << 4 | (unsigned long)hexval(p[idd++]);
  if (p[idd] != '#') return -1;
  if (idd == 3) {
    if (v > CAN_SFF_MASK) return -1; /* 3 hex digits reach 0xFFF; a standard id has 11 bits */
    fr.can_id = (canid_t)v;
  } else if (idd == 8) {
    if (v & (CAN_EFF_FLAG | CAN_RTR_FLAG)) return -1;
    fr.can_id = (canid_t)v;
    if (!(v & CAN_ERR_FLAG)) fr.can_id |= CAN_EFF_FLAG;
  } else {
    return -1;
  }
  p += idd + 1;
  if (*p == 'R' || *p == 'r') {
    if (fr.can_id & CAN_ERR_FLAG) return -1;
    fr.can_id |= CAN_RTR_FLAG;
    p++;
    if (*p >= '0' && *p <= '8') fr.len = (uint8_t)(*p++ - '0');
  } else {
    int len = 0;
    while (hexval(p[0]) >= 0) {
      if (len == CAN_MAX_DLEN || hexval(p[1]) < 0) return -1;
      fr.data[len++] = (uint8_t)(hexval(p[0]) << 4 | hexval(p[1]));
      p += 2;
      if (*p == '.' && hexval(p[1]) >= 0) p++;
    }
    fr.len = (uint8_t)len;
  }
  if (*p == '\r') p++;
  if (*p == '\n') p++;
  if (*p != '\0') return -1;
  *sec = s;
  *usec = u;
  memcpy(iface, is, ilen);
  iface[ilen] = '\0';
  *f = fr;
  return 0;
}
