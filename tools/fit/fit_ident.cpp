/* wmr-fit's identification (see fit_ident.h): the replay and its residuals, the whitened
   variables, the Gauss-Newton covariance. C++ for Eigen; called from C. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* GCC 12 at -O2 and above reports 'result' may be used uninitialized inside Eigen 3.4's
   matrix-vector products that SelfAdjointEigenSolver's tridiagonalization instantiates (a false
   positive; tests/lib/test_wheel_kernels.cpp met it too): off for Eigen's headers only, this file's own
   code keeps the warning. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Eigenvalues>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <pthread.h>

#include <algorithm>
#include <vector>

#include "fit_ident.h"

wmr_status fit_project(const problem *P, const wmr_model *m, double *q, const double *qd, int closure, wmr_data *d) {
  wmr_status st = closure && P->nunknown > 0 ? wmr_solve_closure(m, q, P->unknown, P->nunknown) : WMR_OK;
  if (st == WMR_OK) st = wmr_data_reset(m, d, q, qd);
  if (st == WMR_OK) st = wmr_consistent_rates(m, d, P->given, P->ngiven);
  if (st == WMR_OK && !(d->residual_holonomic <= RES_TOL && d->residual_velocity <= RES_TOL)) st = WMR_ERR_NO_CONVERGENCE;
  return st;
}

int fit_initial_data(const problem *P, const wmr_model *m, const double *x, wmr_data *d) {
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ];
  memcpy(q, P->q, sizeof(double) * (size_t)P->nq);
  memcpy(qd, P->qd, sizeof(double) * (size_t)P->nq);
  if (wmr_data_reset(m, d, q, qd) != WMR_OK) return -1;
  // as logged (or as projected once) when it is consistent under m and nothing of it is fitted: the
  // common case, bit for bit the stored state
  if (P->ninit == 0 && d->residual_holonomic <= RES_TOL && d->residual_velocity <= RES_TOL) return 0;
  // else projected under m: initial-state parameters, or a fitted (or candidate) geometry that moves
  // the closure (a rim radius 1e-5 longer leaves the stored state 1e-5 off the ground)
  for (int j = 0; j < P->np; j++)
    if (P->pinit[j]) {
      if (P->pidx[j] < P->nq) q[P->pidx[j]] = x[j];
      else qd[P->pidx[j] - P->nq] = x[j];
    }
  // the stored first state is consistent: from it, a changed tilt moves the closure's unknowns a
  // little, and Newton converges in a few iterations
  return fit_project(P, m, q, qd, 1, d) == WMR_OK ? 0 : -1;
}

/* One replay (see fit_replay_sim), P unchanged: the plant steps taken go to *steps, so that replays
   can run on several threads at once. */
static double replay_core(const problem *P, const wmr_model *m0, const double *x, double *r, double *sim, int *failed, long long *steps) {
  wmr_model m = *m0;
  if (failed) *failed = 0;
  for (int j = 0; j < P->np; j++)
    if (!P->pinit[j]) m.param[P->pidx[j]] = x[j];
  int reached = 0;
  const int nr = P->nwin - 1;
  wmr_data d;
  int ok = wmr_model_check(&m) == WMR_OK && fit_initial_data(P, &m, x, &d) == 0;
  double cost = 0.0;
  const bool ramp = m.input_hold == WMR_HOLD_LINEAR;
  long long ns = 0;
  for (int k = 0; ok && k < nr; k++) {
    const double *ua = P->u + (size_t)k * P->nu, *ub = ua + P->nu;
    for (int i = 0; i < P->nu; i++) d.u[i] = ua[i];
    const int n = P->nsteps[k];
    for (int s = 0; s < n; s++) {
      // first-order hold: the logged inputs of rows k and k + 1, linear in between; (1 - w) a + w b
      // is a at w = 0 and b at w = 1 exactly, so a log written every step replays bit for bit
      if (ramp)
        for (int i = 0; i < P->nu; i++) {
          const double w0 = (double)s / n, w1 = (double)(s + 1) / n;
          d.u[i] = (1.0 - w0) * ua[i] + w0 * ub[i];
          d.u_end[i] = (1.0 - w1) * ua[i] + w1 * ub[i];
        }
      ns++;
      if (wmr_step(&m, &d) != WMR_OK) {
        ok = 0;
        break;
      }
    }
    if (!ok) break;
    const double *o = P->obs + (size_t)(k + 1) * P->nch;
    for (int c = 0; c < P->nch; c++) {
      int ix = P->chidx[c];
      double v = ix < P->nq ? d.q[ix] : d.qd[ix - P->nq];
      double e = P->chsw[c] * (v - o[c]);
      if (r) r[(size_t)k * P->nch + c] = e;
      if (sim) sim[(size_t)k * P->nch + c] = v;
      cost += e * e;
    }
    reached = k + 1;
  }
  *steps = ns;
  if (!ok || !isfinite(cost)) {
    if (failed) *failed = 1;
    return FAIL_COST * (2.0 - (double)reached / nr);
  }
  return cost;
}

