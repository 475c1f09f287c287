/* The ODrive emulation's bus set-up checks and the argument checks of its functions. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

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

TCase *odrive_can_setup_tcase(void) {
  TCase *tc = tcase_create("setup");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, bus_init_checks);
  tcase_add_test(tc, argument_checks);
  return tc;
}
