/* Check suite for the ODrive "CAN Simple" codec and the candump log format (rig/odrive_can.c). */
#include <check.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "odrive_can.h"

#define LIMIT 2.0 /* N m, the torque limit of the test bus */

static wmr_odrv_bus g_bus;
static const int k_nodes[WMR_ODRV_NAXES] = {3, 17, 63}; /* non-default, includes the maximum */

static void setup(void) { ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, k_nodes, LIMIT), 0); }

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

/* feeds f to g_bus and checks result/reason/axis; returns the event */
static wmr_odrv_event feed_at(const struct can_frame *f, int result, int reason, int axis,
                              int line) {
  wmr_odrv_event ev;
  memset(&ev, 0x5A, sizeof ev);
  wmr_odrv_handle(&g_bus, f, &ev);
  ck_assert_msg(ev.result == result && ev.reason == reason && ev.axis == axis,
                "line %d: id 0x%X len %d: got result %d reason %d (%s) axis %d, want %d %d %d",
                line, (unsigned)f->can_id, f->len, ev.result, ev.reason,
                wmr_odrv_reason_str(ev.reason), ev.axis, result, reason, axis);
  ck_assert_msg(g_bus.rx == g_bus.accepted + g_bus.rejected + g_bus.ignored,
                "line %d: counters do not add up", line);
  return ev;
}
#define feed(f, res, why, ax) feed_at(f, res, why, ax, __LINE__)
#define ACC WMR_ODRV_ACCEPTED
#define IGN WMR_ODRV_IGNORED
#define REJ WMR_ODRV_REJECTED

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

/* ------------------------------------------------------------------ byte layout */

START_TEST(le_byte_order_known_values) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_torque(1, 1.0f, 4, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x02E); /* 1 << 5 | 0x0E, standard id, no flags */
  ck_assert_uint_eq(f.len, 4);
  const uint8_t one[8] = {0x00, 0x00, 0x80, 0x3F, 0, 0, 0, 0};
  ck_assert_mem_eq(f.data, one, 8);
  ck_assert_int_eq(wmr_odrv_cmd_torque(1, -2.5f, 8, &f), 0); /* 0xC0200000 */
  ck_assert_uint_eq(f.len, 8);
  const uint8_t m25[8] = {0x00, 0x00, 0x20, 0xC0, 0, 0, 0, 0};
  ck_assert_mem_eq(f.data, m25, 8);

  ck_assert_int_eq(wmr_odrv_cmd_axis_state(2, 8, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x047);
  ck_assert_uint_eq(f.len, 4);
  const uint8_t eight[4] = {8, 0, 0, 0};
  ck_assert_mem_eq(f.data, eight, 4);
  ck_assert_int_eq(wmr_odrv_cmd_axis_state(2, 0x01020304u, &f), 0);
  const uint8_t le[4] = {4, 3, 2, 1};
  ck_assert_mem_eq(f.data, le, 4);

  ck_assert_int_eq(wmr_odrv_encoder(0, 1.0, -2.5, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x009);
  ck_assert_uint_eq(f.len, 8);
  const uint8_t enc[8] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x20, 0xC0};
  ck_assert_mem_eq(f.data, enc, 8);

  /* heartbeat of a fresh axis 1 (node 17): no error, IDLE, SUCCESS, trajectory done, reserved 0 */
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 1, &f), 0);
  ck_assert_uint_eq(f.can_id, 17u << 5 | 0x01);
  ck_assert_uint_eq(f.len, 8);
  const uint8_t hb[8] = {0, 0, 0, 0, 1, 0, 1, 0};
  ck_assert_mem_eq(f.data, hb, 8);
  ck_assert_int_eq(wmr_odrv_disarm(&g_bus, 1, 0x11223344u), 0);
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 1, &f), 0);
  const uint8_t hb2[8] = {0x44, 0x33, 0x22, 0x11, 1, 0, 1, 0};
  ck_assert_mem_eq(f.data, hb2, 8);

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
}
END_TEST

