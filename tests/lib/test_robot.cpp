// The three-wheeled robot through the public API: placement, consistent rates, constraint
// residuals and work-energy balance over a driven run on hills, the paper's observation about the
// coupling spring (section 4.1), straight driving and turning, determinism and no heap use.
#include <cmath>
#include <cstring>

#include "model_robot.hpp"
#include "solver.hpp"
#include "wmr.h"
#include "heap_guard.h"
// check.h after Eigen: its macros (fail, ...) collide with <iostream> internals
#include <check.h>

namespace {

void hills(wmr_terrain *t) {
  const wmr_sine_term s[2] = {{0.10, 0.7, 0.4, 0.3}, {0.06, -0.5, 0.9, 1.2}};
  ck_assert_int_eq(wmr_terrain_sines(t, 2.0, 2, s, 0, nullptr), WMR_OK);
}

// Place at (4.5, 1.8), yaw gamma, with tilts; rates: the three actuated ones given.
void start(const wmr_model *m, wmr_data *d, double gamma, double delta1, double delta2,
           const double rates[3] = nullptr) {
  double q[27], qd[27] = {};
  const double j[6] = {0.0, 0.0, 0.0, delta1, delta2, 0.0};
  ck_assert_int_eq(wmr_robot_place(m, 4.5, 1.8, gamma, j, q), WMR_OK);
  if (rates) {
    qd[WMR_ROBOT_THETA1] = rates[0];
    qd[WMR_ROBOT_THETA2] = rates[1];
    qd[WMR_ROBOT_PHI3] = rates[2];
  }
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  const int given[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
}

}  // namespace

START_TEST(test_place_on_hills) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, &t, nullptr), WMR_OK);
  wmr_data d;
  const double rates[3] = {-1.0, -1.5, 0.2};
  start(&m, &d, 0.4, 0.05, -0.03, rates);
  ck_assert_double_le(d.residual_holonomic, 1e-12);
  ck_assert_double_le(d.residual_velocity, 1e-12);
  ck_assert_double_le(d.slip_speed, 1e-12);
  // the given values are kept; each contact lies on the terrain and each centre at its attachment
  ck_assert_double_eq(d.q[WMR_ROBOT_GAMMA], 0.4);
  ck_assert_double_eq(d.q[WMR_ROBOT_DELTA1], 0.05);
  ck_assert_double_eq(d.qd[WMR_ROBOT_THETA2], -1.5);
  for (int i = 0; i < 3; i++) {
    double jet[WMR_JET_N];
    ck_assert_int_eq(wmr_terrain_jet(&t, d.contact[i][0], d.contact[i][1], jet), WMR_OK);
    ck_assert_double_le(std::fabs(jet[WMR_JET_F] - d.contact[i][2]), 1e-12);
  }
  // fixed distances between the wheel centres (paper eq. 23): track 1 m, sides sqrt(1 + 0.25)
  auto dist = [&](int a, int b) {
    double s = 0;
    for (int k = 0; k < 3; k++) s += (d.center[a][k] - d.center[b][k]) * (d.center[a][k] - d.center[b][k]);
    return std::sqrt(s);
  };
  ck_assert_double_le(std::fabs(dist(0, 1) - 1.0), 1e-12);
  ck_assert_double_le(std::fabs(dist(0, 2) - std::sqrt(1.25)), 1e-12);
  ck_assert_double_le(std::fabs(dist(1, 2) - std::sqrt(1.25)), 1e-12);
  // the number of given rates must be nq - nc = 3
  const int two[2] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2};
  ck_assert_int_eq(wmr_consistent_rates(&m, &d, two, 2), WMR_ERR_ARG);
}
END_TEST

