/* robot_kernel_suite: wmr::RobotModel (lib/model_robot.hpp and its generated kernels) against the
 * independent long-double finite-difference reference of tests/ref_robot.cpp.
 *
 * States (robot_state): 120 drawn by a seeded LCG, NOT on the constraint manifold: 90 on a
 * sum-of-sines terrain (rref::terrain_hills, heights ~1.45..2.55 m, slopes up to ~0.45) and 30 on a
 * tilted plane; wheel i: u in pi/2 +- 0.6, v, psi in [-pi, pi), (ug, vg) in [1, 9]^2; theta_i,
 * gamma in [-pi, pi), delta_i in +-0.6, phi_3 in +-1, alpha, beta in +-0.5, (x_c, y_c) in [2, 8]^2,
 * z_c in [1.5, 3]; qd in [-1.5, 1.5]^27. Parameters: the defaults on even states, on odd ones every
 * mass, inertia entry (each diagonal entry separately), radius, gravity, k, c and P_i drawn at
 * random (P_i including a z offset). Model and reference see the same doubles; the model gets the
 * terrain jets computed analytically in double.
 * Plus 24 states ON the manifold (rref::Robot::place: 9 coordinates drawn, the 15 contact
 * coordinates and alpha, beta, z_c solved by long-double Newton), with rates in ker Psi.
 *
 * Compared: M, h, Psi, Psidot qd, r, J = dr/dq; errors relative to the 2-norm of the reference
 * quantity and entrywise (each entry relative to itself plus 1e-3 of the norm). Tolerance 1e-10
 * for both; the reference is good to ~1e-14 (test ref_step_sizes). Observed (gcc 12, -O2), worst
 * norm-relative: M 1.7e-16, h 6.2e-16, Psi 3.2e-16, Psidot qd 8.3e-15 (5.0e-14 on the manifold),
 * r 3.5e-16, J 3.8e-16; entrywise <= 1.7e-12 (Psidot qd, the reference's own floor).
 * Also asserted: M symmetric, positive definite, block diagonal (three 5x5 wheel blocks and the
 * 12x12 platform block, off-block entries exactly 0); h(q, 0) = gravity; h independent of k, c;
 * Psi's zero pattern; constraint() equals kernels()'s Psi; Psi's position rows
 * equal J's; ground(). On the manifold: r ~ 0 in double, Psi's holonomic rows = [J_p; R J_o],
 * rates in ker Psi also give J qd = 0, Psi of full rank 24.
 * The platform side is computed at run time by lib/platform_kin.hpp; kernel_platform_vs_symbolic
 * holds it against the SymPy kernels wmr_gen_robot_body/chain1..3 (max-norm relative, 1e-13).
 * Set WMR_TEST_VERBOSE=1 to print the worst error of every comparison.
 */
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "model_robot.hpp"
#include "ref_robot.h"

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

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

bool verbose() {
  const char *e = std::getenv("WMR_TEST_VERBOSE");
  return e && *e && *e != '0';
}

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

void finish(RState *s) {
  for (int k = 0; k < 27; k++) {
    s->lq[k] = s->q[k];
    s->lqd[k] = s->qd[k];
    s->lp[k] = s->p[k];
  }
  for (int i = 0; i < 3; i++) s->ter.jet(s->q[5 * i + 2], s->q[5 * i + 3], s->jet + 10 * i);
}

void draw_params(wref::Lcg &rng, int index, double p[27]) {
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
RState robot_state(int index) {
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
RState manifold_state(int index, real *res) {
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

double rel_err(const double *k, const real *r, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    real e = (real)k[i] - r[i];
    d += e * e;
    s += r[i] * r[i];
  }
  return (double)(std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L));
}

/* Entrywise: max_i |k_i - r_i| / (|r_i| + 1e-3 |r|) (see test_wheel_kernels.cpp). */
double ent_err(const double *k, const real *r, int n) {
  real s = 0, e = 0;
  for (int i = 0; i < n; i++) s += r[i] * r[i];
  const real floor_ = 1e-3L * std::sqrt(s) + 1e-300L;
  for (int i = 0; i < n; i++)
    e = std::fmax(e, std::fabs((real)k[i] - r[i]) / (std::fabs(r[i]) + floor_));
  return (double)e;
}

real rel_diff(const real *a, const real *b, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    s += b[i] * b[i];
  }
  return std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L);
}

