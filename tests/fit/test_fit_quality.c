/* fit_quality_suite: wmr-fit's fit-quality statistics (tools/fit/fit_quality.c): the noise level of a
   sampled sine with and without noise and jumps; the chi-square tail against closed forms and
   high-precision references; Ljung-Box's size on white noise and its power on an AR(1); the HAC
   covariance against the classical one on i.i.d. errors and against Monte Carlo on strongly
   correlated ones (this file); a candidate parameter's gain and step on an exact linear model
   (test_fit_quality_gain.c; both share test_fit_quality.h). The random numbers are a fixed-seed
   xorshift64* with Box-Muller: every run draws the same samples. */
#include "test_fit_quality.h"

/* ---- noise level ---- */

#define NS 2000 /* 20 s at 10 ms: ten periods of the 0.5 Hz sine */
static const double H = 0.01, W = 2 * M_PI * 0.5;

START_TEST(test_noise_level_sine) {
  static double y[NS], clean[NS], scratch[NS];
  rng g;
  rng_seed(&g, 1);
  for (int i = 0; i < NS; i++) clean[i] = sin(W * H * i), y[i] = clean[i] + 1e-3 * rng_normal(&g);
  for (int m = 2; m <= 4; m++) {
    double s = fit_noise_level(y, NS, 1, m, scratch), s0 = fit_noise_level(y, NS, 1, m, NULL);
    printf("fit_quality: noise level order %d: %.4e (sd 1e-3)\n", m, s);
    ck_assert_msg(rel(s, 1e-3) < 0.10, "order %d: %g", m, s);
    ck_assert(s == s0); /* the scratch buffer changes nothing */
  }
  /* without noise: second differences of sin are exactly -4 sin^2(w h / 2) sin(w t), whose median
     |.| over whole periods is 4 sin^2(w h / 2) sin(pi / 4), so order 2 reads 4.2e-4, not < 1e-5:
     the signal's share is ~ (w h)^m, and orders 3 and 4 take it below 1e-5 */
  double pred = 1.482602218505602 * 4 * pow(sin(W * H / 2), 2) * sin(M_PI / 4) / sqrt(6);
  double s2 = fit_noise_level(clean, NS, 1, 2, scratch), s3 = fit_noise_level(clean, NS, 1, 3, scratch),
         s4 = fit_noise_level(clean, NS, 1, 4, scratch);
  printf("fit_quality: noise-free sine: order 2 %.3e (predicted %.3e), 3 %.3e, 4 %.3e\n", s2, pred, s3, s4);
  ck_assert_msg(rel(s2, pred) < 0.02, "%g vs %g", s2, pred);
  ck_assert_msg(s3 < 1e-5 && s4 < 1e-6, "%g %g", s3, s4);
  /* five steps of 1.0 (torque switches): a few spoiled differences, the median does not move */
  for (int i = 0; i < NS; i++) y[i] += (i >= 300) + (i >= 700) - (i >= 1100) + (i >= 1500) + (i >= 1800);
  for (int m = 2; m <= 4; m++) {
    double s = fit_noise_level(y, NS, 1, m, scratch);
    printf("fit_quality: noise level with 5 steps, order %d: %.4e\n", m, s);
    ck_assert_msg(rel(s, 1e-3) < 0.15, "order %d: %g", m, s);
  }
}
END_TEST

