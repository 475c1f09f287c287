/* Fixtures of robot_kernel_suite (test_robot_kernels.cpp: the reference against itself;
   test_robot_kernels_model.cpp: the model against the reference): the drawn states, on and off
   the manifold, error measures, the worst-error record. The functions are inline (each file uses
   a part of them). */
#ifndef WMR_TEST_ROBOT_KERNELS_H
#define WMR_TEST_ROBOT_KERNELS_H

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "model_robot.hpp"
#include "ref_robot.h"

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

#include "worst.h"

using rref::NC;
using rref::NH;
using rref::NQ;
using rref::Q27;
using rref::real;
using wref::M33;
using wref::V3;

namespace {

const int N_HILLS = 90, N_PLANE = 30, N_STATES = N_HILLS + N_PLANE, N_MANIFOLD = 24;
const double TOL = 1e-10;
const double PI = 3.14159265358979323846;

using wmr_test::verbose;
using wmr_test::Worst;
using wmr_test::sym_eig_range;

struct Kern {
  Eigen::Matrix<double, 27, 27, Eigen::RowMajor> M;
  Eigen::Matrix<double, 27, 1> h;
  Eigen::Matrix<double, 24, 27, Eigen::RowMajor> Psi;
  Eigen::Matrix<double, 24, 1> psidot_qd;
};

struct RState {
  wref::Terrain ter;
  double q[27], qd[27], p[27], jet[30];
  Q27 lq, lqd;
  rref::P27 lp;
};

inline void finish(RState *s) {
  for (int k = 0; k < 27; k++) {
    s->lq[k] = s->q[k];
    s->lqd[k] = s->qd[k];
    s->lp[k] = s->p[k];
  }
  for (int i = 0; i < 3; i++) s->ter.jet(s->q[5 * i + 2], s->q[5 * i + 3], s->jet + 10 * i);
}

inline void draw_params(wref::Lcg &rng, int index, double p[27]) {
  const rref::P27 d = rref::default_params();
  for (int k = 0; k < 27; k++) p[k] = (double)d[k];
  if (index % 2 == 0) return;
  p[rref::RP_G] = rng.uniform(1, 20);
  p[rref::RP_MP] = rng.uniform(4, 20);
  for (int k = 0; k < 3; k++) p[rref::RP_IP + k] = rng.uniform(0.3, 3);
  p[rref::RP_MW] = rng.uniform(0.5, 3);
  p[rref::RP_R1] = rng.uniform(0.03, 0.12);
  p[rref::RP_R2] = rng.uniform(0.15, 0.40);
  for (int k = 0; k < 3; k++) {
    p[rref::RP_IACT + k] = rng.uniform(0.02, 0.3);
    p[rref::RP_ILINK + k] = rng.uniform(0.02, 0.3);
  }
  p[rref::RP_K1] = rng.uniform(5, 30);
  p[rref::RP_K2] = rng.uniform(5, 30);
  p[rref::RP_C1] = rng.uniform(0.1, 1);
  p[rref::RP_C2] = rng.uniform(0.1, 1);
  for (int k = 0; k < 9; k++) p[rref::RP_P + k] += rng.uniform(-0.15, 0.15);
}

/* State number `index` (same sequence in every test), off the manifold. */
inline RState robot_state(int index) {
  RState s;
  s.ter = index < N_HILLS ? rref::terrain_hills() : wref::terrain_plane(1.2L, 0.25L, -0.2L);
  wref::Lcg rng(0x0b07ULL + 104729ULL * (unsigned long long)index);
  for (int i = 0; i < 3; i++) {
    s.q[5 * i] = rng.uniform(PI / 2 - 0.6, PI / 2 + 0.6);
    s.q[5 * i + 1] = rng.uniform(-PI, PI);
    s.q[5 * i + 2] = rng.uniform(1, 9);
    s.q[5 * i + 3] = rng.uniform(1, 9);
    s.q[5 * i + 4] = rng.uniform(-PI, PI);
  }
  for (int k = rref::RQ_THETA1; k <= rref::RQ_THETA3; k++) s.q[k] = rng.uniform(-PI, PI);
  s.q[rref::RQ_DELTA1] = rng.uniform(-0.6, 0.6);
  s.q[rref::RQ_DELTA2] = rng.uniform(-0.6, 0.6);
  s.q[rref::RQ_PHI3] = rng.uniform(-1, 1);
  s.q[rref::RQ_ALPHA] = rng.uniform(-0.5, 0.5);
  s.q[rref::RQ_BETA] = rng.uniform(-0.5, 0.5);
  s.q[rref::RQ_GAMMA] = rng.uniform(-PI, PI);
  s.q[rref::RQ_XC] = rng.uniform(2, 8);
  s.q[rref::RQ_YC] = rng.uniform(2, 8);
  s.q[rref::RQ_ZC] = rng.uniform(1.5, 3);
  for (int k = 0; k < 27; k++) s.qd[k] = rng.uniform(-1.5, 1.5);
  draw_params(rng, index, s.p);
  finish(&s);
  return s;
}

/* Manifold state number `index`: terrain hills (16), flat (4) or tilted plane (4); the 9 free
   coordinates drawn, the rest solved in long double and rounded to double; rates: theta_1-dot,
   theta_2-dot, phi_3-dot drawn, the other 24 solved from the reference's Psi qd = 0. */
inline RState manifold_state(int index, real *res) {
  RState s;
  s.ter = index < 16 ? rref::terrain_hills()
                     : (index < 20 ? wref::terrain_plane(0.4L, 0, 0)
                                   : wref::terrain_plane(1.0L, 0.2L, 0.15L));
  wref::Lcg rng(0x3a1fULL + 7727ULL * (unsigned long long)index);
  draw_params(rng, index, s.p);
  for (int k = 0; k < 27; k++) s.lp[k] = s.p[k];
  rref::Robot R(s.ter, s.lp);
  Q27 q{};
  q[rref::RQ_THETA1] = rng.uniform(-PI, PI);
  q[rref::RQ_THETA2] = rng.uniform(-PI, PI);
  q[rref::RQ_THETA3] = rng.uniform(-PI, PI);
  q[rref::RQ_DELTA1] = rng.uniform(-0.4, 0.4);
  q[rref::RQ_DELTA2] = rng.uniform(-0.4, 0.4);
  q[rref::RQ_PHI3] = rng.uniform(-0.8, 0.8);
  q[rref::RQ_GAMMA] = rng.uniform(-PI, PI);
  q[rref::RQ_XC] = rng.uniform(3, 7);
  q[rref::RQ_YC] = rng.uniform(3, 7);
  *res = R.place(&q);
  for (int k = 0; k < 27; k++) s.q[k] = (double)q[k];
  for (int k = 0; k < 27; k++) s.lq[k] = s.q[k];
  Q27 qd{};
  qd[rref::RQ_THETA1] = rng.uniform(-1.5, 1.5);
  qd[rref::RQ_THETA2] = rng.uniform(-1.5, 1.5);
  qd[rref::RQ_PHI3] = rng.uniform(-0.5, 0.5);
  if (!R.admissible_rates(s.lq, &qd)) *res = -1;
  for (int k = 0; k < 27; k++) s.qd[k] = (double)qd[k];
  finish(&s);
  return s;
}

inline double rel_err(const double *k, const real *r, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    real e = (real)k[i] - r[i];
    d += e * e;
    s += r[i] * r[i];
  }
  return (double)(std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L));
}