double rel_diff_d(const double *a, const double *b, int n) {
  double d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    s += b[i] * b[i];
  }
  return std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300);
}

struct Worst {
  const char *name;
  double err;
  int at;
  void add(double e, int i) {
    if (!(e <= err)) { /* NaN counts as worst */
      err = e;
      at = i;
    }
  }
  void report() const {
    if (verbose()) std::printf("  %-44s worst %.3e (state %d)\n", name, err, at);
  }
};

#define CHECK_WORST(w, tol)                                                               \
  do {                                                                                    \
    (w).report();                                                                         \
    ck_assert_msg((w).err <= (tol), "%s: worst error %.3e at state %d exceeds %.1e",      \
                  (w).name, (w).err, (w).at, (double)(tol));                              \
  } while (0)

/* Extreme eigenvalues of a symmetric N x N matrix by cyclic Jacobi rotations (Eigen's
   SelfAdjointEigenSolver trips GCC 12's -Wmaybe-uninitialized under -Werror). */
template <int N>
void sym_eig_range(const Eigen::Matrix<double, N, N> &S, double *lmin, double *lmax) {
  Eigen::Matrix<double, N, N> A = S;
  for (int sweep = 0; sweep < 60; sweep++) {
    double off = 0;
    for (int p = 0; p < N; p++)
      for (int q = p + 1; q < N; q++) off += A(p, q) * A(p, q);
    if (off <= 1e-32 * A.squaredNorm()) break;
    for (int p = 0; p < N; p++)
      for (int q = p + 1; q < N; q++) {
        if (A(p, q) == 0) continue;
        double th = (A(q, q) - A(p, p)) / (2 * A(p, q));
        double t = (th >= 0 ? 1 : -1) / (std::fabs(th) + std::sqrt(th * th + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < N; k++) {
          double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < N; k++) {
          double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
      }
  }
  *lmin = A.diagonal().minCoeff();
  *lmax = A.diagonal().maxCoeff();
}

void model_kernels(const RState &s, Kern *k) {
  wmr::RobotModel::kernels(s.q, s.qd, s.jet, s.p, *k);
}

/* group of coordinate j: wheel 0, 1, 2 or platform side 3 */
int group(int j) { return j < 15 ? j / 5 : 3; }

} // namespace

/* ---------------- the reference against itself ---------------- */

START_TEST(ref_step_sizes) {
  /* The reference at h = 0.02 (used) and h = 0.01: 10th-order truncation falls 1000x per halving,
     so the difference bounds the error of the h = 0.02 values (it is the h = 0.01 rounding). */
  Worst wM{"ref M, h=0.02 vs 0.01", 0, -1}, wh{"ref h, h=0.02 vs 0.01", 0, -1},
      wP{"ref Psi, h=0.02 vs 0.01", 0, -1}, wPd{"ref Psidot qd, h=0.02 vs 0.01", 0, -1},
      wJ{"ref J, h=0.02 vs 0.01", 0, -1};
  static real M1[NQ * NQ], M2[NQ * NQ], P1[NC * NQ], P2[NC * NQ], J1[NH * NQ], J2[NH * NQ];
  for (int i = 0; i < N_STATES; i += 20) {
    RState s = robot_state(i);
    rref::Robot A(s.ter, s.lp, 0.02L), B(s.ter, s.lp, 0.01L);
    real h1[NQ], h2[NQ];
    A.mass(s.lq, M1);
    B.mass(s.lq, M2);
    A.bias(s.lq, s.lqd, h1);
    B.bias(s.lq, s.lqd, h2);
    A.cons(s.lq, P1);
    B.cons(s.lq, P2);
    A.residual_jac(s.lq, J1);
    B.residual_jac(s.lq, J2);
    std::array<real, NC> c1 = A.cons_dot(s.lq, s.lqd), c2 = B.cons_dot(s.lq, s.lqd);
    wM.add((double)rel_diff(M1, M2, NQ * NQ), i);
    wh.add((double)rel_diff(h1, h2, NQ), i);
    wP.add((double)rel_diff(P1, P2, NC * NQ), i);
    wPd.add((double)rel_diff(c1.data(), c2.data(), NC), i);
    wJ.add((double)rel_diff(J1, J2, NH * NQ), i);
  }
  CHECK_WORST(wM, 1e-14);
  CHECK_WORST(wh, 1e-12);
  CHECK_WORST(wP, 1e-14);
  CHECK_WORST(wPd, 1e-12);
  CHECK_WORST(wJ, 1e-14);
}
END_TEST

START_TEST(ref_self_consistency) {
  /* KE a quadratic form (scaling, parallelogram law, = qd'M qd/2); the structured M equals the
     plain 27-coordinate polarization of the total KE; the 3x3 contact chain equals ref_wheel's
     4x4 chain, and the wheel blocks of M and h equal ref_wheel's; Psi's position rows equal the
     residual Jacobian's (both are d/dq of p_contact - p_platform); the rest configuration. */
  Worst wquad{"ref KE(2 qd) vs 4 KE(qd)", 0, -1}, wpar{"ref KE parallelogram law", 0, -1},
      wke{"ref KE vs qd'M qd/2", 0, -1}, wfull{"ref M (groups) vs full polarization", 0, -1},
      wpose{"ref contact chain vs wref::Wheel::pose", 0, -1},
      wwM{"ref wheel blocks of M vs wref::Wheel", 0, -1},
      wwh{"ref wheel rows of h vs wref::Wheel", 0, -1},
      wwP{"ref no-slip rows of Psi vs wref::Wheel", 0, -1},
      wpos{"ref Psi position rows vs J rows", 0, -1}, wjet{"terrain jet (double) vs FD", 0, -1};
  static real M[NQ * NQ], Mf[NQ * NQ], Psi[NC * NQ], J[NH * NQ];
  for (int i = 0; i < N_STATES; i += 10) {
    RState s = robot_state(i);
    rref::Robot R(s.ter, s.lp);
    wref::Params wp{s.lp[rref::RP_G], s.lp[rref::RP_MW], s.lp[rref::RP_R1], s.lp[rref::RP_R2]};
    wref::Wheel W(s.ter, wp);
    R.mass(s.lq, M);
    R.cons(s.lq, Psi);
    R.residual_jac(s.lq, J);
    const real ke = R.kinetic(s.lq, s.lqd);
    real keM = 0;
    for (int a = 0; a < NQ; a++)
      for (int b = 0; b < NQ; b++) keM += s.lqd[a] * M[NQ * a + b] * s.lqd[b] / 2;
    wke.add((double)(std::fabs(ke - keM) / ke), i);
    Q27 q2, qb, qs, qm;
    wref::Lcg rng(77 + i);
    for (int k = 0; k < NQ; k++) {
      q2[k] = 2 * s.lqd[k];
      qb[k] = rng.uniform(-1, 1);
      qs[k] = s.lqd[k] + qb[k];
      qm[k] = s.lqd[k] - qb[k];
    }
    wquad.add((double)(std::fabs(R.kinetic(s.lq, q2) - 4 * ke) / (4 * ke)), i);
    const real kp = R.kinetic(s.lq, qs) + R.kinetic(s.lq, qm),
               kq = 2 * ke + 2 * R.kinetic(s.lq, qb);
    wpar.add((double)(std::fabs(kp - kq) / kq), i);
    if (i % 40 == 0) {
      R.mass_full(s.lq, Mf);
      wfull.add((double)rel_diff(M, Mf, NQ * NQ), i);
    }
    real hall[NQ];
    if (i % 30 == 0) R.bias(s.lq, s.lqd, hall);
    for (int w = 0; w < 3; w++) {
      wref::Q5 q5 = rref::Robot::slice(s.lq, w), qd5 = rref::Robot::slice(s.lqd, w);
      wref::Pose A = R.contact_pose(s.lq, w), B = W.pose(q5);
      real a[12], b[12];
      for (int k = 0; k < 9; k++) {
        a[k] = A.R[k / 3][k % 3];
        b[k] = B.R[k / 3][k % 3];
      }
      for (int k = 0; k < 3; k++) {
        a[9 + k] = A.p[k];
        b[9 + k] = B.p[k];
      }
      wpose.add((double)rel_diff(a, b, 12), i);
      real Mw[25], Mr[25], hw[5], hr[5], Pw[10], Pr[10];
      W.mass(q5, Mw);
      for (int r = 0; r < 5; r++)
        for (int c = 0; c < 5; c++) Mr[5 * r + c] = M[NQ * (5 * w + r) + 5 * w + c];
      wwM.add((double)rel_diff(Mr, Mw, 25), i);
      W.cons(q5, Pw);
      for (int r = 0; r < 2; r++)
        for (int c = 0; c < 5; c++) Pr[5 * r + c] = Psi[NQ * (18 + 2 * w + r) + 5 * w + c];
      wwP.add((double)rel_diff(Pr, Pw, 10), i);
      if (i % 30 == 0) {
        W.bias(q5, qd5, hw);
        for (int k = 0; k < 5; k++) hr[k] = hall[5 * w + k];
        wwh.add((double)rel_diff(hr, hw, 5), i);
      }
    }
    real pa[3 * 3 * NQ], pb[3 * 3 * NQ];
    for (int w = 0; w < 3; w++)
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < NQ; c++) {
          pa[NQ * (3 * w + r) + c] = Psi[NQ * (6 * w + r) + c];
          pb[NQ * (3 * w + r) + c] = J[NQ * (6 * w + r) + c];
        }
    wpos.add((double)rel_diff(pa, pb, 9 * NQ), i);
    /* the jets handed to the model against FD of the long-double terrain */
    for (int w = 0; w < 3; w++) {
      const real x = s.q[5 * w + 2], y = s.q[5 * w + 3], hh = 0.02L;
      auto fg = [&](real X, real Y) {
        real f, gx, gy;
        rref::terrain_fgrad(s.ter, X, Y, &f, &gx, &gy);
        return std::array<real, 3>{f, gx, gy};
      };
      auto dX = [&](real X, real Y) { return wref::fd1<3>([&](real t) { return fg(X + t, Y); }, hh); };
      auto dY = [&](real X, real Y) { return wref::fd1<3>([&](real t) { return fg(X, Y + t); }, hh); };
      const std::array<real, 3> f0 = fg(x, y), dx = dX(x, y), dy = dY(x, y);
      const std::array<real, 3> dxx = wref::fd1<3>([&](real t) { return dX(x + t, y); }, hh);
      const std::array<real, 3> dyy = wref::fd1<3>([&](real t) { return dY(x, y + t); }, hh);
      const real fd[10] = {f0[0], f0[1], f0[2], dx[1], dx[2], dy[2], dxx[1], dxx[2], dyy[1], dyy[2]};
      double e = std::fmax((double)std::fabs(dx[0] - f0[1]), (double)std::fabs(dy[0] - f0[2]));
      for (int k = 0; k < 10; k++) e = std::fmax(e, (double)std::fabs(s.jet[10 * w + k] - fd[k]));
      wjet.add(e, i);
    }
  }
  /* rest configuration: all angles 0 on flat ground, contact chain at u = pi/2, v = 3pi/2,
     psi = -pi under each attachment point: R = identity, residual 0 (docs/design.md §4.4) */
  {
    rref::Robot R(wref::terrain_plane(0, 0, 0), rref::default_params());
    const rref::P27 p = rref::default_params();
    Q27 q{};
    const real pl = 3.141592653589793238462643383279502884L;
    for (int w = 0; w < 3; w++) {
      q[5 * w] = pl / 2;
      q[5 * w + 1] = 1.5L * pl;
      q[5 * w + 2] = p[rref::RP_P + 3 * w];
      q[5 * w + 3] = p[rref::RP_P + 3 * w + 1];
      q[5 * w + 4] = -pl;
    }
    q[rref::RQ_ZC] = p[rref::RP_R1] + p[rref::RP_R2];
    std::array<real, NH> r = R.residual(q);
    real m = 0;
    for (int k = 0; k < NH; k++) m = std::fmax(m, std::fabs(r[k]));
    for (int w = 0; w < 3; w++) {
      wref::Pose P = R.contact_pose(q, w);
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) m = std::fmax(m, std::fabs(P.R[a][b] - (a == b ? 1 : 0)));
    }
    if (verbose()) std::printf("  %-44s %.3e\n", "ref rest configuration |r|, |R - I|", (double)m);
    ck_assert_msg(m < 1e-17L, "rest configuration: %Lg", m);
  }
  CHECK_WORST(wquad, 1e-15);
  CHECK_WORST(wpar, 1e-15);
  CHECK_WORST(wke, 1e-15);
  CHECK_WORST(wfull, 1e-15);
  CHECK_WORST(wpose, 1e-17);
  CHECK_WORST(wwM, 1e-15);
  CHECK_WORST(wwh, 1e-13);
  CHECK_WORST(wwP, 1e-15);
  CHECK_WORST(wpos, 1e-15);
  CHECK_WORST(wjet, 1e-13);
}
END_TEST

