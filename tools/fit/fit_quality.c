/* wmr-fit's fit-quality statistics: see fit_quality.h for what each computes and why. */
#include "fit_quality.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define QUALITY_MAX_NP 16 /* MAX_FIT of fit.h: the module does not depend on the fit's problem */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double fit_noise_level(const double *y, size_t n, size_t stride, int order, double *scratch) {
  if (!y || stride < 1 || order < 1 || order > 4 || n < (size_t)order + 3) return NAN;
  double coef[5]; /* (-1)^j C(m, j) */
  coef[0] = 1;
  for (int j = 1; j <= order; j++) coef[j] = -coef[j - 1] * (order - j + 1) / j;
  double c2m = 1; /* C(2m, m) = var(d) / s^2 for white noise */
  for (int j = 1; j <= order; j++) c2m = c2m * (order + j) / j;
  size_t nd = n - (size_t)order;
  double *d = scratch ? scratch : malloc(nd * sizeof *d);
  if (!d) return NAN;
  for (size_t i = 0; i < nd; i++) {
    double s = 0;
    for (int j = 0; j <= order; j++) s += coef[j] * y[(i + (size_t)j) * stride];
    d[i] = fabs(s);
  }
  /* a NAN sample makes the order meaningless: refuse rather than let qsort place it anywhere */
  int bad = 0;
  for (size_t i = 0; i < nd; i++) bad |= !isfinite(d[i]);
  double med = NAN;
  if (!bad) {
    qsort(d, nd, sizeof *d, cmp_double);
    med = nd % 2 ? d[nd / 2] : 0.5 * (d[nd / 2 - 1] + d[nd / 2]);
  }
  if (!scratch) free(d);
  return 1.482602218505602 * med / sqrt(c2m);
}

/* P(a, x) by its power series e^-x x^a / Gamma(a + 1) sum_n x^n / ((a + 1)...(a + n)): every term
   positive, the ratio x / (a + n) < 1 from the start when x < a + 1 */
static double gamma_p_series(double a, double x) {
  double term = 1, sum = 1;
  for (int n = 1; n < 100000; n++) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * DBL_EPSILON) break;
  }
  return sum * exp(-x + a * log(x) - lgamma(a + 1));
}

/* Q(a, x) = e^-x x^a / Gamma(a) / (b0 + a1 / (b1 + a2 / (b2 + ...))), b_n = x + 2n + 1 - a,
   a_n = -n (n - a) (Legendre's continued fraction), evaluated forward by the modified Lentz
   method: C and D carry the ratios of successive numerators and denominators, so no term is
   ever rescaled; a zero denominator is nudged to TINY. */
static double gamma_q_fraction(double a, double x) {
  const double tiny = 1e-300;
  double f = x + 1 - a;
  if (fabs(f) < tiny) f = tiny;
  double C = f, D = 0;
  for (int n = 1; n < 100000; n++) {
    double an = -n * (n - a), bn = x + 2 * n + 1 - a;
    D = bn + an * D;
    if (fabs(D) < tiny) D = tiny;
    C = bn + an / C;
    if (fabs(C) < tiny) C = tiny;
    D = 1 / D;
    double delta = C * D;
    f *= delta;
    if (fabs(delta - 1) < DBL_EPSILON) break;
  }
  return exp(-x + a * log(x) - lgamma(a)) / f;
}

double fit_gamma_q(double a, double x) {
  if (!(a > 0) || !(x >= 0) || isinf(a)) return NAN;
  if (x == 0) return 1;
  if (isinf(x)) return 0;
  if (x < a + 1) return 1 - gamma_p_series(a, x);
  return gamma_q_fraction(a, x);
}

double fit_chi2_sf(double x, int k) {
  if (k < 1) return NAN;
  if (x <= 0) return x == x ? 1 : NAN;
  return fit_gamma_q(0.5 * k, 0.5 * x);
}

