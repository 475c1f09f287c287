// The fixed-step solver on the single wheel: no heap after init (two independent proofs),
// determinism, constraint residuals at machine precision, fourth-order energy error, and the
// error paths (off-terrain, non-finite input, halting, bad arguments).
#include <cmath>
#include <cstring>

#include "model_wheel.hpp"
#include "solver.hpp"
#include "wmr.h"
#include "heap_guard.h"
// check.h after Eigen: its macros (fail, ...) collide with <iostream> internals
#include <check.h>

// malloc is counted by interposition (tests/heap_guard.c), except under ASan, which owns malloc
#if defined(__SANITIZE_ADDRESS__)
#define WMR_COUNT_MALLOC 0
#else
#define WMR_COUNT_MALLOC 1
#endif

namespace {

// A rolling terrain with curvature everywhere, so every jet component is exercised.
void hills(wmr_terrain *t) {
  const wmr_sine_term s[3] = {{0.12, 0.9, 0.3, 0.2}, {0.08, -0.4, 1.1, 1.0}, {0.05, 1.7, 0.6, -0.5}};
  const wmr_bump_term b[1] = {{0.1, 4.5, 0.0, 1.0}};
  ck_assert_int_eq(wmr_terrain_sines(t, 2.0, 3, s, 1, b), WMR_OK);
}

// The paper's section 2.2 initial conditions; u_g_dot, v_g_dot solved.
void start(const wmr_model *m, wmr_data *d, double vdot = 2.0) {
  const double q[5] = {1.5698, 1.5 * M_PI, 4.00103, 0.49346, -3.141545};
  const double qd[5] = {0.0, vdot, 0.0, 0.0, 0.0};
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  const int given[3] = {0, 1, 4};
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
}

// A wheel on the plane z = 0 at (u_w, 0) heading -pi, spinning at v_w_dot; u_g_dot, v_g_dot solved.
void start_flat(wmr_terrain *t, wmr_model *m, wmr_data *d, double u_w, double vdot) {
  ck_assert_int_eq(wmr_terrain_plane(t, 0.0, 0.0, 0.0), WMR_OK);
  ck_assert_int_eq(wmr_model_wheel(m, t, nullptr), WMR_OK);
  const double q[5] = {u_w, 1.5 * M_PI, 0.0, 0.0, -M_PI}, qd[5] = {0.0, vdot, 0.0, 0.0, 0.0};
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  const int given[3] = {0, 1, 4};
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
}

}  // namespace

START_TEST(test_consistent_rates) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  ck_assert_int_eq(wmr_model_wheel(&m, &t, nullptr), WMR_OK);
  wmr_data d;
  start(&m, &d);
  ck_assert_double_le(d.residual_velocity, 1e-14);
  ck_assert_double_le(d.slip_speed, 1e-14);
  // the given rates are untouched
  ck_assert_double_eq(d.qd[0], 0.0);
  ck_assert_double_eq(d.qd[1], 2.0);
  ck_assert_double_eq(d.qd[4], 0.0);
  // rolling speed ~ (r1 + r2) * v_w_dot for a nearly upright wheel
  double speed = std::hypot(d.qd[2], d.qd[3]);
  ck_assert_double_gt(speed, 0.5);
  ck_assert_double_lt(speed, 0.7);
  // Spinning about the contact normal moves no material point at the contact, so Psi's psi
  // column is zero and psi_dot can never be solved for: giving (u_w, v_w, u_g) rates is singular.
  const int bad[3] = {0, 1, 2};
  ck_assert_int_eq(wmr_consistent_rates(&m, &d, bad, 3), WMR_ERR_SINGULAR);
  const int dup[3] = {0, 0, 4};
  ck_assert_int_eq(wmr_consistent_rates(&m, &d, dup, 3), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_consistent_rates(&m, &d, dup, 2), WMR_ERR_ARG);
}
END_TEST

START_TEST(test_residuals_machine_precision) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  wmr_model_wheel(&m, &t, nullptr);
  wmr_data d;
  start(&m, &d);
  double e0 = d.energy, max_slip = 0, max_res = 0, max_de = 0;
  for (int i = 0; i < 3000; i++) {
    ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
    max_slip = std::fmax(max_slip, d.slip_speed);
    max_res = std::fmax(max_res, d.residual_velocity);
    max_de = std::fmax(max_de, std::fabs(d.energy - e0));
  }
  // After the projection the constraint holds to rounding: ~1e-16 relative to speeds ~1 m/s.
  ck_assert_double_le(max_slip, 1e-13);
  ck_assert_double_le(max_res, 1e-13);
  ck_assert_double_le(max_de / e0, 1e-9);
  // the normal component is identically zero, not merely small after projection
  ck_assert_double_le(std::fabs(d.slip[0][2]), 1e-13);
}
END_TEST