double fit_replay_sim(problem *P, const double *x, double *r, double *sim, int *failed) {
  long long ns;
  const double c = replay_core(P, &P->m0, x, r, sim, failed, &ns);
  P->nevals++;
  P->nplant += ns;
  return c;
}

namespace {
struct batch {
  const problem *P;
  const wmr_model *models;
  int n, nt;
  const double *xs;
  double *const *rs;
  double *costs;
  int *fails;
  long long *ns;
};
struct batch_part {
  const batch *b;
  int t;
};

// replays t, t + nt, t + 2 nt, ...: each writes only its own outputs, so the results do not depend
// on the number of threads or their timing
void *batch_work(void *arg) {
  const batch_part *w = static_cast<const batch_part *>(arg);
  const batch &b = *w->b;
  for (int k = w->t; k < b.n; k += b.nt)
    b.costs[k] = replay_core(b.P, b.models ? &b.models[k] : &b.P->m0, b.xs + (size_t)k * MAX_FIT, b.rs ? b.rs[k] : nullptr, nullptr, &b.fails[k], &b.ns[k]);
  return nullptr;
}
}  // namespace

int fit_replay_batch(problem *P, const wmr_model *models, int n, const double *xs, double *const *rs, double *costs, int *fails) {
  if (n <= 0) return 0;
  std::vector<long long> ns((size_t)n, 0);
  const int nt = std::max(1, std::min(P->nthreads, n));
  const batch b = {P, models, n, nt, xs, rs, costs, fails, ns.data()};
  std::vector<batch_part> parts((size_t)nt);
  std::vector<pthread_t> th((size_t)nt);
  std::vector<char> started((size_t)nt, 0);
  int ran = 1;
  for (int t = 0; t < nt; t++) parts[(size_t)t] = {&b, t};
  for (int t = 1; t < nt; t++) {
    started[(size_t)t] = pthread_create(&th[(size_t)t], nullptr, batch_work, &parts[(size_t)t]) == 0;
    ran += started[(size_t)t];
  }
  batch_work(&parts[0]);
  // a thread that could not be started: its share runs here, so the results are the same
  for (int t = 1; t < nt; t++)
    if (started[(size_t)t]) pthread_join(th[(size_t)t], nullptr);
    else batch_work(&parts[(size_t)t]);
  for (int k = 0; k < n; k++) P->nevals++, P->nplant += ns[(size_t)k];
  return ran;
}

double fit_replay(problem *P, const double *x, double *r, int *failed) { return fit_replay_sim(P, x, r, NULL, failed); }

/* The optimizer's variables to the parameters: x = xc + T y, clamped to [lo, hi]; returns the
   penalty |Ti (x - clamped)|^2 (the whitened distance outside the box; 0 inside). */
