/* Check suite for the ODrive frames and rules added for stock behaviour (rig/odrive/odrive_can.c):
 * positions (0.5 Set_Linear_Count / Get_Encoder_Count, 0.6 Set_Absolute_Position), the answers'
 * values (Iq, temperature, powers, bus current, the 0.5 sensorless and ADC frames), MIRROR,
 * 0.5's board-wide Clear_Errors and Reboot, Set_Axis_Node_ID, and the cyclic messages' rates. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "odrive_can.h"

#define TWO_PI 6.283185307179586476925286766559
#define DT 0.001

static wmr_odrv_bus B;
static double T;

static void init(int protocol) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, protocol);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) c.axis[k].enable_overspeed_error = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&B, &c, 0.0), 0);
  T = 0.0;
}

static struct can_frame frame(int node, int cmd, int len, const void *data) {
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = (canid_t)(node << 5 | cmd);
  f.len = (uint8_t)len;
  if (data) memcpy(f.data, data, (size_t)len);
  return f;
}

static wmr_odrv_event send(struct can_frame f) {
  wmr_odrv_event ev;
  wmr_odrv_handle(&B, T, &f, &ev);
  ck_assert_msg(ev.result == WMR_ODRV_ACCEPTED, "id 0x%03X: %s", (unsigned)f.can_id, wmr_odrv_reason_str(ev.reason));
  return ev;
}

static void update(const double q[3], const double qd[3], double tau[3]) {
  T += DT;
  ck_assert_int_ge(wmr_odrv_update(&B, T, DT, q, qd, tau), 0);
}

static float f32_at(const struct can_frame *f, int off) {
  float x;
  memcpy(&x, f->data + off, 4); /* the test host is little-endian, as the wire */
  return x;
}

static int32_t i32_at(const struct can_frame *f, int off) {
  int32_t x;
  memcpy(&x, f->data + off, 4);
  return x;
}

static struct can_frame answer(int axis, int cmd) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_reply(&B, axis, cmd, &f), 0);
  ck_assert_uint_eq(f.len, 8);
  return f;
}

/* 0.5: Set_Linear_Count moves the estimate to count / 8192 rev where the axis is; the setpoints
   move with it; Get_Encoder_Count reports shadow count and count in cpr */
START_TEST(linear_count_and_encoder_count) {
  init(WMR_ODRV_PROTO_05);
  const double q[3] = {TWO_PI * 0.25, 0, 0}, qd[3] = {0, 0, 0}; /* axis 0 (dir -1) at -0.25 rev */
  double tau[3];
  update(q, qd, tau);
  ck_assert_double_eq_tol(B.axis[0].pos_rev, -0.25, 1e-15);
  struct can_frame a = answer(0, WMR_ODRV_CMD_GET_ENCODER_COUNT);
  ck_assert_int_eq(i32_at(&a, 0), -2048);
  ck_assert_int_eq(i32_at(&a, 4), 8192 - 2048);
  const int32_t count = 3 * 8192 + 100;
  send(frame(0, WMR_ODRV_CMD_SET_LINEAR_COUNT, 4, &count));
  update(q, qd, tau);
  ck_assert_double_eq_tol(B.axis[0].pos_rev, count / 8192.0, 1e-12);
  a = answer(0, WMR_ODRV_CMD_GET_ENCODER_COUNT);
  ck_assert_int_eq(i32_at(&a, 0), count);
  ck_assert_int_eq(i32_at(&a, 4), 100);
  /* armed in position control: holds the same physical place (no jump, zero torque at rest) */
  send(frame(0, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8}));
  update(q, qd, tau);
  ck_assert(fabs(tau[0]) < 1e-9);
  send(frame(0, WMR_ODRV_CMD_SET_LINEAR_COUNT, 4, (const int32_t[]){0}));
  update(q, qd, tau);
  ck_assert(fabs(tau[0]) < 1e-9); /* the setpoint moved with the estimate */
  ck_assert_double_eq_tol(B.axis[0].ctrl.pos_setpoint, 0.0, 1e-9);
}
END_TEST