/* ---------------- the model against the reference ---------------- */

START_TEST(kernel_mass) {
  Worst wM{"M", 0, -1}, wMe{"M, entrywise", 0, -1}, ws{"M - M^T (rel)", 0, -1},
      wpd{"M -lambda_min/lambda_max", -1, -1}, wblk{"M off-block entries / |M|", 0, -1};
  static real M[NQ * NQ];
  for (int i = 0; i < N_STATES; i++) {
    RState s = robot_state(i);
    rref::Robot R(s.ter, s.lp);
    Kern k;
    model_kernels(s, &k);
    R.mass(s.lq, M);
    wM.add(rel_err(k.M.data(), M, NQ * NQ), i);
    wMe.add(ent_err(k.M.data(), M, NQ * NQ), i);
    ws.add((k.M - k.M.transpose()).norm() / k.M.norm(), i);
    Eigen::Matrix<double, 27, 27> Ms = (k.M + k.M.transpose()) / 2;
    Eigen::LLT<Eigen::Matrix<double, 27, 27>> llt(Ms);
    double lmin, lmax;
    sym_eig_range<27>(Ms, &lmin, &lmax);
    wpd.add(llt.info() == Eigen::Success ? -lmin / lmax : 1.0, i);
    /* each wheel's 5x5 block couples to nothing else; the platform side is its own 12x12 block */
    double off = 0;
    for (int a = 0; a < NQ; a++)
      for (int b = 0; b < NQ; b++)
        if (group(a) != group(b)) off = std::fmax(off, std::fabs(k.M(a, b)));
    wblk.add(off / k.M.norm(), i);
  }
  CHECK_WORST(wM, TOL);
  CHECK_WORST(wMe, TOL);
  CHECK_WORST(ws, 1e-15);
  CHECK_WORST(wpd, -1e-6); /* lambda_min > 1e-6 lambda_max at every state */
  CHECK_WORST(wblk, 0.0);  /* exactly zero */
}
END_TEST

