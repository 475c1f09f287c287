/* The ODrive emulation's configuration keys (what a backup-config JSON names, with their 0.6.10
 * SDO endpoints) and the stock configuration of firmware 0.5 and 0.6 (odrive_can.h). */
#include "odrive_can_int.h"

#include <stddef.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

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

const wmr_odrv_key *wmr_odrv_sdo_key(int id) {
  if (id <= 0) return NULL;
  for (int i = 0; i < NKEYS; i++)
    if (wmr_odrv_key_name(&kKeys[i], WMR_ODRV_PROTO_06) && kKeys[i].sdo_id == id) return &kKeys[i];
  return NULL;
}

/* a key whose SDO value is one byte (bool, uint8) */
int wmr_odrv_key_one_byte(const wmr_odrv_key *k) {
  return k->type == WMR_ODRV_KEY_U8 || k->type == WMR_ODRV_KEY_BOOL || k->type == WMR_ODRV_KEY_AXIS;
}

/* RxSdo write of endpoint id with the value bytes v (4): 0 or the reason */