/* 0.6: Set_Absolute_Position (rev) */
START_TEST(absolute_position) {
  init(WMR_ODRV_PROTO_06);
  const double q[3] = {0, 0, TWO_PI * 0.5}, qd[3] = {0, 0, 0};
  double tau[3];
  update(q, qd, tau);
  send(frame(2, WMR_ODRV_CMD_SET_ABSOLUTE_POSITION, 4, (const float[]){-7.25f}));
  update(q, qd, tau);
  struct can_frame e;
  ck_assert_int_eq(wmr_odrv_encoder(&B, 2, &e), 0);
  ck_assert(f32_at(&e, 0) == -7.25f);
  const double q2[3] = {0, 0, TWO_PI * 0.75}; /* a quarter turn on: the estimate follows */
  update(q2, qd, tau);
  ck_assert_double_eq_tol(B.axis[2].pos_rev, -7.0, 1e-12);
  /* NaN refused */
  struct can_frame f = frame(2, WMR_ODRV_CMD_SET_ABSOLUTE_POSITION, 4, (const float[]){NAN});
  wmr_odrv_event ev;
  wmr_odrv_handle(&B, T, &f, &ev);
  ck_assert_int_eq(ev.reason, WMR_ODRV_R_NONFINITE);
}
END_TEST

/* answers: Iq = torque / Kt, temperatures at the ambient, powers = torque x velocity, bus
   current = power / voltage; 0.5 sensorless frames 0, ADC 0 V */
START_TEST(answer_values) {
  init(WMR_ODRV_PROTO_06);
  send(frame(0, WMR_ODRV_CMD_SET_CONTROLLER_MODE, 8, (const uint32_t[]){WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH}));
  send(frame(0, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8}));
  send(frame(0, WMR_ODRV_CMD_SET_INPUT_TORQUE, 4, (const float[]){0.1f}));
  const double q[3] = {0, 0, 0}, qd[3] = {-TWO_PI * 0.5, 0, 0}; /* motor +0.5 rev/s (dir -1) */
  double tau[3];
  update(q, qd, tau);
  const double torque = B.axis[0].ctrl.torque;
  ck_assert_double_eq_tol(torque, 0.1, 1e-7);
  struct can_frame a = answer(0, WMR_ODRV_CMD_GET_IQ);
  ck_assert_double_eq_tol(f32_at(&a, 0), torque / 0.5, 1e-6);
  ck_assert(f32_at(&a, 0) == f32_at(&a, 4));
  a = answer(0, WMR_ODRV_CMD_GET_TEMPERATURE);
  ck_assert(f32_at(&a, 0) == 25.0f && f32_at(&a, 4) == 25.0f);
  const double p = torque * 0.5 * TWO_PI;
  a = answer(0, WMR_ODRV_CMD_GET_POWERS);
  ck_assert_double_eq_tol(f32_at(&a, 0), p, 1e-6);
  ck_assert_double_eq_tol(f32_at(&a, 4), p, 1e-6);
  a = answer(0, WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT);
  ck_assert(f32_at(&a, 0) == 24.0f);
  ck_assert_double_eq_tol(f32_at(&a, 4), p / 24.0, 1e-7);
  init(WMR_ODRV_PROTO_05);
  a = answer(1, WMR_ODRV_CMD_GET_SENSORLESS_ESTIMATES);
  ck_assert(f32_at(&a, 0) == 0.0f && f32_at(&a, 4) == 0.0f);
  a = answer(1, WMR_ODRV_CMD_GET_SENSORLESS_ERROR);
  ck_assert_int_eq(i32_at(&a, 0), 0);
  wmr_odrv_event ev = send(frame(1, WMR_ODRV_CMD_GET_ADC_VOLTAGE, 1, (const uint8_t[]){5}));
  ck_assert_int_eq(ev.reply, WMR_ODRV_CMD_GET_ADC_VOLTAGE);
  a = answer(1, WMR_ODRV_CMD_GET_ADC_VOLTAGE);
  ck_assert(f32_at(&a, 0) == 0.0f);
  struct can_frame bad = frame(1, WMR_ODRV_CMD_GET_ADC_VOLTAGE, 1, (const uint8_t[]){17}); /* no gpio 17 */
  wmr_odrv_handle(&B, T, &bad, &ev);
  ck_assert_int_eq(ev.reason, WMR_ODRV_R_RANGE);
}
END_TEST