START_TEST(kernel_bias) {
  Worst wh{"h", 0, -1}, whe{"h, entrywise", 0, -1}, wg{"h at qd = 0 (gravity)", 0, -1},
      wkc{"h independent of k, c", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    RState s = robot_state(i);
    rref::Robot R(s.ter, s.lp);
    Kern k;
    model_kernels(s, &k);
    real h[NQ];
    R.bias(s.lq, s.lqd, h);
    wh.add(rel_err(k.h.data(), h, NQ), i);
    whe.add(ent_err(k.h.data(), h, NQ), i);
    if (i % 6 == 0) { /* gravity alone: h(q, 0) = dPE/dq */
      RState z = s;
      for (int j = 0; j < NQ; j++) {
        z.qd[j] = 0;
        z.lqd[j] = 0;
      }
      R.bias(z.lq, z.lqd, h);
      Kern kz;
      model_kernels(z, &kz);
      wg.add(rel_err(kz.h.data(), h, NQ), i);
      /* the spring-damper is an applied force (Q), not part of h */
      RState t = s;
      t.p[rref::RP_K1] *= 3;
      t.p[rref::RP_K2] += 7;
      t.p[rref::RP_C1] *= 2;
      t.p[rref::RP_C2] += 1;
      Kern kt;
      model_kernels(t, &kt);
      wkc.add((kt.h - k.h).norm() / k.h.norm(), i);
    }
  }
  CHECK_WORST(wh, TOL);
  CHECK_WORST(whe, TOL);
  CHECK_WORST(wg, TOL);
  CHECK_WORST(wkc, 0.0);
}
END_TEST