START_TEST(test_noise_level_stride_refusals) {
  /* a strided channel reads as its own series: channel 1 of 3 has the noise, the others not */
  enum { N = 1500 };
  static double y[3 * N];
  rng g;
  rng_seed(&g, 7);
  for (int i = 0; i < N; i++) y[3 * i] = 0.1 * i, y[3 * i + 1] = 2e-2 * rng_normal(&g), y[3 * i + 2] = 5;
  double s = fit_noise_level(y + 1, N, 3, 2, NULL);
  ck_assert_msg(rel(s, 2e-2) < 0.10, "%g", s);
  ck_assert(fit_noise_level(y, N, 3, 2, NULL) < 1e-12); /* a ramp: zero second differences */
  ck_assert(fit_noise_level(y, N, 3, 1, NULL) > 0.09);  /* but not zero first ones */
  ck_assert(fit_noise_level(y + 2, N, 3, 2, NULL) == 0);
  /* n < m + 3: fewer than 3 differences */
  ck_assert(isnan(fit_noise_level(y, 4, 1, 2, NULL)));
  ck_assert(!isnan(fit_noise_level(y, 5, 1, 2, NULL)));
  ck_assert(isnan(fit_noise_level(y, 5, 1, 3, NULL)));
  ck_assert(isnan(fit_noise_level(y, N, 1, 0, NULL)));
  ck_assert(isnan(fit_noise_level(y, N, 1, 5, NULL)));
  ck_assert(isnan(fit_noise_level(NULL, N, 1, 2, NULL)));
  double z[6] = {0, 1, NAN, 3, 4, 5};
  ck_assert(isnan(fit_noise_level(z, 6, 1, 2, NULL)));
}
END_TEST

/* ---- chi-square tail ---- */

START_TEST(test_chi2_sf) {
  /* references: mpmath gammainc(k/2, x/2, inf, regularized=True) at 30 digits */
  static const struct { double x; int k; double sf; } ref[] = {
      {18.307, 10, 0.050000589091398120291}, {23.209, 10, 0.010000865814740758984},
      {3.841, 1, 0.050013683763956699076},   {100, 50, 3.4549313829848639421e-05},
      {1, 1, 0.31731050786291410283},        {0.5, 20, 0.99999999999979057515},
      {40, 20, 0.0049954123083075871662},    {5, 3, 0.17179714429673313506},
  };
  for (size_t i = 0; i < sizeof ref / sizeof ref[0]; i++) {
    double sf = fit_chi2_sf(ref[i].x, ref[i].k);
    ck_assert_msg(rel(sf, ref[i].sf) < 1e-10, "sf(%g, %d) = %.17g, ref %.17g", ref[i].x, ref[i].k, sf,
                  ref[i].sf);
  }
  /* closed forms over both branches (series below a + 1, continued fraction above):
     k = 2: e^(-x/2); k = 1: erfc(sqrt(x / 2)); k = 4: e^(-x/2) (1 + x/2) */
  for (double x = 0.01; x < 200; x *= 1.37) {
    double h = x / 2;
    ck_assert_msg(rel(fit_chi2_sf(x, 2), exp(-h)) < 1e-12, "k=2 x=%g", x);
    ck_assert_msg(rel(fit_chi2_sf(x, 1), erfc(sqrt(h))) < 1e-11, "k=1 x=%g", x);
    ck_assert_msg(rel(fit_chi2_sf(x, 4), exp(-h) * (1 + h)) < 1e-12, "k=4 x=%g", x);
  }
  /* the two branches meet at x = a + 1 */
  for (double a = 0.5; a < 60; a *= 1.9) {
    double lo = fit_gamma_q(a, (a + 1) * (1 - 1e-13)), hi = fit_gamma_q(a, a + 1);
    ck_assert_msg(rel(lo, hi) < 1e-11, "a=%g: %.17g %.17g", a, lo, hi);
  }
  ck_assert(fit_chi2_sf(0, 3) == 1 && fit_gamma_q(2, INFINITY) == 0);
  ck_assert(isnan(fit_chi2_sf(1, 0)) && isnan(fit_gamma_q(0, 1)) && isnan(fit_gamma_q(1, -1)) &&
            isnan(fit_chi2_sf(NAN, 3)));
}
END_TEST

/* ---- Ljung-Box ---- */

