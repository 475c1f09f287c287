/* The ODrive emulation's axis state machine: watchdog, Estop, calibration, plant fault, directions. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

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

/* calibration_states' single tasks, on axis 0 */
static void single_calibrations(void) {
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
}

START_TEST(calibration_states) {
  double tau[3];
  single_calibrations();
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

TCase *odrive_can_axis_tcase(void) {
  TCase *tc = tcase_create("axis");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, stale_torque_watchdog);
  tcase_add_test(tc, estop_latch_and_recovery);
  tcase_add_test(tc, calibration_states);
  tcase_add_test(tc, plant_fault_permanent);
  tcase_add_test(tc, direction_per_axis);
  return tc;
}
