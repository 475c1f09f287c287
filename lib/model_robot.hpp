// The three-wheeled robot (paper sections 3-5, docs/design.md §4) as a Model for wmr::Solver:
// 27 coordinates, 24 constraints (18 holonomic closure rows, then 6 no-slip rows): the sizes,
// indices and kernel layouts are generated/wmr_robot_meta.h's and *_kernels.h's.
//
// Structure the kernels exploit: each wheel's energy comes from its own contact chain (its five
// contact coordinates and one terrain jet), the rest from the 12 platform-side coordinates, so M is
// block diagonal: three 5x5 wheel blocks and one 12x12 platform block.
#ifndef WMR_MODEL_ROBOT_HPP
#define WMR_MODEL_ROBOT_HPP

#include <Eigen/Core>
#include <cmath>
#include <cstring>

#include "llt.hpp"
#include "platform_kin.hpp"
#include "qr.hpp"
#include "wheel_kin.hpp"
#include "wmr.h"
#include "wmr_robot_kernels.h"
#include "wmr_wheel_kernels.h"

namespace wmr {

struct RobotModel {
  static constexpr int NQ = WMR_GEN_ROBOT_NQ;
  static constexpr int NC = WMR_GEN_ROBOT_NC;
  static constexpr int NH = WMR_GEN_ROBOT_NH;
  static constexpr int NU = WMR_GEN_ROBOT_NU;
  using MassLLT = BlockLLT<5, 5, 5, WMR_GEN_ROBOT_NPLAT>;  // three wheels, then the platform side
  struct Constrained;  // below: the constrained solve in null-space form
  static constexpr int NCONTACT = WMR_GEN_ROBOT_NCONTACT;
  static constexpr int IP = WMR_GEN_ROBOT_IPLAT;  // first platform-side coordinate (theta_1)
  static constexpr int NPL = WMR_GEN_ROBOT_NPLAT;
  // wmr_gen_wheel_dynjac's out[]; its Jacobian part has wmr_gen_wheel_jac's layout
  enum {
    DJ_M = WMR_GEN_WHEEL_DYNJAC_OUT_M, DJ_H = WMR_GEN_WHEEL_DYNJAC_OUT_H, DJ_PSI = WMR_GEN_WHEEL_DYNJAC_OUT_PSI,
    DJ_PSIDOT = WMR_GEN_WHEEL_DYNJAC_OUT_PSIDOT_QD, DJ_JAC = WMR_GEN_WHEEL_DYNJAC_OUT_JV, DJ_N = WMR_GEN_WHEEL_DYNJAC_OUT_N
  };
  static_assert(DJ_N - DJ_JAC == WMR_GEN_WHEEL_JAC_OUT_N, "dynjac ends in jac's layout");
  // the platform chains' out[] (PlatformKin::chain): one layout for the three wheels
  enum {
    PL_R = WMR_GEN_ROBOT_CHAIN1_OUT_R, PL_JV = WMR_GEN_ROBOT_CHAIN1_OUT_JV, PL_JW = WMR_GEN_ROBOT_CHAIN1_OUT_JW,
    PL_JDV = WMR_GEN_ROBOT_CHAIN1_OUT_JDV, PL_JDW = WMR_GEN_ROBOT_CHAIN1_OUT_JDW, PL_N = WMR_GEN_ROBOT_CHAIN1_OUT_N
  };
  static_assert(WMR_GEN_ROBOT_CHAIN2_OUT_N == PL_N && WMR_GEN_ROBOT_CHAIN3_OUT_N == PL_N &&
                    WMR_GEN_ROBOT_CHAIN3_OUT_JDW == PL_JDW, "the chains share a layout");
  // wmr_gen_robot_body's out[]
  enum { B_H = WMR_GEN_ROBOT_BODY_OUT_H, B_KE = WMR_GEN_ROBOT_BODY_OUT_KE, B_PE = WMR_GEN_ROBOT_BODY_OUT_PE, B_N = WMR_GEN_ROBOT_BODY_OUT_N };

