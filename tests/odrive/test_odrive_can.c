/* Check suite for the ODrive emulation (rig/odrive/odrive_can.c and its odrive_rx.c, odrive_tx.c, odrive_keys.c; rig/odrive/odrive_ctrl.c): the frames of both
 * protocol versions byte by byte, what the plant accepts and rejects, the axis state machine
 * (watchdog, Estop, plant fault, calibration), the requests, the directions, the controller on a
 * simple inertia, and the candump log format. */
#include <check.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "can_log.h"
#include "odrive_can.h"

#define LIMIT 2.0 /* N m, the torque limit of the test bus */
#define TWO_PI 6.283185307179586476925286766559
#define DT 0.001

static wmr_odrv_bus g_bus;
static const int k_nodes[WMR_ODRV_NAXES] = {3, 17, 63}; /* non-default, includes the maximum */

/* rig/odrive/plant_tuned.json, the configuration the rig's tests run with (the firmware's defaults
   have tests of their own: stock_*) */
#define TUNED_VEL_GAIN 80.0f
#define TUNED_VEL_INTEGRATOR_GAIN 800.0f
#define TUNED_POS_GAIN 10.0f
#define TUNED_VEL_LIMIT 10.0f
#define TUNED_VEL_RAMP_RATE 0.5f
#define TUNED_TORQUE_RAMP_RATE 10.0f

static void set_watchdog(wmr_odrv_config *c, double s) {
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    c->axis[k].enable_watchdog = s > 0;
    c->axis[k].watchdog_timeout = (float)s;
  }
}

static void tune(wmr_odrv_config *c) {
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis_config *a = &c->axis[k];
    a->control_mode = WMR_ODRV_CONTROL_TORQUE;
    a->pos_gain = TUNED_POS_GAIN;
    a->vel_gain = TUNED_VEL_GAIN;
    a->vel_integrator_gain = TUNED_VEL_INTEGRATOR_GAIN;
    a->vel_limit = TUNED_VEL_LIMIT;
    a->enable_overspeed_error = 0;
    a->vel_ramp_rate = TUNED_VEL_RAMP_RATE;
    a->torque_ramp_rate = TUNED_TORQUE_RAMP_RATE;
    a->current_lim = 10.0f;
  }
  set_watchdog(c, 0.1);
}

static wmr_odrv_config cfg_for(int protocol) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, protocol);
  tune(&c);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) c.axis[k].node_id = k_nodes[k];
  c.torque_limit = LIMIT;
  return c;
}

static void init_bus(int protocol) {
  wmr_odrv_config c = cfg_for(protocol);
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

static void setup(void) { init_bus(WMR_ODRV_PROTO_06); }

/* the bus defaults (nodes 0, 1, 2, limit 5 N m) with the tuned configuration */
static int init_tuned_default(void) {
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  tune(&c);
  return wmr_odrv_bus_init(&g_bus, &c, 0.0);
}

/* the same with the watchdog on axis k only: the other axes get no frames and would latch
   WATCHDOG (it runs in every state), which is not the subject of the controller tests */
static void init_tuned_watchdog_only(int k) {
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  tune(&c);
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (j != k) c.axis[j].enable_watchdog = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

static uint32_t f2u(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

static float u2f(uint32_t u) {
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

/* an arbitrary frame for tests that must craft ids/lengths by hand */
static struct can_frame mk(canid_t id, int len, const uint8_t *data) {
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.len = (uint8_t)len;
  if (data) memcpy(f.data, data, len > 8 ? 8 : (size_t)len);
  return f;
}

static double g_now; /* the clock frames are handled at */

/* feeds f to g_bus and checks result/reason/axis; returns the event */
static wmr_odrv_event feed_at(const struct can_frame *f, int result, int reason, int axis,
                              int line) {
  wmr_odrv_event ev;
  memset(&ev, 0x5A, sizeof ev);
  wmr_odrv_handle(&g_bus, g_now, f, &ev);
  ck_assert_msg(ev.result == result && ev.reason == reason && ev.axis == axis,
                "line %d: id 0x%X len %d: got result %d reason %d (%s) axis %d, want %d %d %d",
                line, (unsigned)f->can_id, f->len, ev.result, ev.reason,
                wmr_odrv_reason_str(ev.reason), ev.axis, result, reason, axis);
  ck_assert_msg(g_bus.rx == g_bus.accepted + g_bus.rejected + g_bus.ignored,
                "line %d: counters do not add up", line);
  if (ev.result != WMR_ODRV_ACCEPTED) ck_assert_int_eq(ev.reply, -1);
  return ev;
}
#define feed(f, res, why, ax) feed_at(f, res, why, ax, __LINE__)
#define ACC WMR_ODRV_ACCEPTED
#define IGN WMR_ODRV_IGNORED
#define REJ WMR_ODRV_REJECTED
#define OK WMR_ODRV_R_NONE

/* A frame the plant must reject for `reason`: only the counters may change. */
static void rejected_at(const struct can_frame *f, int reason, int axis, int line) {
  static wmr_odrv_bus before;
  memcpy(&before, &g_bus, sizeof before);
  feed_at(f, REJ, reason, axis, line);
  ck_assert_msg(memcmp(&before.cfg, &g_bus.cfg, sizeof before.cfg) == 0, "line %d: cfg changed", line);
  ck_assert_msg(memcmp(before.axis, g_bus.axis, sizeof before.axis) == 0, "line %d: an axis changed", line);
  ck_assert_int_eq(before.plant_failed, g_bus.plant_failed);
  ck_assert_int_eq(g_bus.rx, before.rx + 1);
  ck_assert_int_eq(g_bus.rejected, before.rejected + 1);
  ck_assert_int_eq(g_bus.accepted, before.accepted);
  ck_assert_int_eq(g_bus.rej[reason], before.rej[reason] + 1);
}
#define rejected(f, why, ax) rejected_at(f, why, ax, __LINE__)

static void torque(int axis, float tau, int dlc, int result, int reason) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_torque(g_bus.axis[axis].node_id, tau, dlc, &f), 0);
  feed(&f, result, reason, axis);
}

static void axis_state(int axis, uint32_t state, int result, int reason) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_axis_state(g_bus.axis[axis].node_id, state, &f), 0);
  feed(&f, result, reason, axis);
}

static void ctrl_mode(int axis, uint32_t cm, uint32_t im) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_controller_mode(g_bus.axis[axis].node_id, cm, im, &f), 0);
  feed(&f, ACC, OK, axis);
}

static void clear_errors(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_clear_errors(g_bus.axis[axis].node_id, &f), 0);
  feed(&f, ACC, OK, axis);
}

static void estop(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_estop(g_bus.axis[axis].node_id, &f), 0);
  feed(&f, ACC, OK, axis);
}

/* an accepted frame that changes nothing but the watchdog's feed (a Get_Iq request) */
static void keepalive(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_request(g_bus.axis[axis].node_id, WMR_ODRV_CMD_GET_IQ, &f), 0);
  feed(&f, ACC, OK, axis);
}

/* one plant period at g_now (advanced by DT first) with the given joint estimates */
static int update_q(const double q[3], const double qd[3], double tau[3]) {
  g_now += DT;
  return wmr_odrv_update(&g_bus, g_now, DT, q, qd, tau);
}

static int update0(double tau[3]) {
  static const double z[3] = {0, 0, 0};
  return update_q(z, z, tau);
}

static void hb_bytes(int axis, const uint8_t want[8], int line) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, axis, &f), 0);
  ck_assert_uint_eq(f.can_id, (canid_t)g_bus.axis[axis].node_id << 5 | 0x01);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_msg(memcmp(f.data, want, 8) == 0,
                "line %d: heartbeat %02X %02X %02X %02X %02X %02X %02X %02X, want %02X %02X %02X %02X %02X %02X %02X %02X",
                line, f.data[0], f.data[1], f.data[2], f.data[3], f.data[4], f.data[5], f.data[6], f.data[7],
                want[0], want[1], want[2], want[3], want[4], want[5], want[6], want[7]);
}
#define HB(axis, ...) hb_bytes(axis, (const uint8_t[8]){__VA_ARGS__}, __LINE__)

/* ------------------------------------------------------------------ byte layout */

START_TEST(client_frames_byte_by_byte) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_torque(1, 1.0f, 4, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x02E); /* 1 << 5 | 0x0E, standard id, no flags */
  ck_assert_uint_eq(f.len, 4);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0x00, 0x00, 0x80, 0x3F, 0, 0, 0, 0}), 8);
  ck_assert_int_eq(wmr_odrv_cmd_torque(1, -2.5f, 8, &f), 0); /* 0xC0200000 */
  ck_assert_uint_eq(f.len, 8);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0x00, 0x00, 0x20, 0xC0, 0, 0, 0, 0}), 8);

  ck_assert_int_eq(wmr_odrv_cmd_axis_state(2, 0x01020304u, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x047);
  ck_assert_uint_eq(f.len, 4);
  ck_assert_mem_eq(f.data, ((const uint8_t[4]){4, 3, 2, 1}), 4);

  ck_assert_int_eq(wmr_odrv_cmd_input_vel(3, 1.0f, -2.5f, &f), 0);
  ck_assert_uint_eq(f.can_id, 3u << 5 | 0x0D);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0x80, 0x3F, 0, 0, 0x20, 0xC0}), 8);

  /* Set_Input_Pos: float, then int16 in 0.001 steps: 1.234 -> 1234 = 0x04D2, -0.5 -> -500 = 0xFE0C */
  ck_assert_int_eq(wmr_odrv_cmd_input_pos(4, -2.5f, 1.234f, -0.5f, &f), 0);
  ck_assert_uint_eq(f.can_id, 4u << 5 | 0x0C);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0x20, 0xC0, 0xD2, 0x04, 0x0C, 0xFE}), 8);
  /* rounded to nearest, saturated, NaN -> 0 */
  ck_assert_int_eq(wmr_odrv_cmd_input_pos(4, 0.0f, 0.0006f, 1e9f, &f), 0);
  ck_assert_mem_eq(f.data + 4, ((const uint8_t[4]){0x01, 0x00, 0xFF, 0x7F}), 4);
  ck_assert_int_eq(wmr_odrv_cmd_input_pos(4, 0.0f, -1e9f, NAN, &f), 0);
  ck_assert_mem_eq(f.data + 4, ((const uint8_t[4]){0x00, 0x80, 0x00, 0x00}), 4);

  ck_assert_int_eq(wmr_odrv_cmd_controller_mode(5, 3, 6, &f), 0);
  ck_assert_uint_eq(f.can_id, 5u << 5 | 0x0B);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){3, 0, 0, 0, 6, 0, 0, 0}), 8);

  ck_assert_int_eq(wmr_odrv_cmd_limits(6, 2.0f, 10.0f, &f), 0); /* 0x40000000, 0x41200000 */
  ck_assert_uint_eq(f.can_id, 6u << 5 | 0x0F);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0, 0x40, 0, 0, 0x20, 0x41}), 8);

  ck_assert_int_eq(wmr_odrv_cmd_pos_gain(7, 20.0f, &f), 0); /* 0x41A00000 */
  ck_assert_uint_eq(f.can_id, 7u << 5 | 0x1A);
  ck_assert_uint_eq(f.len, 4);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0xA0, 0x41, 0, 0, 0, 0}), 8);

  ck_assert_int_eq(wmr_odrv_cmd_vel_gains(8, 0.25f, 0.5f, &f), 0); /* 0x3E800000, 0x3F000000 */
  ck_assert_uint_eq(f.can_id, 8u << 5 | 0x1B);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0x80, 0x3E, 0, 0, 0, 0x3F}), 8);

  ck_assert_int_eq(wmr_odrv_cmd_estop(63, &f), 0);
  ck_assert_uint_eq(f.can_id, 63u << 5 | 0x02);
  ck_assert_uint_eq(f.len, 0);
  ck_assert_int_eq(wmr_odrv_cmd_clear_errors(63, &f), 0);
  ck_assert_uint_eq(f.can_id, 63u << 5 | 0x18);
  ck_assert_uint_eq(f.len, 1);
  ck_assert_uint_eq(f.data[0], 0);
  ck_assert_int_eq(wmr_odrv_cmd_sync(&f), 0);
  ck_assert_uint_eq(f.can_id, 0x080);
  ck_assert_uint_eq(f.len, 0);
  ck_assert_int_eq(wmr_odrv_encoder_request(5, &f), 0);
  ck_assert_uint_eq(f.can_id, (5u << 5 | 0x09) | CAN_RTR_FLAG);
  ck_assert_uint_eq(f.len, 0);
  ck_assert_int_eq(wmr_odrv_request(5, 0x1C, &f), 0);
  ck_assert_uint_eq(f.can_id, (5u << 5 | 0x1C) | CAN_RTR_FLAG);
  ck_assert_uint_eq(f.len, 0);
}
END_TEST

/* Both heartbeat layouts, byte by byte, through the states an axis goes through. */
START_TEST(heartbeat_layouts) {
  double tau[3];
  /* 0.6: 0-3 Axis_Error, 4 state, 5 Procedure_Result, 6 Trajectory_Done, 7 zero */
  init_bus(WMR_ODRV_PROTO_06);
  HB(1, 0, 0, 0, 0, 1, 0, 1, 0);
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  HB(1, 0, 0, 0, 0, 8, 0, 1, 0);
  axis_state(1, WMR_ODRV_STATE_MOTOR_CALIBRATION, ACC, OK);
  HB(1, 0, 0, 0, 0, 4, 1, 1, 0); /* BUSY */
  axis_state(1, WMR_ODRV_STATE_IDLE, ACC, OK);
  HB(1, 0, 0, 0, 0, 1, 2, 1, 0); /* CANCELLED */
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  estop(1);
  HB(1, 0, 0, 0, 0x02, 1, 3, 1, 0); /* ESTOP_REQUESTED, IDLE, DISARMED */
  wmr_odrv_plant_fault(&g_bus);
  HB(1, 0x08, 0, 0, 0x02, 1, 3, 1, 0); /* + MISSING_ESTIMATE */
  HB(0, 0x08, 0, 0, 0, 1, 0, 1, 0);    /* axis 0 was IDLE: SUCCESS stays */

  /* 0.5: 0-3 Axis_Error, 4 state, 5 motor flag, 6 encoder flag, 7 bit0 controller flag, bit7 done */
  init_bus(WMR_ODRV_PROTO_05);
  HB(2, 0, 0, 0, 0, 1, 0, 0, 0x80);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  HB(2, 0, 0, 0, 0, 8, 0, 0, 0x80);
  axis_state(2, WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE, ACC, OK);
  HB(2, 0, 0, 0, 0, 4, 0, 0, 0x80); /* the sequence shows its first task, MOTOR_CALIBRATION */
  g_now = 0.0;
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  estop(2);
  HB(2, 0, 0x40, 0, 0, 1, 0, 0, 0x80); /* ESTOP_REQUESTED 0x4000 */
  clear_errors(2);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  for (int i = 0; i < 150; i++) update0(tau); /* watchdog 0.1 s */
  HB(2, 0, 0x08, 0, 0, 1, 0, 0, 0x80); /* WATCHDOG_TIMER_EXPIRED 0x800 */
  wmr_odrv_plant_fault(&g_bus);
  HB(2, 0, 0x09, 0, 0, 1, 0, 1, 0x80); /* + ENCODER_FAILED 0x100, encoder flag */

  /* the parser reads both layouts */
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 2, &f), 0);
  int node = -1;
  uint32_t err = 0;
  uint8_t st = 0;
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, &node, &err, &st), 0);
  ck_assert_int_eq(node, 63);
  ck_assert_uint_eq(err, WMR_ODRV05_AXIS_ERR_WATCHDOG_TIMER_EXPIRED | WMR_ODRV05_AXIS_ERR_ENCODER_FAILED);
  ck_assert_uint_eq(err, wmr_odrv_axis_error(&g_bus, 2));
  ck_assert_uint_eq(st, 1);
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), 0);
  ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, NULL, NULL), -1);
}
END_TEST

