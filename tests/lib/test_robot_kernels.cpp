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
 * In two files sharing test_robot_kernels.h: this one (the reference against itself, and the
 * suite) and test_robot_kernels_model.cpp (the model against the reference).
 */
#include "test_robot_kernels.h"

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

namespace {

/* ref_self_consistency, per wheel of state i: the contact chain and the wheel blocks of M, h
   (hall, set when i % 30 == 0) and Psi against ref_wheel */
void ref_wheel_blocks(const RState &s, rref::Robot &R, wref::Wheel &W, const real *M, const real *Psi,
                      real *hall, int i, Worst &wpose, Worst &wwM, Worst &wwP, Worst &wwh) {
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
}

/* ref_self_consistency: the jets handed to the model against FD of the long-double terrain */
void ref_jets_vs_fd(const RState &s, int i, Worst &wjet) {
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

/* ref_self_consistency's rest configuration: all angles 0 on flat ground, contact chain at
   u = pi/2, v = 3pi/2, psi = -pi under each attachment point: R = identity, residual 0 (docs/design.md §4.4) */
void ref_rest_configuration() {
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

} // namespace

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
    ref_wheel_blocks(s, R, W, M, Psi, hall, i, wpose, wwM, wwP, wwh);
    real pa[3 * 3 * NQ], pb[3 * 3 * NQ];
    for (int w = 0; w < 3; w++)
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < NQ; c++) {
          pa[NQ * (3 * w + r) + c] = Psi[NQ * (6 * w + r) + c];
          pb[NQ * (3 * w + r) + c] = J[NQ * (6 * w + r) + c];
        }
    wpos.add((double)rel_diff(pa, pb, 9 * NQ), i);
    ref_jets_vs_fd(s, i, wjet);
  }
  ref_rest_configuration();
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

extern "C" Suite *robot_kernel_suite(void) {
  Suite *s = suite_create("robot_kernel");
  TCase *tr = tcase_create("reference");
  tcase_set_timeout(tr, 300);
  tcase_add_test(tr, ref_step_sizes);
  tcase_add_test(tr, ref_self_consistency);
  suite_add_tcase(s, tr);
  suite_add_tcase(s, robot_kernel_model_tcase());
  return s;
}