// Driven over hills with the paper's torques: residuals at rounding level, and the actuators'
// work minus the dampers' dissipation equals the change of kinetic + potential + spring energy.
START_TEST(test_driven_balance) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  wmr_model_robot(&m, &t, nullptr);
  wmr_data d;
  start(&m, &d, 0.0, 0.0, 0.0);
  const double e0 = d.energy;
  double max_h = 0, max_v = 0, max_slip = 0, max_bal = 0, max_term = 0, max_delta = 0;
  for (int i = 0; i < 3000; i++) {
    d.u[0] = -0.35;
    d.u[1] = -0.5;
    d.u[2] = -0.001 * d.t;
    ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
    max_h = std::fmax(max_h, d.residual_holonomic);
    max_v = std::fmax(max_v, d.residual_velocity);
    max_slip = std::fmax(max_slip, d.slip_speed);
    max_bal = std::fmax(max_bal, std::fabs(d.energy - e0 - d.work));
    max_term = std::fmax(max_term, std::fmax(std::fabs(d.ke), std::fabs(d.pe)));
    max_delta = std::fmax(max_delta, std::fmax(std::fabs(d.q[WMR_ROBOT_DELTA1]), std::fabs(d.q[WMR_ROBOT_DELTA2])));
  }
  ck_assert_double_le(max_h, 1e-12);
  ck_assert_double_le(max_v, 1e-12);
  ck_assert_double_le(max_slip, 1e-12);
  ck_assert_msg(max_bal <= 1e-6 * max_term, "energy balance error %g of %g", max_bal, max_term);
  ck_assert_double_gt(std::fabs(d.work), 1e-3);  // the torques did work: the balance is not vacuous
  ck_assert_double_lt(max_delta, 0.5);           // tilts bounded
  // it moved
  ck_assert_double_gt(std::hypot(d.q[WMR_ROBOT_XC] - 4.5, d.q[WMR_ROBOT_YC] - 1.8), 0.02);
}
END_TEST

// wmr_applied_force: the actuator torques act on theta_1, theta_2, phi_3 and the couplings
// -k delta - c deltadot on delta_1, delta_2 (paper section 4.1), nothing else; and its power,
// springs aside (their energy is in d.energy), is the rate at which the step accumulates work.
START_TEST(test_applied_force_power) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, &t, nullptr), WMR_OK);
  wmr_data d;
  const double rates[3] = {-1.0, -1.4, 0.3};
  start(&m, &d, 0.2, 0.04, -0.03, rates);
  d.u[0] = 0.3, d.u[1] = -0.2, d.u[2] = 0.05;
  double Q[27];
  ck_assert_int_eq(wmr_applied_force(&m, &d, Q), WMR_OK);
  const double *p = m.param;
  const double k1 = p[WMR_ROBOT_P_K1], k2 = p[WMR_ROBOT_P_K2], c1 = p[WMR_ROBOT_P_C1], c2 = p[WMR_ROBOT_P_C2];
  const double d1 = d.q[WMR_ROBOT_DELTA1], d2 = d.q[WMR_ROBOT_DELTA2];
  const double dd1 = d.qd[WMR_ROBOT_DELTA1], dd2 = d.qd[WMR_ROBOT_DELTA2];
  for (int i = 0; i < m.nq; i++) {
    double want = 0.0;
    if (i == WMR_ROBOT_THETA1) want = 0.3;
    if (i == WMR_ROBOT_THETA2) want = -0.2;
    if (i == WMR_ROBOT_PHI3) want = 0.05;
    if (i == WMR_ROBOT_DELTA1) want = -k1 * d1 - c1 * dd1;
    if (i == WMR_ROBOT_DELTA2) want = -k2 * d2 - c2 * dd2;
    ck_assert_msg(std::fabs(Q[i] - want) <= 1e-15 * (1 + std::fabs(want)), "Q[%d] = %g, want %g", i, Q[i], want);
  }
  // power of Q without the springs, at both ends of one step, against the work the step added
  auto power = [&](const wmr_data &x) {
    double Qx[27], s = 0.0;
    ck_assert_int_eq(wmr_applied_force(&m, &x, Qx), WMR_OK);
    for (int i = 0; i < m.nq; i++) s += Qx[i] * x.qd[i];
    return s + k1 * x.q[WMR_ROBOT_DELTA1] * x.qd[WMR_ROBOT_DELTA1] + k2 * x.q[WMR_ROBOT_DELTA2] * x.qd[WMR_ROBOT_DELTA2];
  };
  // the midpoint state from two half steps of the same start (the projections change the state
  // at rounding level only), then Simpson's rule, O(dt^5) from the exact integral as RK4 is
  wmr_model half = m;
  half.dt = 0.5 * m.dt;
  wmr_data mid = d;
  ck_assert_int_eq(wmr_step(&half, &mid), WMR_OK);
  const double p0 = power(d), pm = power(mid), w0 = d.work;
  ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
  const double p1 = power(d), dw = d.work - w0, simpson = m.dt / 6 * (p0 + 4 * pm + p1);
  ck_assert_double_gt(std::fabs(dw), 1e-5);  // the torques did work in this step
  ck_assert_msg(std::fabs(dw - simpson) <= 1e-10 * std::fabs(dw), "work %.17g, Simpson %.17g", dw, simpson);
  ck_assert_int_eq(wmr_applied_force(&m, &d, nullptr), WMR_ERR_ARG);
}
END_TEST

