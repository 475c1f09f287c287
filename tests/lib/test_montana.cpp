/* montana_suite: the generated no-slip constraint (generated/wmr_wheel_kernels.c, Psi) against
 * Montana's contact kinematics (D. J. Montana, "The kinematics of contact and grasp", IJRR 7(3),
 * 1988), with every surface quantity computed numerically and independently of the kernels.
 *
 * ---------------------------------------------------------------------------------------------
 * Surface forms (computed here by 10th-order finite differences in long double, nested):
 * a chart c(a, b) with an orthonormal frame field (e1, e2, e3), e3 the OUTWARD normal,
 *     e1 = c_a/|c_a|,  e3 = +-(c_a x c_b)/|c_a x c_b| (sign: outward),  e2 = e3 x e1,
 * and the coframe sigma defined by dc = e1 sigma1 + e2 sigma2, sigma = A (da, db):
 *     A = [ e1.c_a  e1.c_b ; e2.c_a  e2.c_b ]          ("metric" M of Montana)
 *     [e1.de3 ; e2.de3] = K sigma,  K = [ e1.e3_a  e1.e3_b ; e2.e3_a  e2.e3_b ] A^-1   (curvature)
 *     e2.de1 = T sigma,             T = [ e2.e1_a  e2.e1_b ] A^-1                         (torsion)
 * For an orthogonal chart with e2 = c_b/|c_b| this is Montana's M = diag(|c_a|, |c_b|), K, T.
 * The terrain chart (x, y) -> (x, y, f) is NOT orthogonal where fx fy != 0. We keep the chart and
 * use the Gram-Schmidt frame of docs/design.md §2.4 (g1 = c_x/|c_x|, g3 = up normal, g2 = g3 x g1 = y1),
 * so the ground "metric" A_g = [ |c_x|  g1.c_y ; 0  g2.c_y ] is upper triangular (c_x has no g2
 * component). A^T A is the first fundamental form; K stays symmetric (shape operator in an
 * orthonormal frame), both asserted.
 * Torus chart in {w} (axle x_w): c_w(u, v) = (r1 cos u, -(r2 + r1 sin u) cos v, (r2 + r1 sin u) sin v).
 * Its (u, v) Gauss frame c_u x c_v points INTO the tube, so with e3 outward: e2 = -c_v/|c_v| and
 *     A_w = diag(r1, -(r2 + r1 sin u)),  K_w = diag(1/r1, sin u/(r2 + r1 sin u)),
 *     T_w = (0, cos u/(r2 + r1 sin u))       (closed forms, asserted against the FD values).
 *
 * Frames of this project (asserted in montana_frames with the reference pose chain):
 *   ground {1} = (g1, g2, g3) exactly;  wheel contact frame {2} = R_01 R_12(psi) = R_0w (e1, e2, e3).
 *   T_12 = [c -s 0; -s -c 0; 0 0 -1] flips the normal (z2 = -z1) and reflects the tangent plane
 *   (as a 3x3 matrix it is a proper rotation, det +1: a half-turn about a horizontal axis).
 *   Its tangent block R_psi = [c -s; -s -c] is symmetric and an involution (R_psi^2 = I), so
 *   "{2} in {1}" and "{1} in {2}" use the same R_psi: this is Montana's contact angle.
 *
 * Derivation (ground G fixed, wheel W moving with R = R_0w, omega its angular velocity in {0},
 * alpha_g = (ug, vg), alpha_w = (u_w, v_w), s_g = A_g alpha_g-dot, s_w = A_w alpha_w-dot, i.e. the
 * contact-point velocities over each surface in its own orthonormal frame):
 *   position  p_w + R c_w(alpha_w) = c_g(alpha_g)  =>  v_c = c_g' alpha_g-dot - R c_w' alpha_w-dot,
 *             in {1}:  (x1.v_c, y1.v_c) = s_g - R_psi s_w                               (M1)
 *   normal    R e3_w = -g3  =>  omega x (-g3) + R de3_w/dt = -dg3/dt, tangential part in {1}:
 *             (-omega_y, omega_x) = -K_g s_g - R_psi K_w s_w                             (M2)
 *   angle     [R e1 R e2 R e3] = [g1 g2 g3] T_12(psi), normal component of the frame rates:
 *             psi-dot = -omega_z + T_g s_g + T_w s_w                                     (M3)
 *   (omega components in {1}.) No slip (Psi qd = 0) turns these into
 *     first-order contact:   A_w alpha_w-dot = R_psi A_g alpha_g-dot         (s_w = R_psi s_g)
 *     rolling:               ( omega_y, -omega_x ) = (K_g + R_psi K_w R_psi) A_g alpha_g-dot
 *     torsion:               psi-dot = -omega_z + T_g A_g alpha_g-dot + T_w A_w alpha_w-dot
 * This is Montana's no-slip system verbatim, M1 alpha1-dot = (K1 + R_psi K2 R_psi)^-1 (-wy, wx),
 * M2 alpha2-dot = R_psi M1 alpha1-dot, psi-dot = wz + T1 M1 alpha1-dot + T2 M2 alpha2-dot, with
 *   object 1 = the ground (frame {1}), object 2 = the wheel (frame {2}), and (wx, wy, wz) the
 *   angular velocity of the GROUND RELATIVE TO THE WHEEL (= -omega) in {1} components,
 *   and the wheel's metric carrying the sign of the reflected frame: M2 = diag(r1, -(r2 + r1 sin u))
 *   (equivalently Montana's positive metric for the chart (u, -v)).
 * Paper eq. 18, (v_x, v_y) = -M_w alpha_w-dot + R_psi M_g alpha_g-dot, is (M1) in {2} components
 * (R_psi applied), and holds with these A_w, A_g; with the positive M_w = diag(r1, r2 + r1 sin u)
 * or the diagonal M_g = diag(|c_x|, |c_y|) it does not (montana_sign_conventions_matter).
 * Psi has an identically zero psi column: psi-dot never enters v_c (M1), so the free rates must
 * include psi-dot.
 * ---------------------------------------------------------------------------------------------
 * Tests: at 160 states (120 on sines, 40 on a tilted plane), 3 rates chosen (psi-dot and two of
 * u_w-dot, v_w-dot, ug-dot, vg-dot, cycling over the 6 pairs for the unknowns), 2 solved from the
 * GENERATED Psi; omega from the reference pose chain (long-double FD). Tolerance 1e-9 relative.
 */
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ref_wheel.h"