double fit_to_params(const problem *P, const double *y, double *x) {
  if (!P->xf_on) {
    memcpy(x, y, sizeof(double) * P->np);
    return 0.0;
  }
  double ex[MAX_FIT], pen = 0.0;
  for (int i = 0; i < P->np; i++) {
    double v = P->xc[i];
    for (int k = 0; k < P->np; k++) v += P->T[i * P->np + k] * y[k];
    x[i] = fmin(fmax(v, P->lo[i]), P->hi[i]);
    ex[i] = v - x[i];
  }
  for (int i = 0; i < P->np; i++) {
    double e = 0.0;
    for (int k = 0; k < P->np; k++) e += P->Ti[i * P->np + k] * ex[k];
    pen += e * e;
  }
  return pen;
}

/* J (nres x np, row-major) of the residuals at x by differences with steps h: forward from r0
   (the residuals at x) or, with r0 NULL, central. The replays run in batches of one column per
   thread (fit_replay_batch), so memory stays a few residual vectors per thread however long the
   log. 0, or -1 when the plant failed at an offset (or out of memory). */
static int jacobian(problem *P, const double *x, const double *h, const double *r0, size_t nres, double *J) {
  const int np = P->np, per = r0 ? 1 : 2, chunk = std::max(1, std::min(P->nthreads, np));
  std::vector<double> xs((size_t)chunk * per * MAX_FIT), cs((size_t)chunk * per), rbuf((size_t)chunk * per * nres);
  std::vector<double *> rs((size_t)chunk * per);
  std::vector<int> fl((size_t)chunk * per);
  int bad = 0;
  for (int j0 = 0; j0 < np && !bad; j0 += chunk) {
    const int nc = std::min(chunk, np - j0);
    for (int c = 0; c < nc; c++)
      for (int s = 0; s < per; s++) {
        const size_t k = (size_t)(c * per + s);
        double *xx = &xs[k * MAX_FIT];
        memcpy(xx, x, sizeof(double) * np);
        xx[j0 + c] = s == 0 ? x[j0 + c] + h[j0 + c] : x[j0 + c] - h[j0 + c];
        rs[k] = &rbuf[k * nres];
      }
    fit_replay_batch(P, nullptr, nc * per, xs.data(), rs.data(), cs.data(), fl.data());
    for (int c = 0; c < nc; c++) {
      const int j = j0 + c;
      const double *a = rs[(size_t)(c * per)], *b = r0 ? r0 : rs[(size_t)(c * per + 1)];
      if (fl[(size_t)(c * per)] || (!r0 && fl[(size_t)(c * per + 1)])) bad = 1;
      const double den = r0 ? h[j] : 2 * h[j];
      for (size_t i = 0; i < nres; i++) J[i * np + j] = (a[i] - b[i]) / den;
    }
  }
  return bad ? -1 : 0;
}

/* ------------------------------------------------------------------ identifiability */

int fit_eig_sym(int n, const double *a, double *w, double *v) {
  /* at most MAX_FIT x MAX_FIT: storage inside the objects, no heap (EIGEN_RUNTIME_NO_MALLOC) */
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, MAX_FIT, MAX_FIT>;
  if (n < 1 || n > MAX_FIT) return -1;
  const Mat A = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a, n, n);
  Eigen::SelfAdjointEigenSolver<Mat> es(A, Eigen::ComputeEigenvectors);
  if (es.info() != Eigen::Success) return -1;
  for (int k = 0; k < n; k++) {
    w[k] = es.eigenvalues()(k);
    int big = 0; /* the sign: the component largest in magnitude (the first of equal ones) positive */
    for (int i = 1; i < n; i++)
      if (fabs(es.eigenvectors()(i, k)) > fabs(es.eigenvectors()(big, k))) big = i;
    const double sg = es.eigenvectors()(big, k) < 0 ? -1.0 : 1.0;
    for (int i = 0; i < n; i++) v[i * n + k] = sg * es.eigenvectors()(i, k);
  }
  return 0;
}

#define REL_SE_MAX 1.0 /* standard error / |fitted value| beyond which a parameter is poorly identified */
#define SENS_FLOOR 1e-9 /* RMS output change per residual for a 100 % parameter change, relative to
                           max(1, RMS of the weighted channels): below it, the replay's round-off */