// Paper section 4.1: actuators free, rear wheels tilted unequally on flat ground. Without the
// coupling spring the wheels fall; with the paper's k and c the tilts oscillate and settle.
START_TEST(test_spring_keeps_wheels_up) {
  wmr_terrain t;
  wmr_terrain_plane(&t, 2.0, 0.0, 0.0);
  for (int spring = 0; spring < 2; spring++) {
    wmr_model m;
    wmr_model_robot(&m, &t, nullptr);
    if (!spring)
      m.param[WMR_ROBOT_P_K1] = m.param[WMR_ROBOT_P_K2] = m.param[WMR_ROBOT_P_C1] = m.param[WMR_ROBOT_P_C2] = 0.0;
    wmr_data d;
    start(&m, &d, 0.0, 0.2, 0.1);
    wmr_status s = WMR_OK;
    double early = 0, late = 0;  // peak |delta_1 deltadot| proxy: amplitude of delta_1 rate
    for (int i = 0; i < 5000 && s == WMR_OK; i++) {
      s = wmr_step(&m, &d);
      double r = std::fabs(d.qd[WMR_ROBOT_DELTA1]);
      if (d.t < 1.5) early = std::fmax(early, r);
      if (d.t > 3.5) late = std::fmax(late, r);
    }
    if (!spring) {
      ck_assert_int_eq(s, WMR_ERR_FALLEN);
      ck_assert_double_lt(d.t, 1.5);  // falls within about a second
      ck_assert_double_gt(std::fabs(d.q[WMR_ROBOT_DELTA1]), 1.0);
    } else {
      ck_assert_int_eq(s, WMR_OK);
      ck_assert_double_lt(std::fabs(d.q[WMR_ROBOT_DELTA1]), 0.25);
      ck_assert_double_lt(std::fabs(d.q[WMR_ROBOT_DELTA2]), 0.25);
      ck_assert_msg(late < 0.5 * early, "tilt rate amplitude %g early, %g late: not settling", early, late);
    }
  }
}
END_TEST

// On a plane: equal drive torques and tau_3 = 0 drive straight (mirror symmetry keeps the yaw);
// opposite torques turn.
START_TEST(test_straight_and_turn) {
  wmr_terrain t;
  wmr_terrain_plane(&t, 2.0, 0.0, 0.0);
  wmr_model m;
  wmr_model_robot(&m, &t, nullptr);
  for (int turn = 0; turn < 2; turn++) {
    wmr_data d;
    start(&m, &d, 0.0, 0.0, 0.0);
    for (int i = 0; i < 2000; i++) {
      d.u[0] = -0.4;
      d.u[1] = turn ? 0.4 : -0.4;
      d.u[2] = 0.0;
      ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
    }
    double yaw = d.q[WMR_ROBOT_GAMMA], dx = d.q[WMR_ROBOT_XC] - 4.5, dy = d.q[WMR_ROBOT_YC] - 1.8;
    if (!turn) {
      ck_assert_double_le(std::fabs(yaw), 1e-9);
      ck_assert_double_le(std::fabs(dx), 1e-9);
      ck_assert_double_gt(std::fabs(dy), 0.1);  // it drove along its heading (y_p)
    } else {
      ck_assert_double_gt(std::fabs(yaw), 1e-3);  // six orders above the straight run's bound
      ck_assert_double_lt(std::hypot(dx, dy), 0.1);  // turning in place, roughly
    }
  }
}
END_TEST

// A closure error the projection is not allowed to remove (no sweeps) stops the plant with a
// named status instead of drifting on; with its sweeps the same state is repaired.
START_TEST(test_projection_failure_is_named) {
  wmr_terrain t;
  hills(&t);
  for (int sweeps = 0; sweeps < 2; sweeps++) {
    wmr_model m;
    wmr_model_robot(&m, &t, nullptr);
    m.position_iterations = sweeps ? 3 : 0;
    wmr_data d;
    start(&m, &d, 0.0, 0.0, 0.0);
    double q[27], qd[27];
    std::memcpy(q, d.q, sizeof q);
    std::memcpy(qd, d.qd, sizeof qd);
    q[WMR_ROBOT_ZC] += 1e-8;  // lift the platform off its wheels by 10 nm
    ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_OK);
    ck_assert_double_gt(d.residual_holonomic, 5e-9);
    wmr_status s = wmr_step(&m, &d);
    if (!sweeps) {
      ck_assert_int_eq(s, WMR_ERR_NO_CONVERGENCE);
      ck_assert_double_eq(d.q[WMR_ROBOT_ZC], q[WMR_ROBOT_ZC]);  // last valid state kept
    } else {
      ck_assert_int_eq(s, WMR_OK);
      ck_assert_double_le(d.residual_holonomic, 1e-14);
    }
  }
}
END_TEST