START_TEST(kernel_cons) {
  Worst wP{"Psi", 0, -1}, wPe{"Psi, entrywise", 0, -1}, wPd{"Psidot qd", 0, -1},
      wPde{"Psidot qd, entrywise", 0, -1}, wcc{"constraint() vs kernels().Psi", 0, -1},
      wzero{"Psi zero pattern (other wheels' columns)", 0, -1};
  static real Psi[NC * NQ];
  for (int i = 0; i < N_STATES; i++) {
    RState s = robot_state(i);
    rref::Robot R(s.ter, s.lp);
    Kern k;
    model_kernels(s, &k);
    R.cons(s.lq, Psi);
    std::array<real, NC> pd = R.cons_dot(s.lq, s.lqd);
    wP.add(rel_err(k.Psi.data(), Psi, NC * NQ), i);
    wPe.add(ent_err(k.Psi.data(), Psi, NC * NQ), i);
    wPd.add(rel_err(k.psidot_qd.data(), pd.data(), NC), i);
    wPde.add(ent_err(k.psidot_qd.data(), pd.data(), NC), i);
    double Pc[NC * NQ];
    wmr::RobotModel::constraint(s.q, s.jet, s.p, Pc);
    wcc.add(rel_diff_d(Pc, k.Psi.data(), NC * NQ), i);
    /* wheel w's rows (6w..6w+5, 18+2w, 19+2w) see no other wheel's contact coordinates; the
       no-slip rows see no platform-side coordinate */
    double z = 0;
    for (int r = 0; r < NC; r++) {
      const int w = r < 18 ? r / 6 : (r - 18) / 2;
      for (int c = 0; c < NQ; c++)
        if ((group(c) < 3 && group(c) != w) || (r >= 18 && group(c) == 3))
          z = std::fmax(z, std::fabs(k.Psi(r, c)));
    }
    wzero.add(z, i);
  }
  CHECK_WORST(wP, TOL);
  CHECK_WORST(wPe, TOL);
  CHECK_WORST(wPd, TOL);
  CHECK_WORST(wPde, TOL);
  CHECK_WORST(wcc, 1e-15);
  CHECK_WORST(wzero, 0.0);
}
END_TEST

