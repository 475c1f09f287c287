/* wheel_kernel_suite's kernels against the reference: pose, M, h, Psi, Psidot qd, obs, and the
   consequences of the design (normal slip, jet dependence, energy conservation). */
#include "test_wheel_kernels.h"

/* ---------------- kernels against the reference ---------------- */

START_TEST(kernel_pose) {
  Worst wR{"pose R_0w", 0, -1}, wp{"pose p_w", 0, -1}, wo{"pose R_0w orthonormal", 0, -1},
      we{"pose, entrywise", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[12];
    wmr_gen_wheel_pose(a.q, a.qd, a.jet, a.p, out);
    wref::Pose P = W.pose(st.q);
    real R[9];
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) R[3 * r + c] = P.R[r][c];
    wR.add(rel_err(out, R, 9), i);
    wp.add(rel_err(out + 9, P.p.data(), 3), i);
    we.add(std::fmax(ent_err(out, R, 9), ent_err(out + 9, P.p.data(), 3)), i);
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rk(out);
    wo.add((Rk.transpose() * Rk - Eigen::Matrix3d::Identity()).norm() +
               std::fabs(Rk.determinant() - 1),
           i);
  }
  CHECK_WORST(wR, TOL);
  CHECK_WORST(wp, TOL);
  CHECK_WORST(wo, 1e-13);
  CHECK_WORST(we, TOL);
}
END_TEST

START_TEST(kernel_mass) {
  Worst wM{"mass M", 0, -1}, wMe{"mass M, entrywise", 0, -1}, ws{"mass M - M^T (rel)", 0, -1},
      wpd{"mass -lambda_min/lambda_max", -1, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[25];
    wmr_gen_wheel_mass(a.q, a.qd, a.jet, a.p, out);
    real M[25];
    W.mass(st.q, M);
    wM.add(rel_err(out, M, 25), i);
    wMe.add(ent_err(out, M, 25), i);
    Eigen::Map<const Eigen::Matrix<double, 5, 5, Eigen::RowMajor>> Mk(out);
    ws.add((Mk - Mk.transpose()).norm() / Mk.norm(), i);
    Eigen::Matrix<double, 5, 5> Ms = (Mk + Mk.transpose()) / 2;
    Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(Ms);
    double lmin, lmax;
    sym_eig_range<5>(Ms, &lmin, &lmax);
    /* positive definite: Cholesky succeeds and the smallest eigenvalue is positive */
    wpd.add(llt.info() == Eigen::Success ? -lmin / lmax : 1.0, i);
  }
  CHECK_WORST(wM, TOL);
  CHECK_WORST(wMe, TOL);
  CHECK_WORST(ws, 1e-14);
  CHECK_WORST(wpd, -1e-8); /* lambda_min > 1e-8 lambda_max at every state */
}
END_TEST

START_TEST(kernel_bias) {
  Worst wh{"bias h", 0, -1}, whe{"bias h, entrywise", 0, -1}, wg{"bias at qd=0 (gravity)", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[5];
    wmr_gen_wheel_bias(a.q, a.qd, a.jet, a.p, out);
    real h[5];
    W.bias(st.q, st.qd, h);
    wh.add(rel_err(out, h, 5), i);
    whe.add(ent_err(out, h, 5), i);
    if (i % 4 == 0) { /* gravity part alone: h(q, 0) = dPE/dq */
      Q5 z{};
      double zd[5] = {0, 0, 0, 0, 0};
      W.bias(st.q, z, h);
      wmr_gen_wheel_bias(a.q, zd, a.jet, a.p, out);
      wg.add(rel_err(out, h, 5), i);
    }
  }
  CHECK_WORST(wh, TOL);
  CHECK_WORST(whe, TOL);
  CHECK_WORST(wg, TOL);
}
END_TEST