START_TEST(test_ljung_box_known) {
  /* alternating +-1, n = 10: mean 0, rho_1 = -9/10, Q = 10 * 12 * 0.81 / 9 = 10.8 */
  double r[10], Q, p;
  for (int i = 0; i < 10; i++) r[i] = i % 2 ? -1 : 1;
  ck_assert_int_eq(fit_ljung_box(r, 10, 1, 1, &Q, &p), 0);
  ck_assert(fabs(Q - 10.8) < 1e-12);
  ck_assert(rel(p, fit_chi2_sf(10.8, 1)) < 1e-15);
  /* strided: the same series as channel 1 of 2 */
  double r2[20];
  for (int i = 0; i < 10; i++) r2[2 * i] = 1e3 * i, r2[2 * i + 1] = r[i];
  double Q2;
  ck_assert_int_eq(fit_ljung_box(r2 + 1, 10, 2, 1, &Q2, NULL), 0);
  ck_assert(Q2 == Q);
  /* refusals: lags < 1, n < lags + 2, zero variance */
  ck_assert_int_eq(fit_ljung_box(r, 10, 1, 0, &Q, &p), -1);
  ck_assert_int_eq(fit_ljung_box(r, 10, 1, 9, &Q, &p), -1);
  ck_assert_int_eq(fit_ljung_box(r, 10, 1, 8, &Q, &p), 0);
  double c[10] = {2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  ck_assert_int_eq(fit_ljung_box(c, 10, 1, 1, &Q, &p), -1);
  ck_assert_int_eq(fit_ljung_box(NULL, 10, 1, 1, &Q, &p), -1);
  /* default lags */
  ck_assert_int_eq(fit_ljung_box_lags(0), 1);
  ck_assert_int_eq(fit_ljung_box_lags(9), 1);
  ck_assert_int_eq(fit_ljung_box_lags(50), 10);
  ck_assert_int_eq(fit_ljung_box_lags(100), 20);
  ck_assert_int_eq(fit_ljung_box_lags(100000), 20);
}
END_TEST

START_TEST(test_ljung_box_size_power) {
  enum { N = 600, H_LAGS = 20, SEEDS = 200 };
  static double e[N];
  int reject = 0;
  double psum = 0;
  for (int seed = 0; seed < SEEDS; seed++) {
    rng g;
    rng_seed(&g, 1000 + (unsigned)seed);
    for (int i = 0; i < N; i++) e[i] = rng_normal(&g);
    double Q, p;
    ck_assert_int_eq(fit_ljung_box(e, N, 1, H_LAGS, &Q, &p), 0);
    reject += p < 0.01;
    psum += p;
  }
  printf("fit_quality: Ljung-Box on white noise (n %d, h %d): %d of %d seeds rejected at p < 0.01, mean p %.3f\n",
         N, H_LAGS, reject, SEEDS, psum / SEEDS);
  ck_assert_msg(reject <= SEEDS / 20, "%d rejections", reject);
  /* the p-values of a right-sized test are uniform: mean 1/2 */
  ck_assert_msg(fabs(psum / SEEDS - 0.5) < 0.06, "mean p %g", psum / SEEDS);
  /* AR(1), phi = 0.5: rho_1 = 0.5 alone makes Q ~ 150 */
  double pmax = 0;
  for (int seed = 0; seed < 20; seed++) {
    rng g;
    rng_seed(&g, 5000 + (unsigned)seed);
    e[0] = rng_normal(&g) / sqrt(0.75);
    for (int i = 1; i < N; i++) e[i] = 0.5 * e[i - 1] + rng_normal(&g);
    double Q, p;
    ck_assert_int_eq(fit_ljung_box(e, N, 1, H_LAGS, &Q, &p), 0);
    if (p > pmax) pmax = p;
  }
  printf("fit_quality: Ljung-Box on AR(1) phi 0.5: largest p over 20 seeds %.3g\n", pmax);
  ck_assert_msg(pmax < 1e-6, "p %g", pmax);
}
END_TEST

/* ---- HAC covariance ---- */

/* OLS of y = a + b t on t = 0..n-1 scaled to [0, 1): J = [1, t], r = fitted - y, Ainv = (J^T J)^-1,
   the classical covariance s^2 Ainv with s^2 = |r|^2 / (n - 2); returns b-hat */
static double ols_line(const double *y, int n, double *J, double *r, double Ainv[4], double cls[4]) {
  double s0 = n, s1 = 0, s2 = 0, sy = 0, sty = 0;
  for (int k = 0; k < n; k++) {
    double t = (double)k / n;
    J[2 * k] = 1, J[2 * k + 1] = t;
    s1 += t, s2 += t * t, sy += y[k], sty += t * y[k];
  }
  double det = s0 * s2 - s1 * s1;
  Ainv[0] = s2 / det, Ainv[1] = Ainv[2] = -s1 / det, Ainv[3] = s0 / det;
  double a = Ainv[0] * sy + Ainv[1] * sty, b = Ainv[2] * sy + Ainv[3] * sty, rr = 0;
  for (int k = 0; k < n; k++) r[k] = a + b * J[2 * k + 1] - y[k], rr += r[k] * r[k];
  for (int i = 0; i < 4; i++) cls[i] = rr / (n - 2) * Ainv[i];
  return b;
}

START_TEST(test_hac_iid) {
  enum { N = 600, SEEDS = 50 };
  static double y[N], J[2 * N], r[N];
  double se_c[2] = {0, 0}, se_h[2] = {0, 0};
  int Lmax = 0;
  for (int seed = 0; seed < SEEDS; seed++) {
    rng g;
    rng_seed(&g, 200 + (unsigned)seed);
    for (int k = 0; k < N; k++) y[k] = 1.5 - 0.7 * k / N + 0.3 * rng_normal(&g);
    double Ainv[4], cls[4], cov[4];
    ols_line(y, N, J, r, Ainv, cls);
    int L = fit_hac_bandwidth(r, N, 1);
    ck_assert(L >= 5 && L <= N / 4); /* Newey-West's term at n = 600: floor(4 * 6^(2/9)) = 5 */
    if (L > Lmax) Lmax = L;
    ck_assert_int_eq(fit_hac_cov(J, r, N, 1, 2, Ainv, L, cov), 0);
    for (int j = 0; j < 2; j++) se_c[j] += sqrt(cls[3 * j]) / SEEDS, se_h[j] += sqrt(cov[3 * j]) / SEEDS;
  }
  printf("fit_quality: HAC on iid errors (n %d, %d seeds, L <= %d): SE a classical %.4e HAC %.4e, "
         "b classical %.4e HAC %.4e\n", N, SEEDS, Lmax, se_c[0], se_h[0], se_c[1], se_h[1]);
  for (int j = 0; j < 2; j++) ck_assert_msg(rel(se_h[j], se_c[j]) < 0.20, "%d: %g vs %g", j, se_h[j], se_c[j]);
}
END_TEST

START_TEST(test_hac_ar1) {
  /* AR(1) errors, phi = 0.95: the long-run variance is (1 + phi) / (1 - phi) = 39 times the
     marginal one, which the classical SE misses by a factor ~ sqrt(39) ~ 6. HAC recovers most of
     it; what it misses is the known small-sample bias at such persistence (the kernel's
     down-weighting of lags up to L, and the fitted line absorbing part of the slow error) */
  enum { N = 600, SEEDS = 300 };
  const double phi = 0.95;
  static double y[N], J[2 * N], r[N], bhat[SEEDS];
  double se_c = 0, se_h = 0, se_nw = 0, Lsum = 0;
  for (int seed = 0; seed < SEEDS; seed++) {
    rng g;
    rng_seed(&g, 9000 + (unsigned)seed);
    double e = rng_normal(&g) / sqrt(1 - phi * phi);
    for (int k = 0; k < N; k++) {
      if (k) e = phi * e + rng_normal(&g);
      y[k] = 1.5 - 0.7 * k / N + e;
    }
    double Ainv[4], cls[4], cov[4];
    bhat[seed] = ols_line(y, N, J, r, Ainv, cls);
    int L = fit_hac_bandwidth(r, N, 1);
    ck_assert(L >= 5 && L <= N / 4);
    Lsum += L;
    ck_assert_int_eq(fit_hac_cov(J, r, N, 1, 2, Ainv, L, cov), 0);
    se_c += sqrt(cls[3]) / SEEDS, se_h += sqrt(cov[3]) / SEEDS;
    ck_assert_int_eq(fit_hac_cov(J, r, N, 1, 2, Ainv, 5, cov), 0); /* Newey-West's rule alone */
    se_nw += sqrt(cov[3]) / SEEDS;
  }
  double m = 0, v = 0;
  for (int s = 0; s < SEEDS; s++) m += bhat[s] / SEEDS;
  for (int s = 0; s < SEEDS; s++) v += (bhat[s] - m) * (bhat[s] - m) / (SEEDS - 1);
  double sd = sqrt(v);
  printf("fit_quality: HAC on AR(1) phi %.2f (n %d, %d seeds): empirical SD of b-hat %.4f, mean SE "
         "classical %.4f (%.2f x), HAC %.4f (%.2f x, mean L %.1f), HAC at L = 5 %.4f (%.2f x)\n",
         phi, N, SEEDS, sd, se_c, se_c / sd, se_h, se_h / sd, Lsum / SEEDS, se_nw, se_nw / sd);
  ck_assert(fabs(m + 0.7) < 3 * sd / sqrt(SEEDS)); /* b-hat unbiased */
  ck_assert_msg(se_c < 0.5 * sd, "classical %g, empirical %g", se_c, sd);
  ck_assert_msg(se_h > 0.6 * sd && se_h < 1.6 * sd, "HAC %g, empirical %g", se_h, sd);
  ck_assert_msg(se_h > 1.2 * se_nw, "the data-driven bandwidth does better than Newey-West's alone");
}
END_TEST

START_TEST(test_hac_direct_sum) {
  /* the window-sum evaluation equals the definition's double sum, several channels and parameters */
  enum { NR = 37, NCH = 3, NP = 4, NRES = NR * NCH };
  static double J[NRES * NP], r[NRES], g[NR][NP];
  rng gen;
  rng_seed(&gen, 77);
  for (int i = 0; i < NRES * NP; i++) J[i] = rng_normal(&gen);
  for (int i = 0; i < NRES; i++) r[i] = rng_normal(&gen) + (i > 0 ? 0.6 * r[i - 1] : 0);
  double Ainv[NP * NP];
  for (int a = 0; a < NP; a++)
    for (int b = 0; b < NP; b++) Ainv[a * NP + b] = (a == b ? 2.0 : 0.0) + 0.1 * (a + b);
  for (int k = 0; k < NR; k++)
    for (int j = 0; j < NP; j++) {
      g[k][j] = 0;
      for (int c = 0; c < NCH; c++) g[k][j] += J[(k * NCH + c) * NP + j] * r[k * NCH + c];
    }
  const int Ls[] = {0, 1, 4, 36, 100};
  for (size_t t = 0; t < sizeof Ls / sizeof Ls[0]; t++) {
    int L = Ls[t], Le = L > NR - 1 ? NR - 1 : L;
    double S[NP * NP] = {0}, ref[NP * NP], cov[NP * NP], T[NP * NP];
    for (int k = 0; k < NR; k++)
      for (int m = 0; m < NR; m++) {
        int l = abs(k - m);
        if (l > Le) continue;
        double w = 1 - (double)l / (Le + 1);
        for (int a = 0; a < NP; a++)
          for (int b = 0; b < NP; b++) S[a * NP + b] += w * g[k][a] * g[m][b];
      }
    for (int a = 0; a < NP; a++)
      for (int b = 0; b < NP; b++) {
        T[a * NP + b] = 0;
        for (int k = 0; k < NP; k++) T[a * NP + b] += Ainv[a * NP + k] * S[k * NP + b];
      }
    double big = 0;
    for (int a = 0; a < NP; a++)
      for (int b = 0; b < NP; b++) {
        ref[a * NP + b] = 0;
        for (int k = 0; k < NP; k++) ref[a * NP + b] += T[a * NP + k] * Ainv[b * NP + k];
        big = fmax(big, fabs(ref[a * NP + b]));
      }
    ck_assert_int_eq(fit_hac_cov(J, r, NR, NCH, NP, Ainv, L, cov), 0);
    for (int i = 0; i < NP * NP; i++) ck_assert_msg(fabs(cov[i] - ref[i]) < 1e-12 * big, "L %d [%d]", L, i);
  }
  double cov[NP * NP];
  ck_assert_int_eq(fit_hac_cov(J, r, NR, NCH, 0, Ainv, 1, cov), -1);
  ck_assert_int_eq(fit_hac_cov(J, r, NR, NCH, 17, Ainv, 1, cov), -1);
  ck_assert_int_eq(fit_hac_cov(J, r, NR, 0, NP, Ainv, 1, cov), -1);
  ck_assert_int_eq(fit_hac_cov(J, r, NR, NCH, NP, Ainv, -1, cov), -1);
  ck_assert_int_eq(fit_hac_cov(J, r, 0, NCH, NP, Ainv, 1, cov), -1);
  ck_assert_int_eq(fit_hac_cov(J, r, NR, NCH, NP, NULL, 1, cov), -1);
}
END_TEST

START_TEST(test_hac_bandwidth_rule) {
  enum { N = 800, NCH = 2 };
  static double r[N * NCH];
  const int nw = (int)floor(4 * pow(N / 100.0, 2.0 / 9.0)); /* 6 */
  /* a slow wave of period 400 rows in both channels: rho crosses 0 near lag 100, 2 l0 > N / 4 */
  for (int k = 0; k < N; k++) r[k * NCH] = sin(2 * M_PI * k / 400.0), r[k * NCH + 1] = cos(2 * M_PI * k / 400.0);
  ck_assert_int_eq(fit_hac_bandwidth(r, N, NCH), N / 4);
  /* period 80 rows: rho crosses 0 at lag ~20 (a quarter period), L = 2 l0 */
  for (int k = 0; k < N; k++) r[k * NCH] = sin(2 * M_PI * k / 80.0), r[k * NCH + 1] = sin(2 * M_PI * k / 80.0 + 1);
  int L = fit_hac_bandwidth(r, N, NCH);
  ck_assert_msg(L >= 40 && L <= 44, "L %d", L);
  /* alternating: rho_1 = -1, Newey-West's term; a constant channel is left out */
  for (int k = 0; k < N; k++) r[k * NCH] = k % 2 ? 1 : -1, r[k * NCH + 1] = 3;
  ck_assert_int_eq(fit_hac_bandwidth(r, N, NCH), nw);
  for (int k = 0; k < N; k++) r[k * NCH] = 3;
  ck_assert_int_eq(fit_hac_bandwidth(r, N, NCH), nw);
  /* few rows: the cap nrow / 4 */
  ck_assert_int_eq(fit_hac_bandwidth(r, 10, NCH), 2);
  ck_assert_int_eq(fit_hac_bandwidth(r, 3, NCH), 0);
  ck_assert_int_eq(fit_hac_bandwidth(r, 1, NCH), -1);
  ck_assert_int_eq(fit_hac_bandwidth(r, N, 0), -1);
  ck_assert_int_eq(fit_hac_bandwidth(NULL, N, NCH), -1);
}
END_TEST

Suite *fit_quality_suite(void) {
  Suite *s = suite_create("fit_quality");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_noise_level_sine);
  tcase_add_test(tc, test_noise_level_stride_refusals);
  tcase_add_test(tc, test_chi2_sf);
  tcase_add_test(tc, test_ljung_box_known);
  tcase_add_test(tc, test_ljung_box_size_power);
  tcase_add_test(tc, test_hac_iid);
  tcase_add_test(tc, test_hac_ar1);
  tcase_add_test(tc, test_hac_direct_sum);
  tcase_add_test(tc, test_hac_bandwidth_rule);
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  suite_add_tcase(s, fit_quality_gain_tcase());
  return s;
}
