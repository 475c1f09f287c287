/* fit_quality_suite's candidate parameter: its gain and step on an exact linear model, a dependent
   candidate, no parameters. Part of fit_quality_suite (test_fit_quality.c). */
#include "test_fit_quality.h"

/* ---- candidate gain ---- */

/* solve the n x n system A x = b in place (Gaussian elimination, partial pivoting; n small) */
static void solve(int n, double *A, double *b) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int i = c + 1; i < n; i++)
      if (fabs(A[i * n + c]) > fabs(A[p * n + c])) p = i;
    for (int j = 0; j < n; j++) {
      double t = A[c * n + j];
      A[c * n + j] = A[p * n + j], A[p * n + j] = t;
    }
    double t = b[c];
    b[c] = b[p], b[p] = t;
    for (int i = c + 1; i < n; i++) {
      double f = A[i * n + c] / A[c * n + c];
      for (int j = c; j < n; j++) A[i * n + j] -= f * A[c * n + j];
      b[i] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    for (int j = c + 1; j < n; j++) b[c] -= A[c * n + j] * b[j];
    b[c] /= A[c * n + c];
  }
}

/* v minus its least-squares projection on the np columns of J (nres x np row-major), by normal
   equations: independent of the module's Gram-Schmidt, fine for the well-conditioned J here */
static void project_off(const double *J, int nres, int np, double *v) {
  double A[16 * 16], b[16];
  for (int a = 0; a < np; a++) {
    b[a] = 0;
    for (int k = 0; k < nres; k++) b[a] += J[k * np + a] * v[k];
    for (int c = 0; c < np; c++) {
      A[a * np + c] = 0;
      for (int k = 0; k < nres; k++) A[a * np + c] += J[k * np + a] * J[k * np + c];
    }
  }
  solve(np, A, b);
  for (int k = 0; k < nres; k++)
    for (int a = 0; a < np; a++) v[k] -= J[k * np + a] * b[a];
}

START_TEST(test_candidate_gain_exact) {
  enum { NRES = 60, NP = 4 };
  static double J[NRES * NP], Jx[NRES * (NP + 1)], jc[NRES], jp[NRES], w[NRES], r[NRES], Js[NRES * NP];
  rng g;
  rng_seed(&g, 31);
  for (int i = 0; i < NRES * NP; i++) J[i] = rng_normal(&g);
  for (int k = 0; k < NRES; k++) jc[k] = 0.8 * J[k * NP] - 0.3 * J[k * NP + 2] + rng_normal(&g), w[k] = rng_normal(&g);
  memcpy(jp, jc, sizeof jp);
  project_off(J, NRES, NP, jp);
  /* w orthogonal to J and jc */
  for (int k = 0; k < NRES; k++) {
    for (int a = 0; a < NP; a++) Jx[k * (NP + 1) + a] = J[k * NP + a];
    Jx[k * (NP + 1) + NP] = jc[k];
  }
  project_off(Jx, NRES, NP + 1, w);
  /* r = beta jperp + w: orthogonal to J (the fitted part at its optimum); in the joint problem
     min |r + J dx + jc db|^2 the candidate's step is db = -beta and the cost drops by beta^2 |jperp|^2 */
  const double beta = 0.37;
  double pp = 0;
  for (int k = 0; k < NRES; k++) r[k] = beta * jp[k] + w[k], pp += jp[k] * jp[k];
  double gain, step;
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, r, jc, &gain, &step), 0);
  ck_assert_msg(rel(gain, beta * beta * pp) < 1e-12, "gain %.17g vs %.17g", gain, beta * beta * pp);
  ck_assert_msg(fabs(step + beta) < 1e-12, "step %.17g", step);
  /* columns scaled by 1e-6 .. 1e6 span the same space: same answer */
  const double scale[NP] = {1e-6, 1, 1e6, 3e3};
  for (int k = 0; k < NRES; k++)
    for (int a = 0; a < NP; a++) Js[k * NP + a] = J[k * NP + a] * scale[a];
  double gs, ss;
  ck_assert_int_eq(fit_candidate_gain(Js, NRES, NP, r, jc, &gs, &ss), 0);
  ck_assert_msg(rel(gs, gain) < 1e-10 && fabs(ss - step) < 1e-10, "%g %g", gs, ss);
  /* a fitted part off its optimum (r + J a) changes nothing: only jperp . r counts */
  for (int k = 0; k < NRES; k++) w[k] = r[k] + 2 * J[k * NP + 1] - 5 * J[k * NP + 3];
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, w, jc, &gs, &ss), 0);
  ck_assert(rel(gs, gain) < 1e-11 && fabs(ss - step) < 1e-11);
  /* a candidate scaled by s: step / s, same gain */
  for (int k = 0; k < NRES; k++) w[k] = 4 * jc[k];
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, r, w, &gs, &ss), 0);
  ck_assert(rel(gs, gain) < 1e-12 && fabs(ss - step / 4) < 1e-12);
}
END_TEST