START_TEST(kernel_cons) {
  Worst wP{"cons Psi", 0, -1}, wPe{"cons Psi, entrywise", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[10];
    wmr_gen_wheel_cons(a.q, a.qd, a.jet, a.p, out);
    real P[10];
    W.cons(st.q, P);
    wP.add(rel_err(out, P, 10), i);
    wPe.add(ent_err(out, P, 10), i);
  }
  CHECK_WORST(wP, TOL);
  CHECK_WORST(wPe, TOL);
}
END_TEST

START_TEST(kernel_cons_dot) {
  Worst wc{"cons_dot Psidot qd", 0, -1}, wce{"cons_dot Psidot qd, entrywise", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[2];
    wmr_gen_wheel_cons_dot(a.q, a.qd, a.jet, a.p, out);
    real c[2];
    W.cons_dot(st.q, st.qd, c);
    wc.add(rel_err(out, c, 2), i);
    wce.add(ent_err(out, c, 2), i);
  }
  CHECK_WORST(wc, TOL);
  CHECK_WORST(wce, TOL);
}
END_TEST

START_TEST(kernel_obs) {
  Worst wpw{"obs p_w", 0, -1}, wpc{"obs p_c", 0, -1}, ws{"obs slip (x1,y1,z1).v_c", 0, -1},
      wke{"obs KE", 0, -1}, wpe{"obs PE", 0, -1}, wst{"obs slip(x1,y1) vs Psi qd", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    double out[11], Psi[10];
    wmr_gen_wheel_obs(a.q, a.qd, a.jet, a.p, out);
    wmr_gen_wheel_cons(a.q, a.qd, a.jet, a.p, Psi);
    real r[11];
    W.obs(st.q, st.qd, r);
    wpw.add(rel_err(out, r, 3), i);
    wpc.add(rel_err(out + 3, r + 3, 3), i);
    ws.add(rel_err(out + 6, r + 6, 3), i);
    wke.add(rel_err(out + 9, r + 9, 1), i);
    wpe.add(rel_err(out + 10, r + 10, 1), i);
    /* the kernel's own consistency: obs slip tangential = kernel Psi qd */
    real pq[2] = {0, 0};
    for (int j = 0; j < 5; j++) {
      pq[0] += Psi[j] * a.qd[j];
      pq[1] += Psi[5 + j] * a.qd[j];
    }
    wst.add(rel_err(out + 6, pq, 2), i);
  }
  CHECK_WORST(wpw, TOL);
  CHECK_WORST(wpc, TOL);
  CHECK_WORST(ws, TOL);
  CHECK_WORST(wke, TOL);
  CHECK_WORST(wpe, TOL);
  CHECK_WORST(wst, 1e-12);
}
END_TEST

START_TEST(kernel_normal_slip_vanishes) {
  /* z1 . v_c = 0 for ARBITRARY qd (the parametrization keeps the surfaces tangent), relative to
     the velocity scale |V_w| + (r1 + r2)|omega| of points near the contact. Each state is tried
     with its qd and with 4 more random qd, including slipping ones. */
  Worst wz{"obs z1.v_c / velocity scale", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    KArgs a = kargs(ter, st);
    wref::Lcg rng(1234567 + i);
    for (int rep = 0; rep < 5; rep++) {
      Q5 qd = st.qd;
      if (rep > 0)
        for (int k = 0; k < 5; k++) qd[k] = rng.uniform(-3, 3);
      double qdd[5], out[11];
      for (int k = 0; k < 5; k++) qdd[k] = (double)qd[k];
      wmr_gen_wheel_obs(a.q, qdd, a.jet, a.p, out);
      real scale = wref::norm(W.vel_centre(st.q, qd)) +
                   (st.p.r1 + st.p.r2) * wref::norm(W.omega_world(st.q, qd));
      wz.add((double)(std::fabs(out[8]) / scale), i);
    }
  }
  CHECK_WORST(wz, 1e-13);
}
END_TEST

