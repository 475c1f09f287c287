/* The host's side of ODrive CAN Simple, for a controller under test: frame builders and parsers
 * (see odrive_can.h). No value checks on purpose: tests craft bad frames with them. */
#include <math.h>

#include "odrive_can.h"
#include "odrive_wire.h"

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