extern "C" {
#include "wmr_wheel_kernels.h"
}

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

#include "worst.h"

using wref::Q5;
using wref::real;
using wref::V3;

namespace {

typedef Eigen::Matrix<real, 2, 2> M2;
typedef Eigen::Matrix<real, 2, 1> V2;
typedef Eigen::Matrix<real, 1, 2> R2;

const int N_SINES = 120, N_PLANE = 40, N_STATES = N_SINES + N_PLANE;
const double TOL = 1e-9;
const real FD_H = 0.02L;

using wmr_test::verbose;
using wmr_test::Worst;

wref::Terrain terrain_for(int index) {
  return index < N_SINES ? wref::terrain_sines() : wref::terrain_plane(1.5L, 0.3L, -0.25L);
}

wref::State state_at(int index) { /* own seed: independent of wheel_kernel_suite's states */
  wref::Lcg rng(0x3047a4aULL + 104729ULL * (unsigned long long)index);
  return wref::sample_state(rng, index);
}

struct Forms {
  M2 A, K;
  R2 T;
  V3 e1, e2, e3; /* frame at the point, chart coordinates */
};

/* Frame field (e1, e2, e3) of a chart at (a, b); outward(c) is a vector pointing out of the
   solid at the surface point c. */
template <class Chart, class Out>
std::array<real, 9> frame_at(const Chart &chart, const Out &outward, real a, real b) {
  V3 ca = wref::fd1<3>([&](real s) { return chart(a + s, b); }, FD_H);
  V3 cb = wref::fd1<3>([&](real s) { return chart(a, b + s); }, FD_H);
  V3 n = wref::cross(ca, cb);
  real nn = wref::norm(n), na = wref::norm(ca);
  if (wref::dot(n, outward(chart(a, b))) < 0) nn = -nn;
  V3 e3{n[0] / nn, n[1] / nn, n[2] / nn}, e1{ca[0] / na, ca[1] / na, ca[2] / na};
  V3 e2 = wref::cross(e3, e1);
  return std::array<real, 9>{e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], e3[0], e3[1], e3[2]};
}