START_TEST(kernel_design_consequences) {
  /* docs/design.md §3.4, with the generated pose: (a) the contact point in {w} is
     (r1 cos u, -(r2 + r1 sin u) cos v, (r2 + r1 sin u) sin v), a point of the torus with axle x_w;
     (b) the ground normal seen from {w} is minus the torus outward normal
     n_t = (cos u, -sin u cos v, sin u sin v); (c) at u = pi/2 the centre is (r1 + r2) above the
     contact along the ground normal, i.e. on flat ground at height f + r1 + r2 straight above. */
  Worst wa{"contact point in {w} = torus formula", 0, -1},
      wtor{"contact point on the torus (implicit)", 0, -1},
      wb{"R_0w^T z1 = -n_torus", 0, -1}, wc{"u=pi/2: p_w = p_c + (r1+r2) z1", 0, -1},
      wflat{"u=pi/2 flat: p_w = (ug, vg, z0+r1+r2)", 0, -1};
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    KArgs a = kargs(ter, st);
    const double r1 = a.p[2], r2 = a.p[3];
    for (int pass = 0; pass < 2; pass++) {
      if (pass == 1) a.q[0] = pi / 2;
      double P[12];
      wmr_gen_wheel_pose(a.q, a.qd, a.jet, a.p, P);
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(P);
      Eigen::Vector3d pw(P[9], P[10], P[11]);
      Eigen::Vector3d pc(a.q[2], a.q[3], a.jet[0]);
      const double fx = a.jet[1], fy = a.jet[2];
      Eigen::Vector3d z1 = Eigen::Vector3d(-fx, -fy, 1).normalized();
      const double u = a.q[0], v = a.q[1], rr = r2 + r1 * std::sin(u);
      Eigen::Vector3d cw = R.transpose() * (pc - pw);
      Eigen::Vector3d cf(r1 * std::cos(u), -rr * std::cos(v), rr * std::sin(v));
      wa.add((cw - cf).norm() / cf.norm(), i);
      double rho = std::hypot(cw(1), cw(2)); /* distance from the axle */
      wtor.add(std::fabs(std::hypot(cw(0), rho - r2) - r1) / r1, i);
      Eigen::Vector3d nt(std::cos(u), -std::sin(u) * std::cos(v), std::sin(u) * std::sin(v));
      wb.add((R.transpose() * z1 + nt).norm(), i);
      if (pass == 1) wc.add((pw - (pc + (r1 + r2) * z1)).norm() / pw.norm(), i);
    }
  }
  /* flat ground */
  wref::Terrain flat = wref::terrain_plane(0.7L, 0, 0);
  for (int i = 0; i < 40; i++) {
    wref::State st = state_at(i);
    st.q[0] = pi / 2;
    KArgs a = kargs(flat, st);
    double P[12];
    wmr_gen_wheel_pose(a.q, a.qd, a.jet, a.p, P);
    Eigen::Vector3d pw(P[9], P[10], P[11]);
    Eigen::Vector3d want(a.q[2], a.q[3], 0.7 + a.p[2] + a.p[3]);
    wflat.add((pw - want).norm() / want.norm(), i);
  }
  CHECK_WORST(wa, 1e-13);
  CHECK_WORST(wtor, 1e-12);
  CHECK_WORST(wb, 1e-13);
  CHECK_WORST(wc, 1e-13);
  CHECK_WORST(wflat, 1e-14);
}
END_TEST