/* MIRROR (0.5): axis 1 follows axis 0 of its board, mirror_ratio times its estimates */
START_TEST(mirror_follows_board_axis) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, WMR_ODRV_PROTO_05);
  c.axis[1].axis_to_mirror = 0, c.axis[1].mirror_ratio = -2.0f, c.axis[1].enable_overspeed_error = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&B, &c, 0.0), 0);
  T = 0;
  send(frame(1, WMR_ODRV_CMD_SET_CONTROLLER_MODE, 8, (const uint32_t[]){WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_MIRROR}));
  send(frame(1, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8}));
  const double q[3] = {-TWO_PI * 0.1, 0, 0}, qd[3] = {-TWO_PI * 0.2, 0, 0}; /* axis 0: +0.1 rev, +0.2 rev/s */
  double tau[3];
  update(q, qd, tau);
  ck_assert_double_eq_tol(B.axis[1].ctrl.pos_setpoint, -0.2, 1e-12);
  ck_assert_double_eq_tol(B.axis[1].ctrl.vel_setpoint, -0.4, 1e-12);
  /* axis 2 is on the other board: MIRROR of axis 0 fails its controller */
  c.axis[2].axis_to_mirror = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&B, &c, 0.0), 0);
  send(frame(2, WMR_ODRV_CMD_SET_CONTROLLER_MODE, 8, (const uint32_t[]){WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_MIRROR}));
  send(frame(2, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8}));
  update(q, qd, tau);
  ck_assert_uint_eq(B.axis[2].faults, WMR_ODRV_FAULT_MIRROR_AXIS);
  ck_assert_uint_eq(B.axis[2].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_uint_eq(wmr_odrv_axis_error(&B, 2), WMR_ODRV05_AXIS_ERR_CONTROLLER_FAILED);
  struct can_frame a = answer(2, WMR_ODRV_CMD_GET_CONTROLLER_ERROR);
  ck_assert_int_eq(i32_at(&a, 0), (int32_t)WMR_ODRV05_CONTROLLER_ERR_INVALID_MIRROR_AXIS);
  struct can_frame hb;
  wmr_odrv_heartbeat(&B, 2, &hb);
  ck_assert_uint_eq(hb.data[7] & 1, 1); /* Controller_Error_Flag */
}
END_TEST

/* 0.5: Clear_Errors and Reboot act on the board (axes 0 and 1 together; axis 2 alone) */
START_TEST(board_wide_clear_and_reboot) {
  init(WMR_ODRV_PROTO_05);
  for (int k = 0; k < 3; k++) send(frame(k, WMR_ODRV_CMD_ESTOP, 0, NULL));
  send(frame(1, WMR_ODRV_CMD_CLEAR_ERRORS, 0, NULL));
  ck_assert_uint_eq(B.axis[0].faults, 0);
  ck_assert_uint_eq(B.axis[1].faults, 0);
  ck_assert_uint_eq(B.axis[2].faults, WMR_ODRV_FAULT_ESTOP);
  send(frame(2, WMR_ODRV_CMD_CLEAR_ERRORS, 0, NULL));
  ck_assert_uint_eq(B.axis[2].faults, 0);
  send(frame(0, WMR_ODRV_CMD_SET_VEL_GAINS, 8, (const float[]){3.0f, 4.0f}));
  send(frame(1, WMR_ODRV_CMD_SET_VEL_GAINS, 8, (const float[]){3.0f, 4.0f}));
  send(frame(2, WMR_ODRV_CMD_SET_VEL_GAINS, 8, (const float[]){3.0f, 4.0f}));
  send(frame(0, WMR_ODRV_CMD_REBOOT, 0, NULL));
  ck_assert(B.axis[0].conf.vel_gain == 1.0f / 6.0f && B.axis[1].conf.vel_gain == 1.0f / 6.0f);
  ck_assert(B.axis[2].conf.vel_gain == 3.0f);
  ck_assert(B.axis[0].reboots == 1 && B.axis[1].reboots == 1 && B.axis[2].reboots == 0);
  /* 0.6: one axis a board */
  init(WMR_ODRV_PROTO_06);
  for (int k = 0; k < 3; k++) send(frame(k, WMR_ODRV_CMD_ESTOP, 0, NULL));
  send(frame(1, WMR_ODRV_CMD_CLEAR_ERRORS, 0, NULL));
  ck_assert(B.axis[0].faults == WMR_ODRV_FAULT_ESTOP && B.axis[1].faults == 0 && B.axis[2].faults == WMR_ODRV_FAULT_ESTOP);
}
END_TEST

