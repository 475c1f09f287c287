/* The ODrive emulation's answers to requests (RTR and DLC-0 frames) in both protocol versions. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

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

TCase *odrive_can_requests_tcase(void) {
  TCase *tc = tcase_create("requests");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, requests_per_version);
  tcase_add_test(tc, reply_contents);
  return tc;
}