START_TEST(test_candidate_gain_dependent) {
  enum { NRES = 40, NP = 3 };
  static double J[NRES * NP], jc[NRES], r[NRES];
  rng g;
  rng_seed(&g, 5);
  for (int i = 0; i < NRES * NP; i++) J[i] = rng_normal(&g);
  for (int k = 0; k < NRES; k++) r[k] = rng_normal(&g), jc[k] = 2 * J[k * NP] - 1e3 * J[k * NP + 1] + 0.5 * J[k * NP + 2];
  double gain = -1, step = -1;
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, r, jc, &gain, &step), 0);
  ck_assert(gain == 0 && step == 0);
  /* a J with a repeated column (unidentified pair): its span is 2-D; the candidate in it is
     still nothing new, one outside it is */
  for (int k = 0; k < NRES; k++) J[k * NP + 2] = -3 * J[k * NP], jc[k] = J[k * NP] + J[k * NP + 1];
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, r, jc, &gain, &step), 0);
  ck_assert(gain == 0 && step == 0);
  for (int k = 0; k < NRES; k++) jc[k] = 0;
  ck_assert_int_eq(fit_candidate_gain(J, NRES, NP, r, jc, &gain, &step), 0);
  ck_assert(gain == 0 && step == 0);
}
END_TEST

START_TEST(test_candidate_gain_np0) {
  /* np = 0: jperp = jc, gain = (jc . r)^2 / |jc|^2, step = -(jc . r) / |jc|^2 */
  const double jc[4] = {1, 2, 0, -1}, r[4] = {0.5, -1, 3, 2};
  double gain, step;
  ck_assert_int_eq(fit_candidate_gain(NULL, 4, 0, r, jc, &gain, &step), 0);
  ck_assert(fabs(gain - 12.25 / 6) < 1e-15 && fabs(step - 3.5 / 6) < 1e-15); /* jc . r = -3.5, |jc|^2 = 6 */
  ck_assert_int_eq(fit_candidate_gain(NULL, 4, 1, r, jc, &gain, &step), -1);
  ck_assert_int_eq(fit_candidate_gain(jc, 4, 17, r, jc, &gain, &step), -1);
  ck_assert_int_eq(fit_candidate_gain(jc, 0, 1, r, jc, &gain, &step), -1);
  ck_assert_int_eq(fit_candidate_gain(NULL, 4, 0, NULL, jc, &gain, &step), -1);
  const double bad[4] = {1, NAN, 0, 0};
  ck_assert_int_eq(fit_candidate_gain(NULL, 4, 0, r, bad, &gain, &step), -1);
  ck_assert_int_eq(fit_candidate_gain(bad, 4, 1, r, jc, &gain, &step), -1);
}
END_TEST

TCase *fit_quality_gain_tcase(void) {
  TCase *tc = tcase_create("gain");
  tcase_add_test(tc, test_candidate_gain_exact);
  tcase_add_test(tc, test_candidate_gain_dependent);
  tcase_add_test(tc, test_candidate_gain_np0);
  tcase_set_timeout(tc, 60);
  return tc;
}