START_TEST(kernel_jet_dependence) {
  /* Which terrain partials each kernel really needs (perturbing the jet entries beyond them by
     O(1) random amounts): pose and Psi only f, fx, fy (v_c = c_g' ag-dot - R c_w' aw-dot in
     {1}); Psidot qd only up to the second partials (the generated expression does contain
     fxxx..fyyy, with coefficients that cancel identically); M needs the second partials (the
     ground frame turns with the contact point) and h the third (dM/d(ug, vg)). So the C^3
     requirement on the terrain comes from h, not from Psidot as the paper's footnote 1 says. */
  Worst wpose{"pose vs 2nd+3rd partials", 0, -1}, wcons{"Psi vs 2nd+3rd partials", 0, -1},
      wcd{"Psidot qd vs 3rd partials", 0, -1}, wm{"-(M vs 2nd partials)", -1e300, -1},
      wb{"-(h vs 3rd partials)", -1e300, -1};
  for (int i = 0; i < N_SINES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    KArgs a = kargs(ter, st);
    wref::Lcg rng(4242 + i);
    double j2[10], j3[10];
    for (int k = 0; k < 10; k++) {
      j2[k] = a.jet[k] + (k >= 3 ? rng.uniform(-1, 1) : 0.0);
      j3[k] = a.jet[k] + (k >= 6 ? rng.uniform(-1, 1) : 0.0);
    }
    auto cmp = [&](void (*fn)(const double *, const double *, const double *, const double *,
                              double *),
                   const double *jet_b, int n) {
      double o1[25], o2[25];
      fn(a.q, a.qd, a.jet, a.p, o1);
      fn(a.q, a.qd, jet_b, a.p, o2);
      double d = 0, s = 0;
      for (int k = 0; k < n; k++) {
        d += (o1[k] - o2[k]) * (o1[k] - o2[k]);
        s += o1[k] * o1[k];
      }
      return std::sqrt(d / s);
    };
    wpose.add(cmp(wmr_gen_wheel_pose, j2, 12), i);
    wcons.add(cmp(wmr_gen_wheel_cons, j2, 10), i);
    wcd.add(cmp(wmr_gen_wheel_cons_dot, j3, 2), i);
    wm.add(-cmp(wmr_gen_wheel_mass, j2, 25), i);
    wb.add(-cmp(wmr_gen_wheel_bias, j3, 5), i);
  }
  CHECK_WORST(wpose, 1e-15);
  CHECK_WORST(wcons, 1e-13);
  CHECK_WORST(wcd, 1e-11);
  CHECK_WORST(wm, -1e-6); /* they do depend */
  CHECK_WORST(wb, -1e-6);
}
END_TEST

