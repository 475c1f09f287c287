// The single torus wheel's per-evaluation quantities (paper section 2, Appendix A; docs/design.md §3, §6.3)
// by forward recursion along the joint chain {1} -> {2} -> {3} -> {4} -> {w}.
//
// Why: the generated wmr_gen_wheel_dyn/dynjac/jac expand J^T M J and differentiate it
// symbolically (thousands of operations). Only the terrain chain must be symbolic: the ground frame
// {1}, its angular-velocity Jacobian and 'Gdot qd' come from wmr_gen_wheel_ground(_dot); every
// joint then costs one sincos and a few cross products, and M, h follow the Jacobian form of
// tools/model/symbolic.py body_dynamics. The functions are drop-in replacements of the generated
// kernels: same arguments (q, qd, jet, p, out) and the out[] layouts of
// generated/wmr_wheel_kernels.txt:
//   dyn    42  M (5x5), h (5), Psi (2x5), Psidot qd (2)
//   dynjac 78  dyn, then J_v (3x5), J_w in {0} (3x5), Jdot_v qd (3), Jdot_w qd in {0} (3)
//   jac    36  J_v, J_w in {0}, Jdot_v qd, Jdot_w qd
//   mass   25, cons 10, pose 12 (R_0w, p_w), obs 11 (p_w, p_c, slip in {1}, KE, PE)
// mass, cons and pose do not read qd (it may be null). Matrices are row-major.
//
// q = (u_w, v_w, u_g, v_g, psi), p = (g, m, r1 = tube radius, r2 = rim radius), as in the paper.
// Frames (Appendix A; e_i columns of the transforms of tools/model/model_wheel.py):
//   {2} = {1} R_12(psi):   x2 = c x1 - s y1,  y2 = -s x1 - c y1,  z2 = -z1;  origin p_c
//   {3} = {2} R_23(u_w):   x3 = su x2 + cu z1,  y3 = y2,  z3 = cu x2 - su z1;  origin p_c + r1 z1
//   {4} = {3} R_34(v_w):   x4 = x3,  y4 = -sv y3 - cv z3,  z4 = cv y3 - sv z3;  origin p_w
//   {w} = {4} ROT_4W:      xw = -x3 (the axle),  yw = y4,  zw = -z4
// so p_w = p_c + rho, rho = r1 z1 - r2 z3, and the joint rates turn the frames about
//   omega_1 = G (u_g', v_g'),  omega_2 = omega_1 - psi' z1,  omega_3 = omega_2 - u_w' y2,
//   omega = omega_3 - v_w' x3   (the wheel's angular velocity in {0}).
// No I/O, no heap, no globals; fixed-size Eigen only.
#ifndef WMR_WHEEL_KIN_HPP
#define WMR_WHEEL_KIN_HPP

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "wmr_wheel_kernels.h"

