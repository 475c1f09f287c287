// The input hold (wmr_model.input_hold): the paper's ramp tau_3 = -0.001 t is first order under
// the zero-order hold and keeps RK4's fourth order under the first-order hold; constant inputs
// give the same bits under both; a bad hold or a non-finite u_end is refused before the solver.
#include <cmath>
#include <cstring>
#include <initializer_list>

#include "wmr.h"
#include <check.h>

namespace {

void hills(wmr_terrain *t) {
  const wmr_sine_term s[2] = {{0.10, 0.7, 0.4, 0.3}, {0.06, -0.5, 0.9, 1.2}};
  ck_assert_int_eq(wmr_terrain_sines(t, 2.0, 2, s, 0, nullptr), WMR_OK);
}

// The paper's torques (section 4.1): the steering torque is a ramp.
void paper_tau(double t, double *u) {
  u[WMR_GEN_ROBOT_U_TAU_1] = -0.35;
  u[WMR_GEN_ROBOT_U_TAU_2] = -0.5;
  u[WMR_GEN_ROBOT_U_TAU_3] = -0.001 * t;
}

void start(const wmr_model *m, wmr_data *d) {
  double q[WMR_GEN_ROBOT_NQ], qd[WMR_GEN_ROBOT_NQ] = {};
  ck_assert_int_eq(wmr_robot_place(m, 4.5, 1.8, 0.0, nullptr, q), WMR_OK);
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  const int given[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
}

// q at t = T from rest at (4.5, 1.8) on the hills, the inputs sampled as a runner samples them:
// u at the step's start d->t, u_end at its end (step + 1) dt.
void run(const wmr_terrain *tr, double dt, int hold, double T, double *q) {
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, tr, nullptr), WMR_OK);
  m.dt = dt;
  m.input_hold = hold;
  ck_assert_int_eq(wmr_model_check(&m), WMR_OK);
  wmr_data d;
  start(&m, &d);
  const long n = std::lround(T / dt);
  for (long i = 0; i < n; i++) {
    paper_tau(d.t, d.u);
    paper_tau((double)(d.step + 1) * dt, d.u_end);
    ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
  }
  std::memcpy(q, d.q, sizeof d.q[0] * WMR_GEN_ROBOT_NQ);
}

double max_diff(const double *a, const double *b) {
  double e = 0.0;
  for (int i = 0; i < WMR_GEN_ROBOT_NQ; i++) e = std::fmax(e, std::fabs(a[i] - b[i]));
  return e;
}

}  // namespace

// Error at T = 1 s against a reference at dt = 0.25 ms (first-order hold), at dt = 8, 4, 2 ms:
// halving dt divides it by 2 under the zero-order hold and by 16 under the first-order hold.
// (Measured: 8.4e-6, 4.2e-6, 2.1e-6 and 2.2e-10, 1.4e-11, 8.9e-13.)
START_TEST(test_ramp_order) {
  wmr_terrain tr;
  hills(&tr);
  const double T = 1.0;
  double ref[WMR_GEN_ROBOT_NQ], q[WMR_GEN_ROBOT_NQ];
  run(&tr, 0.00025, WMR_HOLD_LINEAR, T, ref);
  double err[2][3];
  for (int hold : {WMR_HOLD_ZERO, WMR_HOLD_LINEAR}) {
    int k = 0;
    for (double dt : {0.008, 0.004, 0.002}) {
      run(&tr, dt, hold, T, q);
      err[hold][k++] = max_diff(q, ref);
    }
  }
  for (int k = 0; k < 2; k++) {
    const double o0 = std::log2(err[WMR_HOLD_ZERO][k] / err[WMR_HOLD_ZERO][k + 1]);
    const double o1 = std::log2(err[WMR_HOLD_LINEAR][k] / err[WMR_HOLD_LINEAR][k + 1]);
    ck_assert_msg(o0 > 0.9 && o0 < 1.1, "zero-order hold: order %.3f (errors %g, %g)", o0, err[0][k], err[0][k + 1]);
    ck_assert_msg(o1 > 3.7 && o1 < 4.3, "first-order hold: order %.3f (errors %g, %g)", o1, err[1][k], err[1][k + 1]);
  }
  // the hold, not the integrator, is the zero-order hold's error: 1000 x apart at 2 ms
  ck_assert_msg(err[WMR_HOLD_ZERO][2] > 1000.0 * err[WMR_HOLD_LINEAR][2], "errors at 2 ms: %g (zero), %g (linear)",
                err[WMR_HOLD_ZERO][2], err[WMR_HOLD_LINEAR][2]);
}
END_TEST

// Constant inputs: the first-order hold's midpoint (u + u_end) / 2 is u itself, so a run under
// either hold has the same bits.
START_TEST(test_constant_inputs_same_bits) {
  wmr_terrain tr;
  hills(&tr);
  wmr_model m0, m1;
  ck_assert_int_eq(wmr_model_robot(&m0, &tr, nullptr), WMR_OK);
  m1 = m0;
  m1.input_hold = WMR_HOLD_LINEAR;
  wmr_data a, b;
  start(&m0, &a);
  b = a;
  for (int i = 0; i < 300; i++) {
    paper_tau(0.0, a.u);
    paper_tau(0.0, b.u);
    paper_tau(0.0, b.u_end);
    ck_assert_int_eq(wmr_step(&m0, &a), WMR_OK);
    ck_assert_int_eq(wmr_step(&m1, &b), WMR_OK);
  }
  ck_assert(std::memcmp(a.q, b.q, sizeof a.q) == 0 && std::memcmp(a.qd, b.qd, sizeof a.qd) == 0);
  ck_assert(a.work == b.work && a.energy == b.energy);
  ck_assert_double_gt(std::fabs(a.work), 1e-4);  // the torques acted: the comparison is not vacuous
}
END_TEST

START_TEST(test_bad_hold_refused) {
  wmr_terrain tr;
  hills(&tr);
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, &tr, nullptr), WMR_OK);
  ck_assert_int_eq(m.input_hold, WMR_HOLD_ZERO);  // the default: commands held over the step
  wmr_data d;
  start(&m, &d);
  m.input_hold = 2;
  ck_assert_int_eq(wmr_model_check(&m), WMR_ERR_ARG);
  // under the zero-order hold u_end is not read; under the first-order hold a NaN there is refused,
  // counted, and the state is kept
  m.input_hold = WMR_HOLD_ZERO;
  paper_tau(0.0, d.u);
  d.u_end[0] = NAN;
  ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
  m.input_hold = WMR_HOLD_LINEAR;
  const wmr_data before = d;
  ck_assert_int_eq(wmr_step(&m, &d), WMR_ERR_NONFINITE);
  ck_assert(std::memcmp(d.q, before.q, sizeof d.q) == 0 && d.step == before.step);
  ck_assert_int_eq(d.nfault, before.nfault + 1);
  d.u_end[0] = d.u[0];
  ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);  // a refused input does not halt the plant
}
END_TEST

extern "C" Suite *hold_suite(void) {
  Suite *s = suite_create("hold");
  TCase *tc = tcase_create("hold");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_ramp_order);
  tcase_add_test(tc, test_constant_inputs_same_bits);
  tcase_add_test(tc, test_bad_hold_refused);
  suite_add_tcase(s, tc);
  return s;
}
