/* wheel_kin_suite: the single wheel by forward recursion (lib/wheel_kin.hpp) against BOTH the
 * SymPy-generated kernels it replaces (generated/wmr_wheel_kernels.c: the same functions, so only
 * rounding may differ) and the independent long-double finite-difference reference of
 * tests/ref_wheel.cpp (as wheel_kernel_suite does for the generated kernels).
 *
 * States: the 160 of wheel_kernel_suite (wref::test_state: 120 on the sines terrain, 40 on a
 * tilted plane, random q, qd and parameters). Every output block of every function (M, h, Psi,
 * Psidot qd, J_v, J_w, Jdot_v qd, Jdot_w qd, R_0w, p_w, p_c, slip, KE, PE) is compared on its own,
 * relative to its 2-norm: against the generated kernels to SYM_TOL = 1e-13, against the reference
 * to 1e-9 both norm-relative and entrywise (ent_err of wheel_kernel_suite).
 * The reference's own Jacobians: column k of J_v (J_w) is the reference's centre velocity (world
 * angular velocity) at qd = e_k; Jdot qd is the directional FD of V_w(q, qd) (omega) along qd.
 *
 * Observed worst errors over the 160 states and all functions (gcc 12, -O2, x86-64):
 *   against the generated kernels (norm-relative): Psidot qd 1.3e-14, Jdot_w qd 3.5e-15,
 *     slip 1.8e-15, Jdot_v qd 8.3e-16, KE 7.9e-16, J_w 6.1e-16, h 4.7e-16, Psi 4.2e-16,
 *     M 3.5e-16, PE 2.4e-16, J_v 1.5e-16, R_0w 1.3e-16, p_w 1.3e-16, p_c 0 (rounding only);
 *   against the long-double reference (norm-relative): Psidot qd 2.3e-13, Jdot_v qd 8.4e-14,
 *     Jdot_w qd 3.3e-14, h 6.2e-15, PE 1.1e-15, slip 7.7e-16, KE 5.9e-16, all else <= 3.4e-16
 *     (the generated kernels: the same, wheel_kernel_suite); entrywise <= 5.3e-12 (Jdot_v qd),
 *     3.5e-12 (Psidot qd), 1.2e-12 (h), all else <= 1.9e-13.
 * Set WMR_TEST_VERBOSE=1 to print the worst error of every comparison.
 */
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "ref_wheel.h"
#include "wheel_kin.hpp"

extern "C" {
#include "wmr_wheel_kernels.h"
}

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

using wref::Q5;
using wref::real;
using wref::V3;

namespace {

const double REF_TOL = 1e-9, SYM_TOL = 1e-13;

typedef void (*Fn)(const double *, const double *, const double *, const double *, double *);

bool verbose() {
  const char *e = std::getenv("WMR_TEST_VERBOSE");
  return e && *e && *e != '0';
}

using wref::KArgs;
using wref::kargs;

template <class A, class B>
double rel_err(const A *k, const B *r, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    real e = (real)k[i] - (real)r[i];
    d += e * e;
    s += (real)r[i] * (real)r[i];
  }
  return (double)(std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L));
}

/* max_i |k_i - r_i| / (|r_i| + 1e-3 |r|), as in wheel_kernel_suite */
double ent_err(const double *k, const real *r, int n) {
  real s = 0, e = 0;
  for (int i = 0; i < n; i++) s += r[i] * r[i];
  const real floor_ = 1e-3L * std::sqrt(s) + 1e-300L;
  for (int i = 0; i < n; i++) e = std::fmax(e, std::fabs((real)k[i] - r[i]) / (std::fabs(r[i]) + floor_));
  return (double)e;
}

struct Worst {
  char name[64];
  double err;
  int at;
  void add(double e, int i) {
    if (!(e <= err)) { /* NaN counts as worst */
      err = e;
      at = i;
    }
  }
};

/* An output block of a function: name, first index, length. */
struct Block {
  const char *name;
  int off, n;
};

const Block DYN[] = {{"M", 0, 25}, {"h", 25, 5}, {"Psi", 30, 10}, {"Psidot qd", 40, 2}};
const Block JAC[] = {{"J_v", 0, 15}, {"J_w", 15, 15}, {"Jdot_v qd", 30, 3}, {"Jdot_w qd", 33, 3}};
const Block DYNJAC[] = {{"M", 0, 25},          {"h", 25, 5},          {"Psi", 30, 10},
                        {"Psidot qd", 40, 2},   {"J_v", 42, 15},      {"J_w", 57, 15},
                        {"Jdot_v qd", 72, 3},   {"Jdot_w qd", 75, 3}};