template <class Chart, class Out>
Forms forms_at(const Chart &chart, const Out &outward, real a, real b) {
  std::array<real, 9> F = frame_at(chart, outward, a, b);
  std::array<real, 9> Fa = wref::fd1<9>([&](real s) { return frame_at(chart, outward, a + s, b); },
                                        FD_H);
  std::array<real, 9> Fb = wref::fd1<9>([&](real s) { return frame_at(chart, outward, a, b + s); },
                                        FD_H);
  V3 ca = wref::fd1<3>([&](real s) { return chart(a + s, b); }, FD_H);
  V3 cb = wref::fd1<3>([&](real s) { return chart(a, b + s); }, FD_H);
  Forms f;
  f.e1 = V3{F[0], F[1], F[2]};
  f.e2 = V3{F[3], F[4], F[5]};
  f.e3 = V3{F[6], F[7], F[8]};
  V3 e1a{Fa[0], Fa[1], Fa[2]}, e1b{Fb[0], Fb[1], Fb[2]};
  V3 e3a{Fa[6], Fa[7], Fa[8]}, e3b{Fb[6], Fb[7], Fb[8]};
  using wref::dot;
  f.A << dot(f.e1, ca), dot(f.e1, cb), dot(f.e2, ca), dot(f.e2, cb);
  M2 Ai = f.A.inverse();
  M2 dn;
  dn << dot(f.e1, e3a), dot(f.e1, e3b), dot(f.e2, e3a), dot(f.e2, e3b);
  f.K = dn * Ai;
  R2 de;
  de << dot(f.e2, e1a), dot(f.e2, e1b);
  f.T = de * Ai;
  return f;
}

/* The torus of the wheel in {w}, axle x_w, and the outward direction (away from the rim circle
   of radius r2 in the plane x_w = 0). */
Forms torus_forms(const wref::Params &p, real u, real v) {
  const real r1 = p.r1, r2 = p.r2;
  auto chart = [=](real a, real b) {
    real rr = r2 + r1 * std::sin(a);
    return V3{r1 * std::cos(a), -rr * std::cos(b), rr * std::sin(b)};
  };
  auto outward = [=](const V3 &c) {
    real rho = std::hypot(c[1], c[2]);
    return V3{c[0], c[1] - r2 * c[1] / rho, c[2] - r2 * c[2] / rho};
  };
  return forms_at(chart, outward, u, v);
}

/* The terrain chart (x, y) -> (x, y, f(x, y)), f only (no analytic derivative); outward = up. */
Forms ground_forms(const wref::Terrain &t, real x, real y) {
  auto chart = [&](real a, real b) { return V3{a, b, t.f(a, b)}; };
  auto outward = [](const V3 &) { return V3{0, 0, 1}; };
  return forms_at(chart, outward, x, y);
}

M2 Rpsi(real psi) {
  M2 R;
  R << std::cos(psi), -std::sin(psi), -std::sin(psi), -std::cos(psi);
  return R;
}



void kernel_psi(const wref::Terrain &t, const wref::State &st, const Q5 &qd, double Psi[10]) {
  double q[5], qdd[5], jet[10], p[4] = {(double)st.p.g, (double)st.p.m, (double)st.p.r1,
                                         (double)st.p.r2};
  for (int i = 0; i < 5; i++) {
    q[i] = (double)st.q[i];
    qdd[i] = (double)qd[i];
  }
  t.jet(q[2], q[3], jet);
  wmr_gen_wheel_cons(q, qdd, jet, p, Psi);
}

/* Montana residuals (M1)-(M3) at (q, qd) for either slipping or rolling rates. */
struct Residuals {
  double m1, m2, m3;  /* relative residuals of (M1), (M2), (M3) */
  double psi_m1;      /* generated Psi qd against (M1) */
};

