/* Check suite: the emulated ODrive bus in the loop with the robot plant, in process. The bundled rig
 * scenario (rig/scenarios/rig_hills.toml: the robot at rest on the hills) runs at 1 kHz; each
 * period the bus turns the plant's theta_1, theta_2, phi_3 estimates into the torques d.u
 * (wmr_odrv_update), then wmr_step. A host, as real host code would, talks to the bus only with
 * frames: wmr_odrv_cmd_* builders through wmr_odrv_handle at 100 Hz, and reads the encoder frames.
 * The bus runs with the rig's shipped tuned configuration (rig/odrive/plant_tuned.json, loaded as
 * the rig loads --odrive-config), which these tests check too; the firmware's stock defaults have
 * tests of their own (tests/odrive/test_odrive_can.c). Run from the repository root (as make test does). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "odrive_can.h"
#include "odrive_config.h"
#include "scenario.h"
#include "setup.h"
#include "wmr.h"

#define SCENARIO "rig/scenarios/rig_hills.toml"
#define TUNED "rig/odrive/plant_tuned.json"
#define TWO_PI 6.283185307179586476925286766559

static wmr_scn g_scn;   /* ~50 kB: off the stack */
static wmr_setup g_su;

static const int k_joint[WMR_ODRV_NAXES] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};

static void load(void) {
  char err[1024] = "";
  ck_assert_msg(wmr_scn_load(&g_scn, SCENARIO, err, sizeof err) == 0, "%s", err);
  ck_assert_msg(wmr_setup_from_scenario(&g_scn, &g_su, err, sizeof err) == 0, "%s", err);
  ck_assert(fabs(g_su.model.dt - 0.001) < 1e-15); /* 1 kHz */
}

static void unload(void) {
  wmr_setup_free(&g_su);
  wmr_scn_free(&g_scn);
}

/* the bus at clock now with the shipped tuned configuration over the defaults (protocol 0.6) */
static void init_tuned(wmr_odrv_bus *b, double now) {
  wmr_odrv_config c;
  char err[512] = "";
  int ignored = -1;
  wmr_odrv_config_default(&c);
  ck_assert_msg(wmr_odrv_config_load(TUNED, &c, &ignored, err, sizeof err) == 0, "%s", err);
  ck_assert_int_eq(ignored, 0); /* every key of the shipped file is one the emulation uses */
  for (int k = 0; k < WMR_ODRV_NAXES; k++) { /* the tuned gains and limits the file sets */
    const wmr_odrv_axis_config *a = &c.axis[k];
    ck_assert_int_eq(a->node_id, k);
    ck_assert(a->pos_gain == 10.0f && a->vel_gain == 80.0f && a->vel_integrator_gain == 800.0f);
    ck_assert(a->vel_limit == 10.0f && a->vel_ramp_rate == 0.5f && a->torque_ramp_rate == 10.0f);
  }
  ck_assert_int_eq(wmr_odrv_bus_init(b, &c, now), 0);
}

/* the host's side: a frame it sends must be accepted */
static void send(wmr_odrv_bus *b, double now, const struct can_frame *f) {
  wmr_odrv_event ev;
  wmr_odrv_handle(b, now, f, &ev);
  ck_assert_msg(ev.result == WMR_ODRV_ACCEPTED, "id 0x%X: %s", (unsigned)f->can_id, wmr_odrv_reason_str(ev.reason));
}

/* one plant period with the bus in the loop */
static void period(wmr_odrv_bus *b, wmr_data *d) {
  double q[3], qd[3], tau[3];
  for (int k = 0; k < 3; k++) {
    q[k] = d->q[k_joint[k]];
    qd[k] = d->qd[k_joint[k]];
  }
  ck_assert_int_eq(wmr_odrv_update(b, d->t, g_su.model.dt, q, qd, tau), 0);
  for (int k = 0; k < 3; k++) d->u[k] = tau[k];
  wmr_status st = wmr_step(&g_su.model, d);
  ck_assert_msg(st == WMR_OK, "plant stopped at t = %g: %s", d->t, wmr_status_name(st));
}

