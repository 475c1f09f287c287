/* Independent long-double reference for the three-wheeled robot: see ref_robot.h. This file: the
   parameters, the terrain, the poses, the energies and the dynamics (M, h); the constraints and the
   placement are in ref_robot_constraints.cpp. */
#include "ref_robot_int.h"

namespace rref {

namespace {

const int GROUP0 = 15, NG = 12; /* platform group: q[15..26] */

} // namespace

P27 default_params() {
  P27 p{};
  p[RP_G] = 9.81L;
  p[RP_MP] = 10;
  p[RP_IP + 0] = 10.0L / 12;
  p[RP_IP + 1] = 10.0L / 12;
  p[RP_IP + 2] = 10.0L / 6;
  p[RP_MW] = 1;
  p[RP_R1] = 0.05L;
  p[RP_R2] = 0.25L;
  for (int k = 0; k < 3; k++) {
    p[RP_IACT + k] = 0.1L;
    p[RP_ILINK + k] = 0.1L;
  }
  p[RP_K1] = p[RP_K2] = 16.2376L;
  p[RP_C1] = p[RP_C2] = 0.574L;
  const real P[3][3] = {{0.5L, -1.0L / 3, 0}, {-0.5L, -1.0L / 3, 0}, {0, 2.0L / 3, 0}};
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) p[RP_P + 3 * i + k] = P[i][k];
  return p;
}

wref::Terrain terrain_hills() {
  wref::Terrain t{};
  t.kind = wref::Terrain::SINES;
  t.z0 = 2.0L;
  t.n = 4;
  const real a[4] = {0.30L, 0.15L, 0.08L, 0.04L};
  const real kx[4] = {0.45L, -0.25L, 0.90L, 1.40L};
  const real ky[4] = {0.20L, 0.55L, 0.70L, -1.10L};
  const real ph[4] = {0.7L, 2.1L, 1.3L, 4.0L};
  for (int k = 0; k < 4; k++) {
    t.a[k] = a[k];
    t.kx[k] = kx[k];
    t.ky[k] = ky[k];
    t.ph[k] = ph[k];
  }
  return t;
}

Robot::Robot(const wref::Terrain &t, const P27 &p, real h) : ter_(t), p_(p), h_(h) {}

void terrain_fgrad(const wref::Terrain &t, real x, real y, real *f, real *fx, real *fy) {
  if (t.kind == wref::Terrain::PLANE) {
    *f = t.z0 + t.sx * x + t.sy * y;
    *fx = t.sx;
    *fy = t.sy;
    return;
  }
  real z = t.z0, gx = 0, gy = 0;
  for (int k = 0; k < t.n; k++) {
    const real th = t.kx[k] * x + t.ky[k] * y + t.ph[k];
    const real s = std::sin(th), co = std::cos(th);
    z += t.a[k] * s;
    gx += t.a[k] * t.kx[k] * co;
    gy += t.a[k] * t.ky[k] * co;
  }
  *f = z;
  *fx = gx;
  *fy = gy;
}

void Robot::ground_frame(real ug, real vg, M33 *R01, V3 *o1) const {
  real f, fx, fy;
  terrain_fgrad(ter_, ug, vg, &f, &fx, &fy);
  const real ntu = std::sqrt(1 + fx * fx), nn = std::sqrt(1 + fx * fx + fy * fy);
  const V3 x1{1 / ntu, 0, fx / ntu}, z1{-fx / nn, -fy / nn, 1 / nn};
  const V3 y1 = wref::cross(z1, x1);
  for (int k = 0; k < 3; k++) {
    (*R01)[k][0] = x1[k];
    (*R01)[k][1] = y1[k];
    (*R01)[k][2] = z1[k];
  }
  *o1 = V3{ug, vg, f};
}