Residuals montana_residuals(const wref::Wheel &W, const wref::State &st, const Q5 &qd,
                            const double Psi[10], const Forms &gw, const Forms &gg) {
  const real psi = st.q[4];
  M2 R = Rpsi(psi);
  V2 ad_w(qd[0], qd[1]), ad_g(qd[2], qd[3]);
  V2 s_w = gw.A * ad_w, s_g = gg.A * ad_g;
  wref::M33 R01;
  V3 o1;
  W.ground_frame(st.q[2], st.q[3], &R01, &o1);
  V3 w = wref::mulT(R01, W.omega_world(st.q, qd)); /* wheel angular velocity, {1} components */
  Residuals r;
  /* (M1) tangential slip from the reference pose chain (material contact point FD) */
  V3 vc = wref::mulT(R01, W.slip_world(st.q, qd));
  V2 slip(vc[0], vc[1]);
  V2 m1 = slip - (s_g - R * s_w);
  real sc1 = slip.norm() + s_g.norm() + s_w.norm();
  r.m1 = (double)(m1.norm() / sc1);
  V2 psq((real)0, (real)0);
  for (int j = 0; j < 5; j++) {
    psq(0) += (real)Psi[j] * qd[j];
    psq(1) += (real)Psi[5 + j] * qd[j];
  }
  r.psi_m1 = (double)((psq - (s_g - R * s_w)).norm() / sc1);
  /* (M2) */
  V2 lhs(-w[1], w[0]);
  V2 rhs = -gg.K * s_g - R * gw.K * s_w;
  real sc2 = lhs.norm() + (gg.K * s_g).norm() + (gw.K * s_w).norm();
  r.m2 = (double)((lhs - rhs).norm() / sc2);
  /* (M3) */
  real t = -w[2] + (gg.T * s_g)(0) + (gw.T * s_w)(0);
  real sc3 = std::fabs(qd[4]) + std::fabs(w[2]) + std::fabs((gg.T * s_g)(0)) +
             std::fabs((gw.T * s_w)(0));
  r.m3 = (double)(std::fabs(qd[4] - t) / sc3);
  return r;
}

} // namespace

START_TEST(montana_forms) {
  /* FD forms against closed forms: torus A_w, K_w, T_w; ground A_g upper triangular with
     A_g^T A_g = first fundamental form, K_g symmetric and = -A_g^-T II A_g^-1 with
     II = Hess f / sqrt(1 + |grad f|^2) from the analytic jet; plane: K_g = T_g = 0. */
  Worst wA{"torus A_w = diag(r1, -(r2+r1 sin u))", 0, -1},
      wK{"torus K_w = diag(1/r1, sin u/(r2+r1 sin u))", 0, -1},
      wT{"torus T_w = (0, cos u/(r2+r1 sin u))", 0, -1}, wAg{"ground A_g^T A_g = I", 0, -1},
      wut{"ground A_g[1][0] = 0", 0, -1}, wKs{"ground K_g symmetric", 0, -1},
      wKg{"ground K_g = -A^-T II A^-1", 0, -1}, wpl{"plane K_g, T_g = 0", 0, -1};
  for (int i = 0; i < N_STATES; i += 2) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    const real u = st.q[0], v = st.q[1], r1 = st.p.r1, r2 = st.p.r2, rr = r2 + r1 * std::sin(u);
    Forms fw = torus_forms(st.p, u, v);
    M2 A0, K0;
    A0 << r1, 0, 0, -rr;
    K0 << 1 / r1, 0, 0, std::sin(u) / rr;
    R2 T0((real)0, std::cos(u) / rr);
    wA.add((double)((fw.A - A0).norm() / A0.norm()), i);
    wK.add((double)((fw.K - K0).norm() / K0.norm()), i);
    wT.add((double)((fw.T - T0).norm() / (1 / rr)), i);
    Forms fg = ground_forms(ter, st.q[2], st.q[3]);
    double jet[10];
    ter.jet((double)st.q[2], (double)st.q[3], jet);
    const real fx = jet[1], fy = jet[2], Wn = std::sqrt(1 + fx * fx + fy * fy);
    M2 I1, II;
    I1 << 1 + fx * fx, fx * fy, fx * fy, 1 + fy * fy;
    II << jet[3] / Wn, jet[4] / Wn, jet[4] / Wn, jet[5] / Wn;
    wAg.add((double)((fg.A.transpose() * fg.A - I1).norm() / I1.norm()), i);
    wut.add((double)std::fabs(fg.A(1, 0)), i);
    if (ter.kind == wref::Terrain::PLANE) {
      wpl.add((double)(fg.K.norm() + fg.T.norm()), i);
    } else {
      wKs.add((double)(std::fabs(fg.K(0, 1) - fg.K(1, 0)) / fg.K.norm()), i);
      M2 Ai = fg.A.inverse();
      M2 Kc = -Ai.transpose() * II * Ai;
      wKg.add((double)((fg.K - Kc).norm() / Kc.norm()), i);
    }
  }
  CHECK_WORST(wA, 1e-13);
  CHECK_WORST(wK, 1e-12);
  CHECK_WORST(wT, 1e-12);
  CHECK_WORST(wAg, 1e-13);
  CHECK_WORST(wut, 1e-15);
  CHECK_WORST(wKs, 1e-12);
  CHECK_WORST(wKg, 1e-12);
  CHECK_WORST(wpl, 1e-12);
}
END_TEST