/* 0.5 Set_Axis_Node_ID: at once; a taken or too large id refused; Set_Axis_Startup_Config a no-op */
START_TEST(node_id_and_startup_config) {
  init(WMR_ODRV_PROTO_05);
  send(frame(2, WMR_ODRV_CMD_SET_AXIS_NODE_ID, 4, (const uint32_t[]){9}));
  ck_assert_int_eq(B.axis[2].node_id, 9);
  ck_assert_int_eq(B.axis[2].conf.node_id, 9);
  send(frame(9, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8})); /* answers as node 9 */
  ck_assert_uint_eq(B.axis[2].axis_state, 8);
  const uint32_t bad[2] = {0, 64};
  for (int i = 0; i < 2; i++) {
    struct can_frame f = frame(9, WMR_ODRV_CMD_SET_AXIS_NODE_ID, 4, &bad[i]);
    wmr_odrv_event ev;
    wmr_odrv_handle(&B, T, &f, &ev);
    ck_assert_int_eq(ev.reason, WMR_ODRV_R_RANGE);
  }
  /* 0.6: a node id written by SDO (axis0.config.can.node_id, 229) takes effect at once */
  init(WMR_ODRV_PROTO_06);
  uint8_t w[8] = {1, 229, 0, 0, 12, 0, 0, 0};
  send(frame(1, WMR_ODRV_CMD_RXSDO, 8, w));
  ck_assert(B.axis[1].node_id == 12 && B.axis[1].conf.node_id == 12);
  send(frame(12, WMR_ODRV_CMD_SET_AXIS_STATE, 4, (const uint32_t[]){8}));
  ck_assert_uint_eq(B.axis[1].axis_state, 8);
  init(WMR_ODRV_PROTO_05);
  send(frame(2, WMR_ODRV_CMD_SET_AXIS_NODE_ID, 4, (const uint32_t[]){9}));
  wmr_odrv_config before = B.cfg;
  send(frame(9, WMR_ODRV_CMD_SET_AXIS_STARTUP_CONFIG, 0, NULL));
  ck_assert(memcmp(&before, &B.cfg, sizeof before) == 0);
}
END_TEST

/* cyclic messages: each version's own, at the configured rates in plant cycles, none at 0 ms */
START_TEST(cyclic_rates) {
  const double rate = 1000;
  for (int v = 0; v < 2; v++) {
    init(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06);
    int n[WMR_ODRV_MSG_COUNT] = {0};
    for (long long cyc = 0; cyc < 1000; cyc++)
      for (int m = 0; m < WMR_ODRV_MSG_COUNT; m++) n[m] += wmr_odrv_cyclic_due(&B, 1, m, cyc, rate);
    for (int m = 0; m < WMR_ODRV_MSG_COUNT; m++) /* stock: heartbeat 100 ms, encoder 10 ms, the rest off */
      ck_assert_int_eq(n[m], m == WMR_ODRV_MSG_HEARTBEAT ? 10 : m == WMR_ODRV_MSG_ENCODER ? 100 : 0);
    /* every message at 20 ms: 50 a second, of the slots the version has, each with its answer */
    for (int m = 0; m < WMR_ODRV_MSG_COUNT; m++) B.axis[1].conf.msg_rate_ms[m] = 20;
    int sent = 0;
    for (int m = 0; m < WMR_ODRV_MSG_COUNT; m++) {
      int due = 0;
      for (long long cyc = 0; cyc < 1000; cyc++) due += wmr_odrv_cyclic_due(&B, 1, m, cyc, rate);
      struct can_frame f;
      int has = wmr_odrv_cyclic_frame(&B, 1, m, &f) == 0;
      ck_assert_int_eq(due, has ? 50 : 0);
      if (has) {
        ck_assert_uint_eq(f.can_id >> 5, 1);
        sent++;
      }
    }
    ck_assert_int_eq(sent, v ? 10 : 9); /* 0.5: ten *_rate_ms; 0.6: eight *_msg_rate_ms + version */
    /* a slow plant: at most once a cycle */
    int every = 0;
    for (long long cyc = 0; cyc < 25; cyc++) every += wmr_odrv_cyclic_due(&B, 1, WMR_ODRV_MSG_ENCODER, cyc, 25);
    ck_assert_int_eq(every, 25);
  }
}
END_TEST