/* Every float bit pattern class survives build -> parse (client) and build -> handle (plant). */
START_TEST(roundtrip_bit_exact) {
  const uint32_t pats[] = {0x00000000u, 0x80000000u, 0x00000001u /* smallest subnormal */,
                           0x007FFFFFu, 0x00800000u, 0x3F800000u, 0xBF800001u, 0x7F7FFFFFu,
                           0xFF7FFFFFu, 0x3DCCCCCDu /* 0.1f */, 0x12345678u, 0xC0490FDBu};
  for (size_t i = 0; i < sizeof pats / sizeof pats[0]; i++) {
    float x = u2f(pats[i]), y = u2f(pats[(i + 5) % (sizeof pats / sizeof pats[0])]);
    struct can_frame f;
    /* encoder: the plant's double -> float32 -> wire -> float32 */
    ck_assert_int_eq(wmr_odrv_encoder(9, (double)x, (double)y, &f), 0);
    int node = -1;
    float p = 0, v = 0;
    ck_assert_int_eq(wmr_odrv_parse_encoder(&f, &node, &p, &v), 0);
    ck_assert_int_eq(node, 9);
    ck_assert_uint_eq(f2u(p), pats[i]);
    ck_assert_uint_eq(f2u(v), f2u(y));
    /* torque: client float -> wire -> plant setpoint, bit for bit (when within the limit) */
    if (fabsf(x) <= (float)LIMIT) {
      ck_assert_int_eq(wmr_odrv_cmd_torque(k_nodes[0], x, 8, &f), 0);
      feed(&f, ACC, WMR_ODRV_R_NONE, 0);
      ck_assert_uint_eq(f2u(g_bus.axis[0].torque_setpoint), pats[i]);
    }
  }
  /* double -> float32 rounds to nearest */
  struct can_frame f;
  float p, v;
  ck_assert_int_eq(wmr_odrv_encoder(0, 0.1, 1.0 / 3.0, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, &p, &v), 0);
  ck_assert_uint_eq(f2u(p), f2u(0.1f));
  ck_assert_uint_eq(f2u(v), f2u(1.0f / 3.0f));

  /* heartbeat round trip for every axis and both states */
  axis_state(2, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, ACC, WMR_ODRV_R_NONE);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, k, &f), 0);
    int node = -1;
    uint32_t err = 99;
    uint8_t st = 99;
    ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, &node, &err, &st), 0);
    ck_assert_int_eq(node, k_nodes[k]);
    ck_assert_uint_eq(err, 0);
    ck_assert_uint_eq(st, k == 2 ? WMR_ODRV_STATE_CLOSED_LOOP_CONTROL : WMR_ODRV_STATE_IDLE);
    ck_assert_int_eq(wmr_odrv_parse_heartbeat(&f, NULL, NULL, NULL), 0);
    ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, NULL, NULL), -1);
  }
}
END_TEST

START_TEST(parsers_reject_other_frames) {
  struct can_frame hb, enc;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 0, &hb), 0);
  ck_assert_int_eq(wmr_odrv_encoder(3, 1.0, 2.0, &enc), 0);
  struct can_frame f = hb;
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
}
END_TEST

/* ------------------------------------------------------------------ what the plant accepts */

START_TEST(torque_dlc_4_to_8_accepted_3_rejected) {
  for (int dlc = 4; dlc <= 8; dlc++) {
    float tau = 0.25f * (float)dlc - 1.5f;
    torque(1, tau, dlc, ACC, WMR_ODRV_R_NONE);
    ck_assert_uint_eq(f2u(g_bus.axis[1].torque_setpoint), f2u(tau));
  }
  ck_assert_int_eq(g_bus.axis[1].torque_updates, 5);
  /* bytes after the payload are not looked at (ODrive DBC style frames carry zeros there) */
  const uint8_t junk[8] = {0x00, 0x00, 0x80, 0x3F, 0xFF, 0xFF, 0xFF, 0xFF};
  struct can_frame f = mk(17u << 5 | 0x0E, 8, junk);
  feed(&f, ACC, WMR_ODRV_R_NONE, 1);
  ck_assert_uint_eq(f2u(g_bus.axis[1].torque_setpoint), f2u(1.0f));
  /* classic CAN DLC 9..15 means 8 bytes */
  f.len = 15;
  feed(&f, ACC, WMR_ODRV_R_NONE, 1);
  /* shorter than the payload */
  for (int dlc = 0; dlc <= 3; dlc++) {
    f = mk(17u << 5 | 0x0E, dlc, junk);
    feed(&f, REJ, WMR_ODRV_R_SHORT, 1);
    f = mk(17u << 5 | 0x07, dlc, (const uint8_t[]){8, 0, 0, 0});
    feed(&f, REJ, WMR_ODRV_R_SHORT, 1);
  }
  ck_assert_uint_eq(f2u(g_bus.axis[1].torque_setpoint), f2u(1.0f));
  ck_assert_int_eq(g_bus.axis[1].torque_updates, 7);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_SHORT], 8);
  ck_assert_int_eq(g_bus.rejected, 8);
  ck_assert_int_eq(g_bus.accepted, 7);
  ck_assert_int_eq(g_bus.rx, 15);
  /* Set_Axis_State DLC 8 (ODrive DBC style) */
  f = mk(17u << 5 | 0x07, 8, (const uint8_t[]){8, 0, 0, 0, 0, 0, 0, 0});
  feed(&f, ACC, WMR_ODRV_R_NONE, 1);
  ck_assert_uint_eq(g_bus.axis[1].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
}
END_TEST

