/* Independent numerical reference for the single torus wheel (paper section 2, Appendix A;
 * docs/design.md §2.4, §3), used to test the SymPy-generated kernels in generated/wmr_wheel_kernels.c.
 *
 * Independence: everything here is built from the pose chain only, in long double (x87 80-bit,
 * eps = 1.08e-19), with NO symbolic derivative of anything:
 *   pose(q)   T_0w = T_01(ug, vg) T_12(psi) T_23(u) T_34(v) T_4w, 4x4 homogeneous products of
 *             this file's own matrices; T_01 needs only f, fx, fy of the analytic terrain below.
 *   KE        V_w and R_0w-dot by central finite differences of the pose along qd;
 *             Omega = vee(R^T Rdot), KE = 1/2 Omega^T I_w Omega + 1/2 m |V_w|^2.
 *   M         polarization of the quadratic form KE(q, .) (exact for a quadratic form).
 *   h         Euler-Lagrange: h = d/ds[M(q + s qd) qd] - dKE/dq + dPE/dq, all by FD.
 *   Psi       columns = FD of the material contact point X(q') = p_w(q') + R_0w(q') rho,
 *             rho = R_0w(q)^T (p_c(q) - p_w(q)) frozen in the body, projected on x1, y1.
 *   Psidot qd = d/ds [Psi(q + s qd) qd] by FD (nested FD).
 * The second and third terrain partials the kernels receive in the jet are therefore reproduced
 * here only implicitly, through finite differences of fx, fy.
 *
 * Finite differences: 10th-order central stencils (10 points), step h (default 0.02) along a
 * direction normalized to unit infinity-norm. With long double the truncation error is
 * ~ h^10 |f^(11)|/1000 ~ 1e-18 and the rounding error ~ eps/h ~ 1e-17 per FD level.
 * Achieved (test ref_step_sizes: h = 0.02 against h = 0.01, whose difference is dominated by
 * the h = 0.01 rounding; worst over the test states, relative to the norm):
 *   M 1.9e-16, Psi 1.6e-16, KE 2e-16 (single FD level); h 1.8e-14 (two levels);
 *   Psidot qd 2.8e-13 (two levels, on a velocity-squared quantity). h = 0.04 against 0.02
 * shows the h^10 truncation (2e-14 for M), so 0.02 sits at the rounding floor.
 *
 * Names: r1 is the TUBE radius and r2 the RIM (major) radius, as in the paper.
 */
#ifndef WMR_TESTS_REF_WHEEL_H
#define WMR_TESTS_REF_WHEEL_H

#include <array>
#include <cmath>

namespace wref {

typedef long double real;
typedef std::array<real, 3> V3;
typedef std::array<std::array<real, 3>, 3> M33;
typedef std::array<real, 5> Q5;

/* ---------- analytic terrain, long double (plus its jet in double for the kernels) ---------- */
struct Terrain {
  enum Kind { PLANE = 1, SINES = 2 } kind;
  real z0, sx, sy;          /* plane: z0 + sx x + sy y; sines: offset z0 */
  int n;                    /* sines: sum_k a_k sin(kx_k x + ky_k y + ph_k) */
  real a[4], kx[4], ky[4], ph[4];

