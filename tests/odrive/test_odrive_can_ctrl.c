/* The ODrive emulation's controller (velocity PI, position, torque, ramps) on a simple inertia. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

/* ------------------------------------------------------------------ the controller */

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

TCase *odrive_can_controller_tcase(void) {
  TCase *tc = tcase_create("controller");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, velocity_pi_converges);
  tcase_add_test(tc, position_holds_and_moves);
  tcase_add_test(tc, torque_mode_exact_and_limits);
  tcase_add_test(tc, vel_ramp_and_integrator);
  return tc;
}