START_TEST(kernel_holonomic) {
  Worst wr{"r", 0, -1}, wre{"r, entrywise", 0, -1}, wJ{"J = dr/dq", 0, -1},
      wJe{"J, entrywise", 0, -1}, wpos{"model Psi position rows vs model J rows", 0, -1},
      wg{"ground(k) = (ug_k, vg_k)", 0, -1};
  static real J[NH * NQ];
  for (int i = 0; i < N_STATES; i++) {
    RState s = robot_state(i);
    rref::Robot R(s.ter, s.lp);
    double r[NH], Jm[NH * NQ];
    wmr::RobotModel::holonomic(s.q, s.jet, s.p, r, Jm);
    std::array<real, NH> rr = R.residual(s.lq);
    R.residual_jac(s.lq, J);
    wr.add(rel_err(r, rr.data(), NH), i);
    wre.add(ent_err(r, rr.data(), NH), i);
    wJ.add(rel_err(Jm, J, NH * NQ), i);
    wJe.add(ent_err(Jm, J, NH * NQ), i);
    Kern k;
    model_kernels(s, &k);
    double a[9 * NQ], b[9 * NQ];
    for (int w = 0; w < 3; w++)
      for (int row = 0; row < 3; row++)
        for (int c = 0; c < NQ; c++) {
          a[NQ * (3 * w + row) + c] = k.Psi(6 * w + row, c);
          b[NQ * (3 * w + row) + c] = Jm[NQ * (6 * w + row) + c];
        }
    wpos.add(rel_diff_d(a, b, 9 * NQ), i);
    double e = 0;
    for (int w = 0; w < 3; w++) {
      double x = -1, y = -1;
      wmr::RobotModel::ground(s.q, w, &x, &y);
      e = std::fmax(e, std::fabs(x - s.q[5 * w + 2]) + std::fabs(y - s.q[5 * w + 3]));
    }
    wg.add(e, i);
  }
  CHECK_WORST(wr, TOL);
  CHECK_WORST(wre, TOL);
  CHECK_WORST(wJ, TOL);
  CHECK_WORST(wJe, TOL);
  CHECK_WORST(wpos, 1e-15);
  CHECK_WORST(wg, 0.0);
}
END_TEST