  real f(real x, real y) const;
  void grad(real x, real y, real *fx, real *fy) const; /* analytic first partials */
  /* analytic jet (f, fx, fy, fxx, fxy, fyy, fxxx, fxxy, fxyy, fyyy), evaluated in double */
  void jet(double x, double y, double out[10]) const;
};
Terrain terrain_plane(real z0, real sx, real sy);
/* Heights 1.26 .. 2.66 m over [0,10]^2, slopes up to 0.46, fx fy != 0 almost everywhere. */
Terrain terrain_sines();

struct Params {
  real g, m, r1, r2; /* gravity, wheel mass, tube radius (paper r1), rim radius (paper r2) */
};

/* ---------- 10th-order central finite differences ---------- */
/* d/ds F(s) at s = 0 with step hs, F: real -> std::array<real, N>. */
template <size_t N, class F>
std::array<real, N> fd1(F fun, real hs) {
  static const real c[5] = {5.0L / 6.0L, -5.0L / 21.0L, 5.0L / 84.0L, -5.0L / 504.0L,
                            1.0L / 1260.0L};
  std::array<real, N> d{};
  for (int k = 4; k >= 0; k--) { /* smallest coefficients first */
    std::array<real, N> fp = fun((k + 1) * hs), fm = fun(-(k + 1) * hs);
    for (size_t i = 0; i < N; i++) d[i] += c[k] * (fp[i] - fm[i]);
  }
  for (size_t i = 0; i < N; i++) d[i] /= hs;
  return d;
}

/* Directional derivative d/ds F(q + s dir) at s = 0, step normalized so that the largest
   component of the displacement is h. F: const Q5& -> std::array<real, N>. */
template <size_t N, class F>
std::array<real, N> dir_deriv(F fun, const Q5 &q, const Q5 &dir, real h) {
  real nrm = 0;
  for (int i = 0; i < 5; i++) nrm = std::fmax(nrm, std::fabs(dir[i]));
  if (nrm == 0) return std::array<real, N>{};
  Q5 d;
  for (int i = 0; i < 5; i++) d[i] = dir[i] / nrm;
  std::array<real, N> r = fd1<N>(
      [&](real s) {
        Q5 qs;
        for (int i = 0; i < 5; i++) qs[i] = q[i] + s * d[i];
        return fun(qs);
      },
      h);
  for (size_t i = 0; i < N; i++) r[i] *= nrm;
  return r;
}

/* ---------- the wheel ---------- */
struct Pose {
  M33 R; /* R_0w */
  V3 p;  /* p_w: wheel centre in {0} */
};

class Wheel {
 public:
  Wheel(const Terrain &t, const Params &p, real h = 0.02L) : ter_(t), par_(p), h_(h) {}
  const Terrain &terrain() const { return ter_; }
  const Params &params() const { return par_; }
  real step() const { return h_; }

  /* Ground contact frame {1}: R_01 = [x1 y1 z1] (Gram-Schmidt) and its origin (ug, vg, f). */
  void ground_frame(real ug, real vg, M33 *R01, V3 *o1) const;
  /* The pose chain T_0w (4x4 products). */
  Pose pose(const Q5 &q) const;
  /* Contact point in {0} (= origin of {1}) and in {w}. */
  V3 contact_world(const Q5 &q) const;
  V3 contact_body(const Q5 &q) const;
  /* Wheel contact frame {2} in {0}: R_01 R_12(psi). */
  M33 wheel_contact_frame(const Q5 &q) const;

  /* Kinematics by FD along qd. */
  V3 vel_centre(const Q5 &q, const Q5 &qd) const;   /* V_w in {0} */
  V3 omega_body(const Q5 &q, const Q5 &qd) const;   /* Omega in {w} */
  V3 omega_world(const Q5 &q, const Q5 &qd) const;  /* omega = R_0w Omega in {0} */
  V3 slip_world(const Q5 &q, const Q5 &qd) const;   /* v_c, material contact point velocity, by FD */
  V3 slip_rigid(const Q5 &q, const Q5 &qd) const;   /* V_w + omega x (p_c - p_w) */

  real kinetic(const Q5 &q, const Q5 &qd) const;
  real potential(const Q5 &q) const;
  void mass(const Q5 &q, real M[25]) const;               /* polarization of KE */
  void bias(const Q5 &q, const Q5 &qd, real h[5]) const;  /* Euler-Lagrange by FD */
  void cons(const Q5 &q, real Psi[10]) const;             /* rows x1.v_c, y1.v_c */
  void cons_dot(const Q5 &q, const Q5 &qd, real out[2]) const;
  /* p_w (3), p_c (3), slip in {1} (x1.v_c, y1.v_c, z1.v_c) (3), KE, PE */
  void obs(const Q5 &q, const Q5 &qd, real out[11]) const;

