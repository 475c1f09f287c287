/* The ODrive emulation's received frames: each checked against the frame table and applied
 * only if accepted (odrive_can.h, wmr_odrv_handle; docs/can.md). */
#include "odrive_can_int.h"

#include <stddef.h>
#include <string.h>

#include "odrive_ctrl.h"
#include "odrive_wire.h"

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

static int sdo_readable(int id) {
  switch (id) {
  case EP_VBUS: case EP_IBUS: case EP_ACTIVE_ERRORS: case EP_DISARM_REASON: case EP_CURRENT_STATE:
  case EP_REQUESTED_STATE: case EP_POS_ESTIMATE: case EP_VEL_ESTIMATE: case EP_TORQUE_ESTIMATE: case EP_INPUT_POS:
  case EP_INPUT_VEL: case EP_INPUT_TORQUE: case EP_TRAJECTORY_DONE: case EP_PROCEDURE_RESULT: case EP_TORQUE_CONSTANT:
    return 1;
  default: return wmr_odrv_sdo_key(id) != NULL;
  }
}

static int sdo_write(wmr_odrv_bus *b, int k, double now, int id, const uint8_t *v) {
  wmr_odrv_axis *a = &b->axis[k];
  const wmr_odrv_key *key = wmr_odrv_sdo_key(id);
  float f;
  int r;
  if (key) {
    double x = key->type == WMR_ODRV_KEY_FLOAT ? (double)get_f32(v) : wmr_odrv_key_one_byte(key) ? (double)v[0] : (double)get_u32(v);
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
    wmr_odrv_request_state(b, a, now, v[0]);
    return 0;
  case EP_WATCHDOG_FEED: return 0; /* every frame feeds it already */
  case EP_CLEAR_ERRORS: wmr_odrv_clear_errors(b, k); return 0;
  case EP_REBOOT: wmr_odrv_reboot(b, k, now); return 0;
  case EP_SAVE:
    if (a->axis_state != WMR_ODRV_STATE_IDLE) return WMR_ODRV_R_STATE;
    b->cfg.axis[k] = a->conf;
    wmr_odrv_reboot(b, k, now);
    return 0;
  case EP_ERASE:
    wmr_odrv_axis_config_stock(&b->cfg.axis[k], b->cfg.protocol, k);
    b->cfg.axis[k].node_id = a->conf.node_id; /* keeps the bus' node layout (see docs/can.md) */
    wmr_odrv_reboot(b, k, now);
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
  for (int i = 0; wmr_odrv_key_at(i); i++)
    if (wmr_odrv_key_at(i)->offset == offset) return wmr_odrv_key_at(i);
  return NULL;
}

/* -1 if cmd is not such a frame; else WMR_ODRV_R_NONE (applied) or the reason (nothing changed) */
static int config_frame(wmr_odrv_axis_config *conf, int cmd, const uint8_t *d) {
  for (size_t i = 0; i < sizeof kConfigFrames / sizeof kConfigFrames[0]; i++) {
    if (kConfigFrames[i].cmd != cmd) continue;
    const int n = kConfigFrames[i].n; /* the table's min_dlc is 4 n */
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

/* A frame of a kind the ODrive sends (fr->kind is not COMMAND) that reached axis k: a request
   (answered: *reply = cmd), or an impersonation of the ODrive. */
static int from_odrive(const wmr_odrv_bus *b, const wmr_odrv_frame *fr, const struct can_frame *f, int len, int rtr,
                       int *reply) {
  if (is_request(fr)) {
    if (!rtr && len > 0 && !fr->data_request) return WMR_ODRV_R_IMPERSONATION; /* an answer: only we send those */
    *reply = fr->cmd;
    return WMR_ODRV_R_NONE;
  }
  if (b->cfg.protocol == WMR_ODRV_PROTO_05 && fr->cmd == WMR_ODRV_CMD_GET_ADC_VOLTAGE) { /* byte 0: the gpio */
    if ((len >= 1 && !rtr ? f->data[0] : 0) >= GPIO_COUNT) return WMR_ODRV_R_RANGE;
    *reply = fr->cmd;
    return WMR_ODRV_R_NONE;
  }
  return rtr ? WMR_ODRV_R_UNKNOWN : WMR_ODRV_R_IMPERSONATION; /* Heartbeat, TxSdo */
}

/* Set_Input_Pos, Set_Input_Vel, Set_Input_Torque: the reason, or -1 when cmd is none of them. */
static int apply_input(wmr_odrv_axis *a, int cmd, const uint8_t *d, int len) {
  wmr_odrv_ctrl *c = &a->ctrl;
  float x, y = 0.0f;
  int r;
  switch (cmd) {
  case WMR_ODRV_CMD_SET_INPUT_POS:
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    c->input_pos = x;
    c->input_vel = len >= 6 ? (float)(get_i16(d + 4) / 1000.0) : 0.0f; /* correctly rounded */
    c->input_torque = len >= 8 ? (float)(get_i16(d + 6) / 1000.0) : 0.0f;
    c->input_pos_updated = 1;
    break;
  case WMR_ODRV_CMD_SET_INPUT_VEL:
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    if (len >= 8 && (r = f32_field(d + 4, &y)) != WMR_ODRV_R_NONE) return r;
    c->input_vel = x;
    c->input_torque = y;
    break;
  case WMR_ODRV_CMD_SET_INPUT_TORQUE: /* any finite torque: the controller clamps it */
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
static int set_controller_mode(wmr_odrv_axis *a, const uint8_t *d) {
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
    wmr_odrv_reboot(b, k, now);
    return WMR_ODRV_R_NONE;
  }
  return sdo_write(b, k, now, action == 1 ? EP_SAVE : EP_ERASE, d);
}

/* 0.6 RxSdo: a read (answered with TxSdo when the endpoint is known) or a write */
static int rx_sdo(wmr_odrv_bus *b, int k, double now, const uint8_t *d, int len, int *reply) {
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
  case WMR_ODRV_CMD_ESTOP:
    wmr_odrv_latch(a, now, WMR_ODRV_FAULT_ESTOP);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_CLEAR_ERRORS:
    wmr_odrv_clear_errors(b, k);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_AXIS_STATE:
    wmr_odrv_request_state(b, a, now, get_u32(d));
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_CONTROLLER_MODE:
    return set_controller_mode(a, d);
  case WMR_ODRV_CMD_REBOOT:
    return reboot_frame(b, k, now, d, len);
  case WMR_ODRV_CMD_SET_LINEAR_COUNT: /* 0.5 Set_Linear_Count (counts); 0.6 Set_Absolute_Position (rev) */
    if (v5) {
      set_position(a, (double)(int32_t)get_u32(d) / ENCODER_CPR);
      return WMR_ODRV_R_NONE;
    }
    if ((r = f32_field(d, &x)) != WMR_ODRV_R_NONE) return r;
    set_position(a, x);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_SET_AXIS_NODE_ID: { /* 0.5 (0.6's Address is taken before) */
    uint32_t node = get_u32(d);
    if (node > WMR_ODRV_MAX_NODE || node_taken(b, k, (int)node)) return WMR_ODRV_R_RANGE;
    a->node_id = a->conf.node_id = (int)node;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_AXIS_STARTUP_CONFIG: /* 0.5: "Not Implemented" in the firmware too */
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_RXSDO: /* 0.6 (0.5's 0x04 is a request) */
    return rx_sdo(b, k, now, d, len, reply);
  default:
    return WMR_ODRV_R_UNKNOWN;
  }
}

/* Checks one frame for axis k against the frame table and applies it only if it is accepted;
   returns WMR_ODRV_R_NONE or the reason. *reply gets the cmd_id to answer with. */
static int apply(wmr_odrv_bus *b, int k, double now, const struct can_frame *f, int cmd, int *reply) {
  const int len = frame_len(f), rtr = (f->can_id & CAN_RTR_FLAG) != 0;
  const int v5 = b->cfg.protocol == WMR_ODRV_PROTO_05;
  const wmr_odrv_frame *fr = wmr_odrv_frame_of(b->cfg.protocol, cmd);
  int r;
  if (!fr) /* 0.5's cmd 0 is CANopen NMT (id 0x000 and cmd 0 of any node): the firmware does nothing */
    return v5 && cmd == 0 && !rtr ? WMR_ODRV_R_NONE : WMR_ODRV_R_UNKNOWN;
  if (fr->kind != WMR_ODRV_KIND_COMMAND) return from_odrive(b, fr, f, len, rtr, reply);
  if (!v5 && cmd == WMR_ODRV_CMD_ADDRESS) /* RTR and data frames alike */
    return address(b, k, f, len, rtr, (int)((f->can_id & CAN_SFF_MASK) >> 5), reply);
  if (rtr) return WMR_ODRV_R_UNKNOWN;
  if (len < fr->min_dlc) return WMR_ODRV_R_SHORT;
  if ((r = config_frame(&b->axis[k].conf, cmd, f->data)) >= 0) return r;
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