/* Every fault shows in the next heartbeat, in both protocols: error bits, IDLE, the 0.5 flags and
   the 0.6 Procedure_Result. */
START_TEST(every_fault_in_next_heartbeat) {
  static const struct {
    int protocol;
    uint32_t fault;
    uint8_t hb[8];
  } cases[] = {
      {WMR_ODRV_PROTO_06, WMR_ODRV_FAULT_WATCHDOG, {0, 0, 0, 0x01, 1, 3, 1, 0}},
      {WMR_ODRV_PROTO_06, WMR_ODRV_FAULT_ESTOP, {0, 0, 0, 0x02, 1, 3, 1, 0}},
      {WMR_ODRV_PROTO_06, WMR_ODRV_FAULT_PLANT, {0x08, 0, 0, 0, 1, 3, 1, 0}},
      {WMR_ODRV_PROTO_05, WMR_ODRV_FAULT_WATCHDOG, {0, 0x08, 0, 0, 1, 0, 0, 0x80}},
      {WMR_ODRV_PROTO_05, WMR_ODRV_FAULT_ESTOP, {0, 0x40, 0, 0, 1, 0, 0, 0x80}},
      {WMR_ODRV_PROTO_05, WMR_ODRV_FAULT_PLANT, {0, 0x01, 0, 0, 1, 0, 1, 0x80}},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    init_bus(cases[i].protocol);
    g_now = 0.0;
    double tau[3];
    for (int k = 0; k < 3; k++) axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
    torque(0, 1.0f, 4, ACC, OK);
    update0(tau);
    ck_assert(tau[0] != 0.0);
    HB(0, 0, 0, 0, 0, 8, 0, cases[i].protocol == 6 ? 1 : 0, cases[i].protocol == 6 ? 0 : 0x80);
    if (cases[i].fault == WMR_ODRV_FAULT_WATCHDOG) {
      g_now += 0.2; /* nothing fed for 0.2 s > watchdog_s */
      ck_assert_int_eq(update0(tau), 3);
    } else if (cases[i].fault == WMR_ODRV_FAULT_ESTOP) {
      estop(0);
    } else {
      const double q[3] = {0, NAN, 0}, qd[3] = {0, 0, 0};
      ck_assert_int_eq(update_q(q, qd, tau), 0);
      ck_assert_int_eq(g_bus.plant_failed, 1);
    }
    update0(tau);
    ck_assert(tau[0] == 0.0);
    hb_bytes(0, cases[i].hb, __LINE__);
    ck_assert_uint_eq(g_bus.axis[0].faults, cases[i].fault);
    ck_assert_uint_eq(g_bus.axis[0].disarm_reason, cases[i].fault);
    /* the disarm (Controller::reset) zeroes setpoint and output, the input stays */
    ck_assert(g_bus.axis[0].ctrl.torque_setpoint == 0.0 && g_bus.axis[0].ctrl.torque == 0.0);
    ck_assert(g_bus.axis[0].ctrl.input_torque == 1.0f);
  }
}
END_TEST

/* Every float bit pattern class survives build -> handle -> controller (torque mode) and the
   plant's estimates reach the encoder frame rounded to float32. */
START_TEST(roundtrip_bit_exact) {
  const uint32_t pats[] = {0x00000000u, 0x80000000u, 0x00000001u /* smallest subnormal */,
                           0x007FFFFFu, 0x00800000u, 0x3F800000u, 0xBF800001u, 0x3FFFFFFFu,
                           0xBFFFFFFFu, 0x3DCCCCCDu /* 0.1f */, 0x12345678u, 0xC0000000u};
  double tau[3];
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  for (size_t i = 0; i < sizeof pats / sizeof pats[0]; i++) {
    float x = u2f(pats[i]);
    torque(0, x, 8, ACC, OK);
    ck_assert_uint_eq(f2u(g_bus.axis[0].ctrl.input_torque), pats[i]);
    update0(tau);
    ck_assert_msg(tau[0] == -(double)x, "pattern 0x%08X: applied %a", (unsigned)pats[i], tau[0]);
  }
  /* estimates: joint [rad] -> motor [rev] -> float32 on the wire */
  const double q[3] = {0.1, -7.0, 1e3}, qd[3] = {1.0 / 3.0, 2.5, -1e-3};
  update_q(q, qd, tau);
  for (int k = 0; k < 3; k++) {
    struct can_frame f;
    ck_assert_int_eq(wmr_odrv_encoder(&g_bus, k, &f), 0);
    int node = -1;
    float p = 0, v = 0;
    ck_assert_int_eq(wmr_odrv_parse_encoder(&f, &node, &p, &v), 0);
    ck_assert_int_eq(node, k_nodes[k]);
    ck_assert_uint_eq(f2u(p), f2u((float)(g_bus.axis[k].dir * q[k] / TWO_PI)));
    ck_assert_uint_eq(f2u(v), f2u((float)(g_bus.axis[k].dir * qd[k] / TWO_PI)));
  }
}
END_TEST

START_TEST(parsers_reject_other_frames) {
  struct can_frame hb, enc, f;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 0, &hb), 0);
  ck_assert_int_eq(wmr_odrv_encoder(&g_bus, 0, &enc), 0);
  f = hb;
  f.len = 7;
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), -1);
  f = hb;
  f.can_id |= CAN_RTR_FLAG;
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), -1);
  f = hb;
  f.can_id |= CAN_EFF_FLAG;
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), -1);
  f = hb;
  f.can_id |= CAN_ERR_FLAG;
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), -1);
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&enc, NULL, NULL, NULL), -1);
  f = enc;
  f.len = 4;
  ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, NULL, NULL), -1);
  ck_assert_int_eq(wmr_odrv_encoder_request(3, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, NULL, NULL), -1);
  /* the two-float parser: the cmd must match */
  float a = 0, b = 0;
  int node = -1;
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&enc, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES, &node, &a, &b), 0);
  ck_assert_int_eq(node, 3);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&enc, WMR_ODRV_CMD_GET_IQ, NULL, NULL, NULL), -1);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&enc, 0x29, NULL, NULL, NULL), -1); /* 0x29 & 0x1F == 9 */
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&enc, -1, NULL, NULL, NULL), -1);
}
END_TEST

/* ------------------------------------------------------------------ what the plant accepts */

START_TEST(torque_dlc_and_range) {
  for (int dlc = 4; dlc <= 8; dlc++) {
    float tau = 0.25f * (float)dlc - 1.5f;
    torque(1, tau, dlc, ACC, OK);
    ck_assert_uint_eq(f2u(g_bus.axis[1].ctrl.input_torque), f2u(tau));
  }
  ck_assert_int_eq(g_bus.axis[1].torque_updates, 5);
  /* bytes after the payload are not looked at; classic CAN DLC 9..15 means 8 bytes */
  const uint8_t junk[8] = {0x00, 0x00, 0x80, 0x3F, 0xFF, 0xFF, 0xFF, 0xFF};
  struct can_frame f = mk(17u << 5 | 0x0E, 8, junk);
  feed(&f, ACC, OK, 1);
  f.len = 15;
  feed(&f, ACC, OK, 1);
  ck_assert_uint_eq(f2u(g_bus.axis[1].ctrl.input_torque), f2u(1.0f));
  for (int dlc = 0; dlc <= 3; dlc++) {
    f = mk(17u << 5 | 0x0E, dlc, junk);
    rejected(&f, WMR_ODRV_R_SHORT, 1);
  }
  /* non-finite, every class */
  const uint32_t bad[] = {0x7FC00000u, 0xFFC00000u, 0x7F800001u, 0x7F800000u, 0xFF800000u};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    wmr_odrv_cmd_torque(17, u2f(bad[i]), 4, &f);
    rejected(&f, WMR_ODRV_R_NONFINITE, 1);
  }
  /* any finite torque is accepted and stored as sent (the firmware clamps it in the controller,
     it refuses nothing): the limit, beyond it, -FLT_MAX */
  torque(2, (float)LIMIT, 4, ACC, OK);
  torque(2, (float)-LIMIT, 4, ACC, OK);
  torque(2, 0.75f, 4, ACC, OK);
  ck_assert_uint_eq(f2u(g_bus.axis[2].ctrl.input_torque), f2u(0.75f));
  torque(2, nextafterf((float)LIMIT, 3.0f), 4, ACC, OK);
  ck_assert_uint_eq(f2u(g_bus.axis[2].ctrl.input_torque), f2u(nextafterf((float)LIMIT, 3.0f)));
  torque(2, -FLT_MAX, 8, ACC, OK);
  ck_assert(g_bus.axis[2].ctrl.input_torque == -FLT_MAX);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_RANGE], 0);
  /* applied: clamped to the limit, compared in double (a limit between two floats) */
  wmr_odrv_config c = cfg_for(WMR_ODRV_PROTO_06);
  c.torque_limit = 0.1;
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
  ck_assert(0.1 < (double)0.1f);
  double tau[3];
  g_now = 0.0;
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  torque(0, 0.1f, 4, ACC, OK);
  ck_assert(g_bus.axis[0].ctrl.input_torque == 0.1f);
  update0(tau);
  ck_assert(tau[0] == -0.1); /* 0.1f > 0.1: the limit 0.1 exactly (dir -1) */
  torque(0, nextafterf(0.1f, 0.0f), 4, ACC, OK);
  update0(tau);
  ck_assert(tau[0] == -(double)nextafterf(0.1f, 0.0f)); /* below the limit: as sent */
  torque(0, -FLT_MAX, 4, ACC, OK);
  update0(tau);
  ck_assert(tau[0] == 0.1);
}
END_TEST

START_TEST(input_vel_and_pos_frames) {
  struct can_frame f;
  wmr_odrv_ctrl *c = &g_bus.axis[0].ctrl;
  /* Set_Input_Vel: velocity + torque feed-forward; DLC 4..7: no feed-forward */
  ck_assert_int_eq(wmr_odrv_cmd_input_vel(3, 1.5f, -0.5f, &f), 0);
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_vel == 1.5f && c->input_torque == -0.5f);
  for (int dlc = 4; dlc <= 7; dlc++) {
    f.len = (uint8_t)dlc;
    feed(&f, ACC, OK, 0);
    ck_assert(c->input_vel == 1.5f && c->input_torque == 0.0f);
  }
  ck_assert_int_eq(g_bus.axis[0].torque_updates, 5);
  for (int dlc = 0; dlc <= 3; dlc++) {
    f.len = (uint8_t)dlc;
    rejected(&f, WMR_ODRV_R_SHORT, 0);
  }
  wmr_odrv_cmd_input_vel(3, NAN, 0.0f, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 0);
  wmr_odrv_cmd_input_vel(3, 1.0f, INFINITY, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 0);
  wmr_odrv_cmd_input_vel(3, 1.0f, 2.5f, &f); /* torque feed-forward above the limit: taken */
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_vel == 1.0f && c->input_torque == 2.5f);
  wmr_odrv_cmd_input_vel(3, 1e30f, 0.0f, &f); /* any finite velocity: the controller clamps it */
  feed(&f, ACC, OK, 0);

  /* Set_Input_Pos: float + int16 [0.001] feed-forwards; DLC 4, 6, 8 */
  ck_assert_int_eq(wmr_odrv_cmd_input_pos(3, 0.25f, 1.5f, -1.25f, &f), 0);
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_pos == 0.25f && c->input_vel == 1.5f && c->input_torque == -1.25f);
  f.len = 6;
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_vel == 1.5f && c->input_torque == 0.0f);
  f.len = 4;
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_vel == 0.0f && c->input_torque == 0.0f && c->input_pos == 0.25f);
  for (int dlc = 0; dlc <= 3; dlc++) {
    f.len = (uint8_t)dlc;
    rejected(&f, WMR_ODRV_R_SHORT, 0);
  }
  wmr_odrv_cmd_input_pos(3, -INFINITY, 0, 0, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 0);
  wmr_odrv_cmd_input_pos(3, 1.0f, 0, 2.001f, &f); /* above the limit: taken, clamped when applied */
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_pos == 1.0f && c->input_torque == 2.001f);
  wmr_odrv_cmd_input_pos(3, 1.0f, 0, -2.0f, &f); /* exactly the limit */
  feed(&f, ACC, OK, 0);
  ck_assert(c->input_torque == -2.0f);
  ck_assert_int_eq(g_bus.axis[0].torque_updates, 12);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_RANGE], 0);
}
END_TEST

START_TEST(mode_limit_gain_frames) {
  struct can_frame f;
  wmr_odrv_axis_config *c = &g_bus.axis[1].conf;
  /* defaults */
  ck_assert_uint_eq(c->control_mode, WMR_ODRV_CONTROL_TORQUE);
  ck_assert_uint_eq(c->input_mode, WMR_ODRV_INPUT_PASSTHROUGH);
  ck_assert(c->vel_gain == TUNED_VEL_GAIN && c->pos_gain == TUNED_POS_GAIN);
  ck_assert(c->vel_integrator_gain == TUNED_VEL_INTEGRATOR_GAIN);
  ck_assert(c->vel_limit == TUNED_VEL_LIMIT);
  ck_assert(c->current_lim == 10.0f);

  /* Set_Controller_Mode: every emulated pair; VOLTAGE, MIX_CHANNELS and TUNING rejected; an
     input mode the firmware does not know is taken (it fails the controller when it runs) */
  const uint32_t cms[] = {1, 2, 3}, ims[] = {0, 1, 2, 3, 5, 6, 7, 9, 0x101};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 9; j++) {
      ctrl_mode(1, cms[i], ims[j]);
      ck_assert_uint_eq(c->control_mode, cms[i]);
      ck_assert_uint_eq(c->input_mode, ims[j]);
    }
  ctrl_mode(1, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  const uint32_t bad_cm[] = {0, 4, 5, 0x100, 0xFFFFFFFFu}, bad_im[] = {4, 8};
  for (size_t i = 0; i < sizeof bad_cm / sizeof bad_cm[0]; i++) {
    wmr_odrv_cmd_controller_mode(17, bad_cm[i], 1, &f);
    rejected(&f, WMR_ODRV_R_MODE, 1);
  }
  for (size_t i = 0; i < sizeof bad_im / sizeof bad_im[0]; i++) {
    wmr_odrv_cmd_controller_mode(17, 2, bad_im[i], &f);
    rejected(&f, WMR_ODRV_R_MODE, 1);
  }
  wmr_odrv_cmd_controller_mode(17, 1, 1, &f);
  for (int dlc = 0; dlc < 8; dlc++) {
    f.len = (uint8_t)dlc;
    rejected(&f, WMR_ODRV_R_SHORT, 1);
  }

  /* Set_Limits */
  wmr_odrv_cmd_limits(17, 3.0f, 2.5f, &f);
  feed(&f, ACC, OK, 1);
  ck_assert(c->vel_limit == 3.0f && c->current_lim == 2.5f);
  wmr_odrv_cmd_limits(17, 3.0f, 0.0f, &f); /* zero current: no torque, allowed */
  feed(&f, ACC, OK, 1);
  const float bad_lim[][2] = {{0.0f, 1.0f}, {-1.0f, 1.0f}, {1.0f, -0.5f}, {-0.0f, 1.0f}};
  for (size_t i = 0; i < sizeof bad_lim / sizeof bad_lim[0]; i++) {
    wmr_odrv_cmd_limits(17, bad_lim[i][0], bad_lim[i][1], &f);
    rejected(&f, WMR_ODRV_R_RANGE, 1);
  }
  wmr_odrv_cmd_limits(17, NAN, 1.0f, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 1);
  wmr_odrv_cmd_limits(17, 1.0f, INFINITY, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 1);
  f.len = 7;
  rejected(&f, WMR_ODRV_R_SHORT, 1);

  /* Set_Pos_Gain (DLC 4), Set_Vel_Gains (DLC 8); zero gains allowed, negative not */
  wmr_odrv_cmd_pos_gain(17, 0.0f, &f);
  feed(&f, ACC, OK, 1);
  ck_assert(c->pos_gain == 0.0f);
  wmr_odrv_cmd_pos_gain(17, 12.5f, &f);
  feed(&f, ACC, OK, 1);
  ck_assert(c->pos_gain == 12.5f);
  wmr_odrv_cmd_pos_gain(17, -1.0f, &f);
  rejected(&f, WMR_ODRV_R_RANGE, 1);
  wmr_odrv_cmd_pos_gain(17, NAN, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 1);
  f.len = 3;
  rejected(&f, WMR_ODRV_R_SHORT, 1);
  wmr_odrv_cmd_vel_gains(17, 1.5f, 0.0f, &f);
  feed(&f, ACC, OK, 1);
  ck_assert(c->vel_gain == 1.5f && c->vel_integrator_gain == 0.0f);
  wmr_odrv_cmd_vel_gains(17, 1.5f, -2.0f, &f);
  rejected(&f, WMR_ODRV_R_RANGE, 1);
  wmr_odrv_cmd_vel_gains(17, -FLT_MIN, 1.0f, &f);
  rejected(&f, WMR_ODRV_R_RANGE, 1);
  wmr_odrv_cmd_vel_gains(17, INFINITY, 1.0f, &f);
  rejected(&f, WMR_ODRV_R_NONFINITE, 1);
  f.len = 4;
  rejected(&f, WMR_ODRV_R_SHORT, 1);
  ck_assert_int_eq(g_bus.axis[1].torque_updates, 0); /* none of these is an input */
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_MODE), "unsupported mode");
}
END_TEST

