/* wheel_kernel_suite: the SymPy-generated single-wheel kernels (generated/wmr_wheel_kernels.c)
 * against the independent long-double finite-difference reference of tests/ref_wheel.cpp.
 *
 * States: 120 on a sum-of-sines terrain (heights 1.26..2.66 m, slopes up to 0.46, fx fy != 0) and
 * 40 on a tilted plane (slopes 0.3, -0.25), drawn by a seeded LCG (wref::sample_state): u_w in
 * pi/2 +- 0.6, v_w, psi in [-pi, pi), (ug, vg) in [0, 10]^2, qd in [-1.5, 1.5]^5, random
 * g, m, r1, r2. The kernels get the terrain jet at (ug, vg) computed analytically in double.
 *
 * Errors are relative to the 2-norm of the reference quantity, and also entrywise (ent_err:
 * each entry relative to itself plus 1e-3 of the norm, so that small entries such as the
 * rotational part of M are tested too). Tolerance 1e-9 for both; the reference itself is good
 * to ~3e-13 (test ref_step_sizes). Observed with the SymPy kernels (gcc 12, -O2): norm-relative
 * <= 6e-15 for pose, M, h, Psi, obs and 2.3e-13 for Psidot qd (the reference's own floor);
 * entrywise <= 3.5e-12.
 * Set WMR_TEST_VERBOSE=1 to print the worst error of every comparison.
 * In two files sharing test_wheel_kernels.h: this one (the reference against itself, and the
 * suite) and test_wheel_kernels_model.cpp (the kernels against the reference).
 */
#include "test_wheel_kernels.h"

/* ---------------- the reference against itself ---------------- */

START_TEST(ref_step_sizes) {
  /* Same reference at h = 0.02 (used) and h = 0.01: the difference bounds the error of the
     h = 0.02 result (10th-order truncation falls 1000x per halving; what remains is rounding). */
  Worst wM{"ref M, h=0.02 vs 0.01", 0, -1}, wh{"ref bias, h=0.02 vs 0.01", 0, -1},
      wP{"ref Psi, h=0.02 vs 0.01", 0, -1}, wPd{"ref Psidot qd, h=0.02 vs 0.01", 0, -1};
  for (int i = 0; i < N_STATES; i += 8) {
    wref::State st = state_at(i);
    wref::Wheel A(terrain_for(i), st.p, 0.02L), B(terrain_for(i), st.p, 0.01L);
    real M1[25], M2[25], h1[5], h2[5], P1[10], P2[10], c1[2], c2[2];
    A.mass(st.q, M1);
    B.mass(st.q, M2);
    A.bias(st.q, st.qd, h1);
    B.bias(st.q, st.qd, h2);
    A.cons(st.q, P1);
    B.cons(st.q, P2);
    A.cons_dot(st.q, st.qd, c1);
    B.cons_dot(st.q, st.qd, c2);
    wM.add((double)rel_diff(M1, M2, 25), i);
    wh.add((double)rel_diff(h1, h2, 5), i);
    wP.add((double)rel_diff(P1, P2, 10), i);
    wPd.add((double)rel_diff(c1, c2, 2), i);
  }
  CHECK_WORST(wM, 1e-13);
  CHECK_WORST(wh, 1e-11);
  CHECK_WORST(wP, 1e-13);
  CHECK_WORST(wPd, 1e-10);
}
END_TEST

namespace {

/* ref_self_consistency: the jet handed to the kernels, against 10th-order FD of the long-double
   f itself (first partials; higher partials as FD of the analytic long-double gradient) */
double jet_vs_fd(wref::Terrain &ter, const wref::State &st) {
  double jet[10];
  ter.jet((double)st.q[2], (double)st.q[3], jet);
  const real x = (double)st.q[2], y = (double)st.q[3], hh = 0.02L;
  auto fxy = [&](real X, real Y) {
    real gx, gy;
    ter.grad(X, Y, &gx, &gy);
    return std::array<real, 3>{ter.f(X, Y), gx, gy};
  };
  auto dX = [&](real X, real Y) {
    return wref::fd1<3>([&](real s) { return fxy(X + s, Y); }, hh);
  };
  auto dY = [&](real X, real Y) {
    return wref::fd1<3>([&](real s) { return fxy(X, Y + s); }, hh);
  };
  std::array<real, 3> dx = dX(x, y), dy = dY(x, y);
  std::array<real, 3> dxx = wref::fd1<3>([&](real s) { return dX(x + s, y); }, hh);
  std::array<real, 3> dyy = wref::fd1<3>([&](real s) { return dY(x, y + s); }, hh);
  std::array<real, 3> dxy = wref::fd1<3>([&](real s) { return dX(x, y + s); }, hh);
  /* dx = (fx, fxx, fxy), dy = (fy, fxy, fyy), dxx = (fxx, fxxx, fxxy), dyy = (fyy, fxyy, fyyy),
     dxy = (fxy, fxxy, fxyy) */
  real fd[10] = {ter.f(x, y), dx[0], dy[0], dx[1], dx[2], dy[2], dxx[1], dxx[2], dyy[1], dyy[2]};
  double e = 0; /* absolute: the jet entries are O(1) */
  for (int k = 0; k < 10; k++) e = std::fmax(e, (double)std::fabs(jet[k] - fd[k]));
  e = std::fmax(e, (double)std::fabs(dxy[1] - fd[7]));
  e = std::fmax(e, (double)std::fabs(dxy[2] - fd[8]));
  return e;
}

} // namespace

