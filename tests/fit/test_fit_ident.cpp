// fit_ident_suite: the eigen-decomposition wmr-fit's whitening and covariance use (fit_eig_sym in
// tools/fit/fit_ident.cpp, Eigen's SelfAdjointEigenSolver): known matrices (eigenvalues ascending,
// eigenvectors orthonormal and signed by their largest component), the block wmr-fit builds for
// an unidentified parameter, a 16 x 16 matrix reconstructed, no heap use, refusals.
#include <cmath>
#include <cstring>

#include "fit_ident.h"
#include "heap_guard.h"
// check.h after Eigen: its macros (fail, ...) collide with <iostream> internals
#include <check.h>

namespace {

// |A - V diag(w) V^T| and |V^T V - I|, max norm
void residuals(int n, const double *a, const double *w, const double *v, double *rec, double *orth) {
  *rec = 0, *orth = 0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      double s = 0, o = 0;
      for (int k = 0; k < n; k++) s += v[i * n + k] * w[k] * v[j * n + k], o += v[k * n + i] * v[k * n + j];
      *rec = std::fmax(*rec, std::fabs(s - a[i * n + j]));
      *orth = std::fmax(*orth, std::fabs(o - (i == j)));
    }
}

}  // namespace

START_TEST(test_eig_2x2) {
  const double a[4] = {2, 1, 1, 2};  // eigenvalues 1, 3: (1, -1) / sqrt 2, (1, 1) / sqrt 2
  double w[2], v[4];
  ck_assert_int_eq(fit_eig_sym(2, a, w, v), 0);
  ck_assert(std::fabs(w[0] - 1) < 1e-15 && std::fabs(w[1] - 3) < 1e-15);
  const double r = std::sqrt(0.5);
  // vector 0: (r, -r) or (-r, r); the first of the equal components is the positive one
  ck_assert(std::fabs(v[0] - r) < 1e-15 && std::fabs(v[2] + r) < 1e-15);
  ck_assert(std::fabs(v[1] - r) < 1e-15 && std::fabs(v[3] - r) < 1e-15);
}
END_TEST

START_TEST(test_eig_known_4x4) {
  // A = Q diag(lam) Q^T, Q the Householder reflection I - 2 u u^T / |u|^2 of u = (1, 2, 3, 4)
  // (symmetric and orthogonal), eigenvalues over twelve decades as in an ill-conditioned J^T J
  const int n = 4;
  const double u[4] = {1, 2, 3, 4}, lam[4] = {1e2, 1e-10, 3.5, 1e-4};
  double q[16], a[16];
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) q[i * n + j] = (i == j) - 2 * u[i] * u[j] / 30.0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      a[i * n + j] = 0;
      for (int k = 0; k < n; k++) a[i * n + j] += q[i * n + k] * lam[k] * q[j * n + k];
    }
  double w[4], v[16], rec, orth;
  ck_assert_int_eq(fit_eig_sym(n, a, w, v), 0);
  const double sorted[4] = {1e-10, 1e-4, 3.5, 1e2};
  for (int k = 0; k < n; k++) ck_assert_msg(std::fabs(w[k] - sorted[k]) <= 1e-13 * 1e2, "w[%d] = %.17g", k, w[k]);
  // each eigenvector is +- a column of Q: the one with its largest component positive
  const int col[4] = {1, 3, 2, 0};
  for (int k = 0; k < n; k++) {
    int big = 0;
    for (int i = 1; i < n; i++)
      if (std::fabs(q[i * n + col[k]]) > std::fabs(q[big * n + col[k]])) big = i;
    const double sg = q[big * n + col[k]] < 0 ? -1 : 1;
    ck_assert(v[big * n + k] > 0);
    for (int i = 0; i < n; i++) ck_assert_msg(std::fabs(v[i * n + k] - sg * q[i * n + col[k]]) < 1e-9, "v[%d][%d]", i, k);
  }
  residuals(n, a, w, v, &rec, &orth);
  ck_assert_msg(rec < 1e-14 * 1e2 && orth < 1e-14, "rec %.3g orth %.3g", rec, orth); /* relative to max lam */
}
END_TEST

START_TEST(test_eig_unidentified_block) {
  // wmr-fit's scaled J^T J with parameter 1 unidentified: its row and column are those of the
  // identity; the others a correlated pair (eigenvalues 1 -+ 0.999)
  const double a[9] = {1, 0, 0.999, 0, 1, 0, 0.999, 0, 1};
  double w[3], v[9], rec, orth;
  ck_assert_int_eq(fit_eig_sym(3, a, w, v), 0);
  ck_assert(std::fabs(w[0] - 0.001) < 1e-15 && std::fabs(w[1] - 1) < 1e-15 && std::fabs(w[2] - 1.999) < 1e-15);
  ck_assert(std::fabs(v[1 * 3 + 1] - 1) < 1e-15);  // the unidentified parameter's own eigenvector
  ck_assert(std::fabs(v[0 * 3 + 1]) < 1e-15 && std::fabs(v[2 * 3 + 1]) < 1e-15);
  residuals(3, a, w, v, &rec, &orth);
  ck_assert(rec < 1e-15 && orth < 1e-15);
}
END_TEST

START_TEST(test_eig_16_no_heap) {
  // the largest wmr-fit takes (MAX_FIT parameters): a Hilbert-like matrix plus the identity
  const int n = MAX_FIT;
  double a[MAX_FIT * MAX_FIT], w[MAX_FIT], v[MAX_FIT * MAX_FIT], rec, orth;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) a[i * n + j] = 1.0 / (i + j + 1) + (i == j);
  heap_guard_begin();
  const int rc = fit_eig_sym(n, a, w, v);
  const long allocs = heap_guard_end();
  ck_assert_int_eq(rc, 0);
  ck_assert_int_eq(allocs, 0);
  for (int k = 1; k < n; k++) ck_assert(w[k - 1] <= w[k]);
  ck_assert(w[0] >= 1 - 1e-14);  // the Hilbert matrix is positive definite
  residuals(n, a, w, v, &rec, &orth);
  ck_assert_msg(rec < 1e-14 && orth < 1e-14, "rec %.3g orth %.3g", rec, orth);
}
END_TEST

START_TEST(test_eig_refused) {
  double a[4] = {1, 0, 0, 1}, w[2], v[4];
  ck_assert_int_eq(fit_eig_sym(0, a, w, v), -1);
  ck_assert_int_eq(fit_eig_sym(MAX_FIT + 1, a, w, v), -1);
  const double one = 5;
  ck_assert_int_eq(fit_eig_sym(1, &one, w, v), 0);
  ck_assert(w[0] == 5 && v[0] == 1);
  a[1] = a[2] = NAN;
  ck_assert_int_eq(fit_eig_sym(2, a, w, v), -1);
}
END_TEST

extern "C" Suite *fit_ident_suite(void) {
  Suite *s = suite_create("fit_ident");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_eig_2x2);
  tcase_add_test(tc, test_eig_known_4x4);
  tcase_add_test(tc, test_eig_unidentified_block);
  tcase_add_test(tc, test_eig_16_no_heap);
  tcase_add_test(tc, test_eig_refused);
  suite_add_tcase(s, tc);
  return s;
}