/* cmd_ids that are not emulated in this protocol version (and RTR of commands) are unknown */
START_TEST(unknown_per_version) {
  const uint8_t d8[8] = {0};
  /* 0.6: 0x08, 0x0A, 0x10 (the firmware has no command there, or one the plant does not
     emulate), 0x1E, 0x1F */
  const int un06[] = {0x08, 0x0A, 0x10, 0x1E, 0x1F};
  /* 0.5: 0x10 (Start_Anticogging), 0x1E, 0x1F */
  const int un05[] = {0x10, 0x1E, 0x1F};
  for (int v = 0; v < 2; v++) {
    init_bus(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06);
    const int *un = v ? un05 : un06;
    const int n_un = v ? 3 : 5;
    for (int i = 0; i < n_un; i++) {
      struct can_frame f = mk((canid_t)(3 << 5 | un[i]), 8, d8);
      rejected(&f, WMR_ODRV_R_UNKNOWN, 0);
      f = mk((canid_t)(3 << 5 | un[i]) | CAN_RTR_FLAG, 0, NULL);
      rejected(&f, WMR_ODRV_R_UNKNOWN, 0);
      f = mk((canid_t)(3 << 5 | un[i]), 0, NULL);
      rejected(&f, WMR_ODRV_R_UNKNOWN, 0);
    }
    /* RTR of a command (or of the heartbeat) */
    const int rtr_cmds[] = {0x01, 0x02, 0x07, 0x0B, 0x0C, 0x0D, 0x0E, 0x0F, 0x18, 0x1A, 0x1B};
    for (size_t i = 0; i < sizeof rtr_cmds / sizeof rtr_cmds[0]; i++) {
      struct can_frame f = mk((canid_t)(63 << 5 | rtr_cmds[i]) | CAN_RTR_FLAG, 8, NULL);
      rejected(&f, WMR_ODRV_R_UNKNOWN, 2);
    }
    ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_UNKNOWN], 3 * n_un + 11);
  }
  /* 0.5's 0x1C is Get_ADC_Voltage (no Get_Torques): an RTR reads gpio 0, a data frame names the
     gpio (0..16 on a v3.6) */
  struct can_frame f;
  init_bus(WMR_ODRV_PROTO_05);
  wmr_odrv_request(3, WMR_ODRV_CMD_GET_ADC_VOLTAGE, &f);
  ck_assert_int_eq(feed(&f, ACC, OK, 0).reply, WMR_ODRV_CMD_GET_ADC_VOLTAGE);
  f = mk(3u << 5 | 0x1C, 1, (const uint8_t[]){16});
  ck_assert_int_eq(feed(&f, ACC, OK, 0).reply, WMR_ODRV_CMD_GET_ADC_VOLTAGE);
  f = mk(3u << 5 | 0x1C, 1, (const uint8_t[]){17});
  rejected(&f, WMR_ODRV_R_RANGE, 0);
  /* 0.6: 0x04 is RxSdo (a command: no RTR), 0x05 TxSdo (only the plant sends it), 0x1D is
     Get_Powers (not 0.5's Get_Controller_Error) */
  init_bus(WMR_ODRV_PROTO_06);
  wmr_odrv_request(3, WMR_ODRV_CMD_GET_ENCODER_ERROR, &f);
  rejected(&f, WMR_ODRV_R_UNKNOWN, 0);
  wmr_odrv_request(3, WMR_ODRV_CMD_TXSDO, &f);
  rejected(&f, WMR_ODRV_R_UNKNOWN, 0);
  f = mk(3u << 5 | WMR_ODRV_CMD_TXSDO, 8, d8);
  rejected(&f, WMR_ODRV_R_IMPERSONATION, 0);
  wmr_odrv_request(3, WMR_ODRV_CMD_GET_CONTROLLER_ERROR, &f);
  ck_assert_int_eq(feed(&f, ACC, OK, 0).reply, WMR_ODRV_CMD_GET_POWERS);
  /* every state value is accepted: the unsupported ones latch INVALID_STATE (invalid_state_per_version) */
  const uint32_t states[] = {0, 2, 5, 9, 10, 11, 0x108, 0xFFFFFFFFu};
  for (size_t i = 0; i < sizeof states / sizeof states[0]; i++) {
    wmr_odrv_cmd_axis_state(3, states[i], &f);
    feed(&f, ACC, OK, 0);
  }
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_STATE], 0);
  for (int dlc = 0; dlc < 4; dlc++) {
    f = mk(3u << 5 | 0x07, dlc, (const uint8_t[]){8, 0, 0, 0});
    rejected(&f, WMR_ODRV_R_SHORT, 0);
  }
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_UNKNOWN), "unknown command");
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_STATE), "not idle");
}
END_TEST

START_TEST(ignored_frames) {
  struct can_frame f;
  const int others[] = {0, 1, 2, 4, 16, 18, 62};
  for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
    wmr_odrv_cmd_torque(others[i], 1.0f, 4, &f);
    wmr_odrv_event ev = feed(&f, IGN, OK, -1);
    ck_assert_int_eq(ev.cmd, 0x0E);
    wmr_odrv_cmd_torque(others[i], NAN, 4, &f); /* malformed: not ours */
    f.len = 3;
    feed(&f, IGN, OK, -1);
    wmr_odrv_cmd_estop(others[i], &f);
    feed(&f, IGN, OK, -1);
    wmr_odrv_request(others[i], WMR_ODRV_CMD_GET_IQ, &f);
    feed(&f, IGN, OK, -1);
  }
  f = mk((3u << 5 | 0x02) | CAN_EFF_FLAG, 0, NULL); /* extended id with our node's bits */
  wmr_odrv_event ev = feed(&f, IGN, OK, -1);
  ck_assert_int_eq(ev.cmd, -1);
  f = mk(0x080 | CAN_EFF_FLAG, 0, NULL);
  ev = feed(&f, IGN, OK, -1);
  ck_assert_int_eq(ev.sync, 0);
  f = mk(CAN_ERR_FLAG | 0x004, 8, NULL);
  feed(&f, IGN, OK, -1);
  f = mk(CAN_ERR_FLAG | (3u << 5 | 0x02), 8, NULL);
  feed(&f, IGN, OK, -1);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    ck_assert_uint_eq(g_bus.axis[k].faults, 0);
    ck_assert_int_eq(g_bus.axis[k].torque_updates, 0);
  }
  ck_assert_int_eq(g_bus.ignored, 4 * 7 + 4);
  ck_assert_int_eq(g_bus.accepted + g_bus.rejected, 0);
}
END_TEST

START_TEST(sync_flagged) {
  struct can_frame f;
  wmr_odrv_cmd_sync(&f);
  for (int dlc = 0; dlc <= 8; dlc++) {
    f.len = (uint8_t)dlc;
    wmr_odrv_event ev = feed(&f, ACC, OK, -1);
    ck_assert_int_eq(ev.sync, 1);
    ck_assert_int_eq(ev.reply, -1);
    ck_assert_int_eq(ev.cmd, -1);
  }
  f = mk(0x080 | CAN_RTR_FLAG, 0, NULL); /* an RTR on 0x080 is not a SYNC */
  wmr_odrv_event ev = feed(&f, IGN, OK, -1);
  ck_assert_int_eq(ev.sync, 0);
  /* 0x080 is node 4's cmd 0 (Get_Version): still SYNC when node 4 is on the bus */
  wmr_odrv_config c = cfg_for(WMR_ODRV_PROTO_06);
  c.axis[0].node_id = 4, c.axis[1].node_id = 5, c.axis[2].node_id = 6;
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
  wmr_odrv_cmd_sync(&f);
  ev = feed(&f, ACC, OK, -1);
  ck_assert_int_eq(ev.sync, 1);
  wmr_odrv_cmd_torque(4, 1.0f, 4, &f); /* and node 4 works */
  ev = feed(&f, ACC, OK, 0);
  ck_assert_int_eq(ev.sync, 0);
  wmr_odrv_request(5, WMR_ODRV_CMD_GET_VERSION, &f); /* node 5 gets its version */
  ev = feed(&f, ACC, OK, 1);
  ck_assert_int_eq(ev.reply, WMR_ODRV_CMD_GET_VERSION);
  ck_assert_int_eq(ev.sync, 0);
  /* the feed does not come from a SYNC */
  ck_assert(g_bus.axis[2].last_feed == 0.0);
}
END_TEST

/* Requests: RTR (any DLC) or DLC-0 data frames; answers with the version's layout. */
START_TEST(requests_per_version) {
  /* the Get_* requests (their answer sent by another node is impersonation) */
  static const int req06[] = {0x00, 0x03, 0x09, 0x14, 0x15, 0x17, 0x1C, 0x1D},
                   req05[] = {0x03, 0x04, 0x05, 0x09, 0x0A, 0x14, 0x15, 0x17};
  /* and what else wmr_odrv_reply answers: 0.6 TxSdo (to an RxSdo read) and Address; 0.5
     Get_ADC_Voltage and Get_Controller_Error, which the firmware answers whatever the frame */
  static const int more06[] = {0x05, 0x06}, more05[] = {0x1C, 0x1D};
  for (int v = 0; v < 2; v++) {
    init_bus(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06);
    const int *req = v ? req05 : req06, *more = v ? more05 : more06;
    for (int i = 0; i < 8; i++)
      for (int k = 0; k < 3; k++) {
        struct can_frame f, ans;
        ck_assert_int_eq(wmr_odrv_request(k_nodes[k], req[i], &f), 0);
        for (int dlc = 0; dlc <= 8; dlc += 8) {
          f.len = (uint8_t)dlc;
          wmr_odrv_event ev = feed(&f, ACC, OK, k);
          ck_assert_int_eq(ev.reply, req[i]);
          ck_assert_int_eq(ev.cmd, req[i]);
        }
        struct can_frame d0 = mk((canid_t)(k_nodes[k] << 5 | req[i]), 0, NULL); /* data, DLC 0 */
        wmr_odrv_event ev = feed(&d0, ACC, OK, k);
        ck_assert_int_eq(ev.reply, req[i]);
        ck_assert_int_eq(wmr_odrv_reply(&g_bus, k, req[i], &ans), 0);
        ck_assert_uint_eq(ans.can_id, (canid_t)(k_nodes[k] << 5 | req[i]));
        ck_assert_uint_eq(ans.len, 8);
        /* the answer itself, sent by someone else: impersonation */
        rejected(&ans, WMR_ODRV_R_IMPERSONATION, k);
      }
    /* the heartbeat: any data frame is impersonation */
    struct can_frame hb;
    wmr_odrv_heartbeat(&g_bus, 1, &hb);
    rejected(&hb, WMR_ODRV_R_IMPERSONATION, 1);
    hb.len = 0;
    rejected(&hb, WMR_ODRV_R_IMPERSONATION, 1);
    /* wmr_odrv_reply refuses what is not a request of the version */
    struct can_frame keep, out;
    memset(&keep, 0xA5, sizeof keep);
    out = keep;
    for (int cmd = -1; cmd <= 32; cmd++) {
      int is = cmd == more[0] || cmd == more[1];
      for (int i = 0; i < 8; i++) is |= cmd == req[i];
      ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, cmd, is ? &out : &keep) == 0, is);
    }
    ck_assert_int_eq(wmr_odrv_reply(&g_bus, 3, WMR_ODRV_CMD_GET_IQ, &keep), -1);
    ck_assert_int_eq(wmr_odrv_reply(&g_bus, -1, WMR_ODRV_CMD_GET_IQ, &keep), -1);
    struct can_frame k2;
    memset(&k2, 0xA5, sizeof k2);
    ck_assert_mem_eq(&keep, &k2, sizeof keep);
  }
  /* 0.5 Get_Controller_Error: a data frame is answered too (no impersonation check) */
  init_bus(WMR_ODRV_PROTO_05);
  struct can_frame f = mk(17u << 5 | 0x1D, 8, (const uint8_t[8]){1, 2, 3, 4, 5, 6, 7, 8});
  wmr_odrv_event ev = feed(&f, ACC, OK, 1);
  ck_assert_int_eq(ev.reply, WMR_ODRV_CMD_GET_CONTROLLER_ERROR);
  ck_assert_int_eq(ev.replies, 1 << 1);
}
END_TEST