START_TEST(kernel_energy_conservation) {
  /* Free rolling (Q = 0) with the kernels alone: M qdd + h = Psi^T lambda, Psi qdd = -Psidot qd,
     RK4, no projection. No-slip forces do no work, so KE + PE is conserved to the integrator's
     accuracy, and Psi qd stays 0: this ties M, h, Psi and Psidot together dynamically. */
  const wref::Terrain ter = wref::terrain_sines();
  const double p[4] = {9.81, 1.0, 0.05, 0.25};
  typedef Eigen::Matrix<double, 5, 1> V5;
  auto accel = [&](const V5 &q, const V5 &qd, V5 *qdd) {
    double jet[10], M[25], h[5], Psi[10], c[2];
    ter.jet(q(2), q(3), jet);
    wmr_gen_wheel_mass(q.data(), qd.data(), jet, p, M);
    wmr_gen_wheel_bias(q.data(), qd.data(), jet, p, h);
    wmr_gen_wheel_cons(q.data(), qd.data(), jet, p, Psi);
    wmr_gen_wheel_cons_dot(q.data(), qd.data(), jet, p, c);
    Eigen::Matrix<double, 7, 7> K = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> rhs;
    K.block<5, 5>(0, 0) = Eigen::Map<Eigen::Matrix<double, 5, 5, Eigen::RowMajor>>(M);
    Eigen::Map<Eigen::Matrix<double, 2, 5, Eigen::RowMajor>> Ps(Psi);
    K.block<5, 2>(0, 5) = -Ps.transpose();
    K.block<2, 5>(5, 0) = Ps;
    for (int k = 0; k < 5; k++) rhs(k) = -h[k];
    rhs(5) = -c[0];
    rhs(6) = -c[1];
    Eigen::Matrix<double, 7, 1> x = K.partialPivLu().solve(rhs);
    *qdd = x.head<5>();
  };
  auto energy = [&](const V5 &q, const V5 &qd, double *slip) {
    double jet[10], o[11];
    ter.jet(q(2), q(3), jet);
    wmr_gen_wheel_obs(q.data(), qd.data(), jet, p, o);
    *slip = std::hypot(o[6], o[7]);
    return o[9] + o[10];
  };
  V5 q, qd;
  q << 1.5707963267948966 + 0.05, 1.5 * 3.14159265358979, 4.0, 2.0, 0.3;
  /* choose u_w-dot, v_w-dot, psi-dot; solve the no-slip equations for (ug-dot, vg-dot) */
  {
    double jet[10], Psi[10];
    ter.jet(q(2), q(3), jet);
    qd << 0.1, 8.0, 0, 0, 0.2;
    wmr_gen_wheel_cons(q.data(), qd.data(), jet, p, Psi);
    Eigen::Map<Eigen::Matrix<double, 2, 5, Eigen::RowMajor>> Ps(Psi);
    Eigen::Vector2d rhs = -(Ps.col(0) * qd(0) + Ps.col(1) * qd(1) + Ps.col(4) * qd(4));
    Eigen::Matrix2d A;
    A << Ps.col(2), Ps.col(3);
    Eigen::Vector2d x = A.partialPivLu().solve(rhs);
    qd(2) = x(0);
    qd(3) = x(1);
  }
  double slip0;
  const double E0 = energy(q, qd, &slip0);
  const double dt = 1e-3;
  double worst_dE = 0, worst_slip = slip0;
  for (int n = 0; n < 1500; n++) {
    V5 k1q = qd, k1v, k2q, k2v, k3q, k3v, k4q, k4v;
    accel(q, qd, &k1v);
    k2q = qd + dt / 2 * k1v;
    accel(q + dt / 2 * k1q, k2q, &k2v);
    k3q = qd + dt / 2 * k2v;
    accel(q + dt / 2 * k2q, k3q, &k3v);
    k4q = qd + dt * k3v;
    accel(q + dt * k3q, k4q, &k4v);
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    double slip;
    double E = energy(q, qd, &slip);
    worst_dE = std::fmax(worst_dE, std::fabs(E - E0) / std::fabs(E0));
    worst_slip = std::fmax(worst_slip, slip);
  }
  if (verbose())
    std::printf("  energy: 1.5 s RK4 dt=1e-3: |dE|/E0 %.3e, |slip| %.3e m/s, u_w %.4f, "
                "(ug, vg) = (%.3f, %.3f)\n",
                worst_dE, worst_slip, q(0), q(2), q(3));
  ck_assert_msg(std::fabs(q(0) - 1.5707963267948966) < 1.2, "wheel fell over: u_w = %g", q(0));
  ck_assert_msg(worst_dE < 1e-9, "energy drift %.3e", worst_dE);
  ck_assert_msg(worst_slip < 1e-9, "slip drift %.3e m/s", worst_slip);
}
END_TEST

extern "C" TCase *wheel_kernel_model_tcase(void) {
  TCase *tc = tcase_create("kernels");
  tcase_set_timeout(tc, 300);
  tcase_add_test(tc, kernel_pose);
  tcase_add_test(tc, kernel_mass);
  tcase_add_test(tc, kernel_bias);
  tcase_add_test(tc, kernel_cons);
  tcase_add_test(tc, kernel_cons_dot);
  tcase_add_test(tc, kernel_obs);
  tcase_add_test(tc, kernel_normal_slip_vanishes);
  tcase_add_test(tc, kernel_design_consequences);
  tcase_add_test(tc, kernel_jet_dependence);
  tcase_add_test(tc, kernel_energy_conservation);
  return tc;
}