  // What the kernels give the constrained solve at one state, in the blocks it uses rather than
  // the dense 27 x 27 M and 24 x 27 Psi, which are three-quarters zeros: zeroing and copying them
  // cost ~36k instructions a step. Psi's rows of wheel i, in Constrained::row's order (its 6
  // closure rows, then its 2 no-slip rows), touch only its own 5 columns (C) and, the closure
  // rows, the 8 platform-side columns PlatformKin::kChainCols[i] (D); M is block diagonal.
  static constexpr int NY = PlatformKin::NCHAIN_COLS;
  struct Kern {
    Eigen::Matrix<double, 5, 5, Eigen::RowMajor> Mw[3];    // (5 x 5) wheel i's block of M
    Eigen::Matrix<double, NPL, NPL, Eigen::RowMajor> Mp;  // (12 x 12) the platform side's block
    Eigen::Matrix<double, NQ, 1> h;                       // (27 x 1) bias: Coriolis/centrifugal + gravity
    Eigen::Matrix<double, 8, 5> C[3];                     // (8 x 5) wheel i's rows of Psi on its columns
    Eigen::Matrix<double, 6, NY> D[3];                    // (6 x 8) its closure rows on kChainCols[i]
    Eigen::Matrix<double, NC, 1> psidot_qd;               // (24 x 1) Psidot qd
  };
  // Psi's row of wheel i's r-th row in Kern::C (6 closure rows, then 2 no-slip rows)
  static int psi_row(int i, int r) { return r < 6 ? 6 * i + r : NH + 2 * i + (r - 6); }

  // The single-wheel kernels' parameter layout (g, mass, tube_radius, rim_radius).
  static void wheel_params(const double *p, double *wp) {
    wp[0] = p[WMR_ROBOT_P_G];
    wp[1] = p[WMR_ROBOT_P_WHEEL_MASS];
    wp[2] = p[WMR_ROBOT_P_TUBE_RADIUS];
    wp[3] = p[WMR_ROBOT_P_RIM_RADIUS];
  }

  static void ground(const double *q, int k, double *x, double *y) {
    *x = q[5 * k + 2];
    *y = q[5 * k + 3];
  }

