// The robot's platform side (paper sections 3-4) by forward recursion over its elementary
// rotations, in place of the SymPy kernels wmr_gen_robot_body and wmr_gen_robot_chain1..3, whose
// outputs it reproduces with the same layouts (generated/wmr_robot_kernels.txt). The symbolic
// kernels expand J^T I J and its time derivative into ~6,000 operations; here each frame carries
// its body-frame angular-velocity Jacobian on the few columns it depends on, and the 'Jdot qd'
// bias, so one evaluation is a few hundred multiplications. tests/lib/test_robot_kernels_model.cpp holds
// the two against each other and against the long-double reference.
//
// The frame tree is not written here: tools/model/model_robot.py's FRAMES and WHEELS describe it
// once, the generator emits it as generated/wmr_robot_tree.h (parents, axes, coordinates, inertias,
// hanging frames, chain columns), and eval() walks that table as Pinocchio's forward pass walks
// model.parents, so the symbolic kernels that check this file and this file cannot disagree on the
// vehicle. Today's tree: R_p = Rz(gamma) Ry(beta) Rx(alpha) (eq. 21) through two Euler frames that
// carry no inertia; link_i = R_p Ry(delta_i), actuator_i = link_i Rx(theta_i) for the rear wheels,
// actuator_3 = R_p Rz(phi_3), link_3 = actuator_3 Rx(theta_3) for the steered one; wheel i hangs
// from actuator_1, actuator_2, link_3, its centre at p_c + R_p P_i.
//
// Platform-side coordinates (q[15..26] of the robot, 0..11 here): theta_1, theta_2, theta_3,
// delta_1, delta_2, phi_3, alpha, beta, gamma, x_c, y_c, z_c.
#ifndef WMR_PLATFORM_KIN_HPP
#define WMR_PLATFORM_KIN_HPP

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(): the header stands alone
#include <cmath>

#include "wmr.h"
#include "wmr_robot_kernels.h"
#include "wmr_robot_tree.h"

namespace wmr {

struct PlatformKin {
  static constexpr int NPL = WMR_GEN_ROBOT_NPLAT;
  // The tree, as tools/model/model_robot.py describes it (generated/wmr_robot_tree.h): constexpr,
  // so that eval's loop unrolls into the straight sequence of rotations it stands for.
  static constexpr int NFRAME = WMR_GEN_ROBOT_TREE_NFRAME, NBODY = WMR_GEN_ROBOT_TREE_NBODY;
  static constexpr int NWHEEL = WMR_GEN_ROBOT_TREE_NWHEEL, PLATFORM = WMR_GEN_ROBOT_TREE_PLATFORM;
  static constexpr int kParent[NFRAME] = WMR_GEN_ROBOT_TREE_PARENT;
  static constexpr int kAxis[NFRAME] = WMR_GEN_ROBOT_TREE_AXIS;
  static constexpr int kCoord[NFRAME] = WMR_GEN_ROBOT_TREE_COORD;
  // each frame's principal inertias (Ixx, Iyy, Izz) in the parameter vector, -1: none
  static constexpr int kInertia[NFRAME] = WMR_GEN_ROBOT_TREE_INERTIA;
  static constexpr int kBody[NBODY] = WMR_GEN_ROBOT_TREE_BODY;
  static constexpr int kTrans[3] = WMR_GEN_ROBOT_TREE_TRANSLATION;  // x_c, y_c, z_c
  static constexpr int kHang[NWHEEL] = WMR_GEN_ROBOT_TREE_HANG;
  static constexpr int kAttach[NWHEEL] = WMR_GEN_ROBOT_TREE_ATTACH;
  // The columns wheel i's chain depends on: its hanging frame's rotations and the platform's
  // translation. kernel_chain_columns (tests/lib/test_robot_kernels_model.cpp) checks that the chains'
  // Jacobians vanish outside them; the null-space solve (model_robot.hpp) keeps only these.
  static constexpr int NCHAIN_COLS = WMR_GEN_ROBOT_TREE_NCHAIN_COLS;
  static constexpr int kChainCols[NWHEEL][NCHAIN_COLS] = WMR_GEN_ROBOT_TREE_CHAIN_COLS;
  static_assert(WMR_GEN_ROBOT_TREE_NWHEEL == WMR_GEN_ROBOT_NWHEEL, "one hanging frame per wheel");
  static constexpr int MAXC = WMR_GEN_ROBOT_TREE_MAXDEPTH;  // most columns one frame's rotation depends on
  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;