// Two plants in the same state on the hills, for the tests that step one against the other. Static
// storage: two wmr_data are too large for a test's stack under ASan, and m points at t.
struct Twin {
  wmr_terrain t;
  wmr_model m;
  wmr_data a, b;
};
static Twin &twin_on_hills() {
  static Twin w;
  hills(&w.t);
  ck_assert_int_eq(wmr_model_robot(&w.m, &w.t, nullptr), WMR_OK);
  start(&w.m, &w.a, 0.2, 0.02, 0.0);
  w.b = w.a;
  return w;
}

START_TEST(test_deterministic_and_no_heap) {
  Twin &w = twin_on_hills();
  const wmr_model &m = w.m;
  wmr_data &a = w.a, &b = w.b;
  heap_guard_begin();
  int bad = 0;
  for (int i = 0; i < 300; i++) {
    a.u[0] = b.u[0] = -0.35;
    a.u[1] = b.u[1] = -0.5;
    bad += wmr::Solver<wmr::RobotModel>::step(&m, &a) != WMR_OK;
    bad += wmr_step(&m, &b) != WMR_OK;  // the library's own instantiation, through the C API
  }
  const long allocs = heap_guard_end();
  ck_assert_int_eq(bad, 0);
  ck_assert_msg(allocs == 0, "%ld heap allocations in 600 steps", allocs);
  ck_assert_int_eq(std::memcmp(&a, &b, sizeof a), 0);
}
END_TEST

// The step cache (lib/wmr.h, wmr_data.cache): the Psi factorization the last step's velocity
// projection made at q, used by the next step's first stage. It must give the very bits the stage
// computes without it, and be used only at the key it was made with.
START_TEST(test_step_cache) {
  using S = wmr::Solver<wmr::RobotModel>;
  Twin &w = twin_on_hills();
  const wmr_model &m = w.m;
  const wmr_terrain &t = w.t;
  wmr_data &a = w.a, &b = w.b;
  ck_assert_int_eq(a.cache.valid, 0);  // reset and observe leave none
  // the cache's layout: what save_psi writes is what kPsiDoubles counts
  size_t n = 0;
  static S::Constrained c;
  S::Constrained::fields(c.ps, [&](const double *, int k) { n += (size_t)k; });
  ck_assert_uint_eq(n, S::Constrained::kPsiDoubles);
  int hits = 0;
  for (int i = 0; i < 400; i++) {
    a.u[0] = b.u[0] = -0.35 + 0.2 * std::sin(0.01 * i);
    a.u[1] = b.u[1] = -0.5;
    a.u[2] = b.u[2] = 0.02 * std::cos(0.03 * i);
    hits += S::cache_hit(&m, &a, a.q);
    b.cache.valid = 0;  // b's first stage factors Psi itself, every step
    ck_assert_int_eq(wmr_step(&m, &a), WMR_OK);
    ck_assert_int_eq(wmr_step(&m, &b), WMR_OK);
    ck_assert_int_eq(a.cache.valid, 1);
    ck_assert_msg(std::memcmp(a.q, b.q, sizeof a.q) == 0 && std::memcmp(a.qd, b.qd, sizeof a.qd) == 0 &&
                      std::memcmp(a.qdd, b.qdd, sizeof a.qdd) == 0 && std::memcmp(a.lambda, b.lambda, sizeof a.lambda) == 0 &&
                      a.work == b.work && a.energy == b.energy,
                  "step %d: the cached factorization gave other bits than the stage's own", i);
  }
  ck_assert_int_eq(hits, 399);  // every step but the first found the last one's
  // the key: one ulp of q, any parameter, the terrain, the rank tolerance; then wmr_observe
  ck_assert(S::cache_hit(&m, &a, a.q));
  double q[27];
  std::memcpy(q, a.q, sizeof q);
  q[WMR_ROBOT_GAMMA] = std::nextafter(q[WMR_ROBOT_GAMMA], 1.0);
  ck_assert(!S::cache_hit(&m, &a, q));
  wmr_model m2 = m;
  m2.param[WMR_ROBOT_P_K1] *= 2.0;
  ck_assert(!S::cache_hit(&m2, &a, a.q));
  m2 = m;
  m2.singular_tol *= 2.0;
  ck_assert(!S::cache_hit(&m2, &a, a.q));
  wmr_terrain t2 = t;
  m2 = m;
  m2.terrain = &t2;
  ck_assert(!S::cache_hit(&m2, &a, a.q));
  ck_assert_int_eq(wmr_observe(&m, &a), WMR_OK);
  ck_assert(!S::cache_hit(&m, &a, a.q));
}
END_TEST