  // Closure rows of wheel i (6 x 27, into Psi rows 6i..6i+5) and their Jdot qd terms: the wheel's
  // velocity and angular velocity through its contact chain minus the same through the platform.
  // c: the wheel's contact-chain Jacobians (wmr_gen_wheel_jac layout: J_v, J_w, Jdot_v qd, Jdot_w qd);
  // pl: the same through the platform (wmr_gen_robot_chain layout, PlatformKin::chain).
  // As blocks: C's first 6 rows and D (the chains' Jacobians vanish off kChainCols[i]: the test
  // kernel_chain_columns), jd: the 6 closure rows' Jdot qd.
  static void closure_blocks(int i, const double *c, const double *pl, Eigen::Matrix<double, 8, 5> &C,
                             Eigen::Matrix<double, 6, NY> &D, double *jd) {
    const double *Jvp = pl + PL_JV, *Jwp = pl + PL_JW;
    const int *cols = PlatformKin::kChainCols[i];
    for (int r = 0; r < 3; r++) {
      for (int k = 0; k < 5; k++) {
        C(r, k) = c[WMR_GEN_WHEEL_JAC_OUT_JV + r * 5 + k];
        C(3 + r, k) = c[WMR_GEN_WHEEL_JAC_OUT_JW + r * 5 + k];
      }
      for (int j = 0; j < NY; j++) {
        D(r, j) = -Jvp[r * NPL + cols[j]];
        D(3 + r, j) = -Jwp[r * NPL + cols[j]];
      }
      if (jd) {
        jd[r] = c[WMR_GEN_WHEEL_JAC_OUT_JDV + r] - pl[PL_JDV + r];
        jd[3 + r] = c[WMR_GEN_WHEEL_JAC_OUT_JDW + r] - pl[PL_JDW + r];
      }
    }
  }
  // The kernels at (q, qd) in the blocks the solve uses.
  static void kernels(const double *q, const double *qd, const double *jet, const double *p, Kern &k) {
    double wp[4];
    wheel_params(p, wp);
    PlatformKin pk;
    pk.set(q + IP, qd + IP);
    for (int i = 0; i < 3; i++) {
      double o[DJ_N];  // M, h, Psi, Psidot qd, then the Jacobians of wheel i
      wheel::dynjac(q + 5 * i, qd + 5 * i, jet + 10 * i, wp, o);
      k.Mw[i] = Eigen::Map<const Eigen::Matrix<double, 5, 5, Eigen::RowMajor>>(o + DJ_M);
      for (int r = 0; r < 5; r++) k.h(5 * i + r) = o[DJ_H + r];
      for (int r = 0; r < 2; r++) {
        for (int c = 0; c < 5; c++) k.C[i](6 + r, c) = o[DJ_PSI + r * 5 + c];
        k.psidot_qd(NH + 2 * i + r) = o[DJ_PSIDOT + r];
      }
      double pl[PL_N];
      pk.chain(i, p, pl);
      closure_blocks(i, o + DJ_JAC, pl, k.C[i], k.D[i], k.psidot_qd.data() + 6 * i);
    }
    double b[B_N];
    pk.body(qd + IP, p, b);
    k.Mp = Eigen::Map<const Eigen::Matrix<double, NPL, NPL, Eigen::RowMajor>>(b + WMR_GEN_ROBOT_BODY_OUT_M);
    for (int r = 0; r < NPL; r++) k.h(IP + r) = b[B_H + r];
  }
  // The same as the dense M (27 x 27), h, Psi (24 x 27), Psidot qd (the tests' form: the symbolic
  // kernels' layout).
  template <class Dense>
  static void kernels(const double *q, const double *qd, const double *jet, const double *p, Dense &k) {
    Kern b;
    kernels(q, qd, jet, p, b);
    dense_mass(b, k.M);
    dense_psi(b, k.Psi);
    k.h = b.h;
    k.psidot_qd = b.psidot_qd;
  }
  // Psi v from the blocks (what Psi * v gives, without its zeros)
  static Eigen::Matrix<double, NC, 1> psi_times(const Kern &k, const Eigen::Matrix<double, NQ, 1> &v) {
    Eigen::Matrix<double, NC, 1> r;
    for (int i = 0; i < 3; i++) {
      Eigen::Matrix<double, NY, 1> vp;
      for (int j = 0; j < NY; j++) vp[j] = v[IP + PlatformKin::kChainCols[i][j]];
      const Eigen::Matrix<double, 8, 1> w = k.C[i].lazyProduct(v.segment<5>(5 * i));
      const Eigen::Matrix<double, 6, 1> c = k.D[i].lazyProduct(vp);
      for (int a = 0; a < 6; a++) r[6 * i + a] = w[a] + c[a];
      r[NH + 2 * i] = w[6];
      r[NH + 2 * i + 1] = w[7];
    }
    return r;
  }
  // k's Psi, dense (the tests' and consistent_rates' form)
  template <class MatCQ>
  static void dense_psi(const Kern &k, MatCQ &Psi) {
    Psi.setZero();
    for (int i = 0; i < 3; i++) {
      for (int r = 0; r < 8; r++) Psi.template block<1, 5>(psi_row(i, r), 5 * i) = k.C[i].row(r);
      for (int j = 0; j < NY; j++) Psi.template block<6, 1>(6 * i, IP + PlatformKin::kChainCols[i][j]) = k.D[i].col(j);
    }
  }
  // k's M, dense (the position projection's metric, for MassLLT)
  template <class MatQ>
  static void dense_mass(const Kern &k, MatQ &M) {
    M.setZero();
    for (int i = 0; i < 3; i++) M.template block<5, 5>(5 * i, 5 * i) = k.Mw[i];
    M.template block<NPL, NPL>(IP, IP) = k.Mp;
  }