const Block MASS[] = {{"M", 0, 25}};
const Block CONS[] = {{"Psi", 0, 10}};
const Block POSE[] = {{"R_0w", 0, 9}, {"p_w", 9, 3}};
const Block OBS[] = {{"p_w", 0, 3}, {"p_c", 3, 3}, {"slip", 6, 3}, {"KE", 9, 1}, {"PE", 10, 1}};

struct Case {
  const char *name;
  Fn mine, generated;
  int nout;
  const Block *blocks;
  int nblocks;
};

#define CASE(n, gen, nout, b) {#n, wmr::wheel::n, gen, nout, b, (int)(sizeof b / sizeof b[0])}
const Case CASES[] = {
    CASE(dyn, wmr_gen_wheel_dyn, 42, DYN),    CASE(dynjac, wmr_gen_wheel_dynjac, 78, DYNJAC),
    CASE(jac, wmr_gen_wheel_jac, 36, JAC),    CASE(mass, wmr_gen_wheel_mass, 25, MASS),
    CASE(cons, wmr_gen_wheel_cons, 10, CONS), CASE(pose, wmr_gen_wheel_pose, 12, POSE),
    CASE(obs, wmr_gen_wheel_obs, 11, OBS),
};
#undef CASE

/* The long-double reference for a layout: M, h, Psi, Psidot qd, J_v, J_w, Jdot_v qd, Jdot_w qd at
   out[0..77] (the dynjac layout), the pose at pose[12], the observables at obs[11]. */
struct Ref {
  real all[78], pose[12], obs[11];
};

void reference(const wref::Wheel &W, const wref::State &st, Ref *r) {
  W.mass(st.q, r->all);
  W.bias(st.q, st.qd, r->all + 25);
  W.cons(st.q, r->all + 30);
  W.cons_dot(st.q, st.qd, r->all + 40);
  for (int k = 0; k < 5; k++) {
    Q5 e{};
    e[k] = 1;
    V3 v = W.vel_centre(st.q, e), w = W.omega_world(st.q, e);
    for (int a = 0; a < 3; a++) {
      r->all[42 + 5 * a + k] = v[a];
      r->all[57 + 5 * a + k] = w[a];
    }
  }
  V3 jdv = wref::dir_deriv<3>([&](const Q5 &qs) { return W.vel_centre(qs, st.qd); }, st.q, st.qd, W.step());
  V3 jdw = wref::dir_deriv<3>([&](const Q5 &qs) { return W.omega_world(qs, st.qd); }, st.q, st.qd, W.step());
  for (int a = 0; a < 3; a++) {
    r->all[72 + a] = jdv[a];
    r->all[75 + a] = jdw[a];
  }
  wref::Pose P = W.pose(st.q);
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 3; b++) r->pose[3 * a + b] = P.R[a][b];
    r->pose[9 + a] = P.p[a];
  }
  W.obs(st.q, st.qd, r->obs);
}

/* Where block b of function c sits in the reference. */
const real *ref_for(const Ref &r, const Case &c, const Block &b) {
  const std::string_view n(c.name);
  if (n == "pose") return r.pose + b.off;
  if (n == "obs") return r.obs + b.off;
  if (n == "jac") return r.all + 42 + b.off;
  if (n == "cons") return r.all + 30;
  return r.all + b.off; /* dyn, dynjac and mass start with M */
}

} // namespace

