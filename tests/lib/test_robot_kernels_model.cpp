/* robot_kernel_suite's model against the reference: wmr::RobotModel's M, h, Psi, Psidot qd, r, J (off and on the manifold), the platform recursion against the SymPy kernels. */
#include "test_robot_kernels.h"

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

namespace {

/* kernel_manifold, state i: the holonomic rows of the model's Psi (k) and of the reference's (Psi)
   against [J_p; R J_o] of the model's Jm and the reference's J */
void holonomic_rows(const RState &s, rref::Robot &R, const Kern &k, const double *Jm, const real *Psi,
                    const real *J, int i, Worst &wpsi, Worst &wref_) {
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
}

} // namespace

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
    holonomic_rows(s, R, k, Jm, Psi, J, i, wpsi, wref_);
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

extern "C" TCase *robot_kernel_model_tcase(void) {
  TCase *tc = tcase_create("model");
  tcase_set_timeout(tc, 300);
  tcase_add_test(tc, kernel_mass);
  tcase_add_test(tc, kernel_bias);
  tcase_add_test(tc, kernel_cons);
  tcase_add_test(tc, kernel_holonomic);
  tcase_add_test(tc, kernel_manifold);
  tcase_add_test(tc, kernel_platform_vs_symbolic);
  tcase_add_test(tc, kernel_chain_columns);
  return tc;
}