  struct Frame {
    Mat3 R;                       // world from body
    Eigen::Matrix<double, 3, MAXC> J;  // (3 x nc) body-frame angular-velocity Jacobian on cols[]
    int cols[MAXC];
    int nc;
    Vec3 W;                       // body-frame angular velocity J qd
    Vec3 b;                       // Jdot qd (body frame)
  };

  // child = parent * rot_axis(q_k): Omega_c = Ra^T Omega_p + e qd_k, and with qdd = 0,
  // d/dt Omega_c = Ra^T b_p + (Ra^T Omega_p) x (e qd_k). A rotation about a coordinate axis mixes
  // two components only, so R Ra and Ra^T v are written out on those two.
  static void rotate(const Frame &p, int axis, int k, const double *q, const double *qd, Frame &c) {
    const double s = std::sin(q[k]), co = std::cos(q[k]);
    const int i1 = (axis + 1) % 3, i2 = (axis + 2) % 3;
    auto turn = [&](const Vec3 &v, Vec3 &o) {  // o = Ra^T v
      o[axis] = v[axis];
      o[i1] = co * v[i1] + s * v[i2];
      o[i2] = co * v[i2] - s * v[i1];
    };
    c.R.col(axis) = p.R.col(axis);
    c.R.col(i1) = co * p.R.col(i1) + s * p.R.col(i2);
    c.R.col(i2) = co * p.R.col(i2) - s * p.R.col(i1);
    c.nc = p.nc + 1;
    for (int j = 0; j < p.nc; j++) {
      c.cols[j] = p.cols[j];
      Vec3 o;
      turn(p.J.col(j), o);
      c.J.col(j) = o;
    }
    c.cols[p.nc] = k;
    c.J.col(p.nc).setZero();
    c.J(axis, p.nc) = 1.0;
    Vec3 Wp, bp;
    turn(p.W, Wp);
    turn(p.b, bp);
    c.W = Wp;
    c.W[axis] += qd[k];
    // (Ra^T Omega_p) x (e qd_k), e the unit vector of `axis`
    Vec3 cr;
    cr[axis] = 0.0;
    cr[i1] = Wp[i2] * qd[k];
    cr[i2] = -Wp[i1] * qd[k];
    c.b = bp + cr;
  }

  Frame f[NFRAME];

  // q, qd: the platform-side coordinates and rates (12 each).
  void eval(const double *q, const double *qd) {
    Frame world;
    world.R.setIdentity();
    world.nc = 0;
    world.W.setZero();
    world.b.setZero();
#pragma GCC unroll 16
    for (int k = 0; k < NFRAME; k++) rotate(kParent[k] < 0 ? world : f[kParent[k]], kAxis[k], kCoord[k], q, qd, f[k]);
  }