START_TEST(ref_self_consistency) {
  Worst wke{"ref KE direct vs qd'M qd/2", 0, -1}, wquad{"ref KE(2 qd) vs 4 KE(qd)", 0, -1},
      wpar{"ref KE parallelogram law", 0, -1}, wsym{"ref v_c: material FD vs V+w x r", 0, -1},
      wpsi{"ref Psi qd vs tangential v_c", 0, -1}, wz{"ref z1.v_c / |v_c|", 0, -1},
      wcol{"ref Psi psi-column", 0, -1}, wjet{"terrain jet (double) vs FD of f", 0, -1};
  for (int i = 0; i < N_STATES; i += 4) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    real M[25], Psi[10];
    W.mass(st.q, M);
    W.cons(st.q, Psi);
    real ke = W.kinetic(st.q, st.qd), keM = 0;
    for (int a = 0; a < 5; a++)
      for (int b = 0; b < 5; b++) keM += st.qd[a] * M[5 * a + b] * st.qd[b] / 2;
    wke.add((double)(std::fabs(ke - keM) / ke), i);
    Q5 q2, qa, qb, qs, qm;
    wref::Lcg rng(99 + i);
    for (int k = 0; k < 5; k++) {
      q2[k] = 2 * st.qd[k];
      qa[k] = st.qd[k];
      qb[k] = rng.uniform(-1, 1);
      qs[k] = qa[k] + qb[k];
      qm[k] = qa[k] - qb[k];
    }
    wquad.add((double)(std::fabs(W.kinetic(st.q, q2) - 4 * ke) / (4 * ke)), i);
    real kp = W.kinetic(st.q, qs) + W.kinetic(st.q, qm),
         kq = 2 * W.kinetic(st.q, qa) + 2 * W.kinetic(st.q, qb);
    wpar.add((double)(std::fabs(kp - kq) / kq), i);
    V3 v1 = W.slip_world(st.q, st.qd), v2 = W.slip_rigid(st.q, st.qd);
    wsym.add((double)rel_diff(v1.data(), v2.data(), 3), i);
    wref::M33 R01;
    V3 o1;
    W.ground_frame(st.q[2], st.q[3], &R01, &o1);
    real pq[2] = {0, 0};
    for (int j = 0; j < 5; j++) {
      pq[0] += Psi[j] * st.qd[j];
      pq[1] += Psi[5 + j] * st.qd[j];
    }
    real tang[2] = {wref::dot(wref::col(R01, 0), v1), wref::dot(wref::col(R01, 1), v1)};
    wpsi.add((double)rel_diff(pq, tang, 2), i);
    wz.add((double)(std::fabs(wref::dot(wref::col(R01, 2), v1)) / wref::norm(v1)), i);
    real pn = 0;
    for (int k = 0; k < 10; k++) pn += Psi[k] * Psi[k];
    wcol.add((double)(std::hypot(Psi[4], Psi[9]) / std::sqrt(pn)), i);
    wjet.add(jet_vs_fd(ter, st), i);
  }
  CHECK_WORST(wke, 1e-14);
  CHECK_WORST(wquad, 1e-14);
  CHECK_WORST(wpar, 1e-14);
  CHECK_WORST(wsym, 1e-14);
  CHECK_WORST(wpsi, 1e-14);
  CHECK_WORST(wz, 1e-15);
  CHECK_WORST(wcol, 1e-15);
  CHECK_WORST(wjet, 1e-14);
}
END_TEST

extern "C" Suite *wheel_kernel_suite(void) {
  Suite *s = suite_create("wheel_kernel");
  TCase *tr = tcase_create("reference");
  tcase_set_timeout(tr, 300);
  tcase_add_test(tr, ref_step_sizes);
  tcase_add_test(tr, ref_self_consistency);
  suite_add_tcase(s, tr);
  suite_add_tcase(s, wheel_kernel_model_tcase());
  return s;
}