namespace wmr {
namespace wheel {

using Vec3 = Eigen::Vector3d;
enum { U = 0, V = 1, UG = 2, VG = 3, PSI = 4 };  // positions in q (paper eq. 10)

// The chain's frames at q (no rates).
struct Frames {
  Vec3 x1, y1, z1, G[2];  // {1}, and omega_1 = G[0] u_g' + G[1] v_g' (generated)
  double cu, su, cv, sv, cp, sp;
  Vec3 x2, y2, x3, z3, y4, z4;
  Vec3 pc, rho;  // contact point (u_g, v_g, f) and p_w - p_c
  Vec3 eu, ev;   // dp_c/du_g = (1, 0, fx), dp_c/dv_g = (0, 1, fy)
  double r1, r2, roll;  // roll = r2 + r1 sin u_w: distance of the contact from the axle
};

// g: wmr_gen_wheel_ground output, R_01 (3x3 row-major) then G (3x2 row-major).
inline void frames(const double *q, const double *jet, const double *p, const double *g, Frames &f) {
  const double *R = g + WMR_GEN_WHEEL_GROUND_OUT_R01, *G = g + WMR_GEN_WHEEL_GROUND_OUT_G;
  f.x1 = Vec3(R[0], R[3], R[6]);
  f.y1 = Vec3(R[1], R[4], R[7]);
  f.z1 = Vec3(R[2], R[5], R[8]);
  f.G[0] = Vec3(G[0], G[2], G[4]);
  f.G[1] = Vec3(G[1], G[3], G[5]);
  // glibc's sincos (GCC fuses sin and cos of one angle in C, not always in C++): one call per joint
  sincos(q[U], &f.su, &f.cu);
  sincos(q[V], &f.sv, &f.cv);
  sincos(q[PSI], &f.sp, &f.cp);
  f.x2 = f.cp * f.x1 - f.sp * f.y1;
  f.y2 = -f.sp * f.x1 - f.cp * f.y1;
  f.x3 = f.su * f.x2 + f.cu * f.z1;
  f.z3 = f.cu * f.x2 - f.su * f.z1;
  f.y4 = -f.sv * f.y2 - f.cv * f.z3;
  f.z4 = f.cv * f.y2 - f.sv * f.z3;
  f.r1 = p[WMR_GEN_WHEEL_P_TUBE_RADIUS];
  f.r2 = p[WMR_GEN_WHEEL_P_RIM_RADIUS];
  f.roll = f.r2 + f.r1 * f.su;
  f.pc = Vec3(q[UG], q[VG], jet[0]);
  f.rho = f.r1 * f.z1 - f.r2 * f.z3;
  f.eu = Vec3(1.0, 0.0, jet[1]);
  f.ev = Vec3(0.0, 1.0, jet[2]);
}

// Vector of {0} in {w} components: R_0w^T v.
inline Vec3 to_body(const Frames &f, const Vec3 &v) { return Vec3(-f.x3.dot(v), f.y4.dot(v), -f.z4.dot(v)); }

// Jacobians, columns in q order: V_w = sum Jv[k] qd_k; omega = sum Jw[k] qd_k in {0}, and the same
// in {w} (Jb, the body rate Omega of body_dynamics). A joint about axis a through point o moves p_w
// by a x (p_w - o): u_w about -y2 through p_c + r1 z1 gives r2 y3 x z3 = r2 x3; psi about -z1
// through p_c gives r2 z1 x z3 = -r2 cu y2; v_w spins the wheel about its own centre (no column).
struct Jacobians {
  Vec3 Jv[5], Jw[5], Jb[5];
};

inline void jacobians(const Frames &f, Jacobians &J) {
  J.Jw[U] = -f.y2;
  J.Jw[V] = -f.x3;
  J.Jw[UG] = f.G[0];
  J.Jw[VG] = f.G[1];
  J.Jw[PSI] = -f.z1;
  J.Jv[U] = f.r2 * f.x3;
  J.Jv[V] = Vec3::Zero();
  J.Jv[UG] = f.eu + f.G[0].cross(f.rho);
  J.Jv[VG] = f.ev + f.G[1].cross(f.rho);
  J.Jv[PSI] = (-f.r2 * f.cu) * f.y2;
  // In {w} the joint axes have constant-looking components: y2 = (0, -sv, -cv), x3 = (-1, 0, 0),
  // z1 = (-cu, su cv, -su sv) (minus the torus normal at the contact, docs/design.md §3.4).
  J.Jb[U] = Vec3(0.0, f.sv, f.cv);
  J.Jb[V] = Vec3(1.0, 0.0, 0.0);
  J.Jb[UG] = to_body(f, f.G[0]);
  J.Jb[VG] = to_body(f, f.G[1]);
  J.Jb[PSI] = Vec3(f.cu, -f.su * f.cv, f.su * f.sv);
}

// Rates along the motion with qdd = 0 (forward velocity / bias-acceleration recursion).
struct Rates {
  Vec3 w1, w2, w3, w;  // angular velocities of {1}, {2}, {3}, {w} in {0}
  Vec3 jdw;            // Jdot_w qd in {0}: d/dt omega
  Vec3 V, jdv;         // V_w = J_v qd and Jdot_v qd
  double fxd, fyd;     // rates of fx, fy
};

// gdot: 'Gdot qd' (wmr_gen_wheel_ground_dot).
inline void rates(const Frames &f, const Jacobians &J, const double *qd, const double *jet, const double *gdot,
                  Rates &r) {
  const double ud = qd[U], vd = qd[V], ugd = qd[UG], vgd = qd[VG], pd = qd[PSI];
  r.fxd = jet[3] * ugd + jet[4] * vgd;
  r.fyd = jet[4] * ugd + jet[5] * vgd;
  r.w1 = f.G[0] * ugd + f.G[1] * vgd;
  r.w2 = r.w1 - pd * f.z1;
  r.w3 = r.w2 - ud * f.y2;
  r.w = r.w3 - vd * f.x3;
  // Each joint axis is fixed in its parent frame: d/dt (a_k qd_k) = omega_parent x a_k qd_k.
  const Vec3 a1(gdot[0], gdot[1], gdot[2]);
  const Vec3 a3 = a1 - pd * r.w1.cross(f.z1) - ud * r.w2.cross(f.y2);
  r.jdw = a3 - vd * r.w3.cross(f.x3);
  r.V = J.Jv[U] * ud + J.Jv[UG] * ugd + J.Jv[VG] * vgd + J.Jv[PSI] * pd;
  // Points: p_c'' = (0, 0, u_g' fx' + v_g' fy'); p_c + r1 z1 rides on {1}, p_w = that - r2 z3 on {3}.
  const Vec3 d1 = f.r1 * f.z1, d3 = -f.r2 * f.z3;
  Vec3 acc(0.0, 0.0, ugd * r.fxd + vgd * r.fyd);
  acc += a1.cross(d1) + r.w1.cross(r.w1.cross(d1));
  r.jdv = acc + a3.cross(d3) + r.w3.cross(r.w3.cross(d3));
}

// No slip (paper eq. 18): v_c = V_w + omega x (p_c - p_w) = A qd. With the columns above,
// A = J_v + rho x J_w collapses to: u_w: -r1 x2; v_w: roll y2 (rolling on the rim); u_g, v_g:
// dp_c/du_g, dp_c/dv_g; psi: 0 (spinning about the normal through the contact does not slip).
// Psi = [x1^T A; y1^T A], with x1.x2 = cp, x1.y2 = y1.x2 = -sp, y1.y2 = -cp.
inline void cons_rows(const Frames &f, double *Psi) {
  Psi[0] = -f.r1 * f.cp;
  Psi[1] = -f.roll * f.sp;
  Psi[2] = f.x1.dot(f.eu);
  Psi[3] = f.x1.dot(f.ev);
  Psi[4] = 0.0;
  Psi[5] = f.r1 * f.sp;
  Psi[6] = -f.roll * f.cp;
  Psi[7] = f.y1.dot(f.eu);
  Psi[8] = f.y1.dot(f.ev);
  Psi[9] = 0.0;
}

inline Vec3 contact_velocity(const Frames &f, const double *qd) {
  return (-f.r1 * qd[U]) * f.x2 + (f.roll * qd[V]) * f.y2 + qd[UG] * f.eu + qd[VG] * f.ev;
}

// Psidot qd = d/dt (Psi qd) along the motion with qdd = 0: (x1' . v_c + x1 . v_c', y1' . v_c +
// y1 . v_c'). qd is not in ker Psi at the RK4 stages, so the x1', y1' terms stay.
inline void cons_rates(const Frames &f, const Rates &r, const double *qd, double *out) {
  const double ud = qd[U], vd = qd[V];
  const Vec3 vc = contact_velocity(f, qd);
  Vec3 vcd = (-f.r1 * ud) * r.w2.cross(f.x2) + (f.r1 * f.cu * ud * vd) * f.y2 + (f.roll * vd) * r.w2.cross(f.y2);
  vcd.z() += qd[UG] * r.fxd + qd[VG] * r.fyd;
  out[0] = r.w1.cross(f.x1).dot(vc) + f.x1.dot(vcd);
  out[1] = r.w1.cross(f.y1).dot(vc) + f.y1.dot(vcd);
}

// Torus inertia in {w} (paper, after eq. 16; x_w the axle): diag(a, b, b).
inline Vec3 inertia(const double *p) {
  const double m = p[WMR_GEN_WHEEL_P_MASS], r1 = p[WMR_GEN_WHEEL_P_TUBE_RADIUS], r2 = p[WMR_GEN_WHEEL_P_RIM_RADIUS];
  const double a = m * (3 * r1 * r1 + 4 * r2 * r2) / 4, b = m * (5 * r1 * r1 + 4 * r2 * r2) / 8;
  return Vec3(a, b, b);
}

// M = m J_v^T J_v + J_b^T I J_b (paper eq. 16, symmetric by construction). v_w spins the wheel
// about its axle without moving the centre (J_v[V] = 0, J_b[V] = e_x), so its row is I_xx J_b[k].x.
inline void mass_matrix(const Jacobians &J, const double *p, double *M) {
  const double m = p[1];
  const Vec3 I = inertia(p);
  // Written out pair by pair: -O2 does not unroll the loops, and the index arithmetic cost as much
  // as the products.
  auto put = [&](int i, int j) {
    const Vec3 &vi = J.Jv[i], &vj = J.Jv[j], &bi = J.Jb[i], &bj = J.Jb[j];
    M[5 * i + j] = M[5 * j + i] = m * (vi(0) * vj(0) + vi(1) * vj(1) + vi(2) * vj(2)) +
                                  (I(0) * bi(0) * bj(0) + I(1) * bi(1) * bj(1) + I(2) * bi(2) * bj(2));
  };
  put(U, U), put(U, UG), put(U, VG), put(U, PSI);
  put(UG, UG), put(UG, VG), put(UG, PSI);
  put(VG, VG), put(VG, PSI);
  put(PSI, PSI);
  for (int k : {U, UG, VG, PSI}) M[5 * k + V] = M[5 * V + k] = I(0) * J.Jb[k](0);
  M[5 * V + V] = I(0);
}

// h = m J_v^T (Jdot_v qd + g e_z) + J_b^T (I Jdot_b qd + Omega x I Omega) (body_dynamics; paper eq. 5
// with PE = m g z_w, eq. 17). In {w}: Omega = R^T omega and Jdot_b qd = R^T Jdot_w qd (the
// omega x omega term of d/dt R^T vanishes).
inline void bias(const Frames &f, const Jacobians &J, const Rates &r, const double *p, double *h) {
  const double g = p[WMR_GEN_WHEEL_P_G], m = p[WMR_GEN_WHEEL_P_MASS];
  const Vec3 I = inertia(p);
  const Vec3 W = to_body(f, r.w);
  const Vec3 T = I.cwiseProduct(to_body(f, r.jdw)) + W.cross(I.cwiseProduct(W));
  const Vec3 F = m * (r.jdv + Vec3(0.0, 0.0, g));
  for (int k : {U, UG, VG, PSI}) h[k] = J.Jb[k].dot(T) + J.Jv[k].dot(F);
  h[V] = T(0);  // J_v[V] = 0, J_b[V] = e_x
}

inline void jac_out(const Jacobians &J, const Rates &r, double *o) {
  for (int a = 0; a < 3; a++) {
    for (int k = 0; k < 5; k++) {
      o[WMR_GEN_WHEEL_JAC_OUT_JV + 5 * a + k] = J.Jv[k](a);
      o[WMR_GEN_WHEEL_JAC_OUT_JW + 5 * a + k] = J.Jw[k](a);
    }
    o[WMR_GEN_WHEEL_JAC_OUT_JDV + a] = r.jdv(a);
    o[WMR_GEN_WHEEL_JAC_OUT_JDW + a] = r.jdw(a);
  }
}

// The frames at q (the ground chain generated, the joints here); with rates, also the Jacobians
// and the 'qdd = 0' rates at (q, qd).
inline void at_q(const double *q, const double *jet, const double *p, Frames &f) {
  double g[WMR_GEN_WHEEL_GROUND_OUT_N];
  wmr_gen_wheel_ground(q, nullptr, jet, p, g);
  frames(q, jet, p, g, f);
}
inline void at_q_qd(const double *q, const double *qd, const double *jet, const double *p, Frames &f, Jacobians &J,
                    Rates &r) {
  double g[WMR_GEN_WHEEL_GROUND_OUT_N], gdot[WMR_GEN_WHEEL_GROUND_DOT_OUT_N];
  wmr_gen_wheel_ground(q, qd, jet, p, g);
  wmr_gen_wheel_ground_dot(q, qd, jet, p, gdot);
  frames(q, jet, p, g, f);
  jacobians(f, J);
  rates(f, J, qd, jet, gdot, r);
}

template <bool WITH_JAC>
inline void dynamics(const double *q, const double *qd, const double *jet, const double *p, double *out) {
  Frames f;
  Jacobians J;
  Rates r;
  at_q_qd(q, qd, jet, p, f, J, r);
  // dyn's layout, and dynjac's (the same, then jac's)
  static_assert(WMR_GEN_WHEEL_DYN_OUT_N == WMR_GEN_WHEEL_DYNJAC_OUT_JV && WMR_GEN_WHEEL_DYN_OUT_PSIDOT_QD ==
                    WMR_GEN_WHEEL_DYNJAC_OUT_PSIDOT_QD, "dynjac = dyn, then jac");
  mass_matrix(J, p, out + WMR_GEN_WHEEL_DYN_OUT_M);
  bias(f, J, r, p, out + WMR_GEN_WHEEL_DYN_OUT_H);
  cons_rows(f, out + WMR_GEN_WHEEL_DYN_OUT_PSI);
  cons_rates(f, r, qd, out + WMR_GEN_WHEEL_DYN_OUT_PSIDOT_QD);
  if (WITH_JAC) jac_out(J, r, out + WMR_GEN_WHEEL_DYNJAC_OUT_JV);
}

// ---- drop-in replacements of the generated kernels -----------------------------------------

inline void dyn(const double *q, const double *qd, const double *jet, const double *p, double *out) {
  dynamics<false>(q, qd, jet, p, out);
}

inline void dynjac(const double *q, const double *qd, const double *jet, const double *p, double *out) {
  dynamics<true>(q, qd, jet, p, out);
}

inline void jac(const double *q, const double *qd, const double *jet, const double *p, double *out) {
  Frames f;
  Jacobians J;
  Rates r;
  at_q_qd(q, qd, jet, p, f, J, r);
  jac_out(J, r, out);
}

inline void mass(const double *q, const double *, const double *jet, const double *p, double *out) {
  Frames f;
  at_q(q, jet, p, f);
  Jacobians J;
  jacobians(f, J);
  mass_matrix(J, p, out);
}

inline void cons(const double *q, const double *, const double *jet, const double *p, double *out) {
  Frames f;
  at_q(q, jet, p, f);
  cons_rows(f, out);
}

inline void pose_out(const Frames &f, double *out) {
  for (int a = 0; a < 3; a++) {
    out[WMR_GEN_WHEEL_POSE_OUT_R + 3 * a + 0] = -f.x3(a);
    out[WMR_GEN_WHEEL_POSE_OUT_R + 3 * a + 1] = f.y4(a);
    out[WMR_GEN_WHEEL_POSE_OUT_R + 3 * a + 2] = -f.z4(a);
    out[WMR_GEN_WHEEL_POSE_OUT_PW + a] = f.pc(a) + f.rho(a);
  }
}

inline void pose(const double *q, const double *, const double *jet, const double *p, double *out) {
  Frames f;
  at_q(q, jet, p, f);
  pose_out(f, out);
}

// What the holonomic residuals and Psi need at q, from one pass along the chain: pose's output
// (if pose is not null), jac's J_v and J_w (its Jdot qd entries are not written: they need qd)
// and cons's rows; the same bits as pose(), jac() and cons() give.
inline void geometry(const double *q, const double *jet, const double *p, double *pose, double *jac, double *cons) {
  Frames f;
  at_q(q, jet, p, f);
  if (pose) pose_out(f, pose);
  Jacobians J;
  jacobians(f, J);
  for (int a = 0; a < 3; a++)
    for (int k = 0; k < 5; k++) {
      jac[WMR_GEN_WHEEL_JAC_OUT_JV + 5 * a + k] = J.Jv[k](a);
      jac[WMR_GEN_WHEEL_JAC_OUT_JW + 5 * a + k] = J.Jw[k](a);
    }
  cons_rows(f, cons);
}

// p_w (3), p_c (3), slip (x1, y1, z1 components of v_c) (3), KE, PE.
inline void obs(const double *q, const double *qd, const double *jet, const double *p, double *out) {
  Frames f;
  at_q(q, jet, p, f);
  Jacobians J;
  jacobians(f, J);
  const Vec3 pw = f.pc + f.rho;
  const Vec3 vc = contact_velocity(f, qd);
  Vec3 V = Vec3::Zero(), w = Vec3::Zero();
  for (int k = 0; k < 5; k++) {
    V += J.Jv[k] * qd[k];
    w += J.Jw[k] * qd[k];
  }
  const Vec3 W = to_body(f, w), I = inertia(p);
  for (int a = 0; a < 3; a++) {
    out[WMR_GEN_WHEEL_OBS_OUT_PW + a] = pw(a);
    out[WMR_GEN_WHEEL_OBS_OUT_PC + a] = f.pc(a);
  }
  // the tangential components in the form of Psi's rows (x1.x2 = cos psi, ... substituted):
  // fewer roundings than projecting the assembled vector, so the observable is as tight as Psi qd
  double Psi[WMR_GEN_WHEEL_CONS_OUT_N];
  cons_rows(f, Psi);
  double *slip = out + WMR_GEN_WHEEL_OBS_OUT_SLIP;
  slip[0] = Psi[0] * qd[0] + Psi[1] * qd[1] + Psi[2] * qd[2] + Psi[3] * qd[3];
  slip[1] = Psi[5] * qd[0] + Psi[6] * qd[1] + Psi[7] * qd[2] + Psi[8] * qd[3];
  slip[2] = f.z1.dot(vc);
  const double m = p[WMR_GEN_WHEEL_P_MASS];
  out[WMR_GEN_WHEEL_OBS_OUT_KE] = 0.5 * (m * V.dot(V) + W.dot(I.cwiseProduct(W)));
  out[WMR_GEN_WHEEL_OBS_OUT_PE] = m * p[WMR_GEN_WHEEL_P_G] * pw(2);
}

}  // namespace wheel
}  // namespace wmr
#endif