  // wmr_gen_robot_body's layout: M_p (12x12 row-major), h_p (12), KE, PE. Body-by-body
  // (tools/model/symbolic.py body_dynamics): M += J^T I J, h += J^T (I b + Omega x I Omega); only the
  // platform has mass (links with the platform, actuators with the wheels: paper section 4.1)
  // and it translates along (x_c, y_c, z_c) themselves.
  void body(const double *qd, const double *p, double *out) const {
    Eigen::Map<Eigen::Matrix<double, NPL, NPL, Eigen::RowMajor>> M(out + WMR_GEN_ROBOT_BODY_OUT_M);
    double *h = out + WMR_GEN_ROBOT_BODY_OUT_H;
    M.setZero();
    for (int i = 0; i < NPL; i++) h[i] = 0.0;
    for (int bi = 0; bi < NBODY; bi++) {
      const Frame &fr = f[kBody[bi]];
      const int pi = kInertia[kBody[bi]];
      const Vec3 I(p[pi], p[pi + 1], p[pi + 2]);
      const Vec3 IW = I.cwiseProduct(fr.W);
      const Vec3 g = I.cwiseProduct(fr.b) + fr.W.cross(IW);
      for (int r = 0; r < fr.nc; r++) {
        const Vec3 IJr = I.cwiseProduct(fr.J.col(r));
        for (int c = 0; c < fr.nc; c++) M(fr.cols[c], fr.cols[r]) += fr.J.col(c).dot(IJr);
        h[fr.cols[r]] += fr.J.col(r).dot(g);
      }
    }
    const double m = p[WMR_GEN_ROBOT_TREE_MASS];
    for (int a = 0; a < 3; a++) M(kTrans[a], kTrans[a]) += m;
    h[kTrans[2]] += m * p[WMR_ROBOT_P_G];
    energy(qd, p, out + WMR_GEN_ROBOT_BODY_OUT_KE, out + WMR_GEN_ROBOT_BODY_OUT_PE);
  }
  // body()'s KE and PE alone (the observables need no M or h)
  void energy(const double *qd, const double *p, double *ke_out, double *pe_out) const {
    double ke = 0.0;
    for (int bi = 0; bi < NBODY; bi++) {
      const Frame &fr = f[kBody[bi]];
      const int pi = kInertia[kBody[bi]];
      const Vec3 I(p[pi], p[pi + 1], p[pi + 2]);
      ke += 0.5 * fr.W.dot(I.cwiseProduct(fr.W));
    }
    const double m = p[WMR_GEN_ROBOT_TREE_MASS];
    for (int a = 0; a < 3; a++) ke += 0.5 * m * qd[kTrans[a]] * qd[kTrans[a]];
    *ke_out = ke;
    *pe_out = m * p[WMR_ROBOT_P_G] * pc_[2];
  }

  // wmr_gen_robot_chain<i+1>'s layout: p_w (3), R (3x3 row-major), J_v (3x12 row-major),
  // J_w (3x12 row-major, world), Jdot_v qd (3), Jdot_w qd (3, world). p_w = p_c + R_p P_i:
  // v_w = v_c + omega_p x r, and with qdd = 0, a_w = (R_p b_p) x r + omega_p x (omega_p x r);
  // a frame's world angular acceleration bias is R b (R Omega x Omega vanishes).
  void chain(int i, const double *p, double *out) const {
    const Frame &pl = f[PLATFORM], &fw = f[kHang[i]];
    const double *P = p + kAttach[i];
    const Vec3 r = pl.R * Vec3(P[0], P[1], P[2]);
    for (int a = 0; a < 3; a++) out[WMR_GEN_ROBOT_CHAIN1_OUT_PW + a] = pc_[a] + r[a];
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out + WMR_GEN_ROBOT_CHAIN1_OUT_R) = fw.R;
    Eigen::Map<Eigen::Matrix<double, 3, NPL, Eigen::RowMajor>> Jv(out + WMR_GEN_ROBOT_CHAIN1_OUT_JV),
        Jw(out + WMR_GEN_ROBOT_CHAIN1_OUT_JW);
    Jv.setZero();
    Jw.setZero();
    for (int c = 0; c < fw.nc; c++) Jw.col(fw.cols[c]).noalias() = fw.R * fw.J.col(c);
    for (int c = 0; c < pl.nc; c++) {
      const Vec3 wc = pl.R * pl.J.col(c);
      Jv.col(pl.cols[c]) = wc.cross(r);
    }
    for (int a = 0; a < 3; a++) Jv(a, kTrans[a]) = 1.0;
    const Vec3 w = pl.R * pl.W;
    const Vec3 jdv = (pl.R * pl.b).cross(r) + w.cross(w.cross(r));
    const Vec3 jdw = fw.R * fw.b;
    for (int a = 0; a < 3; a++) {
      out[WMR_GEN_ROBOT_CHAIN1_OUT_JDV + a] = jdv[a];
      out[WMR_GEN_ROBOT_CHAIN1_OUT_JDW + a] = jdw[a];
    }
  }

  // q, qd: the platform-side coordinates and rates (12 each).
  void set(const double *q, const double *qd) {
    eval(q, qd);
    pc_ = Vec3(q[kTrans[0]], q[kTrans[1]], q[kTrans[2]]);
  }

 private:
  Vec3 pc_;  // the platform centre (x_c, y_c, z_c)
};

}  // namespace wmr
#endif
