/* Check suite for the ODrive emulation (rig/odrive/odrive_can.c and its odrive_rx.c, odrive_tx.c,
   odrive_keys.c; rig/odrive/odrive_ctrl.c), in test_odrive_can*.c sharing test_odrive_can.h; this
   file: the frames of both protocol versions byte by byte, and the suite. */
#include "test_odrive_can.h"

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

Suite *odrive_can_suite(void) {
  Suite *su = suite_create("odrive_can");
  TCase *tc = tcase_create("codec");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, client_frames_byte_by_byte);
  tcase_add_test(tc, heartbeat_layouts);
  tcase_add_test(tc, every_fault_in_next_heartbeat);
  tcase_add_test(tc, roundtrip_bit_exact);
  tcase_add_test(tc, parsers_reject_other_frames);
  suite_add_tcase(su, tc);
  suite_add_tcase(su, odrive_can_accept_tcase());
  suite_add_tcase(su, odrive_can_requests_tcase());
  suite_add_tcase(su, odrive_can_axis_tcase());
  suite_add_tcase(su, odrive_can_controller_tcase());
  suite_add_tcase(su, odrive_can_setup_tcase());
  suite_add_tcase(su, odrive_can_firmware_tcase());
  suite_add_tcase(su, odrive_can_firmware_more_tcase());
  suite_add_tcase(su, odrive_can_log_tcase());
  return su;
}