START_TEST(non_finite_rejected) {
  const uint32_t bad[] = {0x7FC00000u /* qNaN */, 0xFFC00000u, 0x7F800001u /* sNaN */,
                          0x7F800000u /* +inf */, 0xFF800000u /* -inf */};
  torque(0, 0.5f, 4, ACC, WMR_ODRV_R_NONE);
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    torque(0, u2f(bad[i]), 4, REJ, WMR_ODRV_R_NONFINITE);
    torque(0, u2f(bad[i]), 8, REJ, WMR_ODRV_R_NONFINITE);
  }
  torque(0, NAN, 4, REJ, WMR_ODRV_R_NONFINITE);
  torque(0, INFINITY, 4, REJ, WMR_ODRV_R_NONFINITE);
  ck_assert_uint_eq(f2u(g_bus.axis[0].torque_setpoint), f2u(0.5f));
  ck_assert_int_eq(g_bus.axis[0].torque_updates, 1);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_NONFINITE], 12);
  ck_assert_int_eq(g_bus.rejected, 12);
}
END_TEST

START_TEST(out_of_range_rejected_never_clamped) {
  torque(2, (float)LIMIT, 4, ACC, WMR_ODRV_R_NONE); /* the limit itself is allowed */
  torque(2, (float)-LIMIT, 4, ACC, WMR_ODRV_R_NONE);
  torque(2, 0.75f, 4, ACC, WMR_ODRV_R_NONE);
  torque(2, nextafterf((float)LIMIT, 3.0f), 4, REJ, WMR_ODRV_R_RANGE);
  torque(2, -nextafterf((float)LIMIT, 3.0f), 8, REJ, WMR_ODRV_R_RANGE);
  torque(2, FLT_MAX, 4, REJ, WMR_ODRV_R_RANGE);
  ck_assert_uint_eq(f2u(g_bus.axis[2].torque_setpoint), f2u(0.75f)); /* unchanged, not clamped */
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_RANGE], 3);
  /* a limit between two floats: compared in double */
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, NULL, 0.1), 0);
  ck_assert(0.1 < (double)0.1f); /* 0.1f is above 0.1 */
  struct can_frame f;
  wmr_odrv_cmd_torque(0, 0.1f, 4, &f);
  feed(&f, REJ, WMR_ODRV_R_RANGE, 0);
  wmr_odrv_cmd_torque(0, nextafterf(0.1f, 0.0f), 4, &f);
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
}
END_TEST