  static void constraint(const double *q, const double *jet, const double *p, double *Psi) {
    Kern k;
    constraint(q, jet, p, k);
    Eigen::Map<Eigen::Matrix<double, NC, NQ, Eigen::RowMajor>> P(Psi);
    dense_psi(k, P);
  }
  // Psi at q into k's blocks (C, D; its M, h and psidot_qd are left as they are)
  static void constraint(const double *q, const double *jet, const double *p, Kern &k) {
    double wp[4], zero[NQ] = {};
    wheel_params(p, wp);
    PlatformKin pk;
    pk.set(q + IP, zero);
    for (int i = 0; i < 3; i++) {
      double c[WMR_GEN_WHEEL_JAC_OUT_N], o[WMR_GEN_WHEEL_CONS_OUT_N], pl[PL_N];
      wheel::geometry(q + 5 * i, jet + 10 * i, wp, nullptr, c, o);
      pk.chain(i, p, pl);
      constraint_blocks(i, o, c, pl, k);
    }
  }
  // Wheel i's 8 rows of Psi into k: its 2 no-slip rows (o: wheel::cons's output) and its 6 closure rows.
  static void constraint_blocks(int i, const double *o, const double *c, const double *pl, Kern &k) {
    for (int r = 0; r < 2; r++)
      for (int a = 0; a < 5; a++) k.C[i](6 + r, a) = o[WMR_GEN_WHEEL_CONS_OUT_PSI + r * 5 + a];
    closure_blocks(i, c, pl, k.C[i], k.D[i], nullptr);
  }

  // Residuals (18): per wheel, centre(contact chain) - centre(platform chain), then
  // vee(E - E^T)/2 with E = R_platform^T R_contact; J = dr/dq exactly: for small world rotations
  // w = dtheta_contact - dtheta_platform, dE = S(R_pl^T w) E and d vee(E - E^T)/2 = (tr E I - E) R_pl^T w / 2.
  // kpsi: if not null, Psi at q into its blocks as well (constraint()), from the same wheel and
  // platform Jacobians.
  static void holonomic(const double *q, const double *jet, const double *p, double *r, double *J,
                        Kern *kpsi = nullptr) {
    double wp[4], zero[NQ] = {};
    wheel_params(p, wp);
    Eigen::Map<Eigen::Matrix<double, NH, NQ, Eigen::RowMajor>> Jm(J);
    Jm.setZero();
    PlatformKin pk;
    pk.set(q + IP, zero);
    for (int i = 0; i < 3; i++) {
      double pose[WMR_GEN_WHEEL_POSE_OUT_N], c[WMR_GEN_WHEEL_JAC_OUT_N], o[WMR_GEN_WHEEL_CONS_OUT_N], pl[PL_N];
      wheel::geometry(q + 5 * i, jet + 10 * i, wp, pose, c, o);
      pk.chain(i, p, pl);
      if (kpsi) constraint_blocks(i, o, c, pl, *kpsi);
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rc(pose + WMR_GEN_WHEEL_POSE_OUT_R), Rpl(pl + PL_R);
      Eigen::Matrix3d E = Rpl.transpose() * Rc;
      for (int a = 0; a < 3; a++) r[6 * i + a] = pose[WMR_GEN_WHEEL_POSE_OUT_PW + a] - pl[WMR_GEN_ROBOT_CHAIN1_OUT_PW + a];
      r[6 * i + 3] = 0.5 * (E(2, 1) - E(1, 2));
      r[6 * i + 4] = 0.5 * (E(0, 2) - E(2, 0));
      r[6 * i + 5] = 0.5 * (E(1, 0) - E(0, 1));
      Eigen::Matrix3d G = 0.5 * (E.trace() * Eigen::Matrix3d::Identity() - E) * Rpl.transpose();
      Eigen::Map<const Eigen::Matrix<double, 3, 5, Eigen::RowMajor>> Jvc(c + WMR_GEN_WHEEL_JAC_OUT_JV), Jwc(c + WMR_GEN_WHEEL_JAC_OUT_JW);
      Eigen::Map<const Eigen::Matrix<double, 3, NPL, Eigen::RowMajor>> Jvp(pl + PL_JV), Jwp(pl + PL_JW);
      Jm.block<3, 5>(6 * i, 5 * i) = Jvc;
      Jm.block<3, NPL>(6 * i, IP) = -Jvp;
      Jm.block<3, 5>(6 * i + 3, 5 * i) = G * Jwc;
      Jm.block<3, NPL>(6 * i + 3, IP) = -G * Jwp;
    }
  }