START_TEST(reply_contents) {
  struct can_frame f;
  double tau[3];
  float a, b;
  /* 0.6 Get_Version */
  init_bus(WMR_ODRV_PROTO_06);
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_VERSION, &f), 0);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){2, 6, 2, 0, 0, 6, 10, 0}), 8); /* Micro 6.2.0, fw 0.6.10 */
  /* Get_Iq, Get_Torques, Get_Bus_Voltage_Current in closed loop at 1 N m, 0.5 rev/s */
  g_now = 0.0;
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  torque(0, 1.0f, 4, ACC, OK);
  const double q[3] = {0, 0, 0}, qd[3] = {-0.5 * TWO_PI, 0, 0}; /* dir -1: +0.5 rev/s */
  update_q(q, qd, tau);
  ck_assert(tau[0] == -1.0);
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_IQ, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_IQ, NULL, &a, &b), 0);
  ck_assert(a == 2.0f && b == 2.0f); /* 1 N m / 0.5 N m/A */
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_TORQUES, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_TORQUES, NULL, &a, &b), 0);
  ck_assert(a == 1.0f && b == 1.0f);
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT, NULL, &a, &b), 0);
  ck_assert(a == 24.0f);
  ck_assert_float_eq_tol(b, (float)(1.0 * 0.5 * TWO_PI / 24.0), 1e-6f); /* P = tau * omega */
  /* Get_Torques shows the target before the limit: velocity mode, far from the setpoint */
  ctrl_mode(0, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  struct can_frame v;
  wmr_odrv_cmd_input_vel(3, 1.0f, 0.0f, &v);
  feed(&v, ACC, OK, 0);
  update_q(q, qd, tau);
  wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_TORQUES, &f);
  wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_TORQUES, NULL, &a, &b);
  ck_assert_float_eq_tol(a, 0.5f * TUNED_VEL_GAIN, 1e-4f);
  ck_assert(b == (float)LIMIT);
  /* Get_Error: active errors and the disarm reason in 0.6 bits */
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_ERROR, &f), 0);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8);
  estop(0);
  wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0, 0, 0, 2, 0, 0, 0, 2}), 8);
  clear_errors(0); /* 0.6: the active error and the disarm reason go */
  wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8);
  HB(0, 0, 0, 0, 0, 1, 3, 1, 0); /* Axis_Error = active | disarm_reason = 0; still DISARMED */
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_IQ, &f), 0); /* disarmed: 0 A */
  wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_IQ, NULL, &a, &b);
  ck_assert(a == 0.0f && b == 0.0f);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  axis_state(0, WMR_ODRV_STATE_IDLE, ACC, OK); /* a requested disarm has no reason */
  wmr_odrv_reply(&g_bus, 0, WMR_ODRV_CMD_GET_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8);

  /* 0.5: motor and controller errors 0, encoder error NO_RESPONSE after a plant fault */
  init_bus(WMR_ODRV_PROTO_05);
  const int zero05[] = {WMR_ODRV_CMD_GET_ERROR, WMR_ODRV_CMD_GET_ENCODER_ERROR, WMR_ODRV_CMD_GET_CONTROLLER_ERROR};
  for (int i = 0; i < 3; i++) {
    ck_assert_int_eq(wmr_odrv_reply(&g_bus, 1, zero05[i], &f), 0);
    ck_assert_uint_eq(f.can_id, (canid_t)(17 << 5 | zero05[i]));
    ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8);
  }
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  estop(1);
  wmr_odrv_reply(&g_bus, 1, WMR_ODRV_CMD_GET_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8); /* the axis error is not a motor error */
  wmr_odrv_plant_fault(&g_bus);
  wmr_odrv_reply(&g_bus, 1, WMR_ODRV_CMD_GET_ENCODER_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){4, 0, 0, 0, 0, 0, 0, 0}), 8);
  wmr_odrv_reply(&g_bus, 1, WMR_ODRV_CMD_GET_CONTROLLER_ERROR, &f);
  ck_assert_mem_eq(f.data, ((const uint8_t[8]){0}), 8);
}
END_TEST

/* ------------------------------------------------------------------ axis state machine */

/* The stale-torque case: axis 1 gets 1.5 N m once and then nothing. Its watchdog trips, it drops
   to IDLE with WATCHDOG and a zeroed setpoint; frames for axis 0 alone keep axis 0 live and axis
   1 at zero; axis 2 (IDLE, never addressed) trips at the same time: the watchdog runs in every
   state. Only Clear_Errors + Set_Axis_State 8 re-arm axis 1, and then the firmware applies the
   kept input_torque again (a disarm keeps the inputs): the host must send a fresh command. */
START_TEST(stale_torque_watchdog) {
  init_tuned_default(); /* the defaults: nodes 0, 1, 2, watchdog 0.1 s */
  g_now = 0.0;
  double tau[3];
  struct can_frame f;
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  torque(1, 1.5f, 4, ACC, OK);
  int trips = 0, live_steps = 0;
  double t_trip = -1;
  for (int i = 1; i <= 500; i++) {
    wmr_odrv_cmd_torque(0, 0.5f, 8, &f);
    feed(&f, ACC, OK, 0);
    int n = update0(tau);
    ck_assert_int_ge(n, 0);
    trips += n;
    if (n) {
      t_trip = g_now;
      ck_assert_int_eq(n, 2); /* both in the same period: both last fed at t = 0 */
    }
    ck_assert(tau[0] == -0.5); /* dir -1 */
    ck_assert(tau[2] == 0.0);
    if (tau[1] != 0.0) {
      ck_assert(tau[1] == -1.5);
      live_steps++;
    }
  }
  ck_assert_int_eq(trips, 2); /* axes 1 and 2, once each (a latched trip is not counted again) */
  /* the first period more than watchdog_timeout (a float32, as in the firmware: 0.1f) after the
     last frame for axis 1 (at t = 0) */
  ck_assert_msg(t_trip > (double)0.1f && t_trip - DT <= (double)0.1f, "tripped at t = %.17g", t_trip);
  ck_assert_int_eq(live_steps, (int)lround(t_trip / DT) - 1);
  ck_assert_int_eq(g_bus.axis[1].watchdog_trips, 1);
  ck_assert_int_eq(g_bus.axis[0].watchdog_trips, 0);
  ck_assert_int_eq(g_bus.axis[2].watchdog_trips, 1); /* IDLE, not fed since the power-on at 0 */
  ck_assert_uint_eq(g_bus.axis[2].faults, WMR_ODRV_FAULT_WATCHDOG);
  ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_IDLE);
  HB(2, 0, 0, 0, 0x01, 1, 0, 1, 0); /* WATCHDOG_TIMER_EXPIRED; nothing was disarmed: SUCCESS */
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_uint_eq(g_bus.axis[1].faults, WMR_ODRV_FAULT_WATCHDOG);
  ck_assert(g_bus.axis[1].ctrl.torque_setpoint == 0.0 && g_bus.axis[1].ctrl.torque == 0.0);
  ck_assert(g_bus.axis[1].ctrl.input_torque == 1.5f); /* Controller::reset keeps the input */
  ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  HB(1, 0, 0, 0, 0x01, 1, 3, 1, 0);
  /* arming alone does not clear the error; Clear_Errors alone does not arm */
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  HB(1, 0, 0, 0, 0x01, 1, 3, 1, 0);
  update0(tau);
  ck_assert(tau[1] == 0.0);
  clear_errors(1);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  update0(tau);
  ck_assert(tau[1] == 0.0);
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  HB(1, 0, 0, 0, 0, 8, 0, 1, 0);
  for (int i = 0; i < 50; i++) {
    ck_assert_int_eq(update0(tau), 0);
    ck_assert(tau[1] == -1.5); /* TORQUE_CONTROL + PASSTHROUGH: the kept 1.5 N m applies again */
  }
  torque(1, 0.25f, 4, ACC, OK); /* a fresh command replaces it */
  update0(tau);
  ck_assert(tau[1] == -0.25);
}
END_TEST

START_TEST(estop_latch_and_recovery) {
  double tau[3];
  torque(2, 1.0f, 4, ACC, OK); /* stored while IDLE */
  update0(tau);
  ck_assert(tau[2] == 0.0);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  update0(tau);
  ck_assert(tau[2] == 1.0); /* armed: it applies (dir +1) */
  estop(2);
  update0(tau);
  ck_assert(tau[2] == 0.0);
  ck_assert_uint_eq(g_bus.axis[2].faults, WMR_ODRV_FAULT_ESTOP);
  ck_assert(g_bus.axis[2].ctrl.input_torque == 1.0f && g_bus.axis[2].ctrl.torque_setpoint == 0.0);
  estop(2); /* again while IDLE: nothing new */
  ck_assert_uint_eq(g_bus.axis[2].disarm_reason, WMR_ODRV_FAULT_ESTOP);
  clear_errors(2);
  ck_assert_uint_eq(g_bus.axis[2].faults, 0);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  update0(tau);
  ck_assert(tau[2] == 1.0); /* re-armed: the kept input applies again (firmware behaviour) */
  torque(2, 0.0f, 4, ACC, OK);
  update0(tau);
  ck_assert(tau[2] == 0.0);
  /* Estop in IDLE latches too: arming is refused until cleared */
  axis_state(2, WMR_ODRV_STATE_IDLE, ACC, OK);
  estop(2);
  ck_assert_uint_eq(g_bus.axis[2].procedure_result, WMR_ODRV_PROC_SUCCESS); /* nothing was disarmed */
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_IDLE);
  /* Clear_Errors with any DLC */
  struct can_frame f = mk(63u << 5 | 0x18, 0, NULL);
  feed(&f, ACC, OK, 2);
  ck_assert_uint_eq(g_bus.axis[2].faults, 0);
  /* a second Set_Axis_State 8 while armed re-arms: the integrator starts again from zero */
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ctrl_mode(2, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  struct can_frame v;
  wmr_odrv_cmd_input_vel(63, 0.01f, 0.0f, &v);
  feed(&v, ACC, OK, 2);
  for (int i = 0; i < 10; i++) update0(tau);
  double integ = g_bus.axis[2].ctrl.vel_integrator_torque;
  ck_assert(integ > 0.0);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert(g_bus.axis[2].ctrl.vel_integrator_torque == 0.0);
  ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  for (int i = 0; i < 10; i++) update0(tau);
  ck_assert(g_bus.axis[2].ctrl.vel_integrator_torque > 0.0);
  axis_state(2, WMR_ODRV_STATE_IDLE, ACC, OK); /* the disarm: integrator zero, input_vel kept */
  ck_assert(g_bus.axis[2].ctrl.vel_integrator_torque == 0.0 && g_bus.axis[2].ctrl.vel_setpoint == 0.0);
  ck_assert(g_bus.axis[2].ctrl.input_vel == 0.01f);
}
END_TEST

