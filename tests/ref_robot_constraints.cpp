/* The robot reference's constraints (Psi, Psidot qd, the holonomic residual and its Jacobian) and
   the placement on the manifold (long-double Newton, admissible rates): see ref_robot.h. */
#include "ref_robot_int.h"

namespace rref {

/* ---------------- constraints ---------------- */

namespace {
/* which part of chain_stack moves along coordinate j */
inline int part_of(int j) { return j < 15 ? j / 5 : 3; }
/* overwrite base with the part `which` of s */
inline void merge_part(std::array<real, 72> *base, const std::array<real, 72> &s, int which) {
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 12; k++) {
      const int at = 24 * i + (which == 3 ? 12 : 0) + k;
      if (which == 3 || which == i) (*base)[at] = s[at];
    }
}
} // namespace

std::array<real, NC> Robot::cons_from(const Q27 &q, const Q27 &qd, int which) const {
  const std::array<real, 72> s = chain_stack(q);
  const std::array<real, 72> d =
      dir_deriv<72>([&](const Q27 &qs) { return chain_stack(qs, which); }, q, qd, h_);
  std::array<real, NC> out{};
  for (int i = 0; i < 3; i++) {
    const real *S = s.data() + 24 * i, *D = d.data() + 24 * i;
    for (int k = 0; k < 3; k++) out[6 * i + k] = D[k] - D[12 + k];
    const M33 Rct = unpack(S + 3), Rpl = unpack(S + 15);
    const V3 wct = vee_skew(mul_bt(unpack(D + 3), Rct)); /* omega = vee(Rdot R^T) */
    const V3 wpl = vee_skew(mul_bt(unpack(D + 15), Rpl));
    for (int k = 0; k < 3; k++) out[6 * i + 3 + k] = wct[k] - wpl[k];
    /* no slip: velocity of the material contact point, rho frozen in the wheel */
    M33 R01;
    V3 o1;
    ground_frame(q[5 * i + 2], q[5 * i + 3], &R01, &o1);
    const V3 rho = wref::mulT(Rct, V3{o1[0] - S[0], o1[1] - S[1], o1[2] - S[2]});
    const V3 Rdr = wref::mul(unpack(D + 3), rho);
    const V3 vc{D[0] + Rdr[0], D[1] + Rdr[1], D[2] + Rdr[2]};
    out[18 + 2 * i] = wref::dot(wref::col(R01, 0), vc);
    out[19 + 2 * i] = wref::dot(wref::col(R01, 1), vc);
  }
  return out;
}

std::array<real, NC> Robot::cons_vel(const Q27 &q, const Q27 &qd) const {
  return cons_from(q, qd, -1);
}

void Robot::cons(const Q27 &q, real Psi[NC * NQ]) const {
  for (int j = 0; j < NQ; j++) {
    const std::array<real, NC> c = cons_from(q, unit(j), part_of(j));
    for (int r = 0; r < NC; r++) Psi[NQ * r + j] = c[r];
  }
}

std::array<real, NC> Robot::cons_dot(const Q27 &q, const Q27 &qd) const {
  return dir_deriv<NC>([&](const Q27 &qs) { return cons_vel(qs, qd); }, q, qd, h_);
}

std::array<real, NH> Robot::residual_from(const std::array<real, 72> &s) {
  std::array<real, NH> r;
  for (int i = 0; i < 3; i++) {
    const real *S = s.data() + 24 * i;
    for (int k = 0; k < 3; k++) r[6 * i + k] = S[k] - S[12 + k];
    const M33 E = mat_tmul(unpack(S + 15), unpack(S + 3)); /* R_pl^T R_ct */
    const V3 w = vee_skew(E);                                /* vee(E - E^T)/2 */
    for (int k = 0; k < 3; k++) r[6 * i + 3 + k] = w[k];
  }
  return r;
}

std::array<real, NH> Robot::residual(const Q27 &q) const { return residual_from(chain_stack(q)); }

void Robot::residual_jac(const Q27 &q, real J[NH * NQ]) const {
  const std::array<real, 72> base = chain_stack(q);
  for (int j = 0; j < NQ; j++) {
    const int w = part_of(j);
    const std::array<real, NH> c = dir_deriv<NH>(
        [&](const Q27 &qs) {
          std::array<real, 72> s = base;
          merge_part(&s, chain_stack(qs, w), w);
          return residual_from(s);
        },
        q, unit(j), h_);
    for (int r = 0; r < NH; r++) J[NQ * r + j] = c[r];
  }
}

/* ---------------- placement ---------------- */