int fit_ljung_box(const double *r, size_t n, size_t stride, int lags, double *Q, double *p) {
  if (!r || stride < 1 || lags < 1 || n < (size_t)lags + 2) return -1;
  double mean = 0;
  for (size_t i = 0; i < n; i++) mean += r[i * stride];
  mean /= (double)n;
  double c0 = 0;
  for (size_t i = 0; i < n; i++) {
    double e = r[i * stride] - mean;
    c0 += e * e;
  }
  if (!(c0 > 0) || !isfinite(c0)) return -1;
  double q = 0;
  for (int l = 1; l <= lags; l++) {
    double c = 0;
    for (size_t i = 0; i + (size_t)l < n; i++) c += (r[i * stride] - mean) * (r[(i + (size_t)l) * stride] - mean);
    double rho = c / c0;
    q += rho * rho / (double)(n - (size_t)l);
  }
  q *= (double)n * (double)(n + 2);
  if (Q) *Q = q;
  if (p) *p = fit_chi2_sf(q, lags);
  return 0;
}

int fit_ljung_box_lags(size_t n) {
  size_t h = n / 5;
  if (h > 20) h = 20;
  return h < 1 ? 1 : (int)h;
}

int fit_hac_cov(const double *J, const double *r, size_t nrow, int nch, int np, const double *Ainv,
                int L, double *cov) {
  if (!J || !r || !Ainv || !cov || nrow < 1 || nch < 1 || np < 1 || np > QUALITY_MAX_NP || L < 0)
    return -1;
  if ((size_t)L > nrow - 1) L = (int)(nrow - 1);
  const size_t P = (size_t)np;
  /* G[k] = sum of the scores of rows 0..k-1 */
  double *G = malloc((nrow + 1) * P * sizeof *G);
  if (!G) return -1;
  memset(G, 0, P * sizeof *G);
  for (size_t k = 0; k < nrow; k++) {
    double *g = G + (k + 1) * P;
    memcpy(g, G + k * P, P * sizeof *g);
    for (int c = 0; c < nch; c++) {
      size_t i = k * (size_t)nch + (size_t)c;
      for (size_t j = 0; j < P; j++) g[j] += J[i * P + j] * r[i];
    }
  }
  double S[QUALITY_MAX_NP * QUALITY_MAX_NP] = {0}, h[QUALITY_MAX_NP];
  for (long long w = -(long long)L; w < (long long)nrow; w++) {
    size_t lo = w < 0 ? 0 : (size_t)w, hi = (size_t)(w + L + 1);
    if (hi > nrow) hi = nrow;
    for (size_t j = 0; j < P; j++) h[j] = G[hi * P + j] - G[lo * P + j];
    for (size_t a = 0; a < P; a++)
      for (size_t b = 0; b <= a; b++) S[a * P + b] += h[a] * h[b];
  }
  free(G);
  for (size_t a = 0; a < P; a++)
    for (size_t b = 0; b <= a; b++) S[b * P + a] = S[a * P + b] /= (double)(L + 1);
  double T[QUALITY_MAX_NP * QUALITY_MAX_NP]; /* Ainv S */
  for (size_t a = 0; a < P; a++)
    for (size_t b = 0; b < P; b++) {
      double s = 0;
      for (size_t k = 0; k < P; k++) s += Ainv[a * P + k] * S[k * P + b];
      T[a * P + b] = s;
    }
  for (size_t a = 0; a < P; a++)
    for (size_t b = 0; b <= a; b++) {
      double s = 0, t = 0; /* (Ainv S Ainv^T)[a][b] and [b][a], averaged: exactly symmetric */
      for (size_t k = 0; k < P; k++) s += T[a * P + k] * Ainv[b * P + k], t += T[b * P + k] * Ainv[a * P + k];
      cov[a * P + b] = cov[b * P + a] = 0.5 * (s + t);
    }
  for (size_t i = 0; i < P * P; i++)
    if (!isfinite(cov[i])) return -1;
  return 0;
}