START_TEST(unknown_and_unsupported) {
  /* commands ODrive has but the plant does not implement, cmd 0 and 0x1F */
  const int cmds[] = {0x00, 0x03, 0x06, 0x0B, 0x0C, 0x0D, 0x0F, 0x16, 0x17, 0x19, 0x1F};
  const uint8_t d8[8] = {0};
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    struct can_frame f = mk((canid_t)(3 << 5 | cmds[i]), 8, d8);
    wmr_odrv_event ev = feed(&f, REJ, WMR_ODRV_R_UNKNOWN, 0);
    ck_assert_int_eq(ev.cmd, cmds[i]);
  }
  /* RTR of anything but Get_Encoder_Estimates */
  const int rtr_cmds[] = {0x01, 0x0E, 0x07, 0x02, 0x18, 0x17};
  for (size_t i = 0; i < sizeof rtr_cmds / sizeof rtr_cmds[0]; i++) {
    struct can_frame f = mk((canid_t)(63 << 5 | rtr_cmds[i]) | CAN_RTR_FLAG, 8, NULL);
    feed(&f, REJ, WMR_ODRV_R_UNKNOWN, 2);
  }
  /* states other than IDLE / CLOSED_LOOP_CONTROL */
  const uint32_t states[] = {0, 2, 3, 4, 6, 7, 9, 11, 0x108, 0xFFFFFFFFu};
  for (size_t i = 0; i < sizeof states / sizeof states[0]; i++)
    axis_state(0, states[i], REJ, WMR_ODRV_R_STATE);
  ck_assert_uint_eq(g_bus.axis[0].axis_state, WMR_ODRV_STATE_IDLE);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_UNKNOWN], 17);
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_STATE], 10);
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_UNKNOWN), "unknown command");
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_STATE), "unsupported state");
}
END_TEST

START_TEST(ignored_frames) {
  struct can_frame f;
  /* other nodes, every command */
  const int others[] = {0, 1, 2, 4, 16, 18, 62};
  for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
    wmr_odrv_cmd_torque(others[i], 1.0f, 4, &f);
    wmr_odrv_event ev = feed(&f, IGN, WMR_ODRV_R_NONE, -1);
    ck_assert_int_eq(ev.cmd, 0x0E);
    ck_assert_int_eq(wmr_odrv_cmd_torque(others[i], NAN, 4, &f), 0); /* malformed: not ours */
    f.len = 3;
    feed(&f, IGN, WMR_ODRV_R_NONE, -1);
    wmr_odrv_cmd_estop(others[i], &f);
    feed(&f, IGN, WMR_ODRV_R_NONE, -1);
    wmr_odrv_encoder(others[i], 1, 2, &f); /* another drive's encoder frame */
    feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  }
  /* extended ids that carry our node's standard id in the low bits */
  f = mk((3u << 5 | 0x02) | CAN_EFF_FLAG, 0, NULL);
  wmr_odrv_event ev = feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  ck_assert_int_eq(ev.cmd, -1);
  f = mk(0x080 | CAN_EFF_FLAG, 0, NULL);
  ev = feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  ck_assert_int_eq(ev.sync, 0);
  /* error frames */
  f = mk(CAN_ERR_FLAG | 0x004, 8, NULL);
  feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  f = mk(CAN_ERR_FLAG | (3u << 5 | 0x02), 8, NULL);
  feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    ck_assert_uint_eq(g_bus.axis[k].axis_error, 0);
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
    wmr_odrv_event ev = feed(&f, ACC, WMR_ODRV_R_NONE, -1);
    ck_assert_int_eq(ev.sync, 1);
    ck_assert_int_eq(ev.encoder_request, 0);
    ck_assert_int_eq(ev.cmd, -1);
  }
  /* an RTR on 0x080 is not a SYNC */
  f = mk(0x080 | CAN_RTR_FLAG, 0, NULL);
  wmr_odrv_event ev = feed(&f, IGN, WMR_ODRV_R_NONE, -1);
  ck_assert_int_eq(ev.sync, 0);
  /* 0x080 is node 4's cmd 0: still SYNC when node 4 is on the bus */
  const int with4[3] = {4, 5, 6};
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, with4, LIMIT), 0);
  wmr_odrv_cmd_sync(&f);
  ev = feed(&f, ACC, WMR_ODRV_R_NONE, -1);
  ck_assert_int_eq(ev.sync, 1);
  wmr_odrv_cmd_torque(4, 1.0f, 4, &f); /* and node 4 works */
  ev = feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  ck_assert_int_eq(ev.sync, 0);
  /* other frames never flag sync or encoder requests */
  wmr_odrv_cmd_estop(5, &f);
  ev = feed(&f, ACC, WMR_ODRV_R_NONE, 1);
  ck_assert_int_eq(ev.sync + ev.encoder_request, 0);
}
END_TEST