  static bool upright(const wmr_model *m, const double *q) {
    for (int i = 0; i < 3; i++)
      if (!(std::fabs(q[5 * i] - 1.5707963267948966) < m->max_tilt)) return false;
    return true;
  }

  // tau_1, tau_2 on theta_1, theta_2; tau_3 on phi_3; the flexible couplings on delta_1, delta_2
  // (paper section 4.1, footnote 4): -k_i delta_i - c_i deltadot_i.
  static void applied(const wmr_model *m, const double *q, const double *qd, const double *u, double *Q) {
    const double *p = m->param;
    enum { D1 = WMR_ROBOT_DELTA1, D2 = WMR_ROBOT_DELTA2 };
    for (int i = 0; i < NQ; i++) Q[i] = 0.0;
    Q[WMR_GEN_ROBOT_U_TAU_1_COORD] = u[WMR_GEN_ROBOT_U_TAU_1];
    Q[WMR_GEN_ROBOT_U_TAU_2_COORD] = u[WMR_GEN_ROBOT_U_TAU_2];
    Q[WMR_GEN_ROBOT_U_TAU_3_COORD] = u[WMR_GEN_ROBOT_U_TAU_3];
    Q[D1] = -p[WMR_ROBOT_P_K1] * q[D1] - p[WMR_ROBOT_P_C1] * qd[D1];
    Q[D2] = -p[WMR_ROBOT_P_K2] * q[D2] - p[WMR_ROBOT_P_C2] * qd[D2];
  }
  // Power of the non-conservative forces (actuators and dampers): the spring is in the energy.
  static double power(const wmr_model *m, const double *q, const double *qd, const double *u) {
    const double *p = m->param;
    enum { D1 = WMR_ROBOT_DELTA1, D2 = WMR_ROBOT_DELTA2 };
    return u[WMR_GEN_ROBOT_U_TAU_1] * qd[WMR_GEN_ROBOT_U_TAU_1_COORD] +
           u[WMR_GEN_ROBOT_U_TAU_2] * qd[WMR_GEN_ROBOT_U_TAU_2_COORD] +
           u[WMR_GEN_ROBOT_U_TAU_3] * qd[WMR_GEN_ROBOT_U_TAU_3_COORD] - p[WMR_ROBOT_P_C1] * qd[D1] * qd[D1] -
           p[WMR_ROBOT_P_C2] * qd[D2] * qd[D2];
  }

