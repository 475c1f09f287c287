/* wmr-fit's verdict on a fit (see fit_assess.h). A fit that converges is not a fit that explains
 * the data: with the platform 5 % heavier than the scenario says, the couplings come back 10-140 %
 * off with standard errors of 1-4 %, and nothing in the cost or the optimizer's result shows it.
 * What does: the residual far above the noise, and structured in time. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_assess.h"
#include "fit_ident.h"
#include "fit_quality.h"

#define NOISE_ORDER 3   /* differences for the noise level: the signal leaks in as (omega h)^3 */
#define ROUNDOFF 1e-9   /* residual RMS, relative to max(1, the channel's RMS), at the replay's round-off */
#define ROBUST_RATIO 2  /* sandwich / classical standard error worth a warning */

static void warn(fit_assessment *A, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void warn(fit_assessment *A, const char *fmt, ...) {
  if (A->nwarn == MAX_WARN) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(A->warn[A->nwarn++], sizeof A->warn[0], fmt, ap);
  va_end(ap);
}

/* The candidates: every run-time parameter of the model not fitted, by a forward difference of the
   replay (one each, P->nthreads at a time), ranked by the share of the cost one Gauss-Newton step
   of it would remove with the fitted ones re-adjusted (fit_candidate_gain). */
static int rank_candidates(problem *P, const double *x, const double *r, const double *J, double cost, fit_assessment *A) {
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  int cand[MAX_CAND], n = 0;
  for (int i = 0; i < P->m0.np && n < MAX_CAND; i++) {
    int fitted = 0;
    for (int j = 0; j < P->np; j++) fitted |= !P->pinit[j] && P->pidx[j] == i;
    if (!fitted) cand[n++] = i;
  }
  const int chunk = P->nthreads < 1 ? 1 : P->nthreads;
  wmr_model *models = malloc(sizeof(wmr_model) * (size_t)chunk);
  double *xs = malloc(sizeof(double) * MAX_FIT * (size_t)chunk), *costs = malloc(sizeof(double) * (size_t)chunk);
  double *rbuf = malloc(sizeof(double) * nres * (size_t)chunk), **rs = malloc(sizeof(double *) * (size_t)chunk);
  double *jc = malloc(sizeof(double) * (nres ? nres : 1)), h[MAX_CAND];
  int *fails = malloc(sizeof(int) * (size_t)chunk), rc = 0;
  if (!models || !xs || !costs || !rbuf || !rs || !jc || !fails) rc = -1;
  for (int c0 = 0; rc == 0 && c0 < n; c0 += chunk) {
    const int nc = n - c0 < chunk ? n - c0 : chunk;
    for (int k = 0; k < nc; k++) {
      const int i = cand[c0 + k];
      models[k] = P->m0;
      /* a step the replay's round-off cannot hide, small enough for a first-order model */
      h[c0 + k] = 1e-5 * fmax(fabs(P->m0.param[i]), 1e-2);
      models[k].param[i] += h[c0 + k];
      memcpy(xs + (size_t)k * MAX_FIT, x, sizeof(double) * (size_t)P->np);
      rs[k] = rbuf + (size_t)k * nres;
    }
    fit_replay_batch(P, models, nc, xs, rs, costs, fails);
    A->evals += nc;
    for (int k = 0; k < nc; k++) {
      const int i = cand[c0 + k];
      double gain = 0, step = 0;
      if (fails[k]) {
        A->cand_failed++;
        continue;
      }
      for (size_t e = 0; e < nres; e++) jc[e] = (rs[k][e] - r[e]) / h[c0 + k];
      if (fit_candidate_gain(J, nres, P->np, r, jc, &gain, &step) != 0) {
        A->cand_failed++;
        continue;
      }
      /* insertion by share, the parameter order among equals */
      const double share = cost > 0 ? gain / cost : 0;
      int at = A->ncand;
      while (at > 0 && A->cand_gain[at - 1] < share) at--;
      memmove(A->cand + at + 1, A->cand + at, sizeof(int) * (size_t)(A->ncand - at));
      memmove(A->cand_gain + at + 1, A->cand_gain + at, sizeof(double) * (size_t)(A->ncand - at));
      memmove(A->cand_value + at + 1, A->cand_value + at, sizeof(double) * (size_t)(A->ncand - at));
      A->cand[at] = i, A->cand_gain[at] = share, A->cand_value[at] = P->m0.param[i] + step;
      A->ncand++;
    }
  }
  free(models), free(xs), free(costs), free(rbuf), free(rs), free(jc), free(fails);
  return rc;
}

int fit_assess(problem *P, const double *x, const double *sim, const double *J, const gn_result *g, const int *at_bound,
               int budget_cut, fit_assessment *A) {
  memset(A, 0, sizeof *A);
  const int nch = P->nch, np = P->np;
  const size_t nrow = (size_t)(P->nrows - 1), nres = nrow * (size_t)nch;
  double *e = malloc(sizeof(double) * (nres ? nres : 1)), *r = malloc(sizeof(double) * (nres ? nres : 1));
  double *scratch = malloc(sizeof(double) * (size_t)P->nrows);
  int rc = 0;
  if (!e || !r || !scratch) rc = -1;
  double cost = 0;
  for (size_t i = 0; rc == 0 && i < nres; i++) {
    const int c = (int)(i % (size_t)nch);
    e[i] = sim[i] - P->obs[(size_t)nch + i]; /* row k of the replay is the log's row k + 1 */
    r[i] = P->chsw[c] * e[i];
    cost += r[i] * r[i];
  }
  if (rc == 0) {
    A->lags = fit_ljung_box_lags(nrow);
    for (int c = 0; c < nch; c++) {
      double s2 = 0, o2 = 0;
      for (size_t k = 0; k < nrow; k++) {
        const double o = P->obs[(k + 1) * (size_t)nch + (size_t)c];
        s2 += e[k * (size_t)nch + (size_t)c] * e[k * (size_t)nch + (size_t)c], o2 += o * o;
      }
      A->rms[c] = sqrt(s2 / (double)nrow);
      A->noise_given[c] = P->chnoise[c] > 0;
      A->noise[c] = A->noise_given[c] ? P->chnoise[c] : fit_noise_level(P->obs + c, (size_t)P->nrows, (size_t)nch, NOISE_ORDER, scratch);
      A->roundoff[c] = A->rms[c] <= ROUNDOFF * fmax(1.0, sqrt(o2 / (double)nrow));
      A->lb_q[c] = A->lb_p[c] = NAN;
      if (!A->roundoff[c]) fit_ljung_box(e + c, nrow, (size_t)nch, A->lags, &A->lb_q[c], &A->lb_p[c]);
    }
    double cov[MAX_FIT * MAX_FIT];
    A->hac_lag = fit_hac_bandwidth(r, nrow, nch);
    const int hac_ok = A->hac_lag >= 0 && np > 0 && fit_hac_cov(J, r, nrow, nch, np, g->ainv, A->hac_lag, cov) == 0;
    for (int a = 0; a < np; a++) A->se_robust[a] = hac_ok && !g->poor[a] ? sqrt(cov[a * np + a]) : NAN;
    rc = rank_candidates(P, x, r, J, cost, A);
  }
  free(e), free(r), free(scratch);
  if (rc != 0) return rc;
  A->done = 1;

  /* the warnings, most telling first */
  int mismatch = 0;
  for (int c = 0; c < nch; c++) {
    if (A->roundoff[c]) continue;
    if (A->rms[c] > NOISE_RATIO * A->noise[c]) {
      mismatch = 1;
      warn(A, "%s: residual RMS %.3g is %.1f x the noise level %.3g (%s): the model does not explain the log", P->chname[c], A->rms[c],
           A->rms[c] / A->noise[c], A->noise[c], A->noise_given[c] ? "--noise" : "estimated from the log");
    }
    if (A->lb_p[c] < WHITE_P) {
      mismatch = 1;
      warn(A, "%s: the residual is structured in time (Ljung-Box Q %.1f over %d lags, p %.2g): a model mismatch, or noise that is not white",
           P->chname[c], A->lb_q[c], A->lags, A->lb_p[c]);
    }
  }
  if (mismatch && A->ncand > 0 && A->cand_gain[0] >= CAND_SHARE)
    warn(A, "%s could remove %.0f %% of the remaining cost (one Gauss-Newton step to %.6g): refit with --param %s=LO:HI", wmr_param_name(&P->m0, A->cand[0]),
         100 * A->cand_gain[0], A->cand_value[0], wmr_param_name(&P->m0, A->cand[0]));
  for (int a = 0; a < np; a++)
    if (at_bound[a]) warn(A, "%s is at its %s bound %g", P->pname[a], at_bound[a] < 0 ? "lower" : "upper", at_bound[a] < 0 ? P->lo[a] : P->hi[a]);
  /* at round-off the sandwich measures the replay's round-off, correlated or not: no verdict */
  int judged = 0;
  for (int c = 0; c < nch; c++) judged |= !A->roundoff[c];
  double worst = 0;
  int wj = -1;
  for (int a = 0; a < np && judged; a++)
    if (!g->poor[a] && g->se[a] > 0 && A->se_robust[a] / g->se[a] > worst) worst = A->se_robust[a] / g->se[a], wj = a;
  if (wj >= 0 && worst > ROBUST_RATIO)
    warn(A, "the residual is correlated in time: the sandwich standard errors are up to %.1f x the classical ones (%s); read those", worst, P->pname[wj]);
  if (budget_cut) warn(A, "--maxeval ran out before the whole log was fitted: raise it");
  return 0;
}