START_TEST(encoder_request_and_impersonation) {
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    struct can_frame f;
    ck_assert_int_eq(wmr_odrv_encoder_request(k_nodes[k], &f), 0);
    for (int dlc = 0; dlc <= 8; dlc += 8) {
      f.len = (uint8_t)dlc;
      wmr_odrv_event ev = feed(&f, ACC, WMR_ODRV_R_NONE, k);
      ck_assert_int_eq(ev.encoder_request, 1);
      ck_assert_int_eq(ev.sync, 0);
      ck_assert_int_eq(ev.cmd, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES);
      ck_assert_int_eq(g_bus.axis[ev.axis].node_id, k_nodes[k]);
    }
    /* data frames only the plant may send, carrying our node id */
    ck_assert_int_eq(wmr_odrv_encoder(k_nodes[k], 0.5, 0.25, &f), 0);
    wmr_odrv_event ev = feed(&f, REJ, WMR_ODRV_R_IMPERSONATION, k);
    ck_assert_int_eq(ev.encoder_request, 0);
    ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, k, &f), 0);
    feed(&f, REJ, WMR_ODRV_R_IMPERSONATION, k);
    f.len = 0; /* any length */
    feed(&f, REJ, WMR_ODRV_R_IMPERSONATION, k);
  }
  ck_assert_int_eq(g_bus.rej[WMR_ODRV_R_IMPERSONATION], 9);
  ck_assert_str_eq(wmr_odrv_reason_str(WMR_ODRV_R_IMPERSONATION), "impersonation");
  /* the event may be NULL: counted all the same */
  struct can_frame f;
  wmr_odrv_encoder_request(k_nodes[0], &f);
  long long acc = g_bus.accepted;
  wmr_odrv_handle(&g_bus, &f, NULL);
  ck_assert_int_eq(g_bus.accepted, acc + 1);
}
END_TEST

/* ------------------------------------------------------------------ axis state machine */

static void expect_axis(int k, uint32_t state, uint32_t err, double eff, int line) {
  ck_assert_msg(g_bus.axis[k].axis_state == state && g_bus.axis[k].axis_error == err,
                "line %d: axis %d state %u error 0x%X, want %u 0x%X", line, k,
                (unsigned)g_bus.axis[k].axis_state, (unsigned)g_bus.axis[k].axis_error,
                (unsigned)state, (unsigned)err);
  double got = wmr_odrv_effective_torque(&g_bus, k);
  ck_assert_msg(got == eff, "line %d: effective torque %g, want %g", line, got, eff);
  struct can_frame hb;
  uint32_t herr;
  uint8_t hst;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, k, &hb), 0);
  ck_assert_int_eq(wmr_odrv_parse_heartbeat(&hb, NULL, &herr, &hst), 0);
  ck_assert_uint_eq(herr, err);
  ck_assert_uint_eq(hst, state);
}
#define EXPECT(k, st, err, eff) expect_axis(k, st, err, eff, __LINE__)
#define IDLE WMR_ODRV_STATE_IDLE
#define CLOSED WMR_ODRV_STATE_CLOSED_LOOP_CONTROL
#define ESTOP_BIT WMR_ODRV_ERR_ESTOP_REQUESTED

