/* What the kernel tests share: the worst error over a set of states, held to a tolerance, and the
   extreme eigenvalues of a symmetric matrix (for definiteness checks). WMR_TEST_VERBOSE=1 prints
   each check's worst error and where it was. */
#ifndef WMR_TESTS_WORST_H
#define WMR_TESTS_WORST_H

#include <Eigen/Dense>
#include <check.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace wmr_test {

inline bool verbose() {
  const char *e = std::getenv("WMR_TEST_VERBOSE");
  return e && *e && *e != '0';
}

struct Worst {
  const char *name;
  double err;
  int at;
  void add(double e, int i) {
    if (!(e <= err)) { /* NaN counts as worst */
      err = e;
      at = i;
    }
  }
  void report() const {
    if (verbose()) std::printf("  %-44s worst %.3e (state %d)\n", name, err, at);
  }
};

/* Extreme eigenvalues of a symmetric N x N matrix by cyclic Jacobi rotations (Eigen's
   SelfAdjointEigenSolver trips GCC 12's -Wmaybe-uninitialized under -Werror). */
template <int N>
inline void sym_eig_range(const Eigen::Matrix<double, N, N> &S, double *lmin, double *lmax) {
  Eigen::Matrix<double, N, N> A = S;
  for (int sweep = 0; sweep < 60; sweep++) {
    double off = 0;
    for (int p = 0; p < N; p++)
      for (int q = p + 1; q < N; q++) off += A(p, q) * A(p, q);
    if (off <= 1e-32 * A.squaredNorm()) break;
    for (int p = 0; p < N; p++)
      for (int q = p + 1; q < N; q++) {
        if (A(p, q) == 0) continue;
        double th = (A(q, q) - A(p, p)) / (2 * A(p, q));
        double t = (th >= 0 ? 1 : -1) / (std::fabs(th) + std::sqrt(th * th + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < N; k++) { /* A <- J^T A J */
          double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < N; k++) {
          double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
      }
  }
  *lmin = A.diagonal().minCoeff();
  *lmax = A.diagonal().maxCoeff();
}

} // namespace wmr_test

#define CHECK_WORST(w, tol)                                                               \
  do {                                                                                    \
    (w).report();                                                                         \
    ck_assert_msg((w).err <= (tol), "%s: worst error %.3e at state %d exceeds %.1e",      \
                  (w).name, (w).err, (w).at, (double)(tol));                              \
  } while (0)

#endif