/* the test bus (cfg_for) with the watchdog set to wd s (0: off) */
static void init_bus_wd(int protocol, double wd) {
  wmr_odrv_config c = cfg_for(protocol);
  set_watchdog(&c, wd);
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

/* runs update0 while axis k is in state s (at most 5000 periods); returns the periods run */
static int run_while(int k, uint32_t s) {
  double tau[3];
  int steps = 0;
  while (g_bus.axis[k].axis_state == s) {
    update0(tau);
    ck_assert(tau[k] == 0.0); /* no torque while calibrating */
    ck_assert_int_lt(++steps, 5000);
  }
  return steps;
}

START_TEST(calibration_states) {
  double tau[3];
  /* the single tasks: calib_s (1 s) then IDLE with SUCCESS; the watchdog is off here (it runs in
     every state, see below) */
  const uint32_t cal[] = {4, 6, 7, 10};
  for (int i = 0; i < 4; i++) {
    init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
    g_now = 0.0;
    torque(0, 1.0f, 4, ACC, OK);
    axis_state(0, cal[i], ACC, OK);
    ck_assert_uint_eq(g_bus.axis[0].axis_state, cal[i]);
    ck_assert_uint_eq(g_bus.axis[0].procedure_result, WMR_ODRV_PROC_BUSY);
    int steps = run_while(0, cal[i]);
    ck_assert_int_ge(steps, 999); /* calib_s = 1 s of 1 ms steps (float rounding of the clock) */
    ck_assert_int_le(steps, 1001);
    ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert_uint_eq(g_bus.axis[0].procedure_result, WMR_ODRV_PROC_SUCCESS);
    ck_assert_uint_eq(g_bus.axis[0].faults, 0);
    HB(0, 0, 0, 0, 0, 1, 0, 1, 0);
  }
  /* STARTUP_SEQUENCE and IDLE: IDLE at once (no startup_* flags) */
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  axis_state(0, WMR_ODRV_STATE_STARTUP_SEQUENCE, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_uint_eq(g_bus.axis[0].faults, 0);
  /* cancelled by another Set_Axis_State: IDLE -> CANCELLED */
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  g_now = 0.0;
  axis_state(1, WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION, ACC, OK);
  for (int i = 0; i < 300; i++) update0(tau);
  axis_state(1, WMR_ODRV_STATE_IDLE, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_CANCELLED);
  HB(1, 0, 0, 0, 0, 1, 2, 1, 0);
  for (int i = 0; i < 1500; i++) update0(tau); /* the timer does not finish a cancelled one */
  ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_CANCELLED);
  /* cancelled into another calibration: restarts its timer (the sequence starts with MOTOR_CALIBRATION) */
  axis_state(1, WMR_ODRV_STATE_MOTOR_CALIBRATION, ACC, OK);
  for (int i = 0; i < 600; i++) update0(tau);
  axis_state(1, WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE, ACC, OK);
  for (int i = 0; i < 600; i++) update0(tau); /* 1.2 s of motor calibration without the restart */
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_MOTOR_CALIBRATION);
  ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_BUSY);
  /* cancelled into closed loop: armed, the rest of the sequence dropped */
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_SUCCESS);
  for (int i = 0; i < 2500; i++) update0(tau);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  /* calibration from closed loop disarms: output zero, the input kept (Controller::reset) */
  torque(1, 1.0f, 4, ACC, OK);
  update0(tau);
  ck_assert(tau[1] == -1.0);
  axis_state(1, WMR_ODRV_STATE_MOTOR_CALIBRATION, ACC, OK);
  ck_assert(g_bus.axis[1].ctrl.torque == 0.0 && g_bus.axis[1].ctrl.torque_setpoint == 0.0);
  ck_assert(g_bus.axis[1].ctrl.input_torque == 1.0f);
  ck_assert_uint_eq(g_bus.axis[1].disarm_reason, 0);
  /* a fault during a calibration ends it: DISARMED */
  estop(1);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_DISARMED);
  ck_assert_uint_eq(g_bus.axis[1].disarm_reason, WMR_ODRV_FAULT_ESTOP);
  /* with an error latched a calibration is refused like arming */
  axis_state(1, WMR_ODRV_STATE_MOTOR_CALIBRATION, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  axis_state(1, WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  /* calib_s = 0: ends at the next update */
  wmr_odrv_config c = cfg_for(WMR_ODRV_PROTO_06);
  c.calib_s = 0.0;
  wmr_odrv_bus_init(&g_bus, &c, g_now);
  axis_state(2, WMR_ODRV_STATE_MOTOR_CALIBRATION, ACC, OK);
  update0(tau);
  ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_uint_eq(g_bus.axis[2].procedure_result, WMR_ODRV_PROC_SUCCESS);
  ck_assert_int_eq(g_bus.axis[2].watchdog_trips, 0);
  /* the watchdog runs during a calibration too (main.cpp checks it in every state): an axis not
     fed for 0.1 s latches WATCHDOG, which ends the calibration (DISARMED) */
  init_bus_wd(WMR_ODRV_PROTO_06, 0.1);
  g_now = 0.0;
  axis_state(2, WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION, ACC, OK);
  int steps = run_while(2, WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION);
  ck_assert_int_ge(steps, 100);
  ck_assert_int_le(steps, 102);
  ck_assert_int_eq(g_bus.axis[2].watchdog_trips, 1);
  ck_assert_uint_eq(g_bus.axis[2].faults, WMR_ODRV_FAULT_WATCHDOG);
  ck_assert_uint_eq(g_bus.axis[2].procedure_result, WMR_ODRV_PROC_DISARMED);
  ck_assert_uint_eq(g_bus.axis[2].disarm_reason, WMR_ODRV_FAULT_WATCHDOG);
}
END_TEST

/* Plant fault: permanent, every axis, zero encoder velocity, frozen position. */
START_TEST(plant_fault_permanent) {
  for (int v = 0; v < 3; v++) {
    init_bus(v == 1 ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06);
    g_now = 0.0;
    double tau[3];
    for (int k = 0; k < 3; k++) axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
    torque(1, 1.0f, 4, ACC, OK);
    const double q[3] = {1.0, 2.0, 0.5}, qd[3] = {0.3, -0.2, 0.1};
    update_q(q, qd, tau);
    ck_assert(tau[1] != 0.0);
    if (v == 2) {
      const double bad[3] = {0, 0, 1e300}; /* beyond float32 in rev */
      update_q(q, bad, tau);
    } else if (v == 1) {
      const double bad[3] = {0, INFINITY, 0};
      update_q(bad, qd, tau);
    } else {
      wmr_odrv_plant_fault(&g_bus);
      update0(tau);
    }
    ck_assert_int_eq(g_bus.plant_failed, 1);
    for (int k = 0; k < 3; k++) {
      ck_assert(tau[k] == 0.0);
      ck_assert_uint_eq(g_bus.axis[k].faults, WMR_ODRV_FAULT_PLANT);
      ck_assert_uint_eq(g_bus.axis[k].axis_state, WMR_ODRV_STATE_IDLE);
    }
    /* cannot be cleared, cannot arm, the encoder keeps the last position with zero velocity */
    for (int k = 0; k < 3; k++) {
      clear_errors(k);
      axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
    }
    const double q2[3] = {5.0, 6.0, 7.0}, qd2[3] = {1, 1, 1};
    for (int i = 0; i < 10; i++) {
      update_q(q2, qd2, tau);
      for (int k = 0; k < 3; k++) ck_assert(tau[k] == 0.0);
    }
    for (int k = 0; k < 3; k++) {
      ck_assert_uint_eq(g_bus.axis[k].faults, WMR_ODRV_FAULT_PLANT);
      ck_assert_uint_eq(g_bus.axis[k].axis_state, WMR_ODRV_STATE_IDLE);
      struct can_frame f;
      float p, vel;
      ck_assert_int_eq(wmr_odrv_encoder(&g_bus, k, &f), 0);
      wmr_odrv_parse_encoder(&f, NULL, &p, &vel);
      ck_assert(vel == 0.0f);
      ck_assert(p == (float)(g_bus.axis[k].dir * q[k] / TWO_PI));
      uint32_t err = 0;
      wmr_odrv_heartbeat(&g_bus, k, &f);
      wmr_odrv_parse_heartbeat(&f, NULL, &err, NULL);
      ck_assert_uint_eq(err, v == 1 ? WMR_ODRV05_AXIS_ERR_ENCODER_FAILED : WMR_ODRV06_ERR_MISSING_ESTIMATE);
    }
  }
}
END_TEST

/* Direction: motor position = dir * joint / 2 pi, plant torque = dir * motor torque. */
START_TEST(direction_per_axis) {
  wmr_odrv_config c = cfg_for(WMR_ODRV_PROTO_06);
  static const int dirs[][3] = {{-1, -1, 1}, {1, -1, -1}, {1, 1, 1}};
  for (int i = 0; i < 3; i++) {
    memcpy(c.dir, dirs[i], sizeof c.dir);
    ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
    g_now = 0.0;
    double tau[3];
    for (int k = 0; k < 3; k++) {
      axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
      torque(k, 0.5f, 4, ACC, OK);
    }
    const double q[3] = {TWO_PI, 2 * TWO_PI, -0.25 * TWO_PI}, qd[3] = {0.5 * TWO_PI, -TWO_PI, TWO_PI};
    update_q(q, qd, tau);
    for (int k = 0; k < 3; k++) {
      ck_assert(tau[k] == 0.5 * dirs[i][k]);
      struct can_frame f;
      float p, v;
      wmr_odrv_encoder(&g_bus, k, &f);
      wmr_odrv_parse_encoder(&f, NULL, &p, &v);
      ck_assert_float_eq_tol(p, (float)(dirs[i][k] * q[k] / TWO_PI), 1e-6f);
      ck_assert_float_eq_tol(v, (float)(dirs[i][k] * qd[k] / TWO_PI), 1e-6f);
    }
  }
  /* the default: positive motor velocity on both drive axes is forward (theta decreasing) */
  wmr_odrv_config_default(&c);
  ck_assert_int_eq(c.dir[0], -1);
  ck_assert_int_eq(c.dir[1], -1);
  ck_assert_int_eq(c.dir[2], 1);
}
END_TEST

/* ------------------------------------------------------------------ the controller */

/* Integrates J qdd = tau + load on axis k (plant units, semi-implicit Euler at DT) for n steps,
   the bus in the loop; the other axes hold still. Returns the last plant torque. */
static double sim_axis(int k, double J, double load, int n, double *q, double *qd) {
  double tau[3] = {0, 0, 0};
  for (int i = 0; i < n; i++) {
    double qq[3] = {0, 0, 0}, vv[3] = {0, 0, 0};
    qq[k] = *q;
    vv[k] = *qd;
    ck_assert_int_eq(update_q(qq, vv, tau), 0);
    *qd += DT * (tau[k] + load) / J;
    *q += DT * *qd;
  }
  return tau[k];
}

START_TEST(velocity_pi_converges) {
  /* a drive wheel: J 0.87 kg m^2 (both wheels pushing), a 1 N m uphill load; 0.265 rev/s */
  init_tuned_watchdog_only(0);
  g_now = 0.0;
  ctrl_mode(0, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  struct can_frame f;
  wmr_odrv_cmd_input_vel(0, 0.265f, 0.0f, &f);
  double q = 0, qd = 0, worst = 0;
  for (int s = 0; s < 200; s++) { /* 10 s, a command every 50 ms feeds the watchdog */
    feed(&f, ACC, OK, 0);
    sim_axis(0, 0.87, 1.0, 50, &q, &qd);
    double v = -qd / TWO_PI;
    if (g_now > 5.0 && fabs(v - 0.265) > worst) worst = fabs(v - 0.265);
  }
  ck_assert_msg(worst < 0.01 * 0.265, "velocity error %g rev/s after 5 s", worst);
  /* the integrator holds the load: torque = -load in plant units, motor torque = +1 */
  ck_assert_double_eq_tol(g_bus.axis[0].ctrl.vel_integrator_torque, 1.0, 1e-3);
  ck_assert_int_eq(g_bus.axis[0].watchdog_trips, 0);
}
END_TEST

START_TEST(position_holds_and_moves) {
  /* the steering: J 0.24 kg m^2, 0.2 N m disturbance */
  init_tuned_watchdog_only(2);
  g_now = 0.0;
  double q = 0.3, qd = 0.0; /* armed away from zero: holds there, no jump */
  sim_axis(2, 0.24, 0.0, 1, &q, &qd);
  ctrl_mode(2, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_PASSTHROUGH);
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert(g_bus.axis[2].ctrl.input_pos == (float)(0.3 / TWO_PI));
  struct can_frame sync;
  wmr_odrv_cmd_pos_gain(2, TUNED_POS_GAIN, &sync); /* any frame feeds the watchdog */
  double worst = 0;
  for (int s = 0; s < 60; s++) { /* 3 s */
    feed(&sync, ACC, OK, 2);
    sim_axis(2, 0.24, 0.2, 50, &q, &qd);
    if (fabs(q - 0.3) > worst) worst = fabs(q - 0.3);
  }
  ck_assert_msg(worst < 0.01, "steering moved %g rad under 0.2 N m", worst);
  ck_assert_msg(fabs(q - 0.3) < 1e-4, "steady error %g rad", q - 0.3);
  /* a new position: reached */
  struct can_frame f;
  wmr_odrv_cmd_input_pos(2, (float)(-0.1 / TWO_PI), 0.0f, 0.0f, &f);
  feed(&f, ACC, OK, 2);
  for (int s = 0; s < 120; s++) { /* 6 s */
    feed(&sync, ACC, OK, 2);
    sim_axis(2, 0.24, 0.2, 50, &q, &qd);
  }
  ck_assert_msg(fabs(q + 0.1) < 1e-4, "position error %g rad", q + 0.1);
  /* switching to position control holds where the axis is */
  ctrl_mode(2, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  wmr_odrv_cmd_input_vel(2, 0.05f, 0.0f, &f);
  feed(&f, ACC, OK, 2);
  for (int s = 0; s < 4; s++) {
    keepalive(2);
    sim_axis(2, 0.24, 0.0, 50, &q, &qd);
  }
  ck_assert(fabs(g_bus.axis[2].pos_rev + 0.1 / TWO_PI) > 1e-3); /* it moved */
  ctrl_mode(2, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_PASSTHROUGH);
  ck_assert(g_bus.axis[2].ctrl.pos_setpoint == g_bus.axis[2].pos_rev);
  ck_assert(g_bus.axis[2].ctrl.input_pos == (float)g_bus.axis[2].pos_rev);
}
END_TEST

START_TEST(torque_mode_exact_and_limits) {
  /* (a): with the defaults the input is the applied torque for |tau| <= limit at any speed up to
     vel_limit - torque_limit / vel_gain (9.9375 rev/s) */
  const double VG = TUNED_VEL_GAIN, VL = TUNED_VEL_LIMIT;
  init_tuned_default();
  g_now = 0.0;
  double tau[3];
  axis_state(1, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  const float taus[] = {5.0f, -5.0f, 2.5f, -0.001f, 0.0f, 4.999f};
  const double speeds[] = {0.0, 2.6, -2.6, 9.93, -9.93, 5.0};
  for (size_t i = 0; i < sizeof taus / sizeof taus[0]; i++)
    for (size_t j = 0; j < sizeof speeds / sizeof speeds[0]; j++) {
      torque(1, taus[i], 4, ACC, OK);
      const double q[3] = {0, 0, 0}, qd[3] = {0, -speeds[j] * TWO_PI, 0};
      update_q(q, qd, tau);
      ck_assert_msg(tau[1] == -(double)taus[i], "tau %g at %g rev/s -> %g", taus[i], speeds[j], -tau[1]);
    }
  /* the torque-mode velocity limit bites above: (vel_limit - vel) * vel_gain */
  torque(1, 5.0f, 4, ACC, OK);
  const double q[3] = {0, 0, 0}, fast[3] = {0, -9.98 * TWO_PI, 0};
  update_q(q, fast, tau);
  ck_assert_double_eq_tol(-tau[1], (VL - 9.98) * VG, 1e-9);
  ck_assert(-tau[1] < 5.0);
  const double over[3] = {0, -11.0 * TWO_PI, 0}; /* beyond vel_limit: it brakes */
  update_q(q, over, tau);
  ck_assert(-tau[1] == -5.0); /* (10 - 11) * vel_gain < -5: limited to -5 */
  /* the current limit: min(Kt * current_limit, torque_limit) */
  struct can_frame f;
  wmr_odrv_cmd_limits(1, 10.0f, 4.0f, &f); /* 0.5 N m/A * 4 A = 2 N m */
  feed(&f, ACC, OK, 1);
  torque(1, -4.5f, 4, ACC, OK);
  const double z[3] = {0, 0, 0};
  update_q(z, z, tau);
  ck_assert(tau[1] == 2.0); /* motor -2, dir -1 */
  ck_assert(g_bus.axis[1].ctrl.torque_setpoint == -2.0); /* setpoints within the limit (0.5.x) */
  wmr_odrv_cmd_limits(1, 10.0f, 1000.0f, &f); /* 500 N m: the bus' 5 N m caps */
  feed(&f, ACC, OK, 1);
  update_q(z, z, tau);
  ck_assert(tau[1] == 4.5);
  /* a torque ramp: 10 N m/s */
  ctrl_mode(1, WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_TORQUE_RAMP);
  torque(1, 1.0f, 4, ACC, OK);
  double prev = g_bus.axis[1].ctrl.torque_setpoint;
  update_q(z, z, tau);
  ck_assert_double_eq_tol(g_bus.axis[1].ctrl.torque_setpoint - prev, 10.0 * DT, 1e-12);
  for (int i = 0; i < 600; i++) { /* -4.5 -> 1 at 10 N m/s */
    if (i % 50 == 0) keepalive(1);
    update_q(z, z, tau);
  }
  ck_assert(g_bus.axis[1].ctrl.torque_setpoint == 1.0);
  /* vel_gain 0 in torque mode: zero torque (the firmware's torque-mode velocity limit) */
  ctrl_mode(1, WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH);
  wmr_odrv_cmd_vel_gains(1, 0.0f, 0.0f, &f);
  feed(&f, ACC, OK, 1);
  update_q(z, z, tau);
  ck_assert(tau[1] == 0.0);
}
END_TEST

START_TEST(vel_ramp_and_integrator) {
  init_tuned_default();
  g_now = 0.0;
  double tau[3];
  const double z[3] = {0, 0, 0};
  struct can_frame f;
  ctrl_mode(0, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_VEL_RAMP);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  wmr_odrv_cmd_input_vel(0, 1.0f, 0.5f, &f);
  feed(&f, ACC, OK, 0);
  /* the ramp: 0.5 rev/s^2, so 0.5 * DT per period; the torque feed-forward is not used */
  for (int i = 1; i <= 40; i++) { /* 40 ms: the torque stays below the limit */
    update_q(z, z, tau);
    ck_assert_double_eq_tol(g_bus.axis[0].ctrl.vel_setpoint, 0.5 * DT * i, 1e-12);
    ck_assert(g_bus.axis[0].ctrl.torque_setpoint == 0.0);
  }
  /* unlimited: the integrator grows by vel_integrator_gain * dt * v_err; the shaft is held still */
  double before = g_bus.axis[0].ctrl.vel_integrator_torque, vs = g_bus.axis[0].ctrl.vel_setpoint;
  update_q(z, z, tau);
  double verr = vs + 0.5 * DT;
  ck_assert_double_eq_tol(g_bus.axis[0].ctrl.vel_integrator_torque - before,
                          TUNED_VEL_INTEGRATOR_GAIN * DT * verr, 1e-12);
  ck_assert_double_eq_tol(-tau[0], TUNED_VEL_GAIN * verr + before, 1e-9);
  /* limited: the integrator decays by 0.99 each period */
  ctrl_mode(0, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  keepalive(0);
  for (int i = 0; i < 50; i++) update_q(z, z, tau); /* 1 rev/s * vel_gain > 5 N m: limited */
  keepalive(0);
  ck_assert(tau[0] == -5.0);
  for (int i = 0; i < 20; i++) {
    double b0 = g_bus.axis[0].ctrl.vel_integrator_torque;
    update_q(z, z, tau);
    ck_assert_double_eq_tol(g_bus.axis[0].ctrl.vel_integrator_torque, 0.99 * b0, 1e-15);
  }
  ck_assert(g_bus.axis[0].ctrl.vel_integrator_torque > 0.0);
  /* velocity clamped to vel_limit */
  wmr_odrv_cmd_input_vel(0, 100.0f, 0.0f, &f);
  feed(&f, ACC, OK, 0);
  update_q(z, z, tau);
  ck_assert(g_bus.axis[0].ctrl.vel_setpoint == 10.0);
  /* torque control resets the integrator */
  ctrl_mode(0, WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH);
  update_q(z, z, tau);
  ck_assert(g_bus.axis[0].ctrl.vel_integrator_torque == 0.0);
}
END_TEST

START_TEST(counters_add_up) {
  struct can_frame f;
  int n_acc = 0, n_rej = 0, n_ign = 0;
  wmr_odrv_cmd_sync(&f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++;
  wmr_odrv_cmd_torque(3, 1.0f, 4, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++;
  wmr_odrv_cmd_torque(3, 9.0f, 4, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++; /* clamped later */
  wmr_odrv_cmd_torque(3, NAN, 4, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  f.len = 2, wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  wmr_odrv_cmd_pos_gain(3, -1.0f, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  wmr_odrv_cmd_axis_state(17, 5, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++; /* INVALID_STATE */
  wmr_odrv_cmd_axis_state(17, 8, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++;
  f = mk(17u << 5 | 0x16, 1, (const uint8_t[]){1}), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++; /* save, armed */
  wmr_odrv_encoder(&g_bus, 2, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  f = mk(63 << 5 | 0x1F, 8, NULL), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  wmr_odrv_cmd_controller_mode(63, 0, 1, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_rej++;
  wmr_odrv_cmd_estop(20, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_ign++;
  f = mk(CAN_ERR_FLAG, 8, NULL), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_ign++;
  f = mk(CAN_EFF_FLAG | 0x1ABCDEF, 8, NULL), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_ign++;
  wmr_odrv_encoder_request(63, &f), wmr_odrv_handle(&g_bus, 0, &f, NULL), n_acc++;
  ck_assert_int_eq(g_bus.rx, n_acc + n_rej + n_ign);
  ck_assert_int_eq(g_bus.accepted, n_acc);
  ck_assert_int_eq(g_bus.rejected, n_rej);
  ck_assert_int_eq(g_bus.ignored, n_ign);
  long long sum = 0;
  for (int r = 0; r < WMR_ODRV_R_COUNT; r++) sum += g_bus.rej[r];
  ck_assert_int_eq(sum, g_bus.rejected);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_NONE], 0);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_SHORT], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_UNKNOWN], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_NONFINITE], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_RANGE], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_STATE], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_IMPERSONATION], 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_MODE], 1);
  for (int r = 0; r < WMR_ODRV_R_COUNT; r++)
    for (int s = r + 1; s < WMR_ODRV_R_COUNT; s++)
      ck_assert_str_ne(wmr_odrv_reason_str(r), wmr_odrv_reason_str(s));
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_COUNT), "?");
  ck_assert_str_eq(wmr_odrv_reason_str(-1), "?");
}
END_TEST

/* ------------------------------------------------------------------ set-up and argument checks */

START_TEST(bus_init_checks) {
  wmr_odrv_bus b;
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  ck_assert_int_eq(c.protocol, WMR_ODRV_PROTO_06);
  ck_assert(c.torque_limit == 5.0 && c.calib_s == 1.0);
  for (int k = 0; k < 3; k++) /* the firmware's: watchdog off */
    ck_assert(c.axis[k].enable_watchdog == 0 && c.axis[k].watchdog_timeout == 0.0f);
  ck_assert(c.torque_constant == 0.5 && c.bus_voltage == 24.0);
  ck_assert_int_eq(wmr_odrv_bus_init(&b, NULL, 2.5), 0);
  for (int k = 0; k < 3; k++) {
    ck_assert_int_eq(b.axis[k].node_id, k);
    ck_assert_uint_eq(b.axis[k].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert_uint_eq(b.axis[k].faults, 0);
    ck_assert(b.axis[k].last_feed == 2.5 && b.axis[k].state_since == 2.5);
    ck_assert(b.axis[k].conf.current_lim == 10.0f);
  }
  const int bad_nodes[][3] = {{-1, 1, 2}, {0, 64, 2}, {0, 1, 1000}, {1, 1, 2}, {0, 2, 0}, {5, 6, 5}};
  for (size_t i = 0; i < sizeof bad_nodes / sizeof bad_nodes[0]; i++) {
    wmr_odrv_config_default(&c);
    for (int k = 0; k < 3; k++) c.axis[k].node_id = bad_nodes[i][k];
    b.rx = 7;
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
    ck_assert_int_eq(b.rx, 0); /* zeroed */
  }
  const double bad_pos[] = {0.0, -1.0, -0.0, NAN, INFINITY, -INFINITY};
  for (size_t i = 0; i < sizeof bad_pos / sizeof bad_pos[0]; i++) {
    wmr_odrv_config_default(&c), c.torque_limit = bad_pos[i];
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
    wmr_odrv_config_default(&c), c.torque_constant = bad_pos[i];
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
    wmr_odrv_config_default(&c), c.bus_voltage = bad_pos[i];
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
    if (bad_pos[i] == 0.0) continue; /* 0 is allowed for the next two */
    wmr_odrv_config_default(&c), set_watchdog(&c, bad_pos[i]);
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
    wmr_odrv_config_default(&c), c.calib_s = bad_pos[i];
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  }
  wmr_odrv_config_default(&c), set_watchdog(&c, 0.0), c.calib_s = 0.0;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), 0);
  wmr_odrv_config_default(&c), c.protocol = 4;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.dir[1] = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.dir[2] = 2;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.torque_limit = 1e39; /* beyond float32 */
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.torque_constant = 1e-38; /* a tiny torque per amp: valid */
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), 0);
  wmr_odrv_config_default(&c), c.axis[1].vel_limit = 0.0f;  /* the axis configuration is checked */
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.axis[2].vel_gain = -1.0f;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c), c.axis[0].control_mode = WMR_ODRV_CONTROL_VOLTAGE;
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), -1);
  wmr_odrv_config_default(&c);
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, NAN), -1);
  c.torque_limit = DBL_MIN, c.torque_constant = 3.0; /* tiny but valid */
  ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), 0);
  ck_assert((double)b.axis[0].conf.current_lim * 3.0 >= DBL_MIN);
  ck_assert_int_eq(wmr_odrv_bus_init(NULL, &c, 0.0), -1);
}
END_TEST