START_TEST(effective_torque_and_estop_latch) {
  EXPECT(0, IDLE, 0, 0.0);
  torque(0, 1.5f, 4, ACC, WMR_ODRV_R_NONE); /* stored while IDLE, not applied */
  ck_assert_uint_eq(f2u(g_bus.axis[0].torque_setpoint), f2u(1.5f));
  EXPECT(0, IDLE, 0, 0.0);
  axis_state(0, CLOSED, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, CLOSED, 0, 1.5);
  EXPECT(1, IDLE, 0, 0.0); /* per axis */
  torque(0, -0.5f, 8, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, CLOSED, 0, -0.5);
  axis_state(0, IDLE, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, IDLE, 0, 0.0);
  axis_state(0, CLOSED, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, CLOSED, 0, -0.5);

  /* Estop: latched, IDLE, setpoint zeroed */
  struct can_frame f;
  wmr_odrv_cmd_estop(k_nodes[0], &f);
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  EXPECT(0, IDLE, ESTOP_BIT, 0.0);
  ck_assert_uint_eq(f2u(g_bus.axis[0].torque_setpoint), 0);
  f.len = 8; /* any DLC */
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  EXPECT(0, IDLE, ESTOP_BIT, 0.0);
  torque(0, 1.0f, 4, ACC, WMR_ODRV_R_NONE); /* accepted and stored ... */
  axis_state(0, CLOSED, ACC, WMR_ODRV_R_NONE); /* ... but the axis refuses to arm */
  EXPECT(0, IDLE, ESTOP_BIT, 0.0);
  torque(0, 1.25f, 4, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, IDLE, ESTOP_BIT, 0.0);

  /* Clear_Errors: error gone, still IDLE until Set_Axis_State 8 */
  wmr_odrv_cmd_clear_errors(k_nodes[0], &f);
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  EXPECT(0, IDLE, 0, 0.0);
  axis_state(0, CLOSED, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, CLOSED, 0, 1.25);
  /* Clear_Errors in closed loop with nothing latched changes nothing; DLC 0 and 8 both fine */
  f.len = 0;
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  f.len = 8;
  f.data[0] = 1; /* Identify */
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  EXPECT(0, CLOSED, 0, 1.25);

  /* a fault from outside the bus (the rig's watchdog) behaves like an Estop */
  ck_assert_int_eq(wmr_odrv_disarm(&g_bus, 0, WMR_ODRV_ERR_WATCHDOG_TIMER_EXPIRED), 0);
  EXPECT(0, IDLE, WMR_ODRV_ERR_WATCHDOG_TIMER_EXPIRED, 0.0);
  wmr_odrv_cmd_estop(k_nodes[0], &f);
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  EXPECT(0, IDLE, WMR_ODRV_ERR_WATCHDOG_TIMER_EXPIRED | ESTOP_BIT, 0.0);
  wmr_odrv_cmd_clear_errors(k_nodes[0], &f);
  feed(&f, ACC, WMR_ODRV_R_NONE, 0);
  torque(0, 0.125f, 4, ACC, WMR_ODRV_R_NONE);
  axis_state(0, CLOSED, ACC, WMR_ODRV_R_NONE);
  EXPECT(0, CLOSED, 0, 0.125);
  ck_assert_int_eq(wmr_odrv_disarm(&g_bus, 0, 0), -1);
  ck_assert_int_eq(wmr_odrv_disarm(&g_bus, 3, ESTOP_BIT), -1);
  ck_assert_int_eq(wmr_odrv_disarm(&g_bus, -1, ESTOP_BIT), -1);
  EXPECT(0, CLOSED, 0, 0.125);

  /* a rejected frame changes nothing */
  torque(0, NAN, 4, REJ, WMR_ODRV_R_NONFINITE);
  axis_state(0, 3, REJ, WMR_ODRV_R_STATE);
  EXPECT(0, CLOSED, 0, 0.125);
  /* effective torque of a bad axis index */
  ck_assert(wmr_odrv_effective_torque(&g_bus, 3) == 0.0);
  ck_assert(wmr_odrv_effective_torque(&g_bus, -1) == 0.0);
}
END_TEST