START_TEST(montana_frames) {
  /* The project's contact frames are Montana's: {1} = ground frame (g1, g2, g3), and the wheel
     contact frame {2} = R_01 R_12(psi) = R_0w (e1, e2, e3) of the torus (outward e3). */
  Worst wg{"{1} = ground Gauss frame", 0, -1}, ww{"{2} = R_0w (torus frame)", 0, -1},
      wn{"z2 = -z1", 0, -1};
  for (int i = 0; i < N_STATES; i += 2) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    Forms fw = torus_forms(st.p, st.q[0], st.q[1]);
    Forms fg = ground_forms(ter, st.q[2], st.q[3]);
    wref::M33 R01;
    V3 o1;
    W.ground_frame(st.q[2], st.q[3], &R01, &o1);
    wref::M33 R02 = W.wheel_contact_frame(st.q);
    wref::Pose P = W.pose(st.q);
    const V3 *eg[3] = {&fg.e1, &fg.e2, &fg.e3}, *ew[3] = {&fw.e1, &fw.e2, &fw.e3};
    real dg = 0, dw = 0;
    for (int k = 0; k < 3; k++) {
      V3 c1 = wref::col(R01, k), c2 = wref::col(R02, k), m = wref::mul(P.R, *ew[k]);
      for (int j = 0; j < 3; j++) {
        dg += std::fabs(c1[j] - (*eg[k])[j]);
        dw += std::fabs(c2[j] - m[j]);
      }
    }
    wg.add((double)dg, i);
    ww.add((double)dw, i);
    V3 z1 = wref::col(R01, 2), z2 = wref::col(R02, 2);
    wn.add((double)wref::norm(V3{z1[0] + z2[0], z1[1] + z2[1], z1[2] + z2[2]}), i);
  }
  CHECK_WORST(wg, 1e-13);
  CHECK_WORST(ww, 1e-13);
  CHECK_WORST(wn, 1e-15);
}
END_TEST

