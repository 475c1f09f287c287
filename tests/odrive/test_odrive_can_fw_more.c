/* The ODrive firmware rules of trajectories, the position filter, reboot, addressing and SDO. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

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

TCase *odrive_can_firmware_more_tcase(void) {
  TCase *tc = tcase_create("firmware_more");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, trap_traj_move);
  tcase_add_test(tc, pos_filter_converges);
  tcase_add_test(tc, reboot_restores_saved_config);
  tcase_add_test(tc, address_broadcast_and_assign);
  tcase_add_test(tc, sdo_read_write);
  return tc;
}
