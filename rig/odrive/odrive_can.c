/* ODrive "CAN Simple" emulation (0.5.x and 0.6.x), the plant's side: see odrive_can.h and
 * docs/can.md. The controller is in odrive_ctrl.c, the host's frame builders and parsers in
 * odrive_client.c. */
#include "odrive_can.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

#define TWO_PI 6.283185307179586476925286766559
#define ENCODER_CPR 8192 /* 0.5 encoder.config.cpr default: Get_Encoder_Count, Set_Linear_Count */
#define GPIO_COUNT 17    /* 0.5 ODrive v3.6: Get_ADC_Voltage's gpio numbers 0..16 */

/* what Get_Version answers (0.6): protocol 2, ODrive Micro hardware 6.2.0 (the board whose
   0.6.10 flat_endpoints.json gives the SDO ids below), firmware 0.6.10, released */
static const uint8_t kVersion[8] = {2, 6, 2, 0, 0, 6, 10, 0};
/* serial numbers (48 bit) of the three emulated boards: fixed, so scripts can address them */
#define SERIAL_BASE 0x203A5F4D3100ull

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
  return s == WMR_ODRV_STATE_MOTOR_CALIBRATION || s == WMR_ODRV_STATE_ENCODER_INDEX_SEARCH ||
         s == WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION || s == WMR_ODRV_STATE_ENCODER_DIR_FIND;
}

/* the Get_* requests of a protocol version (Heartbeat is not one: it is only sent) */
static int is_request(int protocol, int cmd) {
  const int v6 = protocol == WMR_ODRV_PROTO_06;
  switch (cmd) {
  case WMR_ODRV_CMD_GET_ERROR:
  case WMR_ODRV_CMD_GET_ENCODER_ESTIMATES:
  case WMR_ODRV_CMD_GET_IQ:
  case WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT: return 1;
  case WMR_ODRV_CMD_GET_TEMPERATURE: return 1; /* 0.5: Get_Sensorless_Estimates */
  case WMR_ODRV_CMD_GET_VERSION:
  case WMR_ODRV_CMD_GET_TORQUES:
  case WMR_ODRV_CMD_GET_POWERS: return v6;
  case WMR_ODRV_CMD_GET_ENCODER_ERROR:
  case WMR_ODRV_CMD_GET_SENSORLESS_ERROR:
  case WMR_ODRV_CMD_GET_ENCODER_COUNT: return !v6;
  default: return 0;
  }
}

int wmr_odrv_board_of(int protocol, int axis) {
  if (protocol == WMR_ODRV_PROTO_05) return axis < 2 ? 0 : 1;
  return axis;
}

/* ------------------------------------------------------------------ the configuration keys */

