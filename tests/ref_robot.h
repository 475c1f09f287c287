/* Independent long-double numerical reference for the three-wheeled robot (paper sections 3-4,
 * docs/design.md §4), used to test wmr::RobotModel (lib/model_robot.hpp) and its generated kernels.
 *
 * Independence: built from pose functions only, with no symbolic derivative of anything, in long
 * double (x87 80-bit, eps 1.08e-19), by finite differences (wref::fd1: 10th-order central stencil,
 * step h = 0.02 along a direction normalized to unit infinity-norm):
 *   contact chain of wheel i   the T_01 T_12 T_23 T_34 T_4w of docs/design.md §3.3 on q[5i..5i+4]
 *                              as 3x3 products plus translations (this file's own; the test checks it
 *                              against ref_wheel's 4x4 chain), orthonormal ground frame {1} from
 *                              f, fx, fy of the analytic long-double terrain;
 *   platform chain of wheel i  centre p_c + R_p P_i, rotation R_p Ry(delta_i) Rx(theta_i) (rear) or
 *                              R_p Rz(phi_3) Rx(theta_3) (front), R_p = Rz(gamma) Ry(beta) Rx(alpha);
 *   kinetic energy             wheels 1/2 Omega^T I_w Omega + 1/2 m_w |V_w|^2 (contact chain);
 *                              platform 1/2 m_p |p_c dot|^2 + 1/2 Omega_p^T I_p Omega_p; rear links
 *                              R_p Ry(delta_i) (I_link), rear actuators R_p Ry(delta_i) Rx(theta_i)
 *                              (I_act), front actuator R_p Rz(phi_3) (I_act), front link
 *                              R_p Rz(phi_3) Rx(theta_3) (I_link); V = FD of the centre along qd,
 *                              body rate Omega = vee(R^T Rdot) with Rdot = FD of R along qd;
 *   potential energy           m_w g z_w (contact chain) per wheel + m_p g z_c (springs are applied
 *                              forces, not in here);
 *   M                          polarization of KE(q, .);
 *   h                          Euler-Lagrange: d/ds[M(q + s qd) qd] - dKE/dq + dPE/dq by FD, with
 *                              (M qd)_k = dKE/dqd_k = B(D_qd, D_ek), B the bilinear form of KE in
 *                              the pose derivatives D (FD of the poses along qd and along e_k);
 *   Psi qd                     one directional derivative along qd of the six poses, frozen at q:
 *                              rows 6i..6i+2   d/dt (p_w^contact - p_w^platform),
 *                              rows 6i+3..6i+5 omega^contact - omega^platform (world,
 *                                              omega = vee(Rdot R^T)),
 *                              rows 18+2i, 19+2i x1 . v_c, y1 . v_c (wheel i's ground frame),
 *                                              v_c = p_w dot + R_w dot rho, rho = R_w^T (p_c - p_w)
 *                                              frozen in the wheel;
 *                              Psi's columns = Psi e_j; Psidot qd = d/ds [Psi(q + s qd) qd];
 *   holonomic residual r (18)  rows 6i..6i+2 p_w^contact - p_w^platform, rows 6i+3..6i+5
 *                              vee(R_pl^T R_ct - R_ct^T R_pl)/2, vee(S) = (S21, S02, S10);
 *                              J = dr/dq by FD.
 * The second and third terrain partials that the model receives in the jets are reproduced here
 * only implicitly, through finite differences of fx, fy.
 *
 * Structure: the wheels' kinetic and potential energies depend only on their own 5 coordinates and
 * the platform group's (platform, links, actuators) only on q[15..26], so M and h are computed per
 * group (3 wheels and the 12 platform-side coordinates); mass_full() does the plain 27-coordinate
 * polarization of the total KE, to check that decomposition.
 *
 * Accuracy (test ref_step_sizes, h = 0.02 against h = 0.01, relative to the norm): M, Psi, J
 * ~5e-17 (one FD level), h ~1e-16, Psidot qd ~1e-14 (two levels). Cost per state at -O2: M 3 ms,
 * h 14 ms, Psi, Psidot qd, J 1 ms each; place() ~7 ms.
 *
 * Coordinates and parameters: see RQ_* and RP_* below (docs/design.md §4.1, §4.8, 0-based).
 */
