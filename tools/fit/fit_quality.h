/* wmr-fit's fit-quality statistics (issue 16): the measurement noise of a logged channel, the
 * whiteness of the residuals (Ljung-Box), standard errors that survive correlated residuals
 * (Newey-West HAC), and the cost a parameter left out of the fit would remove. Self-contained C:
 * no state between calls, deterministic; heap use is allowed here (tools/, not lib/) and every
 * allocation failure comes back as an error (-1, or NAN).
 *
 * Layouts are wmr-fit's: a residual r[k * nch + c] for rows k = 0..nrow-1 (time) and channels
 * c = 0..nch-1, its Jacobian J[(k * nch + c) * np + j] (row-major, (nrow * nch) x np). A series
 * taken from one channel is (r + c, stride nch). */
#ifndef WMR_TOOLS_FIT_QUALITY_H
#define WMR_TOOLS_FIT_QUALITY_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The standard deviation of the measurement noise of the series y[i * stride], i = 0..n-1, from
   its differences of the given order m (1..4): d_i = sum_j (-1)^j C(m, j) y_{i+j}. Why
   differences: a smooth signal sampled finely has small high-order differences, while white noise
   of sd s gives var(d) = C(2m, m) s^2 (2, 6, 20, 70), so the noise shows through whatever the
   signal does. Why the median of |d| (sigma = 1.4826 median|d| / sqrt(C(2m, m)), 1.4826 making the
   MAD consistent for a normal) rather than the RMS: a torque switch or any jump spoils m + 1
   differences, which the median ignores as long as they are few.
   Why an order: the signal leaks in as ~ A (omega h)^m for a sinusoid of amplitude A, pulsation
   omega, sample interval h; m = 2 (second differences) is enough when omega h is small next to
   (noise / A)^(1/2), e.g. at 10 ms a 0.5 Hz sine of amplitude 1 still reads as 4.2e-4 with m = 2,
   7e-6 with m = 3, 1e-7 with m = 4. A higher order costs robustness: each jump spoils more
   differences, and the estimate's own scatter grows a little.
   scratch: n doubles (the caller's buffer), or NULL to allocate them here.
   Returns NAN when fewer than 3 differences exist (n < m + 3, e.g. n < 5 for m = 2), when m is out
   of range, or when the allocation fails. */
double fit_noise_level(const double *y, size_t n, size_t stride, int order, double *scratch);

/* The regularized upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a), a > 0, x >= 0
   (the power series of P = 1 - Q for x < a + 1, where it converges fast; Q's continued fraction,
   evaluated by the modified Lentz method, otherwise, where the series would lose digits).
   NAN for a <= 0, x < 0 or NAN arguments. */
double fit_gamma_q(double a, double x);

/* The chi-square survival function P(chi2_k > x) = Q(k / 2, x / 2): the p-value of a statistic
   that is chi2_k under the null. NAN for k < 1. */
double fit_chi2_sf(double x, int k);

/* The Ljung-Box portmanteau test of whiteness of r[i * stride], i = 0..n-1, on lags 1..lags:
   Q = n (n + 2) sum_{l=1..lags} rho_l^2 / (n - l), rho_l the sample autocorrelation (the mean
   removed), *p = P(chi2_lags > Q). Why this test: a fit whose model is right leaves residuals
   that are the measurement noise, white when the noise is; a model mismatch leaves structure in
   time that the autocorrelations at small lags show, and Q pools them into one number with a known
   null distribution. The n (n + 2) / (n - l) weights (Ljung and Box's correction of Box-Pierce)
   keep the chi-square approximation good at the sample sizes of a log. No degrees of freedom are
   subtracted for the fitted parameters: they are few next to the rows, and they are not ARMA
   coefficients of the residual. Returns 0, or -1 (lags < 1, n < lags + 2, zero variance, NULL);
   Q or p may be NULL. */
int fit_ljung_box(const double *r, size_t n, size_t stride, int lags, double *Q, double *p);

/* The default number of lags for fit_ljung_box on n rows: min(20, n / 5), at least 1. Why: Q's
   chi-square approximation wants lags small next to n (the usual n / 5 bound: beyond it the far
   autocorrelations are estimated from few products and the test's size drifts), and beyond ~20
   lags the extra degrees of freedom dilute the small-lag autocorrelation a model mismatch
   produces (power lost) while the slow structure is already visible at lag 1..20. */
int fit_ljung_box_lags(size_t n);

/* The heteroskedasticity- and autocorrelation-consistent (Newey-West, Bartlett kernel) covariance
   of a least-squares estimate: scores g_k = sum_c J[(k nch + c), :] r[k nch + c] (np-vectors, one
   per row), S = sum_{l=-L..L} (1 - |l| / (L + 1)) sum_k g_k g_{k+l}^T, cov = Ainv S Ainv^T (np x
   np, row-major; Ainv the caller's (pseudo-)inverse of J^T J, symmetric, so Ainv^T = Ainv).
   Why: the classical s^2 (J^T J)^-1 assumes i.i.d. residuals; a log's residuals are correlated
   in time (model mismatch, filtered sensors), and then the classical standard errors are too
   small. With i.i.d. residuals of variance s^2 (and L small next to nrow), cov -> s^2 (J^T J)^-1.
   The channels of one row are summed into its score, so correlation between channels at the same
   time is accounted for; correlation across rows up to lag L through the kernel. Why Bartlett:
   it keeps S positive semi-definite. S is computed as (1 / (L + 1)) sum_j h_j h_j^T over the
   sums h_j of the scores in the windows [j, j + L] (j = -L..nrow-1, cut to the rows), which is the
   same matrix (a pair of rows k, m lies in L + 1 - |k - m| such windows) at O((nrow + L) np^2)
   instead of O(nrow L np^2), and positive semi-definite by construction.
   1 <= np <= 16, nch >= 1, L >= 0 (L = 0: White's heteroskedasticity-only estimator; L is cut to
   nrow - 1). Returns 0, or -1 (bad sizes, NULL, allocation failure). */
int fit_hac_cov(const double *J, const double *r, size_t nrow, int nch, int np, const double *Ainv,
                int L, double *cov);

/* A bandwidth L for fit_hac_cov: with rho_l the channel-averaged sample autocorrelation of the
   residual over rows (each channel's mean removed; channels of zero variance left out),
   L = min(nrow / 4, max(floor(4 (nrow / 100)^(2/9)), 2 l0)), l0 the first lag at which
   rho_l <= 0. Why not Newey-West's rule alone (the first term): it is tuned for weakly dependent
   residuals, whose correlation dies out within a few rows. A residual structured by model
   mismatch stays correlated over a long stretch; a kernel shorter than that stretch leaves out
   most of the score covariance and the standard errors come out too small. The first zero
   crossing of rho measures the stretch; twice it because the Bartlett weights halve the
   covariance at L / 2. The cap nrow / 4: beyond it the autocovariances are estimated from too few
   products and S becomes noise. Returns L >= 0, or -1 (nrow < 2, nch < 1, NULL). When every
   channel has zero variance, returns Newey-West's term (capped). */
int fit_hac_bandwidth(const double *r, size_t nrow, int nch);

/* The worth of a candidate parameter not in the fit: its Jacobian column jc (nres) projected off
   the span of J's columns (J: nres x np, row-major, np 0..16), jperp = jc - J (J^T J)^+ J^T jc
   (modified Gram-Schmidt with reorthogonalization on the unit-scaled columns of J, so columns of
   very different scales, e.g. a stiffness and a damper, do not lose the small one; a column whose
   part outside the span of the previous ones is below 1e-12 of its norm is dependent and skipped).
   Why the projection: in the joint least-squares problem, the fitted parameters re-adjust to
   absorb whatever of jc they can; only jperp is new. The one-parameter Gauss-Newton step of the
   candidate in the joint problem is then *step = -(jperp . r) / (jperp . jperp), and the cost
   (sum r^2) it removes beyond what re-adjusting the fitted parameters alone removes is
   *gain = (jperp . r)^2 / (jperp . jperp). At the fit's optimum (J^T r = 0) that is the cost the
   candidate would remove, to first order: a ranking of candidates in units of the cost.
   *gain = *step = 0 when |jperp| < 1e-12 |jc| (jc is a combination of the fitted columns:
   nothing new, including jc = 0). np = 0: jperp = jc (J may be NULL).
   Returns 0, or -1 (bad sizes, NULL, non-finite input, allocation failure). */
int fit_candidate_gain(const double *J, size_t nres, int np, const double *r, const double *jc,
                       double *gain, double *step);

#ifdef __cplusplus
}
#endif
#endif