/* The column-scaled J^T J into A (n x n, s: the column norms); a vanishing column (1e-24 of the
   largest squared norm) is poor, and its row and column of A are the identity's. */
static void gn_scaled_normal(int np, const double *J, size_t nres, double *A, double *s, gn_result *g) {
  for (int a = 0; a < np; a++)
    for (int b = 0; b < np; b++) {
      double acc = 0;
      for (size_t i = 0; i < nres; i++) acc += J[i * np + a] * J[i * np + b];
      A[a * np + b] = acc;
    }
  double dmax = 0;
  for (int a = 0; a < np; a++) dmax = fmax(dmax, A[a * np + a]);
  for (int a = 0; a < np; a++) {
    s[a] = sqrt(A[a * np + a]);
    g->poor[a] = !(A[a * np + a] > 1e-24 * dmax) || dmax == 0;
  }
  for (int a = 0; a < np; a++)
    for (int b = 0; b < np; b++) A[a * np + b] = (g->poor[a] || g->poor[b]) ? (a == b) : A[a * np + b] / (s[a] * s[b]);
}

/* Each parameter's effect, g->sens (s: J's column norms); poor when it is at the replay's
   round-off, below SENS_FLOOR max(1, RMS of the weighted channels). */
static void gn_sensitivity(const problem *P, const double *x, const double *s, size_t nres, gn_result *g) {
  const int np = P->np;
  double obs2 = 0; /* the weighted channels' mean square over the compared rows */
  for (int k = 1; k < P->nrows; k++)
    for (int c = 0; c < P->nch; c++) {
      double o = P->chsw[c] * P->obs[(size_t)k * P->nch + c];
      obs2 += o * o;
    }
  const double floor_rms = SENS_FLOOR * fmax(1.0, sqrt(obs2 / (double)nres));
  for (int a = 0; a < np; a++) {
    double xs = fmax(fabs(x[a]), 1e-3 * (P->hi[a] - P->lo[a]));
    g->sens[a] = xs * s[a] / sqrt((double)nres); /* RMS channel change for a 100 % change */
    if (!(g->sens[a] > floor_rms)) g->poor[a] = 1;
  }
}

/* Gauss-Newton covariance at x: J by central differences (step 1e-5 max(|x|, 1e-3 (hi - lo))),
   sigma^2 = cost / (nres - np), cov = sigma^2 (J^T J)^-1 from the eigen-decomposition of the
   column-scaled J^T J. A parameter is poorly identified when
     - its column of J vanishes relative to the largest (1e-24 of the squared norm), or
     - it takes part (|component| > 0.1) in an eigenvector whose eigenvalue is below max / COND_MAX
       (the scaled J^T J is near singular: a combination of parameters is not determined), or
     - its relative standard error exceeds REL_SE_MAX (100 %) (a model parameter): the data do not
       tell the value from zero. This catches weak but not collinear columns, which the eigenvalue ratio cannot, or
     - a 100 % change of it (|x| ||J_a||, |x| at least 1e-3 of its range) changes the channels by
       less than SENS_FLOOR max(1, RMS of the weighted channels) per residual (RMS): its effect is
       at the replay's round-off, so sigma^2 and J are noise and a standard error says nothing
       (noise-free logs that do not excite it, where sigma^2 ~ 0 makes any standard error small). */