#ifndef WMR_TESTS_REF_ROBOT_H
#define WMR_TESTS_REF_ROBOT_H

#include <array>

#include "ref_wheel.h"

namespace rref {

using wref::M33;
using wref::real;
using wref::V3;

enum {
  NQ = 27, NC = 24, NH = 18, NP = 27,
  RQ_THETA1 = 15, RQ_THETA2 = 16, RQ_THETA3 = 17, RQ_DELTA1 = 18, RQ_DELTA2 = 19, RQ_PHI3 = 20,
  RQ_ALPHA = 21, RQ_BETA = 22, RQ_GAMMA = 23, RQ_XC = 24, RQ_YC = 25, RQ_ZC = 26,
  RP_G = 0, RP_MP = 1, RP_IP = 2, RP_MW = 5, RP_R1 = 6, RP_R2 = 7, RP_IACT = 8, RP_ILINK = 11,
  RP_K1 = 14, RP_K2 = 15, RP_C1 = 16, RP_C2 = 17, RP_P = 18 /* P_i at 18 + 3i */
};

typedef std::array<real, NQ> Q27;
typedef std::array<real, NP> P27;

/* The defaults of docs/design.md §4.8, in the library's parameter layout. */
P27 default_params();

/* Robot-scale terrain: 2 m + a sum of four sines, heights ~1.45 .. 2.55 m, slopes up to ~0.45. */
wref::Terrain terrain_hills();

inline M33 rot_x(real a) {
  const real c = std::cos(a), s = std::sin(a);
  return M33{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
}
inline M33 rot_y(real a) {
  const real c = std::cos(a), s = std::sin(a);
  return M33{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}
inline M33 rot_z(real a) {
  const real c = std::cos(a), s = std::sin(a);
  return M33{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}
inline M33 mat_mul(const M33 &a, const M33 &b) {
  M33 c{};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++) c[i][j] += a[i][k] * b[k][j];
  return c;
}
inline M33 mat_tmul(const M33 &a, const M33 &b) { /* a^T b */
  M33 c{};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++) c[i][j] += a[k][i] * b[k][j];
  return c;
}

/* d/ds F(q + s dir) at s = 0 (27 coordinates), step normalized as wref::dir_deriv. */
template <size_t N, class F>
std::array<real, N> dir_deriv(F fun, const Q27 &q, const Q27 &dir, real h) {
  real nrm = 0;
  for (int i = 0; i < NQ; i++) nrm = std::fmax(nrm, std::fabs(dir[i]));
  if (nrm == 0) return std::array<real, N>{};
  Q27 d;
  for (int i = 0; i < NQ; i++) d[i] = dir[i] / nrm;
  std::array<real, N> r = wref::fd1<N>(
      [&](real s) {
        Q27 qs;
        for (int i = 0; i < NQ; i++) qs[i] = q[i] + s * d[i];
        return fun(qs);
      },
      h);
  for (size_t i = 0; i < N; i++) r[i] *= nrm;
  return r;
}

inline Q27 unit(int j) {
  Q27 e{};
  e[j] = 1;
  return e;
}

/* f, fx, fy of a wref::Terrain in one pass (one sin and one cos per term). */
void terrain_fgrad(const wref::Terrain &t, real x, real y, real *f, real *fx, real *fy);

class Robot {
 public:
  Robot(const wref::Terrain &t, const P27 &p, real h = 0.02L);
  const wref::Terrain &terrain() const { return ter_; }
  const P27 &params() const { return p_; }
  real step() const { return h_; }

  static wref::Q5 slice(const Q27 &q, int i) {
    return wref::Q5{q[5 * i], q[5 * i + 1], q[5 * i + 2], q[5 * i + 3], q[5 * i + 4]};
  }

  /* ---- poses ---- */
  /* ground frame {1} at (ug, vg): R_01 = [x1 y1 z1] by Gram-Schmidt, origin (ug, vg, f) */
  void ground_frame(real ug, real vg, M33 *R01, V3 *o1) const;
  /* contact chain of wheel i: R = R_01 R_12(psi) R_23(u) R_34(v) R_4w, p = o1 + R_02 (0, 0, -r1)
     + R_03 (0, 0, -r2) (the 4x4 chain of docs/design.md §3.3 as 3x3 products) */
  wref::Pose contact_pose(const Q27 &q, int i) const;
  M33 platform_rotation(const Q27 &q) const; /* R_p */
  wref::Pose platform_pose(const Q27 &q, int i) const;
  /* Rotations of the platform group's bodies: 0 platform, 1 link 1, 2 actuator 1, 3 link 2,
     4 actuator 2, 5 actuator 3 (steering), 6 link 3 (front wheel's passive rotation). */
  void group_rotations(const Q27 &q, M33 R[7]) const;
  V3 group_inertia(int b) const;
  V3 wheel_inertia() const;

  /* ---- energies ---- */
  real kinetic_wheel(const Q27 &q, const Q27 &qd, int i) const;
  real kinetic_platform_group(const Q27 &q, const Q27 &qd) const;
  real kinetic(const Q27 &q, const Q27 &qd) const;
  real potential(const Q27 &q) const;

  /* ---- dynamics (row-major 27x27 / 27) ---- */
  void mass(const Q27 &q, real M[NQ * NQ]) const;      /* polarization, per group */
  void mass_full(const Q27 &q, real M[NQ * NQ]) const; /* plain polarization of kinetic() */
  void bias(const Q27 &q, const Q27 &qd, real h[NQ]) const;

  /* ---- constraints ---- */
  std::array<real, NC> cons_vel(const Q27 &q, const Q27 &qd) const; /* Psi(q) qd */
  void cons(const Q27 &q, real Psi[NC * NQ]) const;
  std::array<real, NC> cons_dot(const Q27 &q, const Q27 &qd) const; /* Psidot qd */
  std::array<real, NH> residual(const Q27 &q) const;
  void residual_jac(const Q27 &q, real J[NH * NQ]) const;

  /* Place the robot: keep the 9 coordinates theta_1..3, delta_1,2, phi_3, gamma, x_c, y_c of q,
     solve the 18 closure equations for the 15 contact coordinates and alpha, beta, z_c by Newton
     (FD Jacobian, backtracking). Returns the final |r|_inf, or -1 if it did not converge. */
  real place(Q27 *q, int *iterations = nullptr) const;
  /* Rates in ker Psi: keep qd[theta_1], qd[theta_2], qd[phi_3], solve Psi qd = 0 for the rest.
     Returns false if the 24x24 block is singular. */
  bool admissible_rates(const Q27 &q, Q27 *qd) const;

 private:
  /* per wheel (24 each): p_ct, R_ct, p_pl, R_pl; which = -1 all, 0..2 only wheel i's contact
     chain, 3 only the platform chains (the rest left at 0: constant along the FD) */
  std::array<real, 72> chain_stack(const Q27 &q, int which = -1) const;
  /* Psi(q) qd with only the part `which` of the stack moving (qd must not move the others) */
  std::array<real, NC> cons_from(const Q27 &q, const Q27 &qd, int which) const;
  static std::array<real, NH> residual_from(const std::array<real, 72> &s);
  wref::Terrain ter_;
  P27 p_;
  real h_;
};

/* Dense long-double solve A x = b (n <= 27), partial pivoting; false if singular. */
bool solve_ld(int n, real *A /* n x n row-major, destroyed */, real *b /* in: rhs, out: x */);

} // namespace rref

#endif