#define KEY(k5, k6, type, field, sdo) {k5, k6, WMR_ODRV_KEY_##type, offsetof(wmr_odrv_axis_config, field), sdo}
static const wmr_odrv_key kKeys[] = {
    KEY("config.can.node_id", "config.can.node_id", UINT, node_id, 229),
    KEY("config.watchdog_timeout", "config.watchdog_timeout", FLOAT, watchdog_timeout, 200),
    KEY("config.enable_watchdog", "config.enable_watchdog", BOOL, enable_watchdog, 201),
    KEY("controller.config.control_mode", "controller.config.control_mode", U8, control_mode, 382),
    KEY("controller.config.input_mode", "controller.config.input_mode", U8, input_mode, 383),
    KEY("controller.config.pos_gain", "controller.config.pos_gain", FLOAT, pos_gain, 384),
    KEY("controller.config.vel_gain", "controller.config.vel_gain", FLOAT, vel_gain, 385),
    KEY("controller.config.vel_integrator_gain", "controller.config.vel_integrator_gain", FLOAT, vel_integrator_gain, 386),
    KEY("controller.config.vel_integrator_limit", "controller.config.vel_integrator_limit", FLOAT, vel_integrator_limit, 387),
    KEY("controller.config.vel_limit", "controller.config.vel_limit", FLOAT, vel_limit, 388),
    KEY("controller.config.vel_limit_tolerance", "controller.config.vel_limit_tolerance", FLOAT, vel_limit_tolerance, 389),
    KEY("controller.config.enable_vel_limit", "controller.config.enable_vel_limit", BOOL, enable_vel_limit, 377),
    KEY("controller.config.enable_overspeed_error", "controller.config.enable_overspeed_error", BOOL, enable_overspeed_error, 381),
    KEY("controller.config.enable_torque_mode_vel_limit", "controller.config.enable_torque_mode_vel_limit", BOOL,
        enable_torque_mode_vel_limit, 378),
    KEY("controller.config.vel_ramp_rate", "controller.config.vel_ramp_rate", FLOAT, vel_ramp_rate, 390),
    KEY("controller.config.torque_ramp_rate", "controller.config.torque_ramp_rate", FLOAT, torque_ramp_rate, 391),
    KEY("controller.config.inertia", "controller.config.inertia", FLOAT, inertia, 400),
    KEY("controller.config.input_filter_bandwidth", "controller.config.input_filter_bandwidth", FLOAT, input_filter_bandwidth, 401),
    KEY("controller.config.axis_to_mirror", NULL, AXIS, axis_to_mirror, 0),
    KEY("controller.config.mirror_ratio", NULL, FLOAT, mirror_ratio, 0),
    KEY("controller.config.torque_mirror_ratio", NULL, FLOAT, torque_mirror_ratio, 0),
    KEY("motor.config.current_lim", "config.motor.current_soft_max", FLOAT, current_lim, 271),
    KEY("trap_traj.config.vel_limit", "trap_traj.config.vel_limit", FLOAT, traj_vel_limit, 416),
    KEY("trap_traj.config.accel_limit", "trap_traj.config.accel_limit", FLOAT, traj_accel_limit, 417),
    KEY("trap_traj.config.decel_limit", "trap_traj.config.decel_limit", FLOAT, traj_decel_limit, 418),
#define WMR_ODRV_MSG_KEY(slot, cmd, ver, k5, k6, d5, d6, sdo) \
  KEY("config.can." k5, "config.can." k6, UINT, msg_rate_ms[WMR_ODRV_MSG_##slot], sdo),
    WMR_ODRV_MSGS(WMR_ODRV_MSG_KEY)
#undef WMR_ODRV_MSG_KEY
};
#undef KEY
#define NKEYS ((int)(sizeof kKeys / sizeof kKeys[0]))

const wmr_odrv_key *wmr_odrv_key_at(int i) { return i >= 0 && i < NKEYS ? &kKeys[i] : NULL; }

const char *wmr_odrv_key_name(const wmr_odrv_key *k, int protocol) {
  const char *n = protocol == WMR_ODRV_PROTO_05 ? k->key05 : k->key06;
  /* a message rate the version does not have is "config.can." with nothing after it */
  return n && n[strlen(n) - 1] != '.' ? n : NULL;
}

const wmr_odrv_key *wmr_odrv_key_find(int protocol, const char *key) {
  if (!key) return NULL;
  for (int i = 0; i < NKEYS; i++) {
    const char *k = wmr_odrv_key_name(&kKeys[i], protocol);
    if (k && strcmp(k, key) == 0) return &kKeys[i];
  }
  return NULL;
}

double wmr_odrv_key_get(const wmr_odrv_axis_config *a, const wmr_odrv_key *k) {
  const char *p = (const char *)a + k->offset;
  switch (k->type) {
  case WMR_ODRV_KEY_FLOAT: return *(const float *)(const void *)p;
  case WMR_ODRV_KEY_BOOL: return *(const int *)(const void *)p;
  case WMR_ODRV_KEY_AXIS: return *(const int *)(const void *)p < 0 ? 255 : *(const int *)(const void *)p;
  default:
    if (k->offset == offsetof(wmr_odrv_axis_config, node_id)) return a->node_id;
    return *(const uint32_t *)(const void *)p;
  }
}

int wmr_odrv_key_set(wmr_odrv_axis_config *a, const wmr_odrv_key *k, double v) {
  char *p = (char *)a + k->offset;
  if (isnan(v)) return WMR_ODRV_R_NONFINITE;
  switch (k->type) {
  case WMR_ODRV_KEY_FLOAT:
    /* inf is a value ODrive uses on purpose (vel_integrator_limit, "Infinity to disable") */
    if (isinf(v) && k->offset != offsetof(wmr_odrv_axis_config, vel_integrator_limit) &&
        k->offset != offsetof(wmr_odrv_axis_config, vel_limit_tolerance))
      return WMR_ODRV_R_NONFINITE;
    if (!(v >= 0) && k->offset != offsetof(wmr_odrv_axis_config, mirror_ratio) &&
        k->offset != offsetof(wmr_odrv_axis_config, torque_mirror_ratio))
      return WMR_ODRV_R_RANGE;
    /* vel_limit and the trajectory limits divide (the planner, the overspeed check): > 0 */
    if ((k->offset == offsetof(wmr_odrv_axis_config, vel_limit) || k->offset == offsetof(wmr_odrv_axis_config, traj_vel_limit) ||
         k->offset == offsetof(wmr_odrv_axis_config, traj_accel_limit) || k->offset == offsetof(wmr_odrv_axis_config, traj_decel_limit)) &&
        !(v > 0))
      return WMR_ODRV_R_RANGE;
    if (isfinite(v) && !f32_ok(v)) return WMR_ODRV_R_RANGE;
    *(float *)(void *)p = (float)v;
    return 0;
  case WMR_ODRV_KEY_BOOL:
    if (v != 0 && v != 1) return WMR_ODRV_R_RANGE;
    *(int *)(void *)p = (int)v;
    return 0;
  case WMR_ODRV_KEY_AXIS:
    if (v != floor(v) || v < 0 || v > 255) return WMR_ODRV_R_RANGE;
    *(int *)(void *)p = v >= WMR_ODRV_NAXES ? -1 : (int)v;
    return 0;
  default: /* UINT, U8 */
    if (!isfinite(v) || v != floor(v) || v < 0 || v > (k->type == WMR_ODRV_KEY_U8 ? 255.0 : 4294967295.0))
      return WMR_ODRV_R_RANGE;
    if (k->offset == offsetof(wmr_odrv_axis_config, node_id)) {
      if (v > WMR_ODRV_MAX_NODE) return WMR_ODRV_R_RANGE;
      a->node_id = (int)v;
      return 0;
    }
    if (k->offset == offsetof(wmr_odrv_axis_config, control_mode) &&
        !(v == WMR_ODRV_CONTROL_TORQUE || v == WMR_ODRV_CONTROL_VELOCITY || v == WMR_ODRV_CONTROL_POSITION))
      return WMR_ODRV_R_MODE;
    if (k->offset == offsetof(wmr_odrv_axis_config, input_mode) &&
        (v == WMR_ODRV_INPUT_MIX_CHANNELS || v == WMR_ODRV_INPUT_TUNING))
      return WMR_ODRV_R_MODE;
    *(uint32_t *)(void *)p = (uint32_t)v;
    return 0;
  }
}

/* ------------------------------------------------------------------ set-up */

void wmr_odrv_axis_config_stock(wmr_odrv_axis_config *a, int protocol, int k) {
  memset(a, 0, sizeof *a);
  a->node_id = k;
  a->control_mode = WMR_ODRV_CONTROL_POSITION;
  a->input_mode = WMR_ODRV_INPUT_PASSTHROUGH;
  a->pos_gain = 20.0f;
  a->vel_gain = 1.0f / 6.0f;
  a->vel_integrator_gain = 2.0f / 6.0f;
  a->vel_integrator_limit = INFINITY;
  a->vel_limit = protocol == WMR_ODRV_PROTO_06 ? 10.0f : 2.0f; /* 0.6.1 raised it to 10 */
  a->vel_limit_tolerance = 1.2f;
  a->enable_vel_limit = a->enable_overspeed_error = a->enable_torque_mode_vel_limit = 1;
  a->vel_ramp_rate = 1.0f;
  a->torque_ramp_rate = 0.01f;
  a->inertia = 0.0f;
  a->input_filter_bandwidth = 2.0f;
  a->axis_to_mirror = -1;
  a->mirror_ratio = 1.0f;
  a->torque_mirror_ratio = 0.0f;
  a->current_lim = 10.0f;
  a->traj_vel_limit = 2.0f;
  a->traj_accel_limit = 0.5f;
  a->traj_decel_limit = 0.5f;
  a->watchdog_timeout = 0.0f;
  a->enable_watchdog = 0;
#define WMR_ODRV_MSG_DEFAULT(slot, cmd, ver, k5, k6, d5, d6, sdo) \
  a->msg_rate_ms[WMR_ODRV_MSG_##slot] = protocol == WMR_ODRV_PROTO_05 ? (d5) : (d6);
  WMR_ODRV_MSGS(WMR_ODRV_MSG_DEFAULT)
#undef WMR_ODRV_MSG_DEFAULT
}

void wmr_odrv_config_stock(wmr_odrv_config *c, int protocol) {
  static const int dir[WMR_ODRV_NAXES] = WMR_ODRV_DIR_DEFAULT;
  _Static_assert(sizeof dir / sizeof dir[0] == WMR_ODRV_NAXES && sizeof (int[])WMR_ODRV_DIR_DEFAULT == sizeof dir,
                 "WMR_ODRV_DIR_DEFAULT: one direction per axis");
  memset(c, 0, sizeof *c);
  c->protocol = protocol;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    c->dir[k] = dir[k];
    wmr_odrv_axis_config_stock(&c->axis[k], protocol, k);
  }
  c->torque_limit = 5.0;
  c->calib_s = 1.0;
  c->torque_constant = 0.5;
  c->bus_voltage = 24.0;
  c->ambient_c = 25.0;
}

void wmr_odrv_config_default(wmr_odrv_config *c) { wmr_odrv_config_stock(c, WMR_ODRV_PROTO_06); }

static int axis_config_ok(const wmr_odrv_axis_config *a) {
  wmr_odrv_axis_config t = *a;
  for (int i = 0; i < NKEYS; i++)
    if (wmr_odrv_key_set(&t, &kKeys[i], wmr_odrv_key_get(a, &kKeys[i])) != 0) return 0;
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

static void latch(wmr_odrv_axis *a, double now, uint32_t fault) {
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
static void request_state(wmr_odrv_bus *b, wmr_odrv_axis *a, double now, uint32_t s) {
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

/* clear_errors: 0.5 the whole board, 0.6 the axis' board (one axis) and its disarm_reason */
static void clear_errors(wmr_odrv_bus *b, int k) {
  for (int j = 0; j < WMR_ODRV_NAXES; j++) {
    if (wmr_odrv_board_of(b->cfg.protocol, j) != wmr_odrv_board_of(b->cfg.protocol, k)) continue;
    b->axis[j].faults &= WMR_ODRV_FAULT_PLANT; /* the plant fault is for good */
    if (b->cfg.protocol == WMR_ODRV_PROTO_06) b->axis[j].disarm_reason = 0;
  }
}

/* Reboot of axis k's board (0.5: both axes of a v3.6) */
static void reboot(wmr_odrv_bus *b, int k, double now) {
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (wmr_odrv_board_of(b->cfg.protocol, j) == wmr_odrv_board_of(b->cfg.protocol, k)) {
      boot_axis(b, j, now);
      b->axis[j].reboots++;
    }
}

/* ------------------------------------------------------------------ received frames */

/* a float payload field: WMR_ODRV_R_NONE, or why it is refused */
static int f32_field(const uint8_t *p, float *out) {
  *out = get_f32(p);
  return isfinite(*out) ? WMR_ODRV_R_NONE : WMR_ODRV_R_NONFINITE;
}

/* a new position estimate pos [rev] at the current plant position (Set_Linear_Count,
   Set_Absolute_Position): the setpoints move with it, so position control does not jump */
static void set_position(wmr_odrv_axis *a, double pos) {
  double delta = pos - a->pos_rev;
  a->pos_offset += delta;
  a->pos_rev = pos;
  a->ctrl.pos_setpoint += delta;
  a->ctrl.input_pos = (float)((double)a->ctrl.input_pos + delta);
}

static int node_taken(const wmr_odrv_bus *b, int k, int node) {
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (j != k && b->axis[j].node_id == node) return 1;
  return 0;
}

/* the live (non-configuration) endpoints of 0.6.10 that the plant serves by SDO */
enum { EP_VBUS = 1, EP_IBUS = 2, EP_ACTIVE_ERRORS = 175, EP_DISARM_REASON = 176, EP_CURRENT_STATE = 180,
       EP_REQUESTED_STATE = 181, EP_POS_ESTIMATE = 182, EP_VEL_ESTIMATE = 183, EP_TORQUE_ESTIMATE = 350,
       EP_INPUT_POS = 367, EP_INPUT_VEL = 368, EP_INPUT_TORQUE = 369, EP_TRAJECTORY_DONE = 374,
       EP_PROCEDURE_RESULT = 532, EP_WATCHDOG_FEED = 536, EP_SAVE = 606, EP_ERASE = 608, EP_REBOOT = 609,
       EP_CLEAR_ERRORS = 629, EP_TORQUE_CONSTANT = 259 };

static const wmr_odrv_key *sdo_key(int id) {
  if (id <= 0) return NULL;
  for (int i = 0; i < NKEYS; i++)
    if (wmr_odrv_key_name(&kKeys[i], WMR_ODRV_PROTO_06) && kKeys[i].sdo_id == id) return &kKeys[i];
  return NULL;
}

static int sdo_readable(int id) {
  switch (id) {
  case EP_VBUS: case EP_IBUS: case EP_ACTIVE_ERRORS: case EP_DISARM_REASON: case EP_CURRENT_STATE:
  case EP_REQUESTED_STATE: case EP_POS_ESTIMATE: case EP_VEL_ESTIMATE: case EP_TORQUE_ESTIMATE: case EP_INPUT_POS:
  case EP_INPUT_VEL: case EP_INPUT_TORQUE: case EP_TRAJECTORY_DONE: case EP_PROCEDURE_RESULT: case EP_TORQUE_CONSTANT:
    return 1;
  default: return sdo_key(id) != NULL;
  }
}

/* a key whose SDO value is one byte (bool, uint8) */
static int one_byte(const wmr_odrv_key *k) {
  return k->type == WMR_ODRV_KEY_U8 || k->type == WMR_ODRV_KEY_BOOL || k->type == WMR_ODRV_KEY_AXIS;
}

/* RxSdo write of endpoint id with the value bytes v (4): 0 or the reason */
static int sdo_write(wmr_odrv_bus *b, int k, double now, int id, const uint8_t *v) {
  wmr_odrv_axis *a = &b->axis[k];
  const wmr_odrv_key *key = sdo_key(id);
  float f;
  int r;
  if (key) {
    double x = key->type == WMR_ODRV_KEY_FLOAT ? (double)get_f32(v) : one_byte(key) ? (double)v[0] : (double)get_u32(v);
    wmr_odrv_axis_config t = a->conf;
    if ((r = wmr_odrv_key_set(&t, key, x)) != 0) return r;
    if (key->offset == offsetof(wmr_odrv_axis_config, node_id) && node_taken(b, k, t.node_id)) return WMR_ODRV_R_RANGE;
    a->conf = t;
    a->node_id = t.node_id; /* at once here (the firmware takes a new node id at its next reboot) */
    if (key->offset == offsetof(wmr_odrv_axis_config, control_mode)) wmr_odrv_ctrl_mode_updated(&a->ctrl, &a->conf, a->pos_rev);
    return 0;
  }
  switch (id) {
  case EP_INPUT_POS:
    if ((r = f32_field(v, &f))) return r;
    a->ctrl.input_pos = f;
    a->ctrl.input_pos_updated = 1;
    a->torque_updates++;
    return 0;
  case EP_INPUT_VEL:
    if ((r = f32_field(v, &f))) return r;
    a->ctrl.input_vel = f;
    a->torque_updates++;
    return 0;
  case EP_INPUT_TORQUE:
    if ((r = f32_field(v, &f))) return r;
    a->ctrl.input_torque = f;
    a->torque_updates++;
    return 0;
  case EP_REQUESTED_STATE:
    request_state(b, a, now, v[0]);
    return 0;
  case EP_WATCHDOG_FEED: return 0; /* every frame feeds it already */
  case EP_CLEAR_ERRORS: clear_errors(b, k); return 0;
  case EP_REBOOT: reboot(b, k, now); return 0;
  case EP_SAVE:
    if (a->axis_state != WMR_ODRV_STATE_IDLE) return WMR_ODRV_R_STATE;
    b->cfg.axis[k] = a->conf;
    reboot(b, k, now);
    return 0;
  case EP_ERASE:
    wmr_odrv_axis_config_stock(&b->cfg.axis[k], b->cfg.protocol, k);
    b->cfg.axis[k].node_id = a->conf.node_id; /* keeps the bus' node layout (see docs/can.md) */
    reboot(b, k, now);
    return 0;
  default: return sdo_readable(id) ? WMR_ODRV_R_RANGE : 0; /* read-only: refused; unknown: no effect */
  }
}

/* 0.6 Address (cmd 0x06) for axis k: an RTR / empty frame asks for the answer; a frame with a
   node id and a serial number assigns the node id when the serial matches (0 matches any), and
   unaddresses an axis whose node id matches when the serial does not */
static int address(wmr_odrv_bus *b, int k, const struct can_frame *f, int len, int rtr, int to_node, int *reply) {
  wmr_odrv_axis *a = &b->axis[k];
  if (rtr || len == 0) {
    *reply = WMR_ODRV_CMD_ADDRESS;
    return WMR_ODRV_R_NONE;
  }
  if (len < 7) return WMR_ODRV_R_SHORT;
  uint64_t serial = 0;
  for (int i = 0; i < 6; i++) serial |= (uint64_t)f->data[1 + i] << (8 * i);
  int node = f->data[0];
  if (serial == 0 || serial == a->serial) {
    if (node > WMR_ODRV_BROADCAST_NODE || (node != WMR_ODRV_BROADCAST_NODE && node_taken(b, k, node))) return WMR_ODRV_R_RANGE;
    a->node_id = a->conf.node_id = node;
  } else if (to_node == a->node_id && a->node_id != WMR_ODRV_BROADCAST_NODE && !node_taken(b, k, WMR_ODRV_BROADCAST_NODE)) {
    a->node_id = WMR_ODRV_BROADCAST_NODE; /* unaddressed */
  }
  return WMR_ODRV_R_NONE;
}

/* The frames that set configuration values (Set_Limits, Set_Traj_*, Set_Pos_Gain, Set_Vel_Gains):
   float32 payloads written through the key table, so that a frame, the config file and SDO
   refuse the same values. */
static const struct {
  int cmd, n;
  size_t field[2];
} kConfigFrames[] = {
    {WMR_ODRV_CMD_SET_LIMITS, 2, {offsetof(wmr_odrv_axis_config, vel_limit), offsetof(wmr_odrv_axis_config, current_lim)}},
    {WMR_ODRV_CMD_SET_TRAJ_VEL_LIMIT, 1, {offsetof(wmr_odrv_axis_config, traj_vel_limit), 0}},
    {WMR_ODRV_CMD_SET_TRAJ_ACCEL_LIMITS, 2,
     {offsetof(wmr_odrv_axis_config, traj_accel_limit), offsetof(wmr_odrv_axis_config, traj_decel_limit)}},
    {WMR_ODRV_CMD_SET_TRAJ_INERTIA, 1, {offsetof(wmr_odrv_axis_config, inertia), 0}},
    {WMR_ODRV_CMD_SET_POS_GAIN, 1, {offsetof(wmr_odrv_axis_config, pos_gain), 0}},
    {WMR_ODRV_CMD_SET_VEL_GAINS, 2, {offsetof(wmr_odrv_axis_config, vel_gain), offsetof(wmr_odrv_axis_config, vel_integrator_gain)}},
};

static const wmr_odrv_key *key_of_field(size_t offset) {
  for (int i = 0; i < NKEYS; i++)
    if (kKeys[i].offset == offset) return &kKeys[i];
  return NULL;
}

/* -1 if cmd is not such a frame; else WMR_ODRV_R_NONE (applied) or the reason (nothing changed) */
static int config_frame(wmr_odrv_axis_config *conf, int cmd, const uint8_t *d, int len) {
  for (size_t i = 0; i < sizeof kConfigFrames / sizeof kConfigFrames[0]; i++) {
    if (kConfigFrames[i].cmd != cmd) continue;
    const int n = kConfigFrames[i].n;
    if (len < 4 * n) return WMR_ODRV_R_SHORT;
    float x[2];
    int r;
    for (int j = 0; j < n; j++)
      if ((r = f32_field(d + 4 * j, &x[j])) != WMR_ODRV_R_NONE) return r;
    wmr_odrv_axis_config t = *conf;
    for (int j = 0; j < n; j++)
      if ((r = wmr_odrv_key_set(&t, key_of_field(kConfigFrames[i].field[j]), x[j])) != 0) return r;
    *conf = t;
    return WMR_ODRV_R_NONE;
  }
  return -1;
}

/* Checks one frame for axis k and applies it only if it is accepted; returns WMR_ODRV_R_NONE or
   the reason. *reply gets the cmd_id of a request. */
/* Requests, the frames only the plant sends, and the commands that answer whatever the frame
   (0.5's Get_Controller_Error and Get_ADC_Voltage, 0.6's Address): the reason, or -1 when cmd is
   none of them. */
static int apply_request(wmr_odrv_bus *b, int k, const struct can_frame *f, int cmd, int len, int rtr, int *reply) {
  const int v5 = b->cfg.protocol == WMR_ODRV_PROTO_05;
  if (is_request(b->cfg.protocol, cmd)) {
    if (!rtr && len > 0) return WMR_ODRV_R_IMPERSONATION; /* an answer: only we send those */
    *reply = cmd;
    return WMR_ODRV_R_NONE;
  }
  if (cmd == WMR_ODRV_CMD_HEARTBEAT) return rtr ? WMR_ODRV_R_UNKNOWN : WMR_ODRV_R_IMPERSONATION;
  if (v5 && cmd == WMR_ODRV_CMD_GET_CONTROLLER_ERROR) { /* 0.5 answers it whatever the frame */
    *reply = cmd;
    return WMR_ODRV_R_NONE;
  }
  if (v5 && cmd == WMR_ODRV_CMD_GET_ADC_VOLTAGE) { /* a data frame: byte 0 is the gpio */
    if ((len >= 1 && !rtr ? f->data[0] : 0) >= GPIO_COUNT) return WMR_ODRV_R_RANGE;
    *reply = cmd;
    return WMR_ODRV_R_NONE;
  }
  if (!v5 && cmd == WMR_ODRV_CMD_ADDRESS) return address(b, k, f, len, rtr, (int)((f->can_id & CAN_SFF_MASK) >> 5), reply);
  if (!v5 && cmd == WMR_ODRV_CMD_TXSDO) return rtr ? WMR_ODRV_R_UNKNOWN : WMR_ODRV_R_IMPERSONATION;
  return -1;
}

/* Set_Input_Pos, Set_Input_Vel, Set_Input_Torque: the reason, or -1 when cmd is none of them. */
static int apply_input(wmr_odrv_axis *a, int cmd, const uint8_t *d, int len) {
  wmr_odrv_ctrl *c = &a->ctrl;
  float x, y = 0.0f;
  int r;
  switch (cmd) {
  case WMR_ODRV_CMD_SET_INPUT_POS:
    if (len < 4) return WMR_ODRV_R_SHORT;
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    c->input_pos = x;
    c->input_vel = len >= 6 ? (float)(get_i16(d + 4) / 1000.0) : 0.0f; /* correctly rounded */
    c->input_torque = len >= 8 ? (float)(get_i16(d + 6) / 1000.0) : 0.0f;
    c->input_pos_updated = 1;
    break;
  case WMR_ODRV_CMD_SET_INPUT_VEL:
    if (len < 4) return WMR_ODRV_R_SHORT;
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    if (len >= 8 && (r = f32_field(d + 4, &y)) != WMR_ODRV_R_NONE) return r;
    c->input_vel = x;
    c->input_torque = y;
    break;
  case WMR_ODRV_CMD_SET_INPUT_TORQUE: /* any finite torque: the controller clamps it */
    if (len < 4) return WMR_ODRV_R_SHORT;
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    c->input_torque = x;
    break;
  default:
    return -1;
  }
  a->torque_updates++;
  return WMR_ODRV_R_NONE;
}

/* Set_Controller_Mode: the emulated modes only. */
static int set_controller_mode(wmr_odrv_axis *a, const uint8_t *d, int len) {
  if (len < 8) return WMR_ODRV_R_SHORT;
  uint32_t cm = get_u32(d), im = get_u32(d + 4);
  if (cm != WMR_ODRV_CONTROL_TORQUE && cm != WMR_ODRV_CONTROL_VELOCITY && cm != WMR_ODRV_CONTROL_POSITION)
    return WMR_ODRV_R_MODE;
  if (im == WMR_ODRV_INPUT_MIX_CHANNELS || im == WMR_ODRV_INPUT_TUNING) return WMR_ODRV_R_MODE;
  a->conf.control_mode = cm;
  a->conf.input_mode = im; /* an unknown one fails the controller when it runs, as on the firmware */
  wmr_odrv_ctrl_mode_updated(&a->ctrl, &a->conf, a->pos_rev);
  return WMR_ODRV_R_NONE;
}

/* Reboot (0.6: with its action byte: save or erase the configuration) */
static int reboot_frame(wmr_odrv_bus *b, int k, double now, const uint8_t *d, int len) {
  int action = b->cfg.protocol == WMR_ODRV_PROTO_05 || len < 1 ? 0 : d[0]; /* 0.5: NVIC_SystemReset, no payload */
  if (action > 2) return WMR_ODRV_R_UNKNOWN; /* 3: enter DFU, not emulated */
  if (action == 0) {
    reboot(b, k, now);
    return WMR_ODRV_R_NONE;
  }
  return sdo_write(b, k, now, action == 1 ? EP_SAVE : EP_ERASE, d);
}

/* 0.6 RxSdo: a read (answered with TxSdo when the endpoint is known) or a write */
static int rx_sdo(wmr_odrv_bus *b, int k, double now, const uint8_t *d, int len, int *reply) {
  if (len < 4) return WMR_ODRV_R_SHORT;
  int op = d[0], id = d[1] | d[2] << 8;
  if (op == 0) {
    b->axis[k].sdo_id = id;
    if (sdo_readable(id)) *reply = WMR_ODRV_CMD_TXSDO; /* an unknown endpoint: no answer */
    return WMR_ODRV_R_NONE;
  }
  if (op != 1) return WMR_ODRV_R_RANGE;
  uint8_t v[4] = {0};
  memcpy(v, d + 4, len > 4 ? (size_t)(len - 4) : 0);
  return sdo_write(b, k, now, id, v);
}

/* The other commands (a data frame to axis k). */
static int apply_command(wmr_odrv_bus *b, int k, double now, int cmd, const uint8_t *d, int len, int *reply) {
  wmr_odrv_axis *a = &b->axis[k];
  const int v5 = b->cfg.protocol == WMR_ODRV_PROTO_05;
  int r;
  float x;
  switch (cmd) {
  case 0x00: /* 0.5 CANopen NMT (id 0x000 and cmd 0 of any node): the firmware does nothing */
    return v5 ? WMR_ODRV_R_NONE : WMR_ODRV_R_UNKNOWN;
  case WMR_ODRV_CMD_ESTOP:
    latch(a, now, WMR_ODRV_FAULT_ESTOP);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_CLEAR_ERRORS:
    clear_errors(b, k);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_AXIS_STATE:
    if (len < 4) return WMR_ODRV_R_SHORT;
    request_state(b, a, now, get_u32(d));
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_CONTROLLER_MODE:
    return set_controller_mode(a, d, len);
  case WMR_ODRV_CMD_REBOOT:
    return reboot_frame(b, k, now, d, len);
  case WMR_ODRV_CMD_SET_LINEAR_COUNT: /* 0.5 Set_Linear_Count (counts); 0.6 Set_Absolute_Position (rev) */
    if (len < 4) return WMR_ODRV_R_SHORT;
    if (v5) {
      set_position(a, (double)(int32_t)get_u32(d) / ENCODER_CPR);
      return WMR_ODRV_R_NONE;
    }
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    set_position(a, x);
    return WMR_ODRV_R_NONE;
  case 0x06: { /* 0.5 Set_Axis_Node_ID */
    if (len < 4) return WMR_ODRV_R_SHORT;
    uint32_t node = get_u32(d);
    if (node > WMR_ODRV_MAX_NODE || node_taken(b, k, (int)node)) return WMR_ODRV_R_RANGE;
    a->node_id = a->conf.node_id = (int)node;
    return WMR_ODRV_R_NONE;
  }
  case 0x08: /* 0.5 Set_Axis_Startup_Config: "Not Implemented" in the firmware too */
    return v5 ? WMR_ODRV_R_NONE : WMR_ODRV_R_UNKNOWN;
  case WMR_ODRV_CMD_RXSDO: /* 0.6 only here: 0.5's 0x04 is a request, handled above */
    return rx_sdo(b, k, now, d, len, reply);
  default:
    return WMR_ODRV_R_UNKNOWN;
  }
}

static int apply(wmr_odrv_bus *b, int k, double now, const struct can_frame *f, int cmd, int *reply) {
  const int len = frame_len(f), rtr = (f->can_id & CAN_RTR_FLAG) != 0;
  int r;
  if ((r = apply_request(b, k, f, cmd, len, rtr, reply)) >= 0) return r;
  if (rtr) return WMR_ODRV_R_UNKNOWN;
  if ((r = config_frame(&b->axis[k].conf, cmd, f->data, len)) >= 0) return r;
  if ((r = apply_input(&b->axis[k], cmd, f->data, len)) >= 0) return r;
  return apply_command(b, k, now, cmd, f->data, len, reply);
}

static void count(wmr_odrv_bus *b, const wmr_odrv_event *e) {
  if (e->result == WMR_ODRV_ACCEPTED)
    b->accepted++;
  else if (e->result == WMR_ODRV_REJECTED) {
    b->rejected++;
    b->rej[e->reason]++;
  } else
    b->ignored++;
}

void wmr_odrv_handle(wmr_odrv_bus *b, double now, const struct can_frame *f, wmr_odrv_event *ev) {
  wmr_odrv_event e = {WMR_ODRV_IGNORED, WMR_ODRV_R_NONE, -1, -1, 0, -1, 0};
  b->rx++;
  canid_t id = f->can_id;
  if (!(id & (CAN_ERR_FLAG | CAN_EFF_FLAG))) {
    canid_t sid = id & CAN_SFF_MASK;
    int node = (int)(sid >> 5), cmd = (int)(sid & 0x1Fu);
    if (sid == WMR_ODRV_SYNC_ID) {
      if (!(id & CAN_RTR_FLAG)) {
        e.result = WMR_ODRV_ACCEPTED;
        e.sync = 1;
      }
    } else if (b->cfg.protocol == WMR_ODRV_PROTO_06 && cmd == WMR_ODRV_CMD_ADDRESS && node == WMR_ODRV_BROADCAST_NODE) {
      /* an Address broadcast: every axis takes it, the addressed ones too */
      e.cmd = cmd;
      for (int k = 0; k < WMR_ODRV_NAXES; k++) {
        int reply = -1, r = apply(b, k, now, f, cmd, &reply);
        b->axis[k].last_feed = now;
        if (r == WMR_ODRV_R_NONE) {
          e.result = WMR_ODRV_ACCEPTED;
          if (reply >= 0) e.reply = reply, e.replies |= 1 << k;
        } else if (e.result != WMR_ODRV_ACCEPTED) {
          e.result = WMR_ODRV_REJECTED;
          e.reason = r;
        }
      }
      if (e.result == WMR_ODRV_ACCEPTED) e.reason = WMR_ODRV_R_NONE;
      e.axis = e.replies ? __builtin_ctz((unsigned)e.replies) : -1;
    } else {
      e.cmd = cmd;
      for (int k = 0; k < WMR_ODRV_NAXES; k++)
        if (b->axis[k].node_id == node) e.axis = k;
      if (e.axis >= 0) {
        int reply = -1;
        b->axis[e.axis].last_feed = now; /* every frame to the node feeds the watchdog (can_simple.cpp) */
        e.reason = apply(b, e.axis, now, f, cmd, &reply);
        if (e.reason == WMR_ODRV_R_NONE) {
          e.result = WMR_ODRV_ACCEPTED;
          e.reply = reply;
          if (reply >= 0) e.replies = 1 << e.axis;
        } else {
          e.result = WMR_ODRV_REJECTED;
        }
      }
    }
  }
  count(b, &e);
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
      latch(a, now, WMR_ODRV_FAULT_WATCHDOG);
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
      if (fault) latch(a, now, fault);
      else tau[k] = a->dir * a->ctrl.torque;
    }
  }
  return trips;
}

static uint32_t err05(uint32_t f) {
  return (f & WMR_ODRV_FAULT_INVALID_STATE ? WMR_ODRV05_AXIS_ERR_INVALID_STATE : 0u) |
         (f & WMR_ODRV_FAULT_WATCHDOG ? WMR_ODRV05_AXIS_ERR_WATCHDOG_TIMER_EXPIRED : 0u) |
         (f & WMR_ODRV_FAULT_ESTOP ? WMR_ODRV05_AXIS_ERR_ESTOP_REQUESTED : 0u) |
         (f & WMR_ODRV_FAULT_PLANT ? WMR_ODRV05_AXIS_ERR_ENCODER_FAILED : 0u) |
         (f & (WMR_ODRV_FAULT_OVERSPEED | WMR_ODRV_FAULT_INPUT_MODE | WMR_ODRV_FAULT_MIRROR_AXIS)
              ? WMR_ODRV05_AXIS_ERR_CONTROLLER_FAILED : 0u);
}

static uint32_t err05_controller(uint32_t f) {
  return (f & WMR_ODRV_FAULT_OVERSPEED ? WMR_ODRV05_CONTROLLER_ERR_OVERSPEED : 0u) |
         (f & WMR_ODRV_FAULT_INPUT_MODE ? WMR_ODRV05_CONTROLLER_ERR_INVALID_INPUT_MODE : 0u) |
         (f & WMR_ODRV_FAULT_MIRROR_AXIS ? WMR_ODRV05_CONTROLLER_ERR_INVALID_MIRROR_AXIS : 0u);
}

/* the 0.6 error code of a set of faults */
static uint32_t err06(uint32_t f) {
  return (f & WMR_ODRV_FAULT_WATCHDOG ? WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED : 0u) |
         (f & WMR_ODRV_FAULT_ESTOP ? WMR_ODRV06_ERR_ESTOP_REQUESTED : 0u) |
         (f & WMR_ODRV_FAULT_PLANT ? WMR_ODRV06_ERR_MISSING_ESTIMATE : 0u) |
         (f & WMR_ODRV_FAULT_OVERSPEED ? WMR_ODRV06_ERR_VELOCITY_LIMIT_VIOLATION : 0u) |
         (f & (WMR_ODRV_FAULT_INPUT_MODE | WMR_ODRV_FAULT_MIRROR_AXIS) ? WMR_ODRV06_ERR_BAD_CONFIG : 0u);
}

uint32_t wmr_odrv_axis_error(const wmr_odrv_bus *b, int axis) {
  if (!axis_ok(b, axis)) return 0;
  uint32_t f = b->axis[axis].faults;
  return b->cfg.protocol == WMR_ODRV_PROTO_05 ? err05(f) : err06(f);
}

/* ------------------------------------------------------------------ frames the plant sends */

int wmr_odrv_heartbeat(const wmr_odrv_bus *b, int axis, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out) return -1;
  const wmr_odrv_axis *a = &b->axis[axis];
  frame_start(out, odrv_id(a->node_id, WMR_ODRV_CMD_HEARTBEAT), 8);
  if (b->cfg.protocol == WMR_ODRV_PROTO_05) {
    put_u32(out->data, wmr_odrv_axis_error(b, axis));
    out->data[4] = (uint8_t)a->axis_state;
    out->data[5] = 0;                                            /* Motor_Error_Flag */
    out->data[6] = (a->faults & WMR_ODRV_FAULT_PLANT) ? 1 : 0;   /* Encoder_Error_Flag */
    out->data[7] = (uint8_t)((err05_controller(a->faults) ? 1 : 0) | (a->ctrl.trajectory_done ? 0x80 : 0));
  } else {
    /* 0.6.10's DBC: Axis_Error = active_errors | disarm_reason */
    put_u32(out->data, wmr_odrv_axis_error(b, axis) | err06(a->disarm_reason));
    out->data[4] = (uint8_t)a->axis_state;
    out->data[5] = (uint8_t)a->procedure_result;
    out->data[6] = a->ctrl.trajectory_done ? 1 : 0;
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

/* the bus current of one axis: its mechanical power over the bus voltage (a lossless drive) */
static double bus_current(const wmr_odrv_bus *b, const wmr_odrv_axis *a) {
  return a->ctrl.torque * a->vel_rev_s * TWO_PI / b->cfg.bus_voltage;
}

/* TxSdo value of endpoint id for axis k (4 bytes, little-endian; types as flat_endpoints.json) */
static void sdo_value(const wmr_odrv_bus *b, const wmr_odrv_axis *a, int id, uint8_t *v) {
  const wmr_odrv_key *key = sdo_key(id);
  if (key) {
    double x = wmr_odrv_key_get(&a->conf, key);
    if (key->type == WMR_ODRV_KEY_FLOAT) put_f32(v, (float)x);
    else if (one_byte(key)) v[0] = (uint8_t)x;
    else put_u32(v, (uint32_t)x);
    return;
  }
  switch (id) {
  case EP_VBUS: put_f32(v, (float)b->cfg.bus_voltage); break;
  case EP_IBUS: put_f32(v, f32_sat(bus_current(b, a))); break;
  case EP_ACTIVE_ERRORS: put_u32(v, err06(a->faults)); break;
  case EP_DISARM_REASON: put_u32(v, err06(a->disarm_reason)); break;
  case EP_CURRENT_STATE: v[0] = (uint8_t)a->axis_state; break;
  case EP_REQUESTED_STATE: v[0] = 0; break; /* consumed at once */
  case EP_POS_ESTIMATE: put_f32(v, f32_sat(a->pos_rev)); break;
  case EP_VEL_ESTIMATE: put_f32(v, b->plant_failed ? 0.0f : f32_sat(a->vel_rev_s)); break;
  case EP_TORQUE_ESTIMATE: put_f32(v, f32_sat(a->ctrl.torque)); break;
  case EP_INPUT_POS: put_f32(v, a->ctrl.input_pos); break;
  case EP_INPUT_VEL: put_f32(v, a->ctrl.input_vel); break;
  case EP_INPUT_TORQUE: put_f32(v, a->ctrl.input_torque); break;
  case EP_TRAJECTORY_DONE: v[0] = a->ctrl.trajectory_done ? 1 : 0; break;
  case EP_PROCEDURE_RESULT: v[0] = (uint8_t)a->procedure_result; break;
  case EP_TORQUE_CONSTANT: put_f32(v, (float)b->cfg.torque_constant); break;
  default: break;
  }
}

int wmr_odrv_reply(const wmr_odrv_bus *b, int axis, int cmd, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out) return -1;
  const int v5 = b->cfg.protocol == WMR_ODRV_PROTO_05;
  const int ok = is_request(b->cfg.protocol, cmd) || (v5 && (cmd == WMR_ODRV_CMD_GET_CONTROLLER_ERROR || cmd == WMR_ODRV_CMD_GET_ADC_VOLTAGE)) ||
                 (!v5 && (cmd == WMR_ODRV_CMD_ADDRESS || cmd == WMR_ODRV_CMD_TXSDO));
  if (!ok) return -1;
  if (cmd == WMR_ODRV_CMD_GET_ENCODER_ESTIMATES) return wmr_odrv_encoder(b, axis, out);
  const wmr_odrv_axis *a = &b->axis[axis];
  const double torque = a->ctrl.torque, kt = b->cfg.torque_constant;
  frame_start(out, odrv_id(a->node_id, cmd), 8);
  switch (cmd) {
  case WMR_ODRV_CMD_GET_VERSION:
    memcpy(out->data, kVersion, 8);
    break;
  case WMR_ODRV_CMD_GET_ERROR:
    if (!v5) {
      put_u32(out->data, wmr_odrv_axis_error(b, axis));
      put_u32(out->data + 4, err06(a->disarm_reason));
    } /* 0.5 Get_Motor_Error: 0, the emulated motor never fails */
    break;
  case WMR_ODRV_CMD_GET_ENCODER_ERROR: /* 0.5; 0.6's 0x04 (RxSdo) is no request */
    put_u32(out->data, (a->faults & WMR_ODRV_FAULT_PLANT) ? WMR_ODRV05_ENCODER_ERR_NO_RESPONSE : 0u);
    break;
  case WMR_ODRV_CMD_GET_SENSORLESS_ERROR: /* 0.5: 0 (0.6's 0x05 is TxSdo) */
    if (!v5) {
      out->data[0] = 0;
      out->data[1] = (uint8_t)(a->sdo_id & 0xFF);
      out->data[2] = (uint8_t)(a->sdo_id >> 8);
      sdo_value(b, a, a->sdo_id, out->data + 4);
    }
    break;
  case WMR_ODRV_CMD_ADDRESS: /* 0.6: node id and serial number */
    out->data[0] = (uint8_t)a->node_id;
    for (int i = 0; i < 6; i++) out->data[1 + i] = (uint8_t)(a->serial >> (8 * i));
    break;
  case WMR_ODRV_CMD_GET_ENCODER_COUNT: { /* 0.5: shadow_count, count_in_cpr */
    double c = floor(a->pos_rev * ENCODER_CPR + 0.5);
    c = c > 2147483647.0 ? 2147483647.0 : (c < -2147483648.0 ? -2147483648.0 : c);
    int32_t shadow = (int32_t)c;
    int32_t in_cpr = shadow % ENCODER_CPR;
    if (in_cpr < 0) in_cpr += ENCODER_CPR;
    put_u32(out->data, (uint32_t)shadow);
    put_u32(out->data + 4, (uint32_t)in_cpr);
    break;
  }
  case WMR_ODRV_CMD_GET_IQ: /* ideal current control: measured = setpoint */
    put_f32x2(out, torque / kt, torque / kt);
    break;
  case WMR_ODRV_CMD_GET_TEMPERATURE: /* 0.6: FET and motor at the ambient (0.5's 0x15 below) */
    if (!v5) put_f32x2(out, b->cfg.ambient_c, b->cfg.ambient_c);
    /* 0.5 Get_Sensorless_Estimates: the estimator does not run (no sensorless mode): 0, 0 */
    break;
  case WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT:
    put_f32x2(out, b->cfg.bus_voltage, bus_current(b, a));
    break;
  case WMR_ODRV_CMD_GET_TORQUES: /* 0.6 Get_Torques; 0.5 Get_ADC_Voltage: 0 V (nothing wired) */
    if (!v5) put_f32x2(out, a->ctrl.torque_target, torque);
    break;
  case WMR_ODRV_CMD_GET_POWERS: /* 0.6: electrical = mechanical (lossless); 0.5 controller error */
    if (!v5) put_f32x2(out, a->ctrl.mech_power, a->ctrl.mech_power);
    else put_u32(out->data, err05_controller(a->faults));
    break;
  default:
    break;
  }
  return 0;
}

/* ------------------------------------------------------------------ cyclic messages */

static int slot_in(int protocol, int slot) {
  static const int ver[WMR_ODRV_MSG_COUNT] = {
#define WMR_ODRV_MSG_VER(slot, cmd, v, k5, k6, d5, d6, sdo) [WMR_ODRV_MSG_##slot] = v,
      WMR_ODRV_MSGS(WMR_ODRV_MSG_VER)
#undef WMR_ODRV_MSG_VER
  };
  if (slot < 0 || slot >= WMR_ODRV_MSG_COUNT) return 0;
  return protocol == WMR_ODRV_PROTO_05 ? ver[slot] != 6 : ver[slot] != 5;
}

static int slot_cmd(int slot) {
  static const int cmd[WMR_ODRV_MSG_COUNT] = {
#define WMR_ODRV_MSG_CMD(slot, c, v, k5, k6, d5, d6, sdo) [WMR_ODRV_MSG_##slot] = c,
      WMR_ODRV_MSGS(WMR_ODRV_MSG_CMD)
#undef WMR_ODRV_MSG_CMD
  };
  return cmd[slot];
}

int wmr_odrv_cyclic_due(const wmr_odrv_bus *b, int axis, int slot, long long cycle, double rate) {
  if (!axis_ok(b, axis) || !slot_in(b->cfg.protocol, slot) || !(rate > 0)) return 0;
  const wmr_odrv_axis *a = &b->axis[axis];
  uint32_t ms = a->conf.msg_rate_ms[slot];
  if (ms == 0) return 0;
  long long every = llround(ms * 1e-3 * rate);
  if (every < 1) every = 1;
  return cycle % every == 0;
}

int wmr_odrv_cyclic_frame(const wmr_odrv_bus *b, int axis, int slot, struct can_frame *out) {
  if (!axis_ok(b, axis) || !out || !slot_in(b->cfg.protocol, slot)) return -1;
  int cmd = slot_cmd(slot);
  if (cmd == WMR_ODRV_CMD_HEARTBEAT) return wmr_odrv_heartbeat(b, axis, out);
  return wmr_odrv_reply(b, axis, cmd, out);
}

const char *wmr_odrv_reason_str(int reason) {
  switch (reason) {
  case WMR_ODRV_R_NONE: return "none";
  case WMR_ODRV_R_SHORT: return "too short";
  case WMR_ODRV_R_UNKNOWN: return "unknown command";
  case WMR_ODRV_R_NONFINITE: return "non-finite";
  case WMR_ODRV_R_RANGE: return "out of range";
  case WMR_ODRV_R_STATE: return "not idle";
  case WMR_ODRV_R_IMPERSONATION: return "impersonation";
  case WMR_ODRV_R_MODE: return "unsupported mode";
  default: return "?";
  }
}