START_TEST(argument_checks) {
  struct can_frame f, keep;
  memset(&keep, 0xA5, sizeof keep);
  f = keep;
  ck_assert_int_eq(wmr_odrv_cmd_torque(64, 1.0f, 4, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(-1, 1.0f, 4, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(0, 1.0f, 3, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(0, 1.0f, 9, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_input_vel(64, 1, 0, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_input_pos(-1, 1, 0, 0, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_controller_mode(64, 1, 1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_limits(64, 1, 1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_pos_gain(64, 1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_vel_gains(64, 1, 1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_axis_state(64, 8, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_estop(-1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_clear_errors(64, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder_request(64, &f), -1);
  ck_assert_int_eq(wmr_odrv_request(0, 32, &f), -1);
  ck_assert_int_eq(wmr_odrv_request(0, -1, &f), -1);
  ck_assert_int_eq(wmr_odrv_request(64, 9, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(&g_bus, 3, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(&g_bus, -1, &f), -1);
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 3, &f), -1);
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, -1, &f), -1);
  ck_assert_mem_eq(&f, &keep, sizeof f); /* untouched */
  ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, 3), 0);
  ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, -1), 0);
  /* wmr_odrv_update: bad arguments change nothing, zero tau, return -1 */
  static wmr_odrv_bus before;
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  torque(0, 1.0f, 4, ACC, OK);
  memcpy(&before, &g_bus, sizeof before);
  double tau[3] = {7, 7, 7};
  const double z[3] = {0, 0, 0};
  const double bad_dt[] = {0.0, -DT, NAN, INFINITY, 1.0001};
  for (size_t i = 0; i < sizeof bad_dt / sizeof bad_dt[0]; i++) {
    ck_assert_int_eq(wmr_odrv_update(&g_bus, 1.0, bad_dt[i], z, z, tau), -1);
    ck_assert(tau[0] == 0.0 && tau[1] == 0.0 && tau[2] == 0.0);
    tau[0] = 7;
  }
  ck_assert_int_eq(wmr_odrv_update(&g_bus, NAN, DT, z, z, tau), -1);
  ck_assert_int_eq(wmr_odrv_update(&g_bus, 0.0, DT, NULL, z, tau), -1);
  ck_assert_int_eq(wmr_odrv_update(&g_bus, 0.0, DT, z, NULL, tau), -1);
  ck_assert_int_eq(wmr_odrv_update(NULL, 0.0, DT, z, z, tau), -1);
  ck_assert_int_eq(wmr_odrv_update(&g_bus, 0.0, DT, z, z, NULL), -1);
  ck_assert_mem_eq(&before, &g_bus, sizeof before);
  ck_assert_int_eq(wmr_odrv_update(&g_bus, 0.0, 1.0, z, z, tau), 0); /* the longest period */
  ck_assert(tau[0] == -1.0);
}
END_TEST

/* ------------------------------------------------------------------ firmware rules (0.5.6 / 0.6.10) */

/* a data frame to node with n float32 payload fields (frames without a client builder) */
static struct can_frame mk_f32(int node, int cmd, int n, const float *x) {
  uint8_t d[8] = {0};
  for (int i = 0; i < n; i++) {
    uint32_t u = f2u(x[i]);
    for (int b = 0; b < 4; b++) d[4 * i + b] = (uint8_t)(u >> (8 * b));
  }
  return mk((canid_t)(node << 5 | cmd), 4 * n, d);
}

/* (a) the firmware's defaults in both versions; the watchdog is off: no frames for 10 s, no trip */
START_TEST(stock_defaults_both_versions) {
  for (int v = 0; v < 2; v++) {
    const int proto = v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06;
    wmr_odrv_config c;
    wmr_odrv_config_stock(&c, proto);
    ck_assert_int_eq(c.protocol, proto);
    for (int k = 0; k < WMR_ODRV_NAXES; k++) {
      const wmr_odrv_axis_config *a = &c.axis[k];
      ck_assert_int_eq(a->node_id, k);
      ck_assert_uint_eq(a->control_mode, WMR_ODRV_CONTROL_POSITION);
      ck_assert_uint_eq(a->input_mode, WMR_ODRV_INPUT_PASSTHROUGH);
      ck_assert(a->pos_gain == 20.0f);
      ck_assert(a->vel_gain == 1.0f / 6.0f);
      ck_assert(a->vel_integrator_gain == 1.0f / 3.0f);
      ck_assert(a->vel_limit == (v ? 2.0f : 10.0f));
      ck_assert(a->vel_limit_tolerance == 1.2f);
      ck_assert(a->enable_overspeed_error == 1 && a->enable_vel_limit == 1);
      ck_assert(a->enable_watchdog == 0);
    }
    if (!v) { /* wmr_odrv_config_default is the 0.6 stock configuration */
      wmr_odrv_config d;
      wmr_odrv_config_default(&d);
      ck_assert_mem_eq(&c, &d, sizeof c);
    }
    ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
    g_now = 0.0;
    double tau[3];
    int trips = 0;
    for (int i = 0; i < 10000; i++) trips += update0(tau); /* 10 s, no frame at all */
    ck_assert_int_eq(trips, 0);
    for (int k = 0; k < WMR_ODRV_NAXES; k++) {
      ck_assert_uint_eq(g_bus.axis[k].faults, 0);
      ck_assert_int_eq(g_bus.axis[k].watchdog_trips, 0);
    }
    /* overspeed: |vel| > 1.2 * vel_limit latches OVERSPEED (below it does not) */
    const double vl = v ? 2.0 : 10.0;
    axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
    const double q[3] = {0, 0, 0}, slow[3] = {0, 0, 1.19 * vl * TWO_PI}, fast[3] = {0, 0, 1.21 * vl * TWO_PI};
    update_q(q, slow, tau);
    ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
    update_q(q, fast, tau);
    ck_assert(tau[2] == 0.0);
    ck_assert_uint_eq(g_bus.axis[2].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert_uint_eq(g_bus.axis[2].faults, WMR_ODRV_FAULT_OVERSPEED);
    if (v) {
      ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, 2), WMR_ODRV05_AXIS_ERR_CONTROLLER_FAILED);
      HB(2, 0, 0x02, 0, 0, 1, 0, 0, 0x81); /* CONTROLLER_FAILED 0x200, Controller_Error_Flag */
      struct can_frame f;
      ck_assert_int_eq(wmr_odrv_reply(&g_bus, 2, WMR_ODRV_CMD_GET_CONTROLLER_ERROR, &f), 0);
      ck_assert_uint_eq(f.data[0], WMR_ODRV05_CONTROLLER_ERR_OVERSPEED);
    } else {
      ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, 2), WMR_ODRV06_ERR_VELOCITY_LIMIT_VIOLATION);
      HB(2, 0, 0x80, 0, 0, 1, 3, 1, 0); /* VELOCITY_LIMIT_VIOLATION 0x8000, DISARMED */
    }
  }
}
END_TEST

/* (b) any frame to the node feeds the watchdog, an unknown or short one too; it runs in IDLE and a
   trip counts once per latch */
START_TEST(watchdog_fed_by_any_frame_trips_in_idle) {
  init_bus_wd(WMR_ODRV_PROTO_06, 0.1);
  g_now = 0.0;
  double tau[3];
  for (int i = 0; i < 50; i++) ck_assert_int_eq(update0(tau), 0);
  struct can_frame f = mk(3u << 5 | 0x1F, 8, NULL); /* axis 0: unknown */
  feed(&f, REJ, WMR_ODRV_R_UNKNOWN, 0);
  f = mk(17u << 5 | 0x0E, 2, NULL); /* axis 1: Set_Input_Torque too short */
  feed(&f, REJ, WMR_ODRV_R_SHORT, 1);
  ck_assert(g_bus.axis[0].last_feed == g_now && g_bus.axis[1].last_feed == g_now);
  ck_assert(g_bus.axis[2].last_feed == 0.0);
  int t2 = -1, t01 = -1, trips = 0;
  for (int i = 51; i <= 1500; i++) {
    int n = update0(tau);
    trips += n;
    if (n == 1 && t2 < 0) t2 = i;
    if (n == 2 && t01 < 0) t01 = i;
  }
  ck_assert_int_eq(trips, 3); /* once per axis, not again while latched */
  ck_assert_int_ge(t2, 100); /* axis 2: 0.1 s after the power-on */
  ck_assert_int_le(t2, 102);
  ck_assert_int_ge(t01, 150); /* axes 0 and 1: 0.1 s after the rejected frames */
  ck_assert_int_le(t01, 152);
  for (int k = 0; k < 3; k++) {
    ck_assert_uint_eq(g_bus.axis[k].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert_uint_eq(g_bus.axis[k].faults, WMR_ODRV_FAULT_WATCHDOG);
    ck_assert_int_eq(g_bus.axis[k].watchdog_trips, 1);
  }
  HB(2, 0, 0, 0, 0x01, 1, 0, 1, 0);
  /* cleared (the frame feeds it), it trips again when not fed: counted again */
  clear_errors(2);
  ck_assert_uint_eq(g_bus.axis[2].faults, 0);
  for (int i = 0; i < 99; i++) ck_assert_int_eq(update0(tau), 0);
  int n = 0;
  for (int i = 0; i < 3 && !n; i++) n = update0(tau);
  ck_assert_int_eq(n, 1);
  ck_assert_int_eq(g_bus.axis[2].watchdog_trips, 2);
}
END_TEST

/* (c) FULL_CALIBRATION_SEQUENCE: MOTOR_CALIBRATION for calib_s, ENCODER_OFFSET_CALIBRATION for
   calib_s, then IDLE with SUCCESS; the heartbeat never shows 3 */
START_TEST(full_calibration_sequence) {
  for (int v = 0; v < 2; v++) {
    wmr_odrv_config c = cfg_for(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06);
    set_watchdog(&c, 0.0);
    c.calib_s = 0.5;
    ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
    g_now = 0.0;
    axis_state(1, WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE, ACC, OK);
    ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_BUSY);
    int n4 = 0, n7 = 0, i = 0;
    uint8_t st = 0;
    struct can_frame f;
    for (; i < 3000; i++) {
      ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 1, &f), 0);
      ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, &st), 0);
      ck_assert_uint_ne(st, WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE);
      if (st == WMR_ODRV_STATE_MOTOR_CALIBRATION) {
        ck_assert_int_eq(n7, 0); /* motor first */
        n4++;
      } else if (st == WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION) {
        n7++;
      } else {
        break;
      }
      double tau[3];
      update0(tau);
      ck_assert(tau[1] == 0.0);
    }
    ck_assert_uint_eq(st, WMR_ODRV_STATE_IDLE);
    ck_assert_int_ge(n4, 499); /* 0.5 s each at 1 ms (float rounding of the clock) */
    ck_assert_int_le(n4, 501);
    ck_assert_int_ge(n7, 499);
    ck_assert_int_le(n7, 501);
    ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_SUCCESS);
    ck_assert_uint_eq(g_bus.axis[1].faults, 0);
    ck_assert_uint_eq(g_bus.axis[1].chain[0], WMR_ODRV_STATE_UNDEFINED);
  }
}
END_TEST