bool solve_ld(int n, real *A, real *b) {
  for (int c = 0; c < n; c++) {
    int piv = c;
    for (int r = c + 1; r < n; r++)
      if (std::fabs(A[n * r + c]) > std::fabs(A[n * piv + c])) piv = r;
    if (!(std::fabs(A[n * piv + c]) > 0)) return false;
    if (piv != c) {
      for (int k = 0; k < n; k++) std::swap(A[n * c + k], A[n * piv + k]);
      std::swap(b[c], b[piv]);
    }
    for (int r = c + 1; r < n; r++) {
      real f = A[n * r + c] / A[n * c + c];
      for (int k = c; k < n; k++) A[n * r + k] -= f * A[n * c + k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    real s = b[c];
    for (int k = c + 1; k < n; k++) s -= A[n * c + k] * b[k];
    b[c] = s / A[n * c + c];
  }
  return true;
}

real Robot::place(Q27 *qp, int *iterations) const {
  Q27 &q = *qp;
  const real r12 = p_[RP_R1] + p_[RP_R2];
  /* initial guess: level platform resting on the terrain below its wheels */
  q[RQ_ALPHA] = q[RQ_BETA] = 0;
  {
    real zs = 0;
    M33 Rz = rot_z(q[RQ_GAMMA]);
    for (int i = 0; i < 3; i++) {
      V3 d = wref::mul(Rz, V3{p_[RP_P + 3 * i], p_[RP_P + 3 * i + 1], p_[RP_P + 3 * i + 2]});
      zs += ter_.f(q[RQ_XC] + d[0], q[RQ_YC] + d[1]) + r12 - d[2];
    }
    q[RQ_ZC] = zs / 3;
  }
  /* each wheel: the contact chain with the platform chain's orientation, moved under its centre */
  for (int i = 0; i < 3; i++) {
    wref::Pose T = platform_pose(q, i);
    real ug = T.p[0], vg = T.p[1];
    for (int it = 0; it < 6; it++) {
      M33 R01;
      V3 o1;
      ground_frame(ug, vg, &R01, &o1);
      real a, b, c;
      euler_zyx(mat_tmul(R01, T.R), &a, &b, &c);
      q[5 * i] = PI_L / 2 - b;
      q[5 * i + 1] = c + 3 * PI_L / 2;
      q[5 * i + 2] = ug;
      q[5 * i + 3] = vg;
      q[5 * i + 4] = -a - PI_L;
      wref::Pose C = contact_pose(q, i);
      ug += T.p[0] - C.p[0];
      vg += T.p[1] - C.p[1];
    }
  }
  /* Newton on the 18 closure equations in the 15 contact coordinates and alpha, beta, z_c */
  static const int idx[NH] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14,
                              RQ_ALPHA, RQ_BETA, RQ_ZC};
  auto rnorm = [](const std::array<real, NH> &r) {
    real m = 0;
    for (int k = 0; k < NH; k++) m = std::fmax(m, std::fabs(r[k]));
    return m;
  };
  std::array<real, NH> r = residual(q);
  real nr = rnorm(r);
  int it = 0;
  for (; it < 60 && nr > 1e-18L; it++) {
    real A[NH * NH], x[NH];
    for (int c = 0; c < NH; c++) {
      std::array<real, NH> col =
          dir_deriv<NH>([&](const Q27 &qs) { return residual(qs); }, q, unit(idx[c]), h_);
      for (int k = 0; k < NH; k++) A[NH * k + c] = col[k];
    }
    for (int k = 0; k < NH; k++) x[k] = -r[k];
    if (!solve_ld(NH, A, x)) return -1;
    real t = 1;
    Q27 qn = q;
    std::array<real, NH> rn;
    real nn = 0;
    for (int ls = 0; ls < 30; ls++, t /= 2) {
      qn = q;
      for (int c = 0; c < NH; c++) qn[idx[c]] += t * x[c];
      rn = residual(qn);
      nn = rnorm(rn);
      if (nn < nr || nn < 1e-17L) break;
    }
    if (!(nn < nr)) break; /* at the rounding floor */
    q = qn;
    r = rn;
    nr = nn;
  }
  if (iterations) *iterations = it;
  return nr < 1e-15L ? nr : -1;
}

bool Robot::admissible_rates(const Q27 &q, Q27 *qd) const {
  real Psi[NC * NQ];
  cons(q, Psi);
  static const int known[3] = {RQ_THETA1, RQ_THETA2, RQ_PHI3};
  int unk[NC], n = 0;
  for (int j = 0; j < NQ; j++)
    if (j != known[0] && j != known[1] && j != known[2]) unk[n++] = j;
  real A[NC * NC], b[NC];
  for (int r = 0; r < NC; r++) {
    b[r] = 0;
    for (int k = 0; k < 3; k++) b[r] -= Psi[NQ * r + known[k]] * (*qd)[known[k]];
    for (int c = 0; c < NC; c++) A[NC * r + c] = Psi[NQ * r + unk[c]];
  }
  if (!solve_ld(NC, A, b)) return false;
  for (int c = 0; c < NC; c++) (*qd)[unk[c]] = b[c];
  return true;
}

} // namespace rref
