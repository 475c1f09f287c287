/* The ODrive firmware rules (0.5.6 / 0.6.10) of defaults, watchdog, calibration, limits, states, re-arm. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

/* ------------------------------------------------------------------ firmware rules (0.5.6 / 0.6.10) */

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

TCase *odrive_can_firmware_tcase(void) {
  TCase *tc = tcase_create("firmware");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, stock_defaults_both_versions);
  tcase_add_test(tc, watchdog_fed_by_any_frame_trips_in_idle);
  tcase_add_test(tc, full_calibration_sequence);
  tcase_add_test(tc, torque_over_limit_clamped);
  tcase_add_test(tc, invalid_state_per_version);
  tcase_add_test(tc, rearm_in_closed_loop_resets);
  return tc;
}