START_TEST(montana_no_slip) {
  static const int pairs[6][2] = {{0, 1}, {2, 3}, {0, 2}, {0, 3}, {1, 2}, {1, 3}};
  Worst wz{"generated Psi: psi column", 0, -1}, w1{"first-order: A_w aw' = R_psi A_g ag'", 0, -1},
      w2{"rolling: (wy,-wx) = (K_g+R K_w R) A_g ag'", 0, -1},
      w3{"torsion: psi' = -wz + T_g s_g + T_w s_w", 0, -1},
      wsl{"reference slip of the solved rates", 0, -1};
  int used[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    double Psi[10];
    kernel_psi(ter, st, st.qd, Psi);
    real pn = 0;
    for (int k = 0; k < 10; k++) pn += (real)Psi[k] * Psi[k];
    wz.add(std::hypot(Psi[4], Psi[9]) / (double)std::sqrt(pn), i);
    /* unknowns: a pair of {u_w, v_w, ug, vg} with a well-conditioned 2x2 block */
    Eigen::Map<const Eigen::Matrix<double, 2, 5, Eigen::RowMajor>> Ps(Psi);
    int pi_ = -1;
    for (int t = 0; t < 6; t++) {
      const int *pr = pairs[(i + t) % 6];
      Eigen::Matrix2d B;
      B << Ps.col(pr[0]), Ps.col(pr[1]);
      if (std::fabs(B.determinant()) > 1e-3 * B.squaredNorm()) {
        pi_ = (i + t) % 6;
        break;
      }
    }
    ck_assert_msg(pi_ >= 0, "state %d: no solvable pair", i);
    used[pi_]++;
    const int a = pairs[pi_][0], b = pairs[pi_][1];
    Eigen::Matrix2d B;
    B << Ps.col(a), Ps.col(b);
    Eigen::Vector2d rhs(0, 0);
    for (int j = 0; j < 5; j++)
      if (j != a && j != b) rhs -= Ps.col(j) * (double)st.qd[j];
    Eigen::Vector2d x = B.partialPivLu().solve(rhs);
    Q5 qd = st.qd;
    qd[a] = x(0);
    qd[b] = x(1);
    /* Montana */
    Forms fw = torus_forms(st.p, st.q[0], st.q[1]);
    Forms fg = ground_forms(ter, st.q[2], st.q[3]);
    M2 R = Rpsi(st.q[4]);
    V2 s_g = fg.A * V2(qd[2], qd[3]), s_w = fw.A * V2(qd[0], qd[1]);
    w1.add((double)((s_w - R * s_g).norm() / (s_w.norm() + s_g.norm())), i);
    wref::M33 R01;
    V3 o1;
    W.ground_frame(st.q[2], st.q[3], &R01, &o1);
    V3 w = wref::mulT(R01, W.omega_world(st.q, qd));
    V2 lhs(w[1], -w[0]);
    M2 Kt = fg.K + R * fw.K * R;
    V2 rhs2 = Kt * s_g;
    w2.add((double)((lhs - rhs2).norm() / (lhs.norm() + Kt.norm() * s_g.norm())), i);
    real ts = (fg.T * s_g)(0), tw = (fw.T * s_w)(0);
    w3.add((double)(std::fabs(qd[4] - (-w[2] + ts + tw)) /
                    (std::fabs(qd[4]) + std::fabs(w[2]) + std::fabs(ts) + std::fabs(tw))),
           i);
    /* and the reference agrees the solved motion does not slip */
    V3 vc = W.slip_world(st.q, qd);
    wsl.add((double)(wref::norm(vc) / (wref::norm(W.vel_centre(st.q, qd)) + 1e-300L)), i);
  }
  if (verbose())
    std::printf("  unknown pairs used: (uw,vw) %d, (ug,vg) %d, (uw,ug) %d, (uw,vg) %d, "
                "(vw,ug) %d, (vw,vg) %d\n",
                used[0], used[1], used[2], used[3], used[4], used[5]);
  for (int k = 0; k < 6; k++) ck_assert_msg(used[k] > 0, "pair %d never used", k);
  CHECK_WORST(wz, 1e-15);
  CHECK_WORST(w1, TOL);
  CHECK_WORST(w2, TOL);
  CHECK_WORST(w3, TOL);
  CHECK_WORST(wsl, TOL);
}
END_TEST