void fit_gauss_newton(problem *P, const double *x, double cost, gn_result *g, double **Jout) {
  const int np = P->np;
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  double *J = (double *)calloc(nres * np, sizeof(double));
  memset(g, 0, sizeof *g);
  g->ok = J != nullptr;
  if (g->ok) {
    double h[MAX_FIT];
    for (int j = 0; j < np; j++) {
      h[j] = 1e-5 * fmax(fabs(x[j]), 1e-3 * (P->hi[j] - P->lo[j]));
      if (!(h[j] > 0)) h[j] = 1e-8;
    }
    g->ok = jacobian(P, x, h, nullptr, nres, J) == 0;
  }
  if (g->ok) {
    /* A zeroed: GCC cannot see that the loops below set the n x n fit_eig_sym reads */
    double A[MAX_FIT * MAX_FIT] = {0}, V[MAX_FIT * MAX_FIT], w[MAX_FIT], s[MAX_FIT];
    gn_scaled_normal(np, J, nres, A, s, g);
    if (fit_eig_sym(np, A, w, V) != 0) { /* no decomposition (not finite): nothing identified */
      for (int k = 0; k < np * np; k++) V[k] = k % (np + 1) == 0;
      for (int k = 0; k < np; k++) w[k] = 0;
    }
    double wmax = 0, wmin = INFINITY;
    for (int k = 0; k < np; k++) wmax = fmax(wmax, w[k]), wmin = fmin(wmin, w[k]);
    g->cond = wmin > 0 ? wmax / wmin : INFINITY;
    for (int k = 0; k < np; k++)
      if (!(w[k] > wmax / COND_MAX))
        for (int a = 0; a < np; a++)
          if (fabs(V[a * np + k]) > 0.1) g->poor[a] = 1;
    g->sigma2 = nres > (size_t)np ? cost / (double)(nres - np) : NAN;
    gn_sensitivity(P, x, s, nres, g);
    for (int a = 0; a < np; a++) {
      if (g->poor[a]) {
        g->se[a] = NAN;
        continue;
      }
      double inv = 0; /* (scaled A)^-1 diagonal over well-conditioned eigenpairs */
      for (int k = 0; k < np; k++) inv += V[a * np + k] * V[a * np + k] / w[k];
      g->se[a] = sqrt(g->sigma2 * inv) / s[a];
      // an initial tilt or rate near zero is no less determined for it: the relative rule is the
      // model parameters' only
      if (!P->pinit[a] && !(g->se[a] <= REL_SE_MAX * fabs(x[a]))) g->poor[a] = 1;
    }
    for (int a = 0; a < np; a++) /* (J^T J)^-1 over the identified parameters, for the sandwich */
      for (int b = 0; b < np; b++) {
        double acc = 0;
        if (!g->poor[a] && !g->poor[b])
          for (int k = 0; k < np; k++) acc += V[a * np + k] * V[b * np + k] / w[k];
        g->ainv[a * np + b] = g->poor[a] || g->poor[b] ? 0 : acc / (s[a] * s[b]);
      }
  }
  if (Jout && g->ok) *Jout = J;
  else {
    if (Jout) *Jout = NULL;
    free(J);
  }
}

/* ------------------------------------------------------------------ whitened variables */

#define WHITEN_COND 1e12 /* eigenvalue floor of the scaled J^T J for the transform: max / WHITEN_COND */

/* The optimizer's variables for a stage: the Gauss-Newton metric at x over the current window.
   J by forward differences (step 1e-6 max(|x|, 1e-3 (hi - lo)), towards the box's inside), the
   column-scaled J^T J = V diag(lam) V^T (eigenvalues floored at max / WHITEN_COND), and
     x = x_c + D^-1 V lam^-1/2 y,   D = diag(the column norms of J),
   so that near x_c the residual is r0 + U y with U^T U = I: every direction of y alike, a unit
   of y a unit of the root cost. A derivative-free model method is as slow as the cost surface is
   ill-conditioned (BOBYQA on a 4-D quadratic: ~35 evaluations when round, ~230 at condition
   1e4); in y the surface is round up to its nonlinearity. rhobeg: the length of the Gauss-Newton
   step in y, |U^T r0| (at least 10 rhoend); rhoend: the y-step that moves no parameter by more
   than xtol max(|x_j|, 1e-3 (hi_j - lo_j)). 0, or -1 when the plant failed at a difference point
   (then no transform). Takes np + 1 replays; *cost gets the cost at x_c. */