  static void observe(const wmr_model *m, const double *q, const double *qd, const double *jet, wmr_data *d) {
    const double *p = m->param;
    double wp[4];
    wheel_params(p, wp);
    double ke = 0.0, pe = 0.0;
    for (int i = 0; i < 3; i++) {
      double o[WMR_GEN_WHEEL_OBS_OUT_N];
      wheel::obs(q + 5 * i, qd + 5 * i, jet + 10 * i, wp, o);
      for (int a = 0; a < 3; a++) {
        d->center[i][a] = o[WMR_GEN_WHEEL_OBS_OUT_PW + a];
        d->contact[i][a] = o[WMR_GEN_WHEEL_OBS_OUT_PC + a];
        d->slip[i][a] = o[WMR_GEN_WHEEL_OBS_OUT_SLIP + a];
      }
      ke += o[WMR_GEN_WHEEL_OBS_OUT_KE];
      pe += o[WMR_GEN_WHEEL_OBS_OUT_PE];
    }
    PlatformKin pk;
    pk.set(q + IP, qd + IP);
    double ke_p, pe_p;
    pk.energy(qd + IP, p, &ke_p, &pe_p);
    ke += ke_p;
    pe += pe_p;
    d->ke = ke;
    d->pe = pe;
    enum { D1 = WMR_ROBOT_DELTA1, D2 = WMR_ROBOT_DELTA2 };
    d->energy = ke + pe + 0.5 * (p[WMR_ROBOT_P_K1] * q[D1] * q[D1] + p[WMR_ROBOT_P_K2] * q[D2] * q[D2]);
  }
};

// The constrained solve in null-space form, built on the structure of Psi: wheel i's five contact
// coordinates appear only in its 6 closure rows and its 2 no-slip rows (C_i, 8 x 5), the 12
// platform-side coordinates only in the closure rows (D_i, 8 x 12, last two rows zero). With
// C_i = Q_i [R_i; 0], the rows of wheel i split into
//   R_i a_w + (Q_i^T D_i)_top a_p = (Q_i^T b_i)_top    the wheel's rates, given the platform's;
//   (Q_i^T D_i)_bot a_p = (Q_i^T b_i)_bot              3 rows that constrain the platform.
// The 9 platform rows G (9 x 12) leave 3 degrees of freedom: G^T = U [T; 0], N_p = U [0; I_3],
// and N = (-R_i^-1 (Q_i^T D_i)_top N_p ..., N_p) spans ker Psi (27 x 3). Then
//   qdd = a0 + N nu,  (N^T M N) nu = N^T (Q - h - M a0),  a0 any solution of Psi a0 = -Psidot qd,
// the same qdd as the Lagrange multiplier form (range Psi^T = ker N^T), with a 3 x 3 system in
// place of the 24 x 24 Schur complement, and no inverse formed. lambda, when asked for, follows
// from Psi^T lambda = M qdd + h - Q through the same factors.
struct RobotModel::Constrained {
  using MatQ = Eigen::Matrix<double, NQ, NQ, Eigen::RowMajor>;
  using MatCQ = Eigen::Matrix<double, NC, NQ, Eigen::RowMajor>;
  using VecQ = Eigen::Matrix<double, NQ, 1>;
  using VecC = Eigen::Matrix<double, NC, 1>;
  static constexpr int NR = 8;   // constraint rows touching one wheel: 6 closure, 2 no-slip
  static constexpr int NG = 9;   // platform rows left after the wheels' own: 3 per wheel
  static constexpr int NF = 3;   // degrees of freedom
  // What depends on Psi alone (so on q alone): the step cache keeps it (wmr_data.cache).
  struct PsiPart {
    using WheelQR = HouseQR<NR, 5>;
    using WheelY = Eigen::Matrix<double, NR, NY>;
    using PlatformQR = HouseQR<NPL, NG>;
    using PlatformN = Eigen::Matrix<double, NPL, NF>;
    using WheelN = Eigen::Matrix<double, 5, NF>;
    WheelQR wq[3];                             // C_i = Q_i [R_i; 0]
    // D_i has 8 structurally non-zero columns (PlatformKin::kChainCols): Y keeps only those.
    WheelY Y[3];                               // (8 x 8) Q_i^T D_i on wheel i's columns
    PlatformQR gq;                             // G^T = U [T; 0]
    PlatformN Np;                              // (12 x 3) null space of G
    WheelN Nw[3];                              // (5 x 3) wheel i's rows of N
  } ps;
  static constexpr bool kCachesPsi = true;
  const Kern *K = nullptr;                     // the kernels factor() was given (outlive this)
  Eigen::Matrix<double, NQ, NF> MN;            // (27 x 3) M N
  DenseLLT<NF> lr;                             // N^T M N