START_TEST(kin_against_generated_and_reference) {
  const int NC = (int)(sizeof CASES / sizeof CASES[0]);
  Worst sym[NC][8], ref[NC][8], ent[NC][8];
  for (int c = 0; c < NC; c++)
    for (int b = 0; b < CASES[c].nblocks; b++) {
      std::snprintf(sym[c][b].name, sizeof sym[c][b].name, "%s %s vs generated", CASES[c].name, CASES[c].blocks[b].name);
      std::snprintf(ref[c][b].name, sizeof ref[c][b].name, "%s %s vs reference", CASES[c].name, CASES[c].blocks[b].name);
      std::snprintf(ent[c][b].name, sizeof ent[c][b].name, "%s %s vs reference, entrywise", CASES[c].name,
                    CASES[c].blocks[b].name);
      sym[c][b].err = ref[c][b].err = ent[c][b].err = 0;
      sym[c][b].at = ref[c][b].at = ent[c][b].at = -1;
    }
  for (int i = 0; i < wref::TEST_N_STATES; i++) {
    wref::State st = wref::test_state(i);
    wref::Terrain ter = wref::test_terrain(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    Ref r;
    reference(W, st, &r);
    for (int c = 0; c < NC; c++) {
      double mine[78], gen[78];
      CASES[c].mine(a.q, a.qd, a.jet, a.p, mine);
      CASES[c].generated(a.q, a.qd, a.jet, a.p, gen);
      for (int b = 0; b < CASES[c].nblocks; b++) {
        const Block &bl = CASES[c].blocks[b];
        sym[c][b].add(rel_err(mine + bl.off, gen + bl.off, bl.n), i);
        const real *rb = ref_for(r, CASES[c], bl);
        ref[c][b].add(rel_err(mine + bl.off, rb, bl.n), i);
        ent[c][b].add(ent_err(mine + bl.off, rb, bl.n), i);
      }
    }
  }
  int failed = 0;
  for (int c = 0; c < NC; c++)
    for (int b = 0; b < CASES[c].nblocks; b++) {
      const Worst *w[3] = {&sym[c][b], &ref[c][b], &ent[c][b]};
      const double tol[3] = {SYM_TOL, REF_TOL, REF_TOL};
      for (int k = 0; k < 3; k++) {
        const bool ok = w[k]->err <= tol[k];
        if (verbose() || !ok)
          std::printf("  %-5s %-46s worst %.3e (state %d), tol %.0e\n", ok ? "ok" : "FAIL", w[k]->name, w[k]->err,
                      w[k]->at, tol[k]);
        failed += !ok;
      }
    }
  ck_assert_msg(failed == 0, "%d comparisons over tolerance (printed above)", failed);
}
END_TEST

START_TEST(kin_structure) {
  /* What the recursion makes exact: M symmetric bit for bit; the psi column of Psi zero (spin about
     the normal through the contact does not slip); z1 . v_c ~ 0 for any qd; dyn, dynjac, jac, mass
     and cons give the same numbers for the same quantity (one code path). */
  int bad = 0;
  double worst_z = 0;
  for (int i = 0; i < wref::TEST_N_STATES; i++) {
    wref::State st = wref::test_state(i);
    wref::Terrain ter = wref::test_terrain(i);
    KArgs a = kargs(ter, st);
    double d[42], dj[78], j[36], M[25], P[10], o[11];
    wmr::wheel::dyn(a.q, a.qd, a.jet, a.p, d);
    wmr::wheel::dynjac(a.q, a.qd, a.jet, a.p, dj);
    wmr::wheel::jac(a.q, a.qd, a.jet, a.p, j);
    wmr::wheel::mass(a.q, nullptr, a.jet, a.p, M);
    wmr::wheel::cons(a.q, nullptr, a.jet, a.p, P);
    wmr::wheel::obs(a.q, a.qd, a.jet, a.p, o);
    for (int r = 0; r < 5; r++)
      for (int c = 0; c < 5; c++) bad += d[5 * r + c] != d[5 * c + r];
    bad += P[4] != 0.0 || P[9] != 0.0;
    for (int k = 0; k < 42; k++) bad += d[k] != dj[k];
    for (int k = 0; k < 36; k++) bad += j[k] != dj[42 + k];
    for (int k = 0; k < 25; k++) bad += M[k] != d[k];
    for (int k = 0; k < 10; k++) bad += P[k] != d[30 + k];
    const double scale = std::sqrt(o[6] * o[6] + o[7] * o[7]) + std::fabs(a.qd[0]) + std::fabs(a.qd[1]) +
                         std::fabs(a.qd[2]) + std::fabs(a.qd[3]) + std::fabs(a.qd[4]);
    worst_z = std::fmax(worst_z, std::fabs(o[8]) / scale);
  }
  if (verbose()) std::printf("  structure: %d mismatches, |z1.v_c| / |qd|_1 <= %.3e\n", bad, worst_z);
  ck_assert_int_eq(bad, 0);
  ck_assert_msg(worst_z < 1e-15, "z1 . v_c = %.3e of the rates", worst_z);
}
END_TEST

START_TEST(kin_no_heap) {
  /* Fixed-size Eigen only: with Eigen's runtime malloc check armed, every function runs. */
  wref::State st = wref::test_state(3);
  wref::Terrain ter = wref::test_terrain(3);
  KArgs a = kargs(ter, st);
  double out[78];
  Eigen::internal::set_is_malloc_allowed(false);
  for (const Case &c : CASES) c.mine(a.q, a.qd, a.jet, a.p, out);
  Eigen::internal::set_is_malloc_allowed(true);
  ck_assert(std::isfinite(out[0]));
}
END_TEST

extern "C" Suite *wheel_kin_suite(void) {
  Suite *s = suite_create("wheel_kin");
  TCase *tc = tcase_create("recursion");
  tcase_set_timeout(tc, 300);
  tcase_add_test(tc, kin_against_generated_and_reference);
  tcase_add_test(tc, kin_structure);
  tcase_add_test(tc, kin_no_heap);
  suite_add_tcase(s, tc);
  return s;
}