/* (d) a torque above the limit is accepted and applied at the limit min(Kt current_lim, torque_limit) */
START_TEST(torque_over_limit_clamped) {
  double tau[3];
  g_now = 0.0;
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK); /* TORQUE_CONTROL, PASSTHROUGH */
  torque(2, 7.5f, 4, ACC, OK); /* Kt * 10 A = 5 N m, the bus' 2 N m caps */
  update0(tau);
  ck_assert(tau[2] == LIMIT);
  ck_assert(g_bus.axis[2].ctrl.input_torque == 7.5f); /* stored as sent */
  ck_assert(g_bus.axis[2].ctrl.torque == LIMIT);
  torque(2, -1e30f, 4, ACC, OK);
  update0(tau);
  ck_assert(tau[2] == -LIMIT);
  struct can_frame f;
  float a, b;
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 2, WMR_ODRV_CMD_GET_TORQUES, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_f32x2(&f, WMR_ODRV_CMD_GET_TORQUES, NULL, &a, &b), 0);
  ck_assert(b == (float)-LIMIT);
  /* the current limit: 0.5 N m/A * 1.5 A = 0.75 N m below the bus' cap */
  wmr_odrv_cmd_limits(63, 10.0f, 1.5f, &f);
  feed(&f, ACC, OK, 2);
  torque(2, 7.5f, 8, ACC, OK);
  update0(tau);
  ck_assert(tau[2] == 0.75);
  torque(2, -0.5f, 8, ACC, OK); /* within: as sent */
  update0(tau);
  ck_assert(tau[2] == -0.5);
  /* the torque feed-forward of Set_Input_Vel too (velocity control at the setpoint) */
  ctrl_mode(2, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH);
  wmr_odrv_cmd_input_vel(63, 0.0f, 100.0f, &f);
  feed(&f, ACC, OK, 2);
  update0(tau);
  ck_assert(tau[2] == 0.75);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_RANGE], 0);
}
END_TEST

/* (e) an unsupported state is accepted and latches INVALID_STATE: 0.5 AxisError 0x1 (cleared by
   the next Set_Axis_State), 0.6 Procedure_Result INVALID_STATE and no error bit; IDLE in both */
START_TEST(invalid_state_per_version) {
  const uint32_t bad[] = {5, 9, 11, 0x108, 0xFFFFFFFFu};
  for (int v = 0; v < 2; v++)
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
      init_bus_wd(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06, 0.0);
      g_now = 0.0;
      axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
      torque(0, 1.0f, 4, ACC, OK);
      axis_state(0, bad[i], ACC, OK);
      ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_IDLE);
      double tau[3];
      update0(tau);
      ck_assert(tau[0] == 0.0);
      if (v) {
        ck_assert_uint_eq(g_bus.axis[0].faults, WMR_ODRV_FAULT_INVALID_STATE);
        ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, 0), WMR_ODRV05_AXIS_ERR_INVALID_STATE);
        HB(0, 0x01, 0, 0, 0, 1, 0, 0, 0x80);
        /* auto-cleared by the next request, which then runs: armed */
        axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
        ck_assert_uint_eq(g_bus.axis[0].faults, 0);
        ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
      } else {
        ck_assert_uint_eq(g_bus.axis[0].faults, 0);
        ck_assert_uint_eq(g_bus.axis[0].procedure_result, WMR_ODRV_PROC_INVALID_STATE);
        ck_assert_uint_eq(wmr_odrv_axis_error(&g_bus, 0), 0);
        HB(0, 0, 0, 0, 0, 1, 13, 1, 0);
        axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK); /* nothing latched: arms */
        ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
        ck_assert_uint_eq(g_bus.axis[0].procedure_result, WMR_ODRV_PROC_SUCCESS);
      }
      /* from IDLE too */
      axis_state(1, bad[i], ACC, OK);
      ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
      if (v) ck_assert_uint_eq(g_bus.axis[1].faults, WMR_ODRV_FAULT_INVALID_STATE);
      else ck_assert_uint_eq(g_bus.axis[1].procedure_result, WMR_ODRV_PROC_INVALID_STATE);
    }
}
END_TEST

/* (f) CLOSED_LOOP_CONTROL requested in CLOSED_LOOP_CONTROL re-arms: the setpoint at the estimate,
   the integrator zero */
START_TEST(rearm_in_closed_loop_resets) {
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  g_now = 0.0;
  double tau[3];
  const double z[3] = {0, 0, 0};
  ctrl_mode(0, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_PASSTHROUGH);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  struct can_frame f;
  wmr_odrv_cmd_input_pos(3, 0.001f, 0.0f, 0.0f, &f); /* a small error on a held shaft */
  feed(&f, ACC, OK, 0);
  for (int i = 0; i < 20; i++) update_q(z, z, tau);
  ck_assert(g_bus.axis[0].ctrl.vel_integrator_torque > 0.0);
  ck_assert(tau[0] != 0.0);
  /* the shaft is now at 0.25 rev (axis 0: dir -1) */
  const double q[3] = {-0.25 * TWO_PI, 0, 0};
  update_q(q, z, tau);
  ck_assert(g_bus.axis[0].pos_rev == 0.25);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  ck_assert(g_bus.axis[0].ctrl.vel_integrator_torque == 0.0);
  ck_assert(g_bus.axis[0].ctrl.pos_setpoint == 0.25 && g_bus.axis[0].ctrl.input_pos == 0.25f);
  update_q(q, z, tau);
  ck_assert(tau[0] == 0.0); /* at the setpoint, at rest, no integral: no torque */
  ck_assert(g_bus.axis[0].ctrl.vel_integrator_torque == 0.0);
}
END_TEST

/* (g) TRAP_TRAJ: a 1 rev move from rest with vel 2, accel = decel 0.5 is a triangle of
   Tf = 2 sqrt(1 / 0.5); trajectory_done 0 during it, 1 at its end, in the heartbeat too */