START_TEST(test_deterministic) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  wmr_model_wheel(&m, &t, nullptr);
  static wmr_data a, b;
  start(&m, &a);
  start(&m, &b);
  for (int i = 0; i < 2000; i++) {
    ck_assert_int_eq(wmr_step(&m, &a), WMR_OK);
    ck_assert_int_eq(wmr_step(&m, &b), WMR_OK);
  }
  ck_assert_int_eq(std::memcmp(&a, &b, sizeof a), 0);  // bit-identical, every field
}
END_TEST

#if WMR_COUNT_MALLOC
START_TEST(test_no_malloc_counted) {
  // Upright on a plane is an equilibrium: 100000 steps (100 s) of steady rolling and turning.
  wmr_terrain t;
  wmr_model m;
  wmr_data d;
  start_flat(&t, &m, &d, M_PI / 2, 2.0);
  wmr_test_heap_arm(1);
  int ok = 0;
  for (int i = 0; i < 100000; i++) ok += wmr_step(&m, &d) == WMR_OK;
  wmr_test_heap_arm(0);
  const long during = wmr_test_heap_count();
  // the counter itself works: a deliberate allocation is seen (read before Check's own
  // assertions, which may allocate)
  wmr_test_heap_arm(1);
  void *volatile p = std::malloc(16);
  wmr_test_heap_arm(0);
  const long seen = wmr_test_heap_count();
  std::free(p);
  ck_assert_int_eq(ok, 100000);
  ck_assert_int_eq(during, 0);
  ck_assert_int_eq(seen, 1);
}
END_TEST
#endif

START_TEST(test_no_malloc_eigen) {
  // Eigen asserts (aborts the forked test) if it tries to allocate while forbidden.
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  wmr_model_wheel(&m, &t, nullptr);
  wmr_data d;
  start(&m, &d);
  heap_guard_begin();
  int bad = 0;
  for (int i = 0; i < 1000; i++) bad += wmr::Solver<wmr::WheelModel>::step(&m, &d) != WMR_OK;
  bad += wmr::Solver<wmr::WheelModel>::forward(&m, &d) != WMR_OK;
  const long allocs = heap_guard_end();
  ck_assert_int_eq(bad, 0);
  ck_assert_msg(allocs == 0, "%ld heap allocations in 1000 steps", allocs);
}
END_TEST

// Energy error after T = 1 s for dt = h, h/2, h/4: RK4 => ratios near 2^4 = 16.
START_TEST(test_energy_fourth_order) {
  wmr_terrain t;
  hills(&t);
  double err[3];
  const double dts[3] = {8e-3, 4e-3, 2e-3};
  for (int k = 0; k < 3; k++) {
    wmr_model m;
    wmr_model_wheel(&m, &t, nullptr);
    m.dt = dts[k];
    wmr_data d;
    start(&m, &d, 3.0);
    double e0 = d.energy;
    int n = (int)std::lround(1.0 / m.dt);
    for (int i = 0; i < n; i++) ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
    err[k] = std::fabs(d.energy - e0);
  }
  double r1 = err[0] / err[1], r2 = err[1] / err[2];
  ck_assert_msg(err[2] > 1e-13, "error %g at the finest step is at rounding level: the test says nothing", err[2]);
  ck_assert_msg(r1 > 11.0 && r1 < 23.0 && r2 > 11.0 && r2 < 23.0, "energy error ratios %g, %g (errors %g %g %g)", r1, r2,
                err[0], err[1], err[2]);
}
END_TEST

START_TEST(test_off_terrain_keeps_last_state) {
  // a bounded plane: the wheel rolls off its edge
  wmr_terrain t;
  wmr_terrain_plane(&t, 0.0, 0.0, 0.0);
  t.ymin = 0.3;
  wmr_model m;
  wmr_model_wheel(&m, &t, nullptr);
  wmr_data d;
  start(&m, &d);  // rolls toward -y at 0.6 m/s: leaves y >= 0.3 after ~0.32 s
  wmr_data last;
  wmr_status s = WMR_OK;
  int i = 0;
  for (; i < 2000 && s == WMR_OK; i++) {
    last = d;
    s = wmr_step(&m, &d);
  }
  ck_assert_int_eq(s, WMR_ERR_OFF_TERRAIN);
  ck_assert_int_lt(i, 400);
  ck_assert_int_eq(d.status, WMR_ERR_OFF_TERRAIN);
  ck_assert_int_eq(std::memcmp(d.q, last.q, sizeof d.q), 0);  // state left as it was
  ck_assert_int_eq(std::memcmp(d.qd, last.qd, sizeof d.qd), 0);
  ck_assert_double_ge(d.q[3], 0.3);
  ck_assert_int_eq(wmr_step(&m, &d), WMR_ERR_HALTED);  // halted until reset
  ck_assert_int_eq(d.nfault, 1);
  for (int k = 0; k < 5; k++) ck_assert(std::isfinite(d.q[k]) && std::isfinite(d.qd[k]));
}
END_TEST