wref::Pose Robot::contact_pose(const Q27 &q, int i) const {
  const real u = q[5 * i], v = q[5 * i + 1], ug = q[5 * i + 2], vg = q[5 * i + 3],
             psi = q[5 * i + 4];
  M33 R01;
  V3 o1;
  ground_frame(ug, vg, &R01, &o1);
  const real c = std::cos(psi), s = std::sin(psi), su = std::sin(u), cu = std::cos(u),
             sv = std::sin(v), cv = std::cos(v);
  const M33 R12{{{c, -s, 0}, {-s, -c, 0}, {0, 0, -1}}};
  const M33 R23{{{su, 0, cu}, {0, 1, 0}, {-cu, 0, su}}};
  const M33 R34{{{1, 0, 0}, {0, -sv, cv}, {0, -cv, -sv}}};
  const M33 R4w{{{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
  const M33 R02 = mat_mul(R01, R12), R03 = mat_mul(R02, R23);
  wref::Pose P;
  P.R = mat_mul(mat_mul(R03, R34), R4w);
  const real r1 = p_[RP_R1], r2 = p_[RP_R2];
  for (int k = 0; k < 3; k++) P.p[k] = o1[k] - r1 * R02[k][2] - r2 * R03[k][2];
  return P;
}

V3 Robot::wheel_inertia() const {
  const real m = p_[RP_MW], r1 = p_[RP_R1], r2 = p_[RP_R2];
  return V3{m * (3 * r1 * r1 + 4 * r2 * r2) / 4, m * (5 * r1 * r1 + 4 * r2 * r2) / 8,
            m * (5 * r1 * r1 + 4 * r2 * r2) / 8};
}

/* ---------------- poses ---------------- */

M33 Robot::platform_rotation(const Q27 &q) const {
  return mat_mul(mat_mul(rot_z(q[RQ_GAMMA]), rot_y(q[RQ_BETA])), rot_x(q[RQ_ALPHA]));
}

void Robot::group_rotations(const Q27 &q, M33 R[7]) const {
  R[0] = platform_rotation(q);
  R[1] = mat_mul(R[0], rot_y(q[RQ_DELTA1]));
  R[2] = mat_mul(R[1], rot_x(q[RQ_THETA1]));
  R[3] = mat_mul(R[0], rot_y(q[RQ_DELTA2]));
  R[4] = mat_mul(R[3], rot_x(q[RQ_THETA2]));
  R[5] = mat_mul(R[0], rot_z(q[RQ_PHI3]));
  R[6] = mat_mul(R[5], rot_x(q[RQ_THETA3]));
}

V3 Robot::group_inertia(int b) const {
  int base = b == 0 ? RP_IP : ((b == 1 || b == 3 || b == 6) ? RP_ILINK : RP_IACT);
  return V3{p_[base], p_[base + 1], p_[base + 2]};
}

wref::Pose Robot::platform_pose(const Q27 &q, int i) const {
  M33 R[7];
  group_rotations(q, R);
  wref::Pose P;
  P.R = i == 0 ? R[2] : (i == 1 ? R[4] : R[6]);
  V3 Pi{p_[RP_P + 3 * i], p_[RP_P + 3 * i + 1], p_[RP_P + 3 * i + 2]};
  V3 d = wref::mul(R[0], Pi);
  P.p = V3{q[RQ_XC] + d[0], q[RQ_YC] + d[1], q[RQ_ZC] + d[2]};
  return P;
}

std::array<real, 72> Robot::chain_stack(const Q27 &q, int which) const {
  std::array<real, 72> s{};
  M33 R[7];
  if (which < 0 || which == 3) group_rotations(q, R);
  for (int i = 0; i < 3; i++) {
    real *o = s.data() + 24 * i;
    if (which < 0 || which == i) {
      const wref::Pose C = contact_pose(q, i);
      for (int k = 0; k < 3; k++) {
        o[k] = C.p[k];
        for (int c = 0; c < 3; c++) o[3 + 3 * k + c] = C.R[k][c];
      }
    }
    if (which < 0 || which == 3) {
      const M33 &Rpl = i == 0 ? R[2] : (i == 1 ? R[4] : R[6]);
      const V3 d = wref::mul(R[0], V3{p_[RP_P + 3 * i], p_[RP_P + 3 * i + 1], p_[RP_P + 3 * i + 2]});
      const real pc[3] = {q[RQ_XC], q[RQ_YC], q[RQ_ZC]};
      for (int k = 0; k < 3; k++) {
        o[12 + k] = pc[k] + d[k];
        for (int c = 0; c < 3; c++) o[15 + 3 * k + c] = Rpl[k][c];
      }
    }
  }
  return s;
}

/* ---------------- energies ---------------- */
/* A group of bodies G provides its stack G.stack(q) (rotations and positions, std::array<real,
   G::N>), the symmetric bilinear form G.bil(s, D1, D2) of its kinetic energy in the stack's time
   derivatives D (V = D p, Omega = vee(R^T D R): linear in D), so that KE = B(s, D, D)/2 with D
   the FD of the stack along qd, and its potential energy G.pe(q). */
namespace {

inline real rigid_bil(real m, const V3 &I, const M33 &R, const real *dR1, const real *dp1,
                      const real *dR2, const real *dp2) {
  const V3 W1 = vee_skew(mat_tmul(R, unpack(dR1))), W2 = vee_skew(mat_tmul(R, unpack(dR2)));
  real b = I[0] * W1[0] * W2[0] + I[1] * W1[1] * W2[1] + I[2] * W1[2] * W2[2];
  if (dp1) b += m * (dp1[0] * dp2[0] + dp1[1] * dp2[1] + dp1[2] * dp2[2]);
  return b;
}

/* wheel i: its contact chain, stack R (9), p (3) */
struct WheelGroup {
  static const size_t N = 12;
  typedef std::array<real, N> S;
  const Robot &rb;
  int i;
  V3 I;
  real m, g;
  WheelGroup(const Robot &r, int wheel)
      : rb(r), i(wheel), I(r.wheel_inertia()), m(r.params()[RP_MW]), g(r.params()[RP_G]) {}
  S stack(const Q27 &q) const {
    const wref::Pose P = rb.contact_pose(q, i);
    S r;
    for (int k = 0; k < 9; k++) r[k] = P.R[k / 3][k % 3];
    for (int k = 0; k < 3; k++) r[9 + k] = P.p[k];
    return r;
  }
  real bil(const S &s, const S &d1, const S &d2) const {
    return rigid_bil(m, I, unpack(s.data()), d1.data(), d1.data() + 9, d2.data(), d2.data() + 9);
  }
  real pe(const Q27 &q) const { return m * g * rb.contact_pose(q, i).p[2]; }
};

/* platform, links, actuators: stack p_c (3), then the 7 rotations of group_rotations */
struct PlatformGroup {
  static const size_t N = 66;
  typedef std::array<real, N> S;
  const Robot &rb;
  V3 I[7];
  real m, g;
  explicit PlatformGroup(const Robot &r) : rb(r), m(r.params()[RP_MP]), g(r.params()[RP_G]) {
    for (int b = 0; b < 7; b++) I[b] = r.group_inertia(b);
  }
  S stack(const Q27 &q) const {
    S r;
    M33 R[7];
    rb.group_rotations(q, R);
    r[0] = q[RQ_XC];
    r[1] = q[RQ_YC];
    r[2] = q[RQ_ZC];
    for (int b = 0; b < 7; b++)
      for (int k = 0; k < 9; k++) r[3 + 9 * b + k] = R[b][k / 3][k % 3];
    return r;
  }
  real bil(const S &s, const S &d1, const S &d2) const {
    real B = m * (d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]);
    for (int b = 0; b < 7; b++)
      B += rigid_bil(0, I[b], unpack(s.data() + 3 + 9 * b), d1.data() + 3 + 9 * b, nullptr,
                     d2.data() + 3 + 9 * b, nullptr);
    return B;
  }
  real pe(const Q27 &q) const { return m * g * q[RQ_ZC]; }
};

template <class G> typename G::S stack_deriv(const G &g, const Q27 &q, const Q27 &dir, real h) {
  return dir_deriv<G::N>([&](const Q27 &qs) { return g.stack(qs); }, q, dir, h);
}

template <class G> real ke_group(const G &g, const Q27 &q, const Q27 &qd, real h) {
  const typename G::S d = stack_deriv(g, q, qd, h);
  return g.bil(g.stack(q), d, d) / 2;
}

/* M on coordinates [first, first + n) by polarization of the group's KE */
template <class G> void mass_group(const G &g, const Q27 &q, int first, int n, real h, real *M) {
  real d[NQ];
  for (int a = 0; a < n; a++) {
    d[a] = ke_group(g, q, unit(first + a), h);
    M[NQ * (first + a) + first + a] = 2 * d[a];
  }
  for (int a = 0; a < n; a++)
    for (int b = a + 1; b < n; b++) {
      Q27 e{};
      e[first + a] = 1;
      e[first + b] = 1;
      M[NQ * (first + a) + first + b] = M[NQ * (first + b) + first + a] =
          ke_group(g, q, e, h) - d[a] - d[b];
    }
}

/* Euler-Lagrange on coordinates [first, first + n), n <= 12: h = d/ds [M(q + s qd) qd]
   - dKE/dq + dPE/dq, with (M qd)_k = dKE/dqd_k = B(D_qd, D_ek) (FD of the stack along qd and
   along e_k) */
template <class G>
void bias_group(const G &g, const Q27 &q, const Q27 &qd, int first, int n, real h, real *out) {
  Q27 qg{};
  for (int a = 0; a < n; a++) qg[first + a] = qd[first + a];
  const std::array<real, 12> Mdq = dir_deriv<12>(
      [&](const Q27 &qs) {
        std::array<real, 12> r{};
        const typename G::S s = g.stack(qs), dv = stack_deriv(g, qs, qg, h);
        for (int a = 0; a < n; a++) r[a] = g.bil(s, dv, stack_deriv(g, qs, unit(first + a), h));
        return r;
      },
      q, qg, h);
  for (int a = 0; a < n; a++) {
    const std::array<real, 2> t = dir_deriv<2>(
        [&](const Q27 &qs) { return std::array<real, 2>{ke_group(g, qs, qg, h), g.pe(qs)}; }, q,
        unit(first + a), h);
    out[first + a] = Mdq[a] - t[0] + t[1];
  }
}

} // namespace

real Robot::kinetic_wheel(const Q27 &q, const Q27 &qd, int i) const {
  return ke_group(WheelGroup(*this, i), q, qd, h_);
}

real Robot::kinetic_platform_group(const Q27 &q, const Q27 &qd) const {
  return ke_group(PlatformGroup(*this), q, qd, h_);
}

real Robot::kinetic(const Q27 &q, const Q27 &qd) const {
  real T = kinetic_platform_group(q, qd);
  for (int i = 0; i < 3; i++) T += kinetic_wheel(q, qd, i);
  return T;
}

real Robot::potential(const Q27 &q) const {
  real V = PlatformGroup(*this).pe(q);
  for (int i = 0; i < 3; i++) V += WheelGroup(*this, i).pe(q);
  return V;
}

/* ---------------- dynamics ---------------- */

void Robot::mass(const Q27 &q, real M[NQ * NQ]) const {
  for (int k = 0; k < NQ * NQ; k++) M[k] = 0;
  for (int i = 0; i < 3; i++) mass_group(WheelGroup(*this, i), q, 5 * i, 5, h_, M);
  mass_group(PlatformGroup(*this), q, GROUP0, NG, h_, M);
}

void Robot::mass_full(const Q27 &q, real M[NQ * NQ]) const {
  real d[NQ];
  for (int a = 0; a < NQ; a++) {
    d[a] = kinetic(q, unit(a));
    M[NQ * a + a] = 2 * d[a];
  }
  for (int a = 0; a < NQ; a++)
    for (int b = a + 1; b < NQ; b++) {
      Q27 e{};
      e[a] = 1;
      e[b] = 1;
      M[NQ * a + b] = M[NQ * b + a] = kinetic(q, e) - d[a] - d[b];
    }
}

void Robot::bias(const Q27 &q, const Q27 &qd, real h[NQ]) const {
  for (int i = 0; i < 3; i++) bias_group(WheelGroup(*this, i), q, qd, 5 * i, 5, h_, h);
  bias_group(PlatformGroup(*this), q, qd, GROUP0, NG, h_, h);
}

} // namespace rref