START_TEST(kernel_manifold) {
  /* On the manifold (r = 0): the holonomic rows of Psi are the time derivative of the residual:
     position rows = J's rows, orientation rows (omega_ct - omega_pl, world) = R J's rows, since
     there d vee(E - E^T)/2 = R^T (omega_ct - omega_pl) dt (E = R_pl^T R_ct = I). Rates in ker Psi
     (solved with the reference) satisfy the model's Psi qd = 0 and J qd = 0; Psi has full rank
     24; and M, h, Psi, Psidot qd, J agree with the reference there too. */
  Worst wres{"place: reference |r|_inf (long double)", 0, -1}, wr{"model |r|_inf on manifold", 0, -1},
      wpsi{"model Psi holonomic rows vs [J_p; R J_o]", 0, -1},
      wref_{"ref Psi holonomic rows vs [J_p; R J_o]", 0, -1},
      wker{"model |Psi qd| / |Psi||qd|", 0, -1}, wjq{"model |J qd| / |J||qd|", 0, -1},
      wrank{"-(sigma_min/sigma_max of Psi)", -1, -1}, wM{"manifold: M", 0, -1},
      wh{"manifold: h", 0, -1}, wP{"manifold: Psi", 0, -1}, wPd{"manifold: Psidot qd", 0, -1},
      wJ{"manifold: J", 0, -1};
  static real M[NQ * NQ], Psi[NC * NQ], J[NH * NQ];
  for (int i = 0; i < N_MANIFOLD; i++) {
    real res;
    RState s = manifold_state(i, &res);
    wres.add(res < 0 ? 1.0 : (double)res, i);
    rref::Robot R(s.ter, s.lp);
    Kern k;
    model_kernels(s, &k);
    double r[NH], Jm[NH * NQ];
    wmr::RobotModel::holonomic(s.q, s.jet, s.p, r, Jm);
    double rm = 0;
    for (int a = 0; a < NH; a++) rm = std::fmax(rm, std::fabs(r[a]));
    wr.add(rm, i);
    Eigen::Map<const Eigen::Matrix<double, NH, NQ, Eigen::RowMajor>> Jmap(Jm);
    R.cons(s.lq, Psi);
    R.residual_jac(s.lq, J);
    double dm = 0, nm = 0;
    real dr = 0, nr = 0;
    for (int w = 0; w < 3; w++) {
      const wref::Pose P = R.contact_pose(s.lq, w);
      for (int row = 0; row < 6; row++)
        for (int c = 0; c < NQ; c++) {
          double want = 0;
          real want_r = 0;
          if (row < 3) {
            want = Jm[NQ * (6 * w + row) + c];
            want_r = J[NQ * (6 * w + row) + c];
          } else
            for (int a = 0; a < 3; a++) {
              want += (double)P.R[row - 3][a] * Jm[NQ * (6 * w + 3 + a) + c];
              want_r += P.R[row - 3][a] * J[NQ * (6 * w + 3 + a) + c];
            }
          const double got = k.Psi(6 * w + row, c);
          const real got_r = Psi[NQ * (6 * w + row) + c];
          dm += (got - want) * (got - want);
          nm += want * want;
          dr += (got_r - want_r) * (got_r - want_r);
          nr += want_r * want_r;
        }
    }
    wpsi.add(std::sqrt(dm / nm), i);
    wref_.add((double)std::sqrt(dr / nr), i);
    Eigen::Map<const Eigen::Matrix<double, 27, 1>> qd(s.qd);
    wker.add((k.Psi * qd).norm() / (k.Psi.norm() * qd.norm()), i);
    wjq.add((Jmap * qd).norm() / (Jmap.norm() * qd.norm()), i);
    double lmin, lmax;
    Eigen::Matrix<double, 24, 24> G = k.Psi * k.Psi.transpose();
    sym_eig_range<24>(G, &lmin, &lmax);
    wrank.add(-std::sqrt(std::fmax(lmin, 0.0) / lmax), i);
    R.mass(s.lq, M);
    wM.add(rel_err(k.M.data(), M, NQ * NQ), i);
    real h[NQ];
    R.bias(s.lq, s.lqd, h);
    wh.add(rel_err(k.h.data(), h, NQ), i);
    wP.add(rel_err(k.Psi.data(), Psi, NC * NQ), i);
    std::array<real, NC> pd = R.cons_dot(s.lq, s.lqd);
    wPd.add(rel_err(k.psidot_qd.data(), pd.data(), NC), i);
    wJ.add(rel_err(Jm, J, NH * NQ), i);
  }
  CHECK_WORST(wres, 1e-17);
  CHECK_WORST(wr, 1e-14);
  CHECK_WORST(wpsi, 1e-12);
  CHECK_WORST(wref_, 1e-14);
  CHECK_WORST(wker, 1e-13);
  CHECK_WORST(wjq, 1e-13);
  CHECK_WORST(wrank, -1e-4);
  CHECK_WORST(wM, TOL);
  CHECK_WORST(wh, TOL);
  CHECK_WORST(wP, TOL);
  CHECK_WORST(wPd, TOL);
  CHECK_WORST(wJ, TOL);
}
END_TEST