// The null-space solve (RobotModel::Constrained) against the dense Lagrange-multiplier form
// (DenseSchur over the full 27 x 27 M and 24 x 27 Psi): qdd and lambda agree, and both satisfy
// M qdd + h = Q + Psi^T lambda and Psi qdd = -Psidot qd, also where qd is not in ker Psi (as at
// the inner RK4 stages).
START_TEST(test_nullspace_vs_lagrange) {
  wmr_terrain t;
  hills(&t);
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, &t, nullptr), WMR_OK);
  using S = wmr::Solver<wmr::RobotModel>;
  using Dense = wmr::DenseSchur<27, 24, wmr::DenseLLT<27>>;
  double worst_q = 0, worst_l = 0, worst_eq = 0;
  for (int k = 0; k < 8; k++) {
    wmr_data d;
    const double rates[3] = {-1.0 + 0.3 * k, 0.5 - 0.2 * k, 0.1 * (k - 3)};
    start(&m, &d, 0.3 * k, 0.04 * (k % 3) - 0.03, -0.02 * (k % 2), rates);
    if (k >= 4)  // off the velocity manifold by ~1e-3
      for (int i = 0; i < 27; i++) d.qd[i] += 1e-3 * std::sin(1.7 * i + k);
    d.u[0] = -0.3 + 0.1 * k;
    d.u[1] = 0.2;
    d.u[2] = -0.01 * k;
    ck_assert_int_eq(wmr_forward(&m, &d), WMR_OK);
    double jet[3 * WMR_JET_N];
    ck_assert_int_eq(S::stage_jets(&m, d.q, jet), WMR_OK);
    S::DenseKern kn;
    wmr::RobotModel::kernels(d.q, d.qd, jet, m.param, kn);
    S::VecQ Q;
    wmr::RobotModel::applied(&m, d.q, d.qd, d.u, Q.data());
    Dense ds;
    ck_assert_int_eq(ds.factor(kn.M, kn.Psi, m.singular_tol), WMR_OK);
    double qdd[27], lam[24];
    ds.accel(kn.Psi, S::VecQ(Q - kn.h), kn.psidot_qd, qdd, lam);
    Eigen::Map<const S::VecQ> a(d.qdd), b(qdd);
    Eigen::Map<const S::VecC> la(d.lambda), lb(lam);
    worst_q = std::fmax(worst_q, (a - b).norm() / b.norm());
    worst_l = std::fmax(worst_l, (la - lb).norm() / lb.norm());
    const S::VecQ force = kn.M * a + kn.h - Q - kn.Psi.transpose() * la;
    const S::VecC acc = kn.Psi * a + kn.psidot_qd;
    worst_eq = std::fmax(worst_eq, force.cwiseAbs().maxCoeff() / (kn.M * a).cwiseAbs().maxCoeff());
    worst_eq = std::fmax(worst_eq, acc.cwiseAbs().maxCoeff() / kn.psidot_qd.cwiseAbs().maxCoeff());
  }
  ck_assert_msg(worst_q <= 1e-9, "qdd differs from the Lagrange form by %g (relative)", worst_q);
  ck_assert_msg(worst_l <= 1e-9, "lambda differs from the Lagrange form by %g (relative)", worst_l);
  ck_assert_msg(worst_eq <= 1e-10, "equations of motion met to %g only", worst_eq);
}
END_TEST

extern "C" Suite *robot_suite(void) {
  Suite *s = suite_create("robot");
  TCase *tc = tcase_create("robot");
  tcase_set_timeout(tc, 300);
  tcase_add_test(tc, test_place_on_hills);
  tcase_add_test(tc, test_driven_balance);
  tcase_add_test(tc, test_applied_force_power);
  tcase_add_test(tc, test_spring_keeps_wheels_up);
  tcase_add_test(tc, test_straight_and_turn);
  tcase_add_test(tc, test_projection_failure_is_named);
  tcase_add_test(tc, test_deterministic_and_no_heap);
  tcase_add_test(tc, test_step_cache);
  tcase_add_test(tc, test_nullspace_vs_lagrange);
  suite_add_tcase(s, tc);
  return s;
}