/* what the host reads from axis k's encoder frame */
static void encoder(const wmr_odrv_bus *b, int k, float *pos, float *vel) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_encoder(b, k, &f), 0);
  ck_assert_int_eq(wmr_odrv_parse_encoder(&f, NULL, pos, vel), 0);
}

/* Velocity control on both drive wheels at 0.265 rev/s (0.5 m/s on 0.3 m wheels), position
   control holding the steering where it was armed, over the hills for 8 s, the tuned gains. */
START_TEST(velocity_and_steering_hold_on_hills) {
  load();
  wmr_data d = g_su.data0;
  wmr_odrv_bus bus;
  init_tuned(&bus, d.t);
  const float v_cmd = 0.265f;
  struct can_frame f;
  /* the first period in IDLE: the bus has the estimates (as the host has the encoder frames) */
  period(&bus, &d);
  float steer0, v0;
  encoder(&bus, 2, &steer0, &v0);
  wmr_odrv_cmd_controller_mode(0, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH, &f);
  send(&bus, d.t, &f);
  wmr_odrv_cmd_controller_mode(1, WMR_ODRV_CONTROL_VELOCITY, WMR_ODRV_INPUT_PASSTHROUGH, &f);
  send(&bus, d.t, &f);
  wmr_odrv_cmd_controller_mode(2, WMR_ODRV_CONTROL_POSITION, WMR_ODRV_INPUT_PASSTHROUGH, &f);
  send(&bus, d.t, &f);
  for (int k = 0; k < 3; k++) {
    wmr_odrv_cmd_axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    send(&bus, d.t, &f);
  }
  double t_in = -1, worst_v = 0, worst_steer = 0, max_v = 0;
  const double t_end = 8.0;
  while (d.t < t_end - 1e-9) {
    if (d.step % 10 == 0) { /* the host at 100 Hz */
      for (int k = 0; k < 2; k++) {
        wmr_odrv_cmd_input_vel(k, v_cmd, 0.0f, &f);
        send(&bus, d.t, &f);
      }
      wmr_odrv_cmd_input_pos(2, steer0, 0.0f, 0.0f, &f);
      send(&bus, d.t, &f);
    }
    period(&bus, &d);
    float p[3], v[3];
    for (int k = 0; k < 3; k++) encoder(&bus, k, &p[k], &v[k]);
    double ev = fmax(fabs(v[0] - v_cmd), fabs(v[1] - v_cmd)) / v_cmd;
    if (ev > 0.01) t_in = -1;
    else if (t_in < 0) t_in = d.t;
    if (d.t >= 3.0 && ev > worst_v) worst_v = ev;
    double es = fabs(p[2] - steer0) * TWO_PI; /* [rad] */
    if (es > worst_steer) worst_steer = es;
    if (fabs(v[0]) > max_v) max_v = fabs(v[0]);
    if (fabs(v[1]) > max_v) max_v = fabs(v[1]);
  }
  for (int k = 0; k < 3; k++) {
    ck_assert_uint_eq(bus.axis[k].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
    ck_assert_uint_eq(bus.axis[k].faults, 0);
  }
  float pe, ve;
  encoder(&bus, 2, &pe, &ve);
  printf("odrive_plant: both wheels within 1 %% of %.3f rev/s from t = %.3f s on (worst after 3 s %.3f %%), "
         "peak %.3f rev/s; steering held within %.2e rad (final %.2e rad); platform at (%.2f, %.2f) m\n",
         v_cmd, t_in, 100 * worst_v, max_v, worst_steer, fabs(pe - steer0) * TWO_PI, d.q[WMR_ROBOT_XC],
         d.q[WMR_ROBOT_YC]);
  fflush(stdout);
  /* measured: within 1 % from 0.91 s on, 0.70 % worst after 3 s; steering within 6.4e-4 rad */
  ck_assert_msg(t_in > 0 && t_in < 1.5, "speed within 1 %% only from t = %g s", t_in);
  ck_assert_msg(worst_v < 0.01, "speed error %g %% after 3 s", 100 * worst_v);
  ck_assert_msg(worst_steer < 2e-3, "steering moved %g rad", worst_steer);
  ck_assert_msg(fabs(pe - steer0) * TWO_PI < 5e-4, "steering error %g rad at the end", fabs(pe - steer0) * TWO_PI);
  ck_assert(d.q[WMR_ROBOT_YC] > g_su.data0.q[WMR_ROBOT_YC] + 3.0); /* it drove forward (+y) ~4 m */
  unload();
}
END_TEST

/* Torque control with the tuned configuration on the same plant: the applied torque is the
   command. */
START_TEST(torque_mode_passes_commands_unchanged) {
  load();
  wmr_data d = g_su.data0;
  wmr_odrv_bus bus;
  init_tuned(&bus, d.t);
  struct can_frame f;
  for (int k = 0; k < 3; k++) { /* the host sets the mode it uses (the file need not) */
    wmr_odrv_cmd_controller_mode(k, WMR_ODRV_CONTROL_TORQUE, WMR_ODRV_INPUT_PASSTHROUGH, &f);
    send(&bus, d.t, &f);
    wmr_odrv_cmd_axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    send(&bus, d.t, &f);
  }
  const float cmd[3] = {1.5f, 1.2f, 0.0f}; /* motor frame: forward, a slight right turn */
  while (d.t < 2.0 - 1e-9) {
    for (int k = 0; k < 3; k++) {
      wmr_odrv_cmd_torque(k, cmd[k], 8, &f);
      send(&bus, d.t, &f);
    }
    period(&bus, &d);
    for (int k = 0; k < 3; k++) ck_assert(d.u[k] == bus.axis[k].dir * (double)cmd[k]);
  }
  ck_assert(d.q[WMR_ROBOT_YC] > g_su.data0.q[WMR_ROBOT_YC]);
  unload();
}
END_TEST

/* The firmware's stock gains (pos_gain 20, vel_gain 1/6, vel_integrator_gain 1/3) on this plant:
   position control holding where it armed does not hold. With the steering's J = 1.5 N m/(rev/s^2)
   the loop J s^3 + kv s^2 + (kv kp + ki) s + ki kp = 1.5 s^3 + 0.167 s^2 + 3.67 s + 6.67 fails
   Routh's test (0.167 x 3.67 = 0.61 < 1.5 x 6.67 = 10), and so do the drive wheels' (J = 5.5): the
   axes oscillate with a growing amplitude, as a real ODrive with these gains on this load would.
   docs/can.md says so; the shipped rig/odrive/plant_tuned.json is the remedy. */
START_TEST(stock_gains_do_not_hold) {
  load();
  wmr_data d = g_su.data0;
  wmr_odrv_bus bus;
  ck_assert_int_eq(wmr_odrv_bus_init(&bus, NULL, d.t), 0); /* stock: position control */
  period(&bus, &d);
  struct can_frame f;
  for (int k = 0; k < 3; k++) {
    wmr_odrv_cmd_axis_state(k, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL, &f);
    send(&bus, d.t, &f);
  }
  double early = 0, late = 0; /* the steering's largest |velocity| in 1-4 s and 6-9 s */
  for (int i = 0; i < 9000; i++) {
    period(&bus, &d);
    double v = fabs(bus.axis[2].vel_rev_s);
    if (d.t >= 1 && d.t < 4 && v > early) early = v;
    if (d.t >= 6 && v > late) late = v;
    ck_assert_uint_eq(bus.axis[2].axis_state, WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
  }
  printf("odrive_plant: stock gains: steering |vel| peaks %.3f rev/s in 1-4 s, %.3f rev/s in 6-9 s\n", early, late);
  ck_assert_msg(late > 3 * early, "the steering's oscillation did not grow: %.3f then %.3f rev/s", early, late);
  unload();
}
END_TEST

Suite *odrive_plant_suite(void) {
  Suite *su = suite_create("odrive_plant");
  TCase *tc = tcase_create("hills");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, velocity_and_steering_hold_on_hills);
  tcase_add_test(tc, torque_mode_passes_commands_unchanged);
  tcase_add_test(tc, stock_gains_do_not_hold);
  suite_add_tcase(su, tc);
  return su;
}