  /* Inertia diagonal in {w}. */
  V3 inertia() const;

 private:
  V3 material_point(const Q5 &q, const V3 &rho) const; /* p_w(q) + R_0w(q) rho */
  void twist(const Q5 &q, const Q5 &qd, V3 *V, V3 *W) const; /* V_w in {0}, Omega in {w} */
  Terrain ter_;
  Params par_;
  real h_;
};

/* small helpers */
inline V3 cross(const V3 &a, const V3 &b) {
  return V3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline real dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline real norm(const V3 &a) { return std::sqrt(dot(a, a)); }
inline V3 col(const M33 &R, int j) { return V3{R[0][j], R[1][j], R[2][j]}; }
inline V3 mulT(const M33 &R, const V3 &v) { /* R^T v */
  return V3{R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2]};
}
inline V3 mul(const M33 &R, const V3 &v) {
  return V3{R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2],
            R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
            R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2]};
}

/* ---------- deterministic pseudo-random test states ---------- */
struct Lcg {
  unsigned long long s;
  explicit Lcg(unsigned long long seed) : s(seed) {}
  double next() { /* Knuth MMIX LCG; top 53 bits -> [0, 1) */
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(s >> 11) * (1.0 / 9007199254740992.0);
  }
  double uniform(double a, double b) { return a + (b - a) * next(); }
};

struct State {
  Q5 q, qd;
  Params p;
};

/* u_w in pi/2 +- 0.6, v_w and psi in [-pi, pi), (ug, vg) in [0, 10]^2, qd in [-1.5, 1.5]^5;
   parameters: g = 9.81 on even draws, else in [1, 20]; m in [0.5, 3]; r1 (tube) in [0.03, 0.12];
   r2 (rim) in [0.15, 0.40]. Every value is a double, so kernel and reference see the same state. */
inline State sample_state(Lcg &rng, int index) {
  const double pi = 3.14159265358979323846;
  State st;
  st.q[0] = rng.uniform(pi / 2 - 0.6, pi / 2 + 0.6);
  st.q[1] = rng.uniform(-pi, pi);
  st.q[2] = rng.uniform(0, 10);
  st.q[3] = rng.uniform(0, 10);
  st.q[4] = rng.uniform(-pi, pi);
  for (int i = 0; i < 5; i++) st.qd[i] = rng.uniform(-1.5, 1.5);
  st.p.g = (index % 2 == 0) ? 9.81 : rng.uniform(1, 20);
  st.p.m = rng.uniform(0.5, 3);
  st.p.r1 = rng.uniform(0.03, 0.12);
  st.p.r2 = rng.uniform(0.15, 0.40);
  return st;
}

/* The test set shared by wheel_kernel_suite and wheel_kin_suite: states 0..119 on the sines
   terrain, 120..159 on a tilted plane (slopes 0.3, -0.25); state i is drawn from its own seed. */
const int TEST_N_SINES = 120, TEST_N_PLANE = 40, TEST_N_STATES = TEST_N_SINES + TEST_N_PLANE;
inline Terrain test_terrain(int index) {
  return index < TEST_N_SINES ? terrain_sines() : terrain_plane(1.5L, 0.3L, -0.25L);
}
inline State test_state(int index) {
  Lcg rng(0x5eed0001ULL + 7919ULL * (unsigned long long)index);
  return sample_state(rng, index);
}

/* A state as the kernels take it: doubles, and the terrain jet at (u_g, v_g) in double. */
struct KArgs {
  double q[5], qd[5], jet[10], p[4];
};
inline KArgs kargs(const Terrain &t, const State &st) {
  KArgs a;
  for (int i = 0; i < 5; i++) {
    a.q[i] = (double)st.q[i];
    a.qd[i] = (double)st.qd[i];
  }
  t.jet(a.q[2], a.q[3], a.jet);
  a.p[0] = (double)st.p.g;
  a.p[1] = (double)st.p.m;
  a.p[2] = (double)st.p.r1;
  a.p[3] = (double)st.p.r2;
  return a;
}

} // namespace wref

#endif