/* The codec holds to the frame table (odrive_frames.h, from rig/odrive/odrive_frames.py): in
   each protocol, every cmd_id without a row is refused as unknown (but 0.5's cmd 0, CANopen NMT);
   a request is answered (RTR) with a frame of its id and DLC 8, and its data frame is an
   impersonation (unless a data frame asks it too); a command is refused one byte short of its
   min_dlc and as RTR, and acted on (not unknown) at 8 bytes; a frame only the ODrive sends is an
   impersonation; wmr_odrv_reply answers exactly the frames the table says are answered. */
START_TEST(codec_follows_the_frame_table) {
  int rows = 0;
  for (const wmr_odrv_frame *fr; (fr = wmr_odrv_frame_at(rows)) != NULL; rows++)
    ck_assert(fr->cmd >= 0 && fr->cmd < 32 && fr->versions && fr->name && fr->min_dlc >= 0 && fr->min_dlc <= 8);
  ck_assert_int_ge(rows, 39);
  static const int protos[2] = {WMR_ODRV_PROTO_05, WMR_ODRV_PROTO_06};
  for (int pi = 0; pi < 2; pi++)
    for (int cmd = 0; cmd < 32; cmd++) {
      const int p = protos[pi];
      const wmr_odrv_frame *fr = wmr_odrv_frame_of(p, cmd);
      const unsigned char one[8] = {0, 0, 0x80, 0x3f, 0, 0, 0x80, 0x3f}; /* 1.0f, 1.0f: valid for every command */
      init(p);
      struct can_frame rtr = frame(1, cmd, 0, NULL), data8 = frame(1, cmd, 8, one);
      rtr.can_id |= CAN_RTR_FLAG;
      wmr_odrv_event ev;
      struct can_frame out;
      const int answered = wmr_odrv_reply(&B, 1, cmd, &out) == 0;
      if (!fr) {
        wmr_odrv_handle(&B, T, &rtr, &ev);
        ck_assert_int_eq(ev.reason, WMR_ODRV_R_UNKNOWN);
        wmr_odrv_handle(&B, T, &data8, &ev);
        ck_assert_int_eq(ev.reason, p == WMR_ODRV_PROTO_05 && cmd == 0 ? WMR_ODRV_R_NONE : WMR_ODRV_R_UNKNOWN);
        ck_assert_msg(!answered, "cmd 0x%02X: answered without a row", cmd);
        continue;
      }
      const int request = fr->kind == WMR_ODRV_KIND_REQUEST || fr->kind == WMR_ODRV_KIND_CYCLIC_REQUEST;
      ck_assert_msg(answered == (request || fr->kind == WMR_ODRV_KIND_ANSWER || fr->answered), "%s", fr->name);
      if (request) {
        ev = send(rtr);
        ck_assert_int_eq(ev.reply, cmd);
        ck_assert_int_eq(wmr_odrv_reply(&B, ev.axis, ev.reply, &out), 0);
        ck_assert_int_eq(out.can_id, (canid_t)(1 << 5 | cmd));
        ck_assert_int_eq(out.len, 8);
        wmr_odrv_handle(&B, T, &data8, &ev);
        ck_assert_int_eq(ev.reason, fr->data_request ? WMR_ODRV_R_NONE : WMR_ODRV_R_IMPERSONATION);
      } else if (fr->kind == WMR_ODRV_KIND_COMMAND) {
        if (fr->min_dlc > 0) {
          struct can_frame s = frame(1, cmd, fr->min_dlc - 1, one);
          wmr_odrv_handle(&B, T, &s, &ev);
          ck_assert_msg(ev.reason == WMR_ODRV_R_SHORT, "%s at DLC %d: %s", fr->name, fr->min_dlc - 1, wmr_odrv_reason_str(ev.reason));
        }
        if (!fr->answered) {
          wmr_odrv_handle(&B, T, &rtr, &ev);
          ck_assert_int_eq(ev.reason, WMR_ODRV_R_UNKNOWN);
        }
        wmr_odrv_handle(&B, T, &data8, &ev);
        ck_assert_msg(ev.reason != WMR_ODRV_R_UNKNOWN && ev.reason != WMR_ODRV_R_SHORT, "%s: %s", fr->name,
                      wmr_odrv_reason_str(ev.reason));
      } else if (!(p == WMR_ODRV_PROTO_05 && cmd == WMR_ODRV_CMD_GET_ADC_VOLTAGE)) { /* asked by a data frame */
        wmr_odrv_handle(&B, T, &data8, &ev);
        ck_assert_int_eq(ev.reason, WMR_ODRV_R_IMPERSONATION);
      }
    }
}
END_TEST