static int whiten_in(problem *P, const double *x, double xtol, double *rhobeg, double *rhoend, double *cost, double *cond,
                     size_t nres, double *r0, double *J) {
  const int np = P->np;
  int f;
  *cost = fit_replay(P, x, r0, &f);
  if (f) return -1;
  double xs[MAX_FIT], hj[MAX_FIT];
  for (int j = 0; j < np; j++) {
    xs[j] = fmax(fabs(x[j]), 1e-3 * (P->hi[j] - P->lo[j]));
    if (!(xs[j] > 0)) xs[j] = 1e-6;
    hj[j] = 1e-6 * xs[j];
    if (x[j] + hj[j] > P->hi[j]) hj[j] = -hj[j];
  }
  if (jacobian(P, x, hj, r0, nres, J) != 0) return -1;
  double A[MAX_FIT * MAX_FIT], V[MAX_FIT * MAX_FIT], w[MAX_FIT], d[MAX_FIT], g[MAX_FIT];
  for (int a = 0; a < np; a++) {
    g[a] = 0;
    for (size_t i = 0; i < nres; i++) g[a] += J[i * np + a] * r0[i];
    for (int b = 0; b < np; b++) {
      double acc = 0;
      for (size_t i = 0; i < nres; i++) acc += J[i * np + a] * J[i * np + b];
      A[a * np + b] = acc;
    }
  }
  double dmax = 0;
  for (int a = 0; a < np; a++) dmax = fmax(dmax, A[a * np + a]);
  int zero[MAX_FIT];
  for (int a = 0; a < np; a++) { /* a column without effect: a unit of y moves it by 10 % */
    zero[a] = !(A[a * np + a] > 1e-24 * dmax) || dmax == 0;
    d[a] = zero[a] ? 1.0 / (0.1 * xs[a]) : sqrt(A[a * np + a]);
  }
  for (int a = 0; a < np; a++) {
    g[a] = zero[a] ? 0 : g[a] / d[a];
    for (int b = 0; b < np; b++) A[a * np + b] = (zero[a] || zero[b]) ? (a == b) : A[a * np + b] / (d[a] * d[b]);
  }
  if (fit_eig_sym(np, A, w, V) != 0) return -1;
  double wmax = 0, wmin = INFINITY;
  for (int k = 0; k < np; k++) wmax = fmax(wmax, w[k]), wmin = fmin(wmin, w[k]);
  *cond = wmin > 0 ? wmax / wmin : INFINITY;
  double y2 = 0;
  for (int k = 0; k < np; k++) {
    double lam = fmax(w[k], wmax / WHITEN_COND), sl = sqrt(lam), yk = 0;
    for (int i = 0; i < np; i++) {
      P->T[i * np + k] = V[i * np + k] / sl / d[i];
      P->Ti[k * np + i] = sl * V[i * np + k] * d[i];
      yk -= V[i * np + k] * g[i];
    }
    yk /= sl;
    P->ygn[k] = yk;
    y2 += yk * yk;
  }
  double re = INFINITY;
  for (int j = 0; j < np; j++) {
    double tn = 0;
    for (int k = 0; k < np; k++) tn += P->T[j * np + k] * P->T[j * np + k];
    re = fmin(re, xtol * xs[j] / sqrt(tn));
  }
  memcpy(P->xc, x, sizeof(double) * np);
  *rhoend = re;
  *rhobeg = fmax(sqrt(y2), 10 * re);
  P->xf_on = 1;
  return 0;
}

int fit_whiten(problem *P, const double *x, double xtol, double *rhobeg, double *rhoend, double *cost, double *cond) {
  const size_t nres = (size_t)(P->nwin - 1) * P->nch;
  double *r0 = (double *)malloc(nres * sizeof(double)), *J = (double *)malloc(nres * P->np * sizeof(double));
  P->xf_on = 0;
  int rc = r0 && J ? whiten_in(P, x, xtol, rhobeg, rhoend, cost, cond, nres, r0, J) : -1;
  free(r0);
  free(J);
  return rc;
}
