/* The private helpers of the robot reference (ref_robot.cpp, ref_robot_constraints.cpp): skew
   parts, unpacked rotations, ZYX Euler angles. */
#ifndef WMR_REF_ROBOT_INT_H
#define WMR_REF_ROBOT_INT_H

#include "ref_robot.h"

namespace rref {

namespace {

const real PI_L = 3.141592653589793238462643383279502884L;

inline V3 vee_skew(const M33 &A) { /* vee of the skew part of A: (A21, A02, A10) antisymmetrized */
  return V3{(A[2][1] - A[1][2]) / 2, (A[0][2] - A[2][0]) / 2, (A[1][0] - A[0][1]) / 2};
}

inline M33 unpack(const real *a) {
  M33 R;
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) R[r][c] = a[3 * r + c];
  return R;
}

inline M33 mul_bt(const M33 &a, const M33 &b) { /* a b^T */
  M33 c{};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++) c[i][j] += a[i][k] * b[j][k];
  return c;
}

/* ZYX Euler angles: E = Rz(a) Ry(b) Rx(c). */
inline void euler_zyx(const M33 &E, real *a, real *b, real *c) {
  *a = std::atan2(E[1][0], E[0][0]);
  real s = -E[2][0];
  s = s > 1 ? 1 : (s < -1 ? -1 : s);
  *b = std::asin(s);
  *c = std::atan2(E[2][1], E[2][2]);
}

} // namespace

} // namespace rref

#endif