/* Entrywise: max_i |k_i - r_i| / (|r_i| + 1e-3 |r|) (see test_wheel_kernels.cpp). */
inline double ent_err(const double *k, const real *r, int n) {
  real s = 0, e = 0;
  for (int i = 0; i < n; i++) s += r[i] * r[i];
  const real floor_ = 1e-3L * std::sqrt(s) + 1e-300L;
  for (int i = 0; i < n; i++)
    e = std::fmax(e, std::fabs((real)k[i] - r[i]) / (std::fabs(r[i]) + floor_));
  return (double)e;
}

inline real rel_diff(const real *a, const real *b, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    s += b[i] * b[i];
  }
  return std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L);
}

inline double rel_diff_d(const double *a, const double *b, int n) {
  double d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    s += b[i] * b[i];
  }
  return std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300);
}




inline void model_kernels(const RState &s, Kern *k) {
  wmr::RobotModel::kernels(s.q, s.qd, s.jet, s.p, *k);
}

/* group of coordinate j: wheel 0, 1, 2 or platform side 3 */
inline int group(int j) { return j < 15 ? j / 5 : 3; }

} // namespace

/* robot_kernel_suite's TCase in test_robot_kernels_model.cpp */
extern "C" TCase *robot_kernel_model_tcase(void);

#endif