  wmr_status factor(const Kern &k, double tol) {
    wmr_status st = factor_psi(k, tol);
    return st != WMR_OK ? st : factor_mass(k, tol);
  }
  // the part of the factorization that depends on Psi alone (into ps)
  wmr_status factor_psi(const Kern &k, double tol) {
    Eigen::Matrix<double, NPL, NG> Gt;
    for (int i = 0; i < 3; i++) {
      if (ps.wq[i].factor(k.C[i], tol) != WMR_OK) return WMR_ERR_SINGULAR;
      const int *cols = PlatformKin::kChainCols[i];
      ps.Y[i].topRows<6>() = k.D[i];
      ps.Y[i].bottomRows<2>().setZero();
      ps.wq[i].apply_qt(ps.Y[i]);
      Gt.middleCols<3>(3 * i).setZero();
      for (int j = 0; j < NY; j++) Gt.block<1, 3>(cols[j], 3 * i) = ps.Y[i].col(j).tail<3>().transpose();
    }
    if (ps.gq.factor(Gt, tol) != WMR_OK) return WMR_ERR_SINGULAR;
    ps.Np.setZero();
    ps.Np.bottomRows<NF>().setIdentity();
    ps.gq.apply_q(ps.Np);
    for (int i = 0; i < 3; i++) {
      Eigen::Matrix<double, NY, NF> Npi;
      for (int j = 0; j < NY; j++) Npi.row(j) = ps.Np.row(PlatformKin::kChainCols[i][j]);
      ps.Nw[i].noalias() = -ps.Y[i].topRows<5>().lazyProduct(Npi);
      solve_r(i, ps.Nw[i]);
    }
    return WMR_OK;
  }
  // the rest, given ps: N^T M N and its factor
  wmr_status factor_mass(const Kern &k, double tol) {
    K = &k;
    MN.middleRows<NPL>(IP).noalias() = k.Mp.lazyProduct(ps.Np);
    Eigen::Matrix<double, NF, NF> Mr = ps.Np.transpose().lazyProduct(MN.middleRows<NPL>(IP));
    for (int i = 0; i < 3; i++) {
      MN.middleRows<5>(5 * i).noalias() = k.Mw[i].lazyProduct(ps.Nw[i]);
      Mr.noalias() += ps.Nw[i].transpose().lazyProduct(MN.middleRows<5>(5 * i));
    }
    return lr.factor(Mr, tol);
  }
  // ps to and from the step cache (wmr_data.cache.factor), field by field: PsiPart's own bytes
  // include alignment padding, which would carry stack garbage into wmr_data.
  template <class P, class F>
  static void fields(P &x, F &&f) {
    for (auto &w : x.wq) PsiPart::WheelQR::fields(w, f);
    for (auto &y : x.Y) f(y.data(), (int)y.size());
    PsiPart::PlatformQR::fields(x.gq, f);
    f(x.Np.data(), (int)x.Np.size());
    for (auto &n : x.Nw) f(n.data(), (int)n.size());
  }
  // what fields() visits, from the same members' types (test_step_cache counts it the other way)
  static constexpr size_t kPsiDoubles =
      3 * PsiPart::WheelQR::kDoubles + 3 * PsiPart::WheelY::SizeAtCompileTime + PsiPart::PlatformQR::kDoubles +
      PsiPart::PlatformN::SizeAtCompileTime + 3 * PsiPart::WheelN::SizeAtCompileTime;
  void save_psi(double *to) const {
    size_t off = 0;
    fields(ps, [&](const double *v, int n) {
      std::memcpy(to + off, v, sizeof(double) * (size_t)n);
      off += (size_t)n;
    });
  }
  void load_psi(const double *from) {
    size_t off = 0;
    fields(ps, [&](double *v, int n) {
      std::memcpy(v, from + off, sizeof(double) * (size_t)n);
      off += (size_t)n;
    });
  }
  template <class Mat>
  void solve_r(int i, Mat &y) const {
    ps.wq[i].solve_t(y);
  }
  // N x for x in R^3
  VecQ times_n(const Eigen::Matrix<double, NF, 1> &x) const {
    VecQ v;
    for (int i = 0; i < 3; i++) v.segment<5>(5 * i).noalias() = ps.Nw[i].lazyProduct(x);
    v.segment<NPL>(IP).noalias() = ps.Np.lazyProduct(x);
    return v;
  }
  Eigen::Matrix<double, NF, 1> times_nt(const VecQ &f) const {
    Eigen::Matrix<double, NF, 1> r = ps.Np.transpose().lazyProduct(f.segment<NPL>(IP));
    for (int i = 0; i < 3; i++) r.noalias() += ps.Nw[i].transpose().lazyProduct(f.segment<5>(5 * i));
    return r;
  }
  VecQ times_m(const VecQ &x) const {
    VecQ v;
    for (int i = 0; i < 3; i++) v.segment<5>(5 * i).noalias() = K->Mw[i].lazyProduct(x.segment<5>(5 * i));
    v.segment<NPL>(IP).noalias() = K->Mp.lazyProduct(x.segment<NPL>(IP));
    return v;
  }