int fit_hac_bandwidth(const double *r, size_t nrow, int nch) {
  if (!r || nrow < 2 || nch < 1) return -1;
  const size_t C = (size_t)nch;
  size_t cap = nrow / 4;
  size_t nw = (size_t)floor(4 * pow((double)nrow / 100.0, 2.0 / 9.0));
  double *mean = malloc(2 * C * sizeof *mean);
  if (!mean) return -1;
  double *c0 = mean + C;
  int nvalid = 0, bad = 0;
  for (size_t c = 0; c < C; c++) {
    double m = 0, v = 0;
    for (size_t k = 0; k < nrow; k++) m += r[k * C + c];
    m /= (double)nrow;
    for (size_t k = 0; k < nrow; k++) v += (r[k * C + c] - m) * (r[k * C + c] - m);
    mean[c] = m, c0[c] = v;
    bad |= !isfinite(v);
    nvalid += v > 0;
  }
  size_t L = nw;
  if (!bad && nvalid > 0) {
    /* the first lag with rho <= 0; once 2 l reaches the cap the answer is the cap, so stop there */
    size_t l0 = 0;
    for (size_t l = 1; l < nrow; l++) {
      if (2 * l >= cap) {
        l0 = l;
        break;
      }
      double rho = 0;
      for (size_t c = 0; c < C; c++) {
        if (!(c0[c] > 0)) continue;
        double s = 0;
        for (size_t k = 0; k + l < nrow; k++) s += (r[k * C + c] - mean[c]) * (r[(k + l) * C + c] - mean[c]);
        rho += s / c0[c];
      }
      if (rho <= 0) {
        l0 = l;
        break;
      }
    }
    if (2 * l0 > L) L = 2 * l0;
  }
  free(mean);
  if (bad) return -1;
  if (L > cap) L = cap;
  return (int)L;
}

static double dot(const double *a, const double *b, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; i++) s += a[i] * b[i];
  return s;
}

/* v -= (q_i . v) q_i for each of the nq orthonormal columns in Q (nres each), twice: one pass of
   modified Gram-Schmidt leaves components of size eps |v| / |v after| along the q's, which a
   nearly dependent v magnifies; the second pass removes them ("twice is enough") */
static void orthogonalize(double *v, const double *Q, int nq, size_t nres) {
  for (int pass = 0; pass < 2; pass++)
    for (int i = 0; i < nq; i++) {
      const double *q = Q + (size_t)i * nres;
      double s = dot(q, v, nres);
      for (size_t k = 0; k < nres; k++) v[k] -= s * q[k];
    }
}

int fit_candidate_gain(const double *J, size_t nres, int np, const double *r, const double *jc,
                       double *gain, double *step) {
  if (!r || !jc || !gain || !step || nres < 1 || np < 0 || np > QUALITY_MAX_NP || (np > 0 && !J))
    return -1;
  const double njc = sqrt(dot(jc, jc, nres));
  if (!isfinite(njc) || !isfinite(dot(r, r, nres))) return -1;
  /* columns of Q: the orthonormal basis of J's span (column-major, nres each), then jperp */
  double *Q = malloc(((size_t)np + 1) * nres * sizeof *Q);
  if (!Q) return -1;
  int nq = 0;
  for (int j = 0; j < np; j++) {
    double *v = Q + (size_t)nq * nres;
    double n0 = 0;
    for (size_t k = 0; k < nres; k++) v[k] = J[k * (size_t)np + (size_t)j], n0 += v[k] * v[k];
    n0 = sqrt(n0);
    if (!isfinite(n0)) {
      free(Q);
      return -1;
    }
    if (n0 == 0) continue;
    for (size_t k = 0; k < nres; k++) v[k] /= n0;
    orthogonalize(v, Q, nq, nres);
    double n1 = sqrt(dot(v, v, nres));
    if (n1 < 1e-12) continue; /* dependent on the previous columns */
    for (size_t k = 0; k < nres; k++) v[k] /= n1;
    nq++;
  }
  double *jp = Q + (size_t)nq * nres;
  memcpy(jp, jc, nres * sizeof *jp);
  orthogonalize(jp, Q, nq, nres);
  double pp = dot(jp, jp, nres);
  if (!(sqrt(pp) > 1e-12 * njc)) {
    *gain = *step = 0;
  } else {
    double pr = dot(jp, r, nres);
    *gain = pr * pr / pp;
    *step = -pr / pp;
  }
  free(Q);
  return 0;
}
