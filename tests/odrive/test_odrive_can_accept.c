/* What the ODrive emulation accepts, rejects and ignores, frame by frame, and the counters of each. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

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

/* mode_limit_gain_frames' Set_Controller_Mode part, on axis 1 (node 17) whose configuration is c */
static void controller_mode_frames(const wmr_odrv_axis_config *c) {
  struct can_frame f;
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
}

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

  controller_mode_frames(c);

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

TCase *odrive_can_accept_tcase(void) {
  TCase *tc = tcase_create("accept");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, torque_dlc_and_range);
  tcase_add_test(tc, input_vel_and_pos_frames);
  tcase_add_test(tc, mode_limit_gain_frames);
  tcase_add_test(tc, unknown_per_version);
  tcase_add_test(tc, ignored_frames);
  tcase_add_test(tc, sync_flagged);
  tcase_add_test(tc, counters_add_up);
  return tc;
}