  // a0 with Psi a0 = b: each wheel's rows through Q_i, the platform's minimal-norm part through U.
  void particular(const VecC &b, VecQ &a0) const {
    Eigen::Matrix<double, NR, 1> beta[3];
    Eigen::Matrix<double, NPL, 1> ap;
    for (int i = 0; i < 3; i++) {
      for (int r = 0; r < NR; r++) beta[i][r] = b[psi_row(i, r)];
      ps.wq[i].apply_qt(beta[i]);
      ap.segment<3>(3 * i) = beta[i].bottomRows<3>();
    }
    Eigen::Matrix<double, NG, 1> y = ap.head<NG>();
    ps.gq.solve_tt(y);  // G a_p = g: a_p = U [T^-T g; 0]
    ap.head<NG>() = y;
    ap.tail<NF>().setZero();
    ps.gq.apply_q(ap);
    a0.segment<NPL>(IP) = ap;
    for (int i = 0; i < 3; i++) {
      Eigen::Matrix<double, NY, 1> api;
      for (int j = 0; j < NY; j++) api[j] = ap[PlatformKin::kChainCols[i][j]];
      Eigen::Matrix<double, 5, 1> aw = beta[i].topRows<5>() - ps.Y[i].topRows<5>().lazyProduct(api);
      solve_r(i, aw);
      a0.segment<5>(5 * i) = aw;
    }
  }

  // qdd from M qdd + h = F + Psi^T lambda (F = Q - h given), Psi qdd = -Psidot qd.
  void accel(const Kern &k, const VecQ &F, double *qdd, double *lambda) const {
    VecQ a0;
    particular(-k.psidot_qd, a0);
    const VecQ f = F - times_m(a0);
    const Eigen::Matrix<double, NF, 1> nu = lr.solve(times_nt(f));
    Eigen::Map<VecQ> a(qdd);
    a = a0 + times_n(nu);
    if (!lambda) return;
    // Psi^T lambda = M qdd - F: per wheel, R_i^T (Q_i^T lambda_i)_top = r_w; on the platform,
    // sum_i (Q_i^T D_i)^T (Q_i^T lambda_i) = r_p, whose bottom parts form G^T.
    const VecQ r = times_m(a) - F;
    Eigen::Matrix<double, NR, 1> kap[3];
    Eigen::Matrix<double, NPL, 1> s = r.segment<NPL>(IP);
    for (int i = 0; i < 3; i++) {
      Eigen::Matrix<double, 5, 1> top = r.segment<5>(5 * i);
      ps.wq[i].solve_tt(top);
      kap[i].topRows<5>() = top;
      const Eigen::Matrix<double, NY, 1> si = ps.Y[i].topRows<5>().transpose().lazyProduct(top);
      for (int j = 0; j < NY; j++) s[PlatformKin::kChainCols[i][j]] -= si[j];
    }
    ps.gq.apply_qt(s);
    Eigen::Matrix<double, NG, 1> kb = s.head<NG>();
    ps.gq.solve_t(kb);
    for (int i = 0; i < 3; i++) {
      kap[i].bottomRows<3>() = kb.segment<3>(3 * i);
      ps.wq[i].apply_q(kap[i]);
      for (int r2 = 0; r2 < NR; r2++) lambda[psi_row(i, r2)] = kap[i][r2];
    }
  }
  // qd <- its projection onto ker Psi, minimal in the kinetic-energy metric. Driven by the residual
  // r = Psi qd: with Psi a0 = r, P qd = qd - a0 + P a0 (P = N (N^T M N)^-1 N^T M), which keeps
  // the rounding proportional to r rather than to qd; a second sweep removes what is left.
  // k: the kernels factor() was given (their Psi blocks).
  void project(const Kern &k, double *qd) const {
    Eigen::Map<VecQ> v(qd);
    for (int sweep = 0; sweep < 2; sweep++) {
      VecQ a0;
      particular(psi_times(k, v), a0);
      const Eigen::Matrix<double, NF, 1> x = lr.solve(MN.transpose().lazyProduct(a0));
      v -= a0 - times_n(x);
    }
  }
};

}  // namespace wmr
#endif