START_TEST(montana_general_rates) {
  /* Slipping motion (arbitrary qd): (M1) with the reference slip and with the generated Psi,
     (M2), (M3). */
  Worst w1{"(M1) reference slip = s_g - R_psi s_w", 0, -1},
      wp{"(M1) generated Psi qd = s_g - R_psi s_w", 0, -1},
      w2{"(M2) (-wy, wx) = -K_g s_g - R_psi K_w s_w", 0, -1},
      w3{"(M3) psi' = -wz + T_g s_g + T_w s_w", 0, -1};
  for (int i = 0; i < N_STATES; i++) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    wref::Wheel W(ter, st.p);
    double Psi[10];
    kernel_psi(ter, st, st.qd, Psi);
    Forms fw = torus_forms(st.p, st.q[0], st.q[1]);
    Forms fg = ground_forms(ter, st.q[2], st.q[3]);
    Residuals r = montana_residuals(W, st, st.qd, Psi, fw, fg);
    w1.add(r.m1, i);
    wp.add(r.psi_m1, i);
    w2.add(r.m2, i);
    w3.add(r.m3, i);
  }
  CHECK_WORST(w1, TOL);
  CHECK_WORST(wp, TOL);
  CHECK_WORST(w2, TOL);
  CHECK_WORST(w3, TOL);
}
END_TEST

START_TEST(montana_sign_conventions_matter) {
  /* The conventions above are not cosmetic. On states where the effect is O(1):
     - the positive wheel metric diag(r1, r2 + r1 sin u) (Montana's, for the (u, v) chart whose
       Gauss normal points inward) in place of A_w breaks (M1) unless v_w-dot = 0;
     - the diagonal ground metric diag(|c_x|, |c_y|) in place of the Gram-Schmidt A_g breaks (M1)
       where fx fy != 0.
     Each must leave a residual > 1e-3 on the generated Psi. */
  double worst_w = 1e300, worst_g = 1e300;
  for (int i = 0; i < N_SINES; i += 3) {
    wref::State st = state_at(i);
    wref::Terrain ter = terrain_for(i);
    double Psi[10];
    kernel_psi(ter, st, st.qd, Psi);
    Forms fw = torus_forms(st.p, st.q[0], st.q[1]);
    Forms fg = ground_forms(ter, st.q[2], st.q[3]);
    M2 R = Rpsi(st.q[4]);
    V2 ad_w(st.qd[0], st.qd[1]), ad_g(st.qd[2], st.qd[3]);
    V2 psq((real)0, (real)0);
    for (int j = 0; j < 5; j++) {
      psq(0) += (real)Psi[j] * st.qd[j];
      psq(1) += (real)Psi[5 + j] * st.qd[j];
    }
    M2 Aw_pos = fw.A;
    Aw_pos(1, 1) = -Aw_pos(1, 1);
    real cx = std::sqrt(fg.A(0, 0) * fg.A(0, 0)),
         cy = std::sqrt(fg.A(0, 1) * fg.A(0, 1) + fg.A(1, 1) * fg.A(1, 1));
    M2 Ag_diag;
    Ag_diag << cx, 0, 0, cy;
    real sc = (fg.A * ad_g).norm() + (fw.A * ad_w).norm();
    real rw = (psq - (fg.A * ad_g - R * Aw_pos * ad_w)).norm() / sc;
    real rg = (psq - (Ag_diag * ad_g - R * fw.A * ad_w)).norm() / sc;
    if (std::fabs(st.qd[1]) > 0.3) worst_w = std::fmin(worst_w, (double)rw);
    if (std::fabs(fg.A(0, 1)) > 0.02 && std::fabs(st.qd[3]) > 0.3)
      worst_g = std::fmin(worst_g, (double)rg);
  }
  if (verbose())
    std::printf("  smallest residual with positive M_w %.3e, with diagonal M_g %.3e\n", worst_w,
                worst_g);
  ck_assert_msg(worst_w > 1e-3 && worst_w < 1e300, "positive M_w residual %.3e", worst_w);
  ck_assert_msg(worst_g > 1e-3 && worst_g < 1e300, "diagonal M_g residual %.3e", worst_g);
}
END_TEST

extern "C" Suite *montana_suite(void) {
  Suite *s = suite_create("montana");
  TCase *tc = tcase_create("contact_kinematics");
  tcase_set_timeout(tc, 300);
  tcase_add_test(tc, montana_forms);
  tcase_add_test(tc, montana_frames);
  tcase_add_test(tc, montana_no_slip);
  tcase_add_test(tc, montana_general_rates);
  tcase_add_test(tc, montana_sign_conventions_matter);
  suite_add_tcase(s, tc);
  return s;
}
