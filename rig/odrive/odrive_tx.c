/* The frames the emulated ODrives send: heartbeats, encoder estimates, the answers to requests
 * and the cyclic messages, with the faults as each protocol's error bits (odrive_can.h). */
#include "odrive_can_int.h"

#include <stddef.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

/* what Get_Version answers (0.6): protocol 2, ODrive Micro hardware 6.2.0 (the board whose
   0.6.10 flat_endpoints.json gives the SDO ids below), firmware 0.6.10, released */
static const uint8_t kVersion[8] = {2, 6, 2, 0, 0, 6, 10, 0};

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
uint32_t wmr_odrv_err06(uint32_t f) {
  return (f & WMR_ODRV_FAULT_WATCHDOG ? WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED : 0u) |
         (f & WMR_ODRV_FAULT_ESTOP ? WMR_ODRV06_ERR_ESTOP_REQUESTED : 0u) |
         (f & WMR_ODRV_FAULT_PLANT ? WMR_ODRV06_ERR_MISSING_ESTIMATE : 0u) |
         (f & WMR_ODRV_FAULT_OVERSPEED ? WMR_ODRV06_ERR_VELOCITY_LIMIT_VIOLATION : 0u) |
         (f & (WMR_ODRV_FAULT_INPUT_MODE | WMR_ODRV_FAULT_MIRROR_AXIS) ? WMR_ODRV06_ERR_BAD_CONFIG : 0u);
}

uint32_t wmr_odrv_axis_error(const wmr_odrv_bus *b, int axis) {
  if (!axis_ok(b, axis)) return 0;
  uint32_t f = b->axis[axis].faults;
  return b->cfg.protocol == WMR_ODRV_PROTO_05 ? err05(f) : wmr_odrv_err06(f);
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
    put_u32(out->data, wmr_odrv_axis_error(b, axis) | wmr_odrv_err06(a->disarm_reason));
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
  const wmr_odrv_key *key = wmr_odrv_sdo_key(id);
  if (key) {
    double x = wmr_odrv_key_get(&a->conf, key);
    if (key->type == WMR_ODRV_KEY_FLOAT) put_f32(v, (float)x);
    else if (wmr_odrv_key_one_byte(key)) v[0] = (uint8_t)x;
    else put_u32(v, (uint32_t)x);
    return;
  }
  switch (id) {
  case EP_VBUS: put_f32(v, (float)b->cfg.bus_voltage); break;
  case EP_IBUS: put_f32(v, f32_sat(bus_current(b, a))); break;
  case EP_ACTIVE_ERRORS: put_u32(v, wmr_odrv_err06(a->faults)); break;
  case EP_DISARM_REASON: put_u32(v, wmr_odrv_err06(a->disarm_reason)); break;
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
  if (!is_answered(wmr_odrv_frame_of(b->cfg.protocol, cmd))) return -1;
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
      put_u32(out->data + 4, wmr_odrv_err06(a->disarm_reason));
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
  static const char *const kText[WMR_ODRV_R_COUNT] = {
#define WMR_ODRV_REASON_TEXT(id, text, meaning) text,
      WMR_ODRV_REASONS(WMR_ODRV_REASON_TEXT)
#undef WMR_ODRV_REASON_TEXT
  };
  return reason >= 0 && reason < WMR_ODRV_R_COUNT ? kText[reason] : "?";
}