START_TEST(test_fallen_wheel_stops) {
  // At rest with a 0.3 rad tilt the wheel falls; the plant stops with a named status before the
  // contact degenerates, with the last valid state finite and within the tilt limit.
  wmr_terrain t;
  wmr_model m;
  wmr_data d;
  start_flat(&t, &m, &d, M_PI / 2 + 0.3, 0.0);
  wmr_status s = WMR_OK;
  int i = 0;
  for (; i < 5000 && s == WMR_OK; i++) s = wmr_step(&m, &d);
  ck_assert_int_eq(s, WMR_ERR_FALLEN);
  ck_assert_str_eq(wmr_status_name(s), "fallen");
  ck_assert_double_lt(std::fabs(d.q[0] - M_PI / 2), m.max_tilt);
  ck_assert_double_gt(std::fabs(d.q[0] - M_PI / 2), m.max_tilt - 0.1);
  for (int k = 0; k < 5; k++) ck_assert(std::isfinite(d.q[k]) && std::isfinite(d.qd[k]));
}
END_TEST

START_TEST(test_bad_arguments) {
  wmr_terrain t;
  wmr_terrain_plane(&t, 0.0, 0.0, 0.0);
  wmr_model m;
  ck_assert_int_eq(wmr_model_wheel(nullptr, &t, nullptr), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_model_wheel(&m, nullptr, nullptr), WMR_ERR_ARG);
  const double bad[4] = {9.81, -1.0, 0.05, 0.25};
  ck_assert_int_eq(wmr_model_wheel(&m, &t, bad), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_model_wheel(&m, &t, nullptr), WMR_OK);
  wmr_data d;
  double q[5] = {M_PI / 2, 0, 0, 0, 0}, qd[5] = {0, 0, 0, 0, 0};
  q[1] = NAN;
  ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_ERR_NONFINITE);
  q[1] = 0;
  ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_OK);
  m.dt = 0.0;
  ck_assert_int_eq(wmr_model_check(&m), WMR_ERR_ARG);
  m.dt = 1e-3;
  ck_assert_int_eq(wmr_step(nullptr, &d), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_step(&m, nullptr), WMR_ERR_ARG);
  ck_assert_str_eq(wmr_status_name(WMR_ERR_OFF_TERRAIN), "off_terrain");
  ck_assert_str_eq(wmr_coord_name(&m, 4), "psi");
  ck_assert_int_eq(wmr_param_index(&m, "rim_radius"), WMR_WHEEL_P_RIM_RADIUS);
  ck_assert_int_eq(wmr_param_index(&m, "nope"), -1);
}
END_TEST

START_TEST(test_forward_satisfies_equations) {
  // qdd from wmr_forward satisfies Psi qdd + Psidot qd = 0 and M qdd + h = Psi^T lambda.
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  wmr_model_wheel(&m, &t, nullptr);
  wmr_data d;
  start(&m, &d);
  for (int i = 0; i < 500; i++) wmr_step(&m, &d);
  ck_assert_int_eq(wmr_forward(&m, &d), WMR_OK);
  double M[25], h[5], Psi[10], pd[2];
  wmr_gen_wheel_mass(d.q, d.qd, d.jet[0], m.param, M);
  wmr_gen_wheel_bias(d.q, d.qd, d.jet[0], m.param, h);
  wmr_gen_wheel_cons(d.q, d.qd, d.jet[0], m.param, Psi);
  wmr_gen_wheel_cons_dot(d.q, d.qd, d.jet[0], m.param, pd);
  for (int r = 0; r < 2; r++) {
    double acc = pd[r];
    for (int c = 0; c < 5; c++) acc += Psi[r * 5 + c] * d.qdd[c];
    ck_assert_double_le(std::fabs(acc), 1e-11);
  }
  for (int r = 0; r < 5; r++) {
    double acc = h[r];
    for (int c = 0; c < 5; c++) acc += M[r * 5 + c] * d.qdd[c];
    for (int k = 0; k < 2; k++) acc -= Psi[k * 5 + r] * d.lambda[k];
    ck_assert_double_le(std::fabs(acc), 1e-10);
  }
}
END_TEST

extern "C" Suite *solver_suite(void) {
  Suite *s = suite_create("solver");
  TCase *tc = tcase_create("wheel");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_consistent_rates);
  tcase_add_test(tc, test_residuals_machine_precision);
  tcase_add_test(tc, test_deterministic);
#if WMR_COUNT_MALLOC  // ASan owns malloc: there the Eigen no-malloc test stands alone
  tcase_add_test(tc, test_no_malloc_counted);
#endif
  tcase_add_test(tc, test_no_malloc_eigen);
  tcase_add_test(tc, test_energy_fourth_order);
  tcase_add_test(tc, test_off_terrain_keeps_last_state);
  tcase_add_test(tc, test_fallen_wheel_stops);
  tcase_add_test(tc, test_bad_arguments);
  tcase_add_test(tc, test_forward_satisfies_equations);
  suite_add_tcase(s, tc);
  return s;
}