START_TEST(trap_traj_move) {
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  g_now = 0.0;
  const int k = 2; /* dir +1, node 63 */
  struct can_frame f = mk_f32(63, WMR_ODRV_CMD_SET_TRAJ_VEL_LIMIT, 1, (const float[]){2.0f});
  feed(&f, ACC, OK, k);
  f = mk_f32(63, WMR_ODRV_CMD_SET_TRAJ_ACCEL_LIMITS, 2, (const float[]){0.5f, 0.5f});
  feed(&f, ACC, OK, k);
  const wmr_odrv_axis_config *conf = &g_bus.axis[k].conf;
  ck_assert(conf->traj_vel_limit == 2.0f && conf->traj_accel_limit == 0.5f && conf->traj_decel_limit == 0.5f);
  ctrl_mode(k, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_TRAP_TRAJ);
  axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  double q = 0, qd = 0;
  sim_axis(k, 0.24, 0.0, 10, &q, &qd); /* armed at rest: nothing to do */
  ck_assert_int_eq(g_bus.axis[k].ctrl.trajectory_done, 1);
  ck_assert(fabs(q) < 1e-12);
  wmr_odrv_cmd_input_pos(63, 1.0f, 0.0f, 0.0f, &f);
  feed(&f, ACC, OK, k);
  sim_axis(k, 0.24, 0.0, 1, &q, &qd);
  const wmr_odrv_traj *tr = &g_bus.axis[k].ctrl.traj;
  const double Tf = 2.0 * sqrt(1.0 / 0.5); /* triangle: peak sqrt(0.5) < 2 rev/s */
  ck_assert_double_eq_tol(tr->Tf, Tf, 1e-12);
  ck_assert_double_eq_tol(tr->Ta, Tf / 2, 1e-12);
  ck_assert_double_eq_tol(tr->Td, Tf / 2, 1e-12);
  ck_assert(tr->Tv == 0.0);
  ck_assert_double_eq_tol(tr->Vr, sqrt(0.5), 1e-12);
  int busy = 1, peak_ok = 1;
  double worst_track = 0;
  while (g_bus.axis[k].ctrl.trajectory_done == 0) {
    struct can_frame hb;
    wmr_odrv_heartbeat(&g_bus, k, &hb);
    ck_assert_uint_eq(hb.data[6], 0);
    if (fabs(g_bus.axis[k].ctrl.vel_setpoint) > sqrt(0.5) + 1e-9) peak_ok = 0;
    double track = fabs(g_bus.axis[k].ctrl.pos_setpoint - q / TWO_PI);
    if (track > worst_track) worst_track = track;
    sim_axis(k, 0.24, 0.0, 1, &q, &qd);
    ck_assert_int_lt(++busy, 5000);
  }
  ck_assert_msg(fabs(busy - Tf / DT) <= 2.0, "busy for %d periods, Tf %g s", busy, Tf);
  ck_assert(peak_ok);
  ck_assert_msg(worst_track < 0.01, "tracking error %g rev", worst_track);
  HB(k, 0, 0, 0, 0, 8, 0, 1, 0);
  ck_assert(g_bus.axis[k].ctrl.pos_setpoint == 1.0);
  sim_axis(k, 0.24, 0.0, 1000, &q, &qd);
  ck_assert_msg(fabs(q / TWO_PI - 1.0) < 1e-4, "ended at %g rev", q / TWO_PI);
  ck_assert_uint_eq(g_bus.axis[k].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  /* a long move: a trapezoid, Ta = Td = vmax / a = 4 s, cruise (10 - 8) / 2 = 1 s */
  wmr_odrv_cmd_input_pos(63, 11.0f, 0.0f, 0.0f, &f);
  feed(&f, ACC, OK, k);
  sim_axis(k, 0.24, 0.0, 1, &q, &qd);
  ck_assert_int_eq(g_bus.axis[k].ctrl.trajectory_done, 0);
  ck_assert_double_eq_tol(tr->Ta, 4.0, 1e-9);
  ck_assert_double_eq_tol(tr->Tv, 1.0, 1e-9);
  ck_assert_double_eq_tol(tr->Td, 4.0, 1e-9);
  ck_assert_double_eq_tol(tr->Tf, 9.0, 1e-9);
}
END_TEST

/* (h) POS_FILTER: the setpoint follows a step of input_pos as the critically damped filter
   (bandwidth 2/s: x = 1 - (1 + 2t) e^-2t), without overshoot, to input_pos */
START_TEST(pos_filter_converges) {
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  g_now = 0.0;
  const int k = 2;
  ck_assert(g_bus.axis[k].conf.input_filter_bandwidth == 2.0f);
  ctrl_mode(k, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_POS_FILTER);
  axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  struct can_frame f;
  wmr_odrv_cmd_input_pos(63, 1.0f, 0.0f, 0.0f, &f);
  feed(&f, ACC, OK, k);
  double q = 0, qd = 0, prev = 0, worst = 0;
  for (int i = 1; i <= 6000; i++) {
    sim_axis(k, 0.24, 0.0, 1, &q, &qd);
    double sp = g_bus.axis[k].ctrl.pos_setpoint, t = i * DT;
    ck_assert_msg(sp >= prev - 1e-12, "setpoint went back at t = %g", t);
    ck_assert_msg(sp <= 1.0, "overshoot %g at t = %g", sp - 1.0, t);
    double want = 1.0 - (1.0 + 2.0 * t) * exp(-2.0 * t);
    if (fabs(sp - want) > worst) worst = fabs(sp - want);
    prev = sp;
  }
  ck_assert_msg(worst < 5e-3, "setpoint off the critically damped response by %g rev", worst);
  ck_assert_double_eq_tol(g_bus.axis[k].ctrl.pos_setpoint, 1.0, 1e-3);
  ck_assert_double_eq_tol(q / TWO_PI, 1.0, 1e-3); /* and the shaft with it */
}
END_TEST

/* (i) Reboot returns the live configuration to the saved one; Reboot save (0.6) stores it, and
   only in IDLE (WMR_ODRV_R_STATE) */
START_TEST(reboot_restores_saved_config) {
  for (int v = 0; v < 2; v++) {
    init_bus_wd(v ? WMR_ODRV_PROTO_05 : WMR_ODRV_PROTO_06, 0.0);
    g_now = 0.0;
    struct can_frame f;
    wmr_odrv_cmd_vel_gains(3, 1.5f, 2.5f, &f);
    feed(&f, ACC, OK, 0);
    wmr_odrv_cmd_vel_gains(17, 3.5f, 4.5f, &f);
    feed(&f, ACC, OK, 1);
    ck_assert(g_bus.axis[0].conf.vel_gain == 1.5f);
    axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
    f = mk(3u << 5 | WMR_ODRV_CMD_REBOOT, 0, NULL);
    feed(&f, ACC, OK, 0);
    ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert(g_bus.axis[0].conf.vel_gain == TUNED_VEL_GAIN);
    ck_assert(g_bus.axis[0].conf.vel_integrator_gain == TUNED_VEL_INTEGRATOR_GAIN);
    ck_assert_mem_eq(&g_bus.axis[0].conf, &g_bus.cfg.axis[0], sizeof g_bus.cfg.axis[0]);
    ck_assert_int_eq(g_bus.axis[0].reboots, 1);
    /* 0.5: both axes of the v3.6 board reboot; 0.6: one axis per board */
    ck_assert(g_bus.axis[1].conf.vel_gain == (v ? TUNED_VEL_GAIN : 3.5f));
    ck_assert_int_eq(g_bus.axis[1].reboots, v ? 1 : 0);
    ck_assert_int_eq(g_bus.axis[2].reboots, 0);
  }
  /* 0.6 save: refused while armed, stored in IDLE (and rebooted into) */
  init_bus_wd(WMR_ODRV_PROTO_06, 0.0);
  struct can_frame f;
  wmr_odrv_cmd_vel_gains(3, 1.5f, 2.5f, &f);
  feed(&f, ACC, OK, 0);
  axis_state(0, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, OK);
  f = mk(3u << 5 | WMR_ODRV_CMD_REBOOT, 1, (const uint8_t[]){1});
  rejected(&f, WMR_ODRV_R_STATE, 0);
  axis_state(0, WMR_ODRV_STATE_IDLE, ACC, OK);
  feed(&f, ACC, OK, 0);
  ck_assert(g_bus.cfg.axis[0].vel_gain == 1.5f && g_bus.axis[0].conf.vel_gain == 1.5f);
  ck_assert_int_eq(g_bus.axis[0].reboots, 1);
  f = mk(3u << 5 | WMR_ODRV_CMD_REBOOT, 0, NULL);
  feed(&f, ACC, OK, 0);
  ck_assert(g_bus.axis[0].conf.vel_gain == 1.5f);
}
END_TEST

/* (j) 0.6 Address: an RTR to the broadcast node is answered by every axis with its node id and
   serial number; an Address with a matching serial sets that axis' node id */
START_TEST(address_broadcast_and_assign) {
  struct can_frame f = mk((WMR_ODRV_BROADCAST_NODE << 5 | WMR_ODRV_CMD_ADDRESS) | CAN_RTR_FLAG, 0, NULL);
  wmr_odrv_event ev = feed(&f, ACC, OK, 0);
  ck_assert_int_eq(ev.reply, WMR_ODRV_CMD_ADDRESS);
  ck_assert_int_eq(ev.replies, 7);
  for (int k = 0; k < 3; k++) {
    struct can_frame ans;
    ck_assert_int_eq(wmr_odrv_reply(&g_bus, k, WMR_ODRV_CMD_ADDRESS, &ans), 0);
    ck_assert_uint_eq(ans.can_id, (canid_t)(k_nodes[k] << 5 | WMR_ODRV_CMD_ADDRESS));
    ck_assert_uint_eq(ans.data[0], k_nodes[k]);
    uint64_t serial = 0;
    for (int i = 0; i < 6; i++) serial |= (uint64_t)ans.data[1 + i] << (8 * i);
    ck_assert(serial == g_bus.axis[k].serial);
    ck_assert(serial != 0 && serial >> 48 == 0);
    for (int j = 0; j < k; j++) ck_assert(g_bus.axis[j].serial != serial);
  }
  /* assign node 20 to the axis with axis 1's serial, sent to the broadcast node */
  uint8_t d[8] = {20};
  for (int i = 0; i < 6; i++) d[1 + i] = (uint8_t)(g_bus.axis[1].serial >> (8 * i));
  f = mk(WMR_ODRV_BROADCAST_NODE << 5 | WMR_ODRV_CMD_ADDRESS, 8, d);
  ev = feed(&f, ACC, OK, -1);
  ck_assert_int_eq(ev.replies, 0);
  ck_assert_int_eq(g_bus.axis[1].node_id, 20);
  ck_assert_int_eq(g_bus.axis[1].conf.node_id, 20);
  ck_assert_int_eq(g_bus.axis[0].node_id, 3);
  ck_assert_int_eq(g_bus.axis[2].node_id, 63);
  wmr_odrv_cmd_torque(20, 0.5f, 4, &f); /* the axis answers to its new id, not the old one */
  feed(&f, ACC, OK, 1);
  wmr_odrv_cmd_torque(17, 0.5f, 4, &f);
  feed(&f, IGN, OK, -1);
}
END_TEST

/* (k) 0.6 RxSdo / TxSdo: read of endpoint 385 (vel_gain) answers the float; a write of 388
   (vel_limit) sets it; a read of an unknown endpoint gets no answer */
START_TEST(sdo_read_write) {
  const uint8_t rd[8] = {0, 385 & 0xFF, 385 >> 8, 0, 0, 0, 0, 0};
  struct can_frame f = mk(17u << 5 | WMR_ODRV_CMD_RXSDO, 8, rd);
  wmr_odrv_event ev = feed(&f, ACC, OK, 1);
  ck_assert_int_eq(ev.reply, WMR_ODRV_CMD_TXSDO);
  struct can_frame ans;
  ck_assert_int_eq(wmr_odrv_reply(&g_bus, 1, WMR_ODRV_CMD_TXSDO, &ans), 0);
  ck_assert_uint_eq(ans.can_id, 17u << 5 | WMR_ODRV_CMD_TXSDO);
  ck_assert_uint_eq(ans.data[0], 0);
  ck_assert_uint_eq(ans.data[1] | ans.data[2] << 8, 385);
  uint32_t u = (uint32_t)ans.data[4] | (uint32_t)ans.data[5] << 8 | (uint32_t)ans.data[6] << 16 | (uint32_t)ans.data[7] << 24;
  ck_assert(u2f(u) == TUNED_VEL_GAIN);
  uint32_t w = f2u(4.5f);
  const uint8_t wr[8] = {1, 388 & 0xFF, 388 >> 8, 0, (uint8_t)w, (uint8_t)(w >> 8), (uint8_t)(w >> 16), (uint8_t)(w >> 24)};
  f = mk(17u << 5 | WMR_ODRV_CMD_RXSDO, 8, wr);
  ev = feed(&f, ACC, OK, 1);
  ck_assert_int_eq(ev.reply, -1);
  ck_assert(g_bus.axis[1].conf.vel_limit == 4.5f);
  const uint8_t unk[8] = {0, 9999 & 0xFF, 9999 >> 8, 0, 0, 0, 0, 0};
  f = mk(17u << 5 | WMR_ODRV_CMD_RXSDO, 8, unk);
  ev = feed(&f, ACC, OK, 1);
  ck_assert_int_eq(ev.reply, -1);
}
END_TEST

/* ------------------------------------------------------------------ candump -L log lines */

static void log_roundtrip(const struct can_frame *f, long long sec, long usec, const char *iface,
                          const char *want) {
  char line[128];
  int n = wmr_can_log_format(line, sizeof line, sec, usec, iface, f);
  ck_assert_int_eq(n, (int)strlen(want));
  ck_assert_str_eq(line, want);
  long long s2 = -1;
  long u2 = -1;
  char ifc[16];
  struct can_frame g;
  memset(&g, 0x77, sizeof g);
  ck_assert_msg(wmr_can_log_parse(line, &s2, &u2, ifc, sizeof ifc, &g) == 0, "'%s' did not parse",
                line);
  ck_assert_int_eq(s2, sec);
  ck_assert_int_eq(u2, usec);
  ck_assert_str_eq(ifc, iface);
  ck_assert_uint_eq(g.can_id, f->can_id);
  ck_assert_uint_eq(g.len, f->len);
  if (!(f->can_id & CAN_RTR_FLAG)) ck_assert_mem_eq(g.data, f->data, f->len);
  char nl[130];
  snprintf(nl, sizeof nl, "%s\n", line);
  ck_assert_int_eq(wmr_can_log_parse(nl, &s2, &u2, ifc, sizeof ifc, &g), 0);
  ck_assert_uint_eq(g.can_id, f->can_id);
  /* format is exact about the buffer: n + 1 fits, n does not */
  ck_assert_int_eq(wmr_can_log_format(line, (size_t)n + 1, sec, usec, iface, f), n);
  ck_assert_int_eq(wmr_can_log_format(line, (size_t)n, sec, usec, iface, f), -1);
  ck_assert_str_eq(line, "");
}

START_TEST(log_format_parse_roundtrip) {
  struct can_frame f;
  wmr_odrv_cmd_torque(0, 1.0f, 4, &f);
  log_roundtrip(&f, 1700000000, 123456, "vcan0", "(1700000000.123456) vcan0 00E#0000803F");
  wmr_odrv_cmd_torque(7, -2.5f, 8, &f);
  log_roundtrip(&f, 1, 0, "can0", "(0000000001.000000) can0 0EE#000020C000000000");
  wmr_odrv_encoder_request(1, &f);
  log_roundtrip(&f, 0, 999999, "vcan0", "(0000000000.999999) vcan0 029#R");
  f.len = 8;
  log_roundtrip(&f, 0, 1, "vcan0", "(0000000000.000001) vcan0 029#R8");
  wmr_odrv_cmd_sync(&f);
  log_roundtrip(&f, 12345678901LL, 42, "vcan0", "(12345678901.000042) vcan0 080#");
  wmr_odrv_cmd_estop(63, &f);
  log_roundtrip(&f, 5, 5, "a", "(0000000005.000005) a 7E2#");
  wmr_odrv_cmd_clear_errors(2, &f);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 058#00");
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 2, &f), 0);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 7E1#0000000001000100");
  wmr_odrv_cmd_input_vel(1, 1.0f, 0.0f, &f);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 02D#0000803F00000000");
  f = mk(CAN_EFF_FLAG | 0x1ABCDEF0, 3, (const uint8_t[]){0xDE, 0xAD, 0x01});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 1ABCDEF0#DEAD01");
  f = mk(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x00000123, 2, NULL);
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 00000123#R2");
  f = mk(CAN_ERR_FLAG | 0x004, 8, (const uint8_t[]){0, 4, 0, 0, 0, 0, 0, 0});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 20000004#0004000000000000");
  f = mk(0x7FF, 0, NULL);
  log_roundtrip(&f, 7, 7, "fifteen_chars15", "(0000000007.000007) fifteen_chars15 7FF#");
  const uint8_t d[8] = {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF};
  const char *want[9] = {"", "01", "0123", "012345", "01234567", "0123456789",
                         "0123456789AB", "0123456789ABCD", "0123456789ABCDEF"};
  for (int len = 0; len <= 8; len++) {
    f = mk(0x123, len, d);
    char w[64];
    snprintf(w, sizeof w, "(1700000000.000000) vcan0 123#%s", want[len]);
    log_roundtrip(&f, 1700000000, 0, "vcan0", w);
  }
}
END_TEST

START_TEST(log_parse_variants_and_malformed) {
  long long s;
  long u;
  char ifc[16];
  struct can_frame f;
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 00e#0000803f\r\n", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x00E);
  ck_assert_uint_eq(f.data[3], 0x3F);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 123#01.23.45", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.len, 3);
  ck_assert_uint_eq(f.data[2], 0x45);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#r", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x029 | CAN_RTR_FLAG);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R0", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.len, 0);
  ck_assert_int_eq(s, 1);
  ck_assert_int_eq(u, 1);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 7FF#", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x7FF);

  const char *bad[] = {
      "",
      "\n",
      "vcan0 00E#0000803F",
      "(1700000000.123456)vcan0 00E#0000803F",
      "(1700000000.123456) vcan0  00E#0000803F",
      "(1700000000.12345) vcan0 00E#0000803F",
      "(1700000000.1234567) vcan0 00E#0000803F",
      "(1700000000) vcan0 00E#0000803F",
      "(.123456) vcan0 00E#0000803F",
      "(-1.123456) vcan0 00E#0000803F",
      "(1234567890123456789.000000) vcan0 00E#",
      "(1700000000.123456 vcan0 00E#0000803F",
      "(1700000000.123456) 00E#0000803F",
      "(1700000000.123456) sixteen_chars_16 00E#00",
      "(1700000000.123456) vcan0 00E0000803F",
      "(1700000000.123456) vcan0 0E#0000803F",
      "(1700000000.123456) vcan0 000E#0000803F",
      "(1700000000.123456) vcan0 800#00",
      "(1700000000.123456) vcan0 FFF#R",
      "(1700000000.123456) vcan0 00000000E#00",
      "(1700000000.123456) vcan0 80000001#00",
      "(1700000000.123456) vcan0 40000001#00",
      "(1700000000.123456) vcan0 G0E#0000803F",
      "(1700000000.123456) vcan0 00E#0000803",
      "(1700000000.123456) vcan0 00E#0000803G",
      "(1700000000.123456) vcan0 00E#000102030405060708",
      "(1700000000.123456) vcan0 00E##10000803F",
      "(1700000000.123456) vcan0 00E#00.",
      "(1700000000.123456) vcan0 00E#.00",
      "(1700000000.123456) vcan0 00E#00..01",
      "(1700000000.123456) vcan0 029#R9",
      "(1700000000.123456) vcan0 029#R88",
      "(1700000000.123456) vcan0 20000004#R",
      "(1700000000.123456) vcan0 00E#0000803F T",
      "(1700000000.123456) vcan0 00E#0000803F ",
      "(1700000000.123456) vcan0 00E#0000803F\n\n",
      "(1700000000.123456) vcan0 123#0102030405060708_9",
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ck_assert_msg(wmr_can_log_parse(bad[i], &s, &u, ifc, 16, &f) == -1, "accepted '%s'", bad[i]);
  }
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R", &s, &u, ifc, 6, &f), 0);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R", &s, &u, ifc, 5, &f), -1);
}
END_TEST

START_TEST(log_format_rejects) {
  char buf[128];
  struct can_frame f;
  wmr_odrv_cmd_torque(0, 1.0f, 4, &f);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, -1, 0, "vcan0", &f), -1);
  ck_assert_str_eq(buf, "");
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, -1, "vcan0", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 1000000, "vcan0", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "v can", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "sixteen_chars_16", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, 0, 0, 0, "vcan0", &f), -1);
  f.len = 9;
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(0x800, 0, NULL);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(CAN_ERR_FLAG | CAN_RTR_FLAG | 1, 8, NULL);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(0x123, 1, (const uint8_t[]){0xAB});
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), 32);
  ck_assert_str_eq(buf, "(0000000000.000000) vcan0 123#AB");
}
END_TEST

static void reset_clock(void) {
  g_now = 0.0;
  setup();
}

Suite *odrive_can_suite(void) {
  Suite *su = suite_create("odrive_can");
  TCase *tc = tcase_create("codec");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, client_frames_byte_by_byte);
  tcase_add_test(tc, heartbeat_layouts);
  tcase_add_test(tc, every_fault_in_next_heartbeat);
  tcase_add_test(tc, roundtrip_bit_exact);
  tcase_add_test(tc, parsers_reject_other_frames);
  tcase_add_test(tc, torque_dlc_and_range);
  tcase_add_test(tc, input_vel_and_pos_frames);
  tcase_add_test(tc, mode_limit_gain_frames);
  tcase_add_test(tc, unknown_per_version);
  tcase_add_test(tc, ignored_frames);
  tcase_add_test(tc, sync_flagged);
  tcase_add_test(tc, requests_per_version);
  tcase_add_test(tc, reply_contents);
  tcase_add_test(tc, counters_add_up);
  tcase_add_test(tc, bus_init_checks);
  tcase_add_test(tc, argument_checks);
  tcase_add_test(tc, log_format_parse_roundtrip);
  tcase_add_test(tc, log_parse_variants_and_malformed);
  tcase_add_test(tc, log_format_rejects);
  suite_add_tcase(su, tc);
  TCase *sm = tcase_create("axis");
  tcase_add_checked_fixture(sm, reset_clock, NULL);
  tcase_add_test(sm, stale_torque_watchdog);
  tcase_add_test(sm, estop_latch_and_recovery);
  tcase_add_test(sm, calibration_states);
  tcase_add_test(sm, plant_fault_permanent);
  tcase_add_test(sm, direction_per_axis);
  suite_add_tcase(su, sm);
  TCase *ct = tcase_create("controller");
  tcase_add_checked_fixture(ct, reset_clock, NULL);
  tcase_add_test(ct, velocity_pi_converges);
  tcase_add_test(ct, position_holds_and_moves);
  tcase_add_test(ct, torque_mode_exact_and_limits);
  tcase_add_test(ct, vel_ramp_and_integrator);
  suite_add_tcase(su, ct);
  TCase *fw = tcase_create("firmware");
  tcase_add_checked_fixture(fw, reset_clock, NULL);
  tcase_add_test(fw, stock_defaults_both_versions);
  tcase_add_test(fw, watchdog_fed_by_any_frame_trips_in_idle);
  tcase_add_test(fw, full_calibration_sequence);
  tcase_add_test(fw, torque_over_limit_clamped);
  tcase_add_test(fw, invalid_state_per_version);
  tcase_add_test(fw, rearm_in_closed_loop_resets);
  tcase_add_test(fw, trap_traj_move);
  tcase_add_test(fw, pos_filter_converges);
  tcase_add_test(fw, reboot_restores_saved_config);
  tcase_add_test(fw, address_broadcast_and_assign);
  tcase_add_test(fw, sdo_read_write);
  suite_add_tcase(su, fw);
  return su;
}