START_TEST(counters_add_up) {
  struct can_frame f;
  int n_acc = 0, n_rej = 0, n_ign = 0;
  wmr_odrv_cmd_sync(&f), wmr_odrv_handle(&g_bus, &f, NULL), n_acc++;
  wmr_odrv_cmd_torque(3, 1.0f, 4, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_acc++;
  wmr_odrv_cmd_torque(3, 9.0f, 4, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  wmr_odrv_cmd_torque(3, NAN, 4, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  f.len = 2, wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  wmr_odrv_cmd_axis_state(17, 5, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  wmr_odrv_cmd_axis_state(17, 8, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_acc++;
  wmr_odrv_encoder(63, 0, 0, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  f = mk(63 << 5 | 0x0C, 8, NULL), wmr_odrv_handle(&g_bus, &f, NULL), n_rej++;
  wmr_odrv_cmd_estop(20, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_ign++;
  f = mk(CAN_ERR_FLAG, 8, NULL), wmr_odrv_handle(&g_bus, &f, NULL), n_ign++;
  f = mk(CAN_EFF_FLAG | 0x1ABCDEF, 8, NULL), wmr_odrv_handle(&g_bus, &f, NULL), n_ign++;
  wmr_odrv_encoder_request(63, &f), wmr_odrv_handle(&g_bus, &f, NULL), n_acc++;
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
  /* every reason has its own text */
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
  ck_assert_int_eq(wmr_odrv_bus_init(&b, NULL, 1.0), 0);
  for (int k = 0; k < 3; k++) {
    ck_assert_int_eq(b.axis[k].node_id, k);
    ck_assert_uint_eq(b.axis[k].axis_state, WMR_ODRV_STATE_IDLE);
    ck_assert_uint_eq(b.axis[k].axis_error, 0);
    ck_assert_int_eq(b.axis[k].torque_updates, 0);
  }
  ck_assert_int_eq(b.rx, 0);
  const int bad[][3] = {{-1, 1, 2}, {0, 64, 2}, {0, 1, 1000}, {1, 1, 2}, {0, 2, 0}, {5, 6, 5}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    b.rx = 7;
    ck_assert_int_eq(wmr_odrv_bus_init(&b, bad[i], 1.0), -1);
    ck_assert_int_eq(b.rx, 0); /* zeroed */
  }
  const int ok[3] = {63, 0, 32};
  ck_assert_int_eq(wmr_odrv_bus_init(&b, ok, 1.0), 0);
  const double badlim[] = {0.0, -1.0, -0.0, NAN, INFINITY, -INFINITY};
  for (size_t i = 0; i < sizeof badlim / sizeof badlim[0]; i++)
    ck_assert_int_eq(wmr_odrv_bus_init(&b, ok, badlim[i]), -1);
  ck_assert_int_eq(wmr_odrv_bus_init(&b, ok, DBL_MIN), 0);
}
END_TEST

START_TEST(builder_argument_checks) {
  struct can_frame f, keep;
  memset(&keep, 0xA5, sizeof keep);
  f = keep;
  ck_assert_int_eq(wmr_odrv_cmd_torque(64, 1.0f, 4, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(-1, 1.0f, 4, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(0, 1.0f, 3, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_torque(0, 1.0f, 9, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_axis_state(64, 8, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_estop(-1, &f), -1);
  ck_assert_int_eq(wmr_odrv_cmd_clear_errors(64, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder_request(64, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(64, 0, 0, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(0, NAN, 0, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(0, 0, INFINITY, &f), -1);
  ck_assert_int_eq(wmr_odrv_encoder(0, 1e39, 0, &f), -1); /* overflows float32 */
  ck_assert_int_eq(wmr_odrv_encoder(0, 0, -1e39, &f), -1);
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 3, &f), -1);
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, -1, &f), -1);
  ck_assert_mem_eq(&f, &keep, sizeof f); /* untouched */
  ck_assert_int_eq(wmr_odrv_encoder(0, (double)FLT_MAX, -(double)FLT_MAX, &f), 0);
  ck_assert_int_eq(wmr_odrv_cmd_torque(63, 1.0f, 8, &f), 0);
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
  /* the line plus a newline, as in a file */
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
  f = mk(CAN_EFF_FLAG | 0x1ABCDEF0, 3, (const uint8_t[]){0xDE, 0xAD, 0x01});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 1ABCDEF0#DEAD01");
  f = mk(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x00000123, 2, NULL);
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 00000123#R2");
  f = mk(CAN_ERR_FLAG | 0x004, 8, (const uint8_t[]){0, 4, 0, 0, 0, 0, 0, 0});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 20000004#0004000000000000");
  f = mk(0x7FF, 0, NULL);
  log_roundtrip(&f, 7, 7, "fifteen_chars15", "(0000000007.000007) fifteen_chars15 7FF#");
  /* every DLC */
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
  /* accepted variants that can-utils writes or reads */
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
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 7FF#", &s, &u, ifc, 16, &f), 0); /* the largest */
  ck_assert_uint_eq(f.can_id, 0x7FF);

  const char *bad[] = {
      "",
      "\n",
      "vcan0 00E#0000803F",                          /* no time stamp */
      "(1700000000.123456)vcan0 00E#0000803F",       /* no space */
      "(1700000000.123456) vcan0  00E#0000803F",     /* two spaces */
      "(1700000000.12345) vcan0 00E#0000803F",       /* 5-digit usec */
      "(1700000000.1234567) vcan0 00E#0000803F",     /* 7-digit usec */
      "(1700000000) vcan0 00E#0000803F",             /* no usec */
      "(.123456) vcan0 00E#0000803F",                /* no sec */
      "(-1.123456) vcan0 00E#0000803F",              /* negative */
      "(1234567890123456789.000000) vcan0 00E#",     /* sec overflows */
      "(1700000000.123456 vcan0 00E#0000803F",       /* no ')' */
      "(1700000000.123456) 00E#0000803F",            /* no iface */
      "(1700000000.123456) sixteen_chars_16 00E#00", /* iface too long */
      "(1700000000.123456) vcan0 00E0000803F",       /* no '#' */
      "(1700000000.123456) vcan0 0E#0000803F",       /* 2-digit id */
      "(1700000000.123456) vcan0 000E#0000803F",     /* 4-digit id */
      "(1700000000.123456) vcan0 800#00",            /* standard id above 0x7FF */
      "(1700000000.123456) vcan0 FFF#R",             /* standard id above 0x7FF, RTR */
      "(1700000000.123456) vcan0 00000000E#00",      /* 9-digit id */
      "(1700000000.123456) vcan0 80000001#00",       /* EFF flag bit in the 8 digits */
      "(1700000000.123456) vcan0 40000001#00",       /* RTR flag bit in the 8 digits */
      "(1700000000.123456) vcan0 G0E#0000803F",      /* not hex */
      "(1700000000.123456) vcan0 00E#0000803",       /* odd number of digits */
      "(1700000000.123456) vcan0 00E#0000803G",      /* not hex */
      "(1700000000.123456) vcan0 00E#000102030405060708", /* 9 bytes */
      "(1700000000.123456) vcan0 00E##10000803F",    /* CAN FD */
      "(1700000000.123456) vcan0 00E#00.",           /* dangling separator */
      "(1700000000.123456) vcan0 00E#.00",           /* leading separator */
      "(1700000000.123456) vcan0 00E#00..01",        /* double separator */
      "(1700000000.123456) vcan0 029#R9",            /* RTR DLC > 8 */
      "(1700000000.123456) vcan0 029#R88",           /* trailing junk */
      "(1700000000.123456) vcan0 20000004#R",        /* RTR error frame */
      "(1700000000.123456) vcan0 00E#0000803F T",    /* trailing field */
      "(1700000000.123456) vcan0 00E#0000803F ",     /* trailing space */
      "(1700000000.123456) vcan0 00E#0000803F\n\n",  /* two lines */
      "(1700000000.123456) vcan0 123#0102030405060708_9", /* len8_dlc not supported */
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ck_assert_msg(wmr_can_log_parse(bad[i], &s, &u, ifc, 16, &f) == -1, "accepted '%s'", bad[i]);
  }
  /* iface must fit the caller's buffer with its NUL */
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
  f = mk(0x800, 0, NULL); /* standard id out of range */
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(CAN_ERR_FLAG | CAN_RTR_FLAG | 1, 8, NULL);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(0x123, 1, (const uint8_t[]){0xAB});
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), 32);
  ck_assert_str_eq(buf, "(0000000000.000000) vcan0 123#AB");
}
END_TEST

Suite *odrive_can_suite(void) {
  Suite *su = suite_create("odrive_can");
  TCase *tc = tcase_create("codec");
  tcase_add_checked_fixture(tc, setup, NULL);
  tcase_add_test(tc, le_byte_order_known_values);
  tcase_add_test(tc, roundtrip_bit_exact);
  tcase_add_test(tc, parsers_reject_other_frames);
  tcase_add_test(tc, torque_dlc_4_to_8_accepted_3_rejected);
  tcase_add_test(tc, non_finite_rejected);
  tcase_add_test(tc, out_of_range_rejected_never_clamped);
  tcase_add_test(tc, unknown_and_unsupported);
  tcase_add_test(tc, ignored_frames);
  tcase_add_test(tc, sync_flagged);
  tcase_add_test(tc, encoder_request_and_impersonation);
  tcase_add_test(tc, effective_torque_and_estop_latch);
  tcase_add_test(tc, counters_add_up);
  tcase_add_test(tc, bus_init_checks);
  tcase_add_test(tc, builder_argument_checks);
  tcase_add_test(tc, log_format_parse_roundtrip);
  tcase_add_test(tc, log_parse_variants_and_malformed);
  tcase_add_test(tc, log_format_rejects);
  suite_add_tcase(su, tc);
  return su;
}