/* Every client builder's frame is a command of both versions, at least its min_dlc long. */
START_TEST(client_builders_follow_the_frame_table) {
  static const int protos[2] = {WMR_ODRV_PROTO_05, WMR_ODRV_PROTO_06};
  struct can_frame f;
  struct {
    int cmd, len;
  } got[12];
  int n = 0;
#define BUILT(call, c)                                      \
  ck_assert_int_eq(call, 0);                                \
  got[n].cmd = (int)(f.can_id & 0x1F), got[n].len = f.len; \
  ck_assert_int_eq(got[n++].cmd, c)
  BUILT(wmr_odrv_cmd_torque(1, 1.0f, 4, &f), WMR_ODRV_CMD_SET_INPUT_TORQUE);
  BUILT(wmr_odrv_cmd_input_vel(1, 1.0f, 0.0f, &f), WMR_ODRV_CMD_SET_INPUT_VEL);
  BUILT(wmr_odrv_cmd_input_pos(1, 1.0f, 0.0f, 0.0f, &f), WMR_ODRV_CMD_SET_INPUT_POS);
  BUILT(wmr_odrv_cmd_controller_mode(1, 2, 1, &f), WMR_ODRV_CMD_SET_CONTROLLER_MODE);
  BUILT(wmr_odrv_cmd_limits(1, 2.0f, 10.0f, &f), WMR_ODRV_CMD_SET_LIMITS);
  BUILT(wmr_odrv_cmd_pos_gain(1, 20.0f, &f), WMR_ODRV_CMD_SET_POS_GAIN);
  BUILT(wmr_odrv_cmd_vel_gains(1, 0.1f, 0.2f, &f), WMR_ODRV_CMD_SET_VEL_GAINS);
  BUILT(wmr_odrv_cmd_axis_state(1, 8, &f), WMR_ODRV_CMD_SET_AXIS_STATE);
  BUILT(wmr_odrv_cmd_estop(1, &f), WMR_ODRV_CMD_ESTOP);
  BUILT(wmr_odrv_cmd_clear_errors(1, &f), WMR_ODRV_CMD_CLEAR_ERRORS);
#undef BUILT
  for (int i = 0; i < n; i++)
    for (int pi = 0; pi < 2; pi++) {
      const wmr_odrv_frame *fr = wmr_odrv_frame_of(protos[pi], got[i].cmd);
      ck_assert_ptr_nonnull(fr);
      ck_assert_int_eq(fr->kind, WMR_ODRV_KIND_COMMAND);
      ck_assert_int_ge(got[i].len, fr->min_dlc);
    }
}
END_TEST

Suite *odrive_frames_suite(void) {
  Suite *s = suite_create("odrive_frames");
  TCase *tc = tcase_create("frames");
  tcase_add_test(tc, linear_count_and_encoder_count);
  tcase_add_test(tc, absolute_position);
  tcase_add_test(tc, answer_values);
  tcase_add_test(tc, mirror_follows_board_axis);
  tcase_add_test(tc, board_wide_clear_and_reboot);
  tcase_add_test(tc, node_id_and_startup_config);
  tcase_add_test(tc, cyclic_rates);
  tcase_add_test(tc, codec_follows_the_frame_table);
  tcase_add_test(tc, client_builders_follow_the_frame_table);
  suite_add_tcase(s, tc);
  return s;
}