/* The run-time platform recursion (lib/platform_kin.hpp) against the SymPy kernels it replaces,
 * output by output, on the 120 off-manifold states: body (M_p, h_p, KE, PE) and chain1..3. */
START_TEST(kernel_platform_vs_symbolic) {
  double worst = 0.0;
  int worst_k = -1;
  for (int i = 0; i < 120; i++) {
    RState s = robot_state(i);
    wmr::PlatformKin pk;
    pk.set(s.q + 15, s.qd + 15);
    double a[158], b[158];
    pk.body(s.qd + 15, s.p, a);
    wmr_gen_robot_body(s.q, s.qd, nullptr, s.p, b);
    double na = 0, nd = 0;
    for (int k = 0; k < 158; k++) na = std::fmax(na, std::fabs(b[k]));
    for (int k = 0; k < 158; k++) {
      const double e = std::fabs(a[k] - b[k]) / (na + 1e-300);
      if (e > nd) nd = e;
      if (e > worst) worst = e, worst_k = k;
    }
    for (int w = 0; w < 3; w++) {
      void (*gen)(const double *, const double *, const double *, const double *, double *) =
          w == 0 ? wmr_gen_robot_chain1 : w == 1 ? wmr_gen_robot_chain2 : wmr_gen_robot_chain3;
      double c[90], g[90];
      pk.chain(w, s.p, c);
      gen(s.q, s.qd, nullptr, s.p, g);
      double n = 0;
      for (int k = 0; k < 90; k++) n = std::fmax(n, std::fabs(g[k]));
      for (int k = 0; k < 90; k++) {
        const double e = std::fabs(c[k] - g[k]) / (n + 1e-300);
        if (e > worst) worst = e, worst_k = 1000 * (w + 1) + k;
      }
    }
  }
  if (verbose()) printf("robot_kernel: platform recursion vs SymPy kernels: worst %.3g (output %d)\n", worst, worst_k);
  ck_assert_msg(worst <= 1e-13, "platform recursion differs from the SymPy kernels by %g (output %d)", worst, worst_k);
}
END_TEST

/* The null-space solve keeps only the columns of kChainCols per wheel: everything else in the
 * chains' Jacobians (and so in Psi's platform block) must be exactly zero. */
START_TEST(kernel_chain_columns) {
  int outside = 0;
  for (int i = 0; i < 120; i++) {
    RState s = robot_state(i);
    for (int w = 0; w < 3; w++) {
      double g[90];
      void (*gen)(const double *, const double *, const double *, const double *, double *) =
          w == 0 ? wmr_gen_robot_chain1 : w == 1 ? wmr_gen_robot_chain2 : wmr_gen_robot_chain3;
      gen(s.q, s.qd, nullptr, s.p, g);  // the SymPy kernel: its zeros are structural
      for (int c = 0; c < 12; c++) {
        bool listed = false;
        for (int j = 0; j < wmr::PlatformKin::NCHAIN_COLS; j++) listed |= wmr::PlatformKin::kChainCols[w][j] == c;
        if (listed) continue;
        for (int r = 0; r < 3; r++) outside += g[12 + 12 * r + c] != 0.0 || g[48 + 12 * r + c] != 0.0;
      }
    }
  }
  ck_assert_msg(outside == 0, "%d Jacobian entries outside PlatformKin::kChainCols are non-zero", outside);
}
END_TEST

extern "C" Suite *robot_kernel_suite(void) {
  Suite *s = suite_create("robot_kernel");
  TCase *tr = tcase_create("reference");
  tcase_set_timeout(tr, 300);
  tcase_add_test(tr, ref_step_sizes);
  tcase_add_test(tr, ref_self_consistency);
  suite_add_tcase(s, tr);
  TCase *tk = tcase_create("model");
  tcase_set_timeout(tk, 300);
  tcase_add_test(tk, kernel_mass);
  tcase_add_test(tk, kernel_bias);
  tcase_add_test(tk, kernel_cons);
  tcase_add_test(tk, kernel_holonomic);
  tcase_add_test(tk, kernel_manifold);
  tcase_add_test(tk, kernel_platform_vs_symbolic);
  tcase_add_test(tk, kernel_chain_columns);
  suite_add_tcase(s, tk);
  return s;
}
