/* wmr-fit's driver (see fit_drive.h). The fit (long logs: the open-loop replay over many seconds
 * makes the cost surface narrow, curved and ill-conditioned, where BOBYQA in the raw parameters
 * crawls):
 *   - continuation: windows of the log's first W0, 2 W0, 4 W0, ... seconds, then the whole log,
 *     each stage warm-started from the previous one; the first window is the shortest on which the
 *     Gauss-Newton metric at the guess is conditioned at most START_COND (the shorter ones are only
 *     probed: a window that does not excite every parameter cannot start the fit);
 *   - whitened variables: in each stage the local method (BOBYQA, or SBPLX) runs in variables y
 *     with x = x_c + D^-1 V lam^-1/2 y (see fit_whiten()), where the cost is round near x_c;
 *   - a Gauss-Newton warm start: from the same forward-difference Jacobian, Gauss-Newton steps
 *     (halved until the cost decreases) while they at least halve the cost; the local method then
 *     polishes to the tolerance and decides the result.
 * Everything is deterministic (the replays that run on threads each write their own results; no
 * clocks in the arithmetic; ISRES with --seed). */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fit_drive.h"
#include "fit_names.h"

#define STAGE_XTOL 1e-6  /* the relative tolerance of the stages before the last (at least --xtol) */
#define INNER_CAP 40     /* evaluations of one whitened local run; then it is whitened anew where it stopped */
#define MAX_PASSES 50
#define MAX_GN 30
#define GN_HALVINGS 5

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double objective(unsigned n, const double *y, double *grad, void *data) {
  (void)n;
  (void)grad; /* derivative-free algorithms only */
  problem *P = data;
  double x[MAX_FIT];
  double pen = fit_to_params(P, y, x);
  return fit_replay(P, x, NULL, NULL) + pen;
}

/* Windows of W0, 2 W0, 4 W0, ... seconds (from the first row) while shorter than 3/4 of the log,
   then the whole log; W0 <= 0 or >= 3/4 of the log: one stage. Each window holds at least one
   residual per parameter. */
static int make_schedule(const problem *P, double w0, stage_info *st) {
  int n = 0;
  const double len = P->t[P->nrows - 1] - P->t[0];
  for (double w = w0; w0 > 0 && w < 0.75 * len && n + 1 < MAX_STAGES; w *= 2) {
    int rows = 1;
    while (rows < P->nrows && P->t[rows] - P->t[0] <= w * (1 + 1e-12)) rows++;
    if ((size_t)(rows - 1) * P->nch <= (size_t)P->np) continue;
    if (n > 0 && rows <= st[n - 1].rows) continue;
    memset(&st[n], 0, sizeof st[n]);
    st[n].rows = rows;
    st[n].t_end = P->t[rows - 1] - P->t[0];
    n++;
  }
  memset(&st[n], 0, sizeof st[n]);
  st[n].rows = P->nrows;
  st[n].t_end = len;
  return n + 1;
}

static long long min_ll(long long a, long long b) { return a < b ? a : b; }

/* One search: the options, the point and its cost, the replays' budget, the schedule, and the
   whitening last made (its radii rb, re, its cost cw and conditioning; wh: it is P's transform;
   fresh: made at x and not used yet). */
typedef struct {
  problem *P;
  const fit_opts *opt;
  double x[MAX_FIT], cost;
  nlopt_result res, res_global;
  long long global_evals;
  stage_info *st;
  int nst, first;
  int probed, probe_ok;      /* the last window probed; its whitening is P's transform */
  double prb, pre, pcw, pcond;
  double rb, re, cw, cond;
  int wh, fresh;
  long long share, e0;       /* the stage's share of the budget; evaluations at its start */
} search;

/* --maxeval caps the replays of the fit (probes, whitening, Gauss-Newton steps, the local method;
   not the standard errors'), counted from the cost at the guess; ISRES gets as many again
   (global_evals) */
static long long budget(const search *S) { return S->opt->maxeval - (S->P->nevals - 1 - S->global_evals); }
/* stage s's budget: its share, and what the whole has left */
static long long stage_budget(const search *S, int s) {
  return min_ll(budget(S), S->share - (S->P->nevals - S->e0 - S->st[s].global_evals));
}
static double stage_xtol(const search *S, int s) { return s + 1 == S->nst ? S->opt->xtol : fmax(S->opt->xtol, STAGE_XTOL); }

/* The first window: the shortest whose Gauss-Newton metric at the guess is conditioned at most
   START_COND (else the best conditioned); the shorter ones are only probed. */
static void probe_windows(search *S) {
  problem *P = S->P;
  double best = INFINITY;
  for (int s = 0; s < S->nst && budget(S) >= P->np + 1; s++) {
    double cond = INFINITY;
    P->nwin = S->st[s].rows;
    long long e0 = P->nevals, p0 = P->nplant;
    S->probe_ok = fit_whiten(P, S->x, stage_xtol(S, s), &S->prb, &S->pre, &S->pcw, &cond) == 0;
    if (!S->probe_ok) cond = INFINITY;
    S->pcond = cond;
    S->probed = s;
    S->st[s].probe_cond = cond, S->st[s].probe_evals = P->nevals - e0, S->st[s].steps = P->nplant - p0;
    if (cond < best) best = cond, S->first = s;
    if (cond <= START_COND) break;
  }
}

/* The global search on the first window, in the parameters (--algo isres). */
static void global_search(search *S, int s) {
  problem *P = S->P;
  nlopt_srand(S->opt->seed);
  nlopt_opt g = nlopt_create(NLOPT_GN_ISRES, (unsigned)P->np);
  nlopt_set_lower_bounds(g, P->lo);
  nlopt_set_upper_bounds(g, P->hi);
  nlopt_set_min_objective(g, objective, P);
  nlopt_set_xtol_rel(g, S->opt->xtol);
  nlopt_set_maxeval(g, (int)S->opt->maxeval);
  S->res_global = nlopt_optimize(g, S->x, &S->cost);
  nlopt_destroy(g);
  S->st[s].global_evals = P->nevals - S->e0;
  S->global_evals = S->st[s].global_evals;
}

/* Gauss-Newton warm start: from the whitening at x, the Gauss-Newton point (halved up to
   GN_HALVINGS times until the cost decreases); again while each step at least halves the cost. */
static void gn_warm_start(search *S, int s) {
  problem *P = S->P;
  stage_info *st = &S->st[s];
  for (int it = 0; S->opt->whitening && it < MAX_GN; it++) {
    if (!S->fresh) {
      if (stage_budget(S, s) < P->np + 2) break;
      long long e1 = P->nevals;
      S->wh = fit_whiten(P, S->x, stage_xtol(S, s), &S->rb, &S->re, &S->cw, &S->cond) == 0;
      st->whiten_evals += P->nevals - e1;
      S->fresh = S->wh;
    }
    P->xf_on = S->wh;
    if (!S->wh || !S->opt->gn_start) break;
    double yg[MAX_FIT], xg[MAX_FIT], cg = INFINITY, f = 1.0;
    int h;
    for (h = 0; h <= GN_HALVINGS && stage_budget(S, s) > 0; h++, f *= 0.5) {
      for (int k = 0; k < P->np; k++) yg[k] = f * P->ygn[k];
      double pen = fit_to_params(P, yg, xg);
      int fl;
      cg = fit_replay(P, xg, NULL, &fl) + pen;
      st->gn_evals++;
      if (!fl && cg < S->cw) break;
    }
    if (!(cg < S->cw)) break; /* no decrease along the Gauss-Newton direction: BOBYQA from x */
    memcpy(S->x, xg, sizeof(double) * P->np);
    S->cost = cg;
    st->gn_steps++;
    if (S->opt->verbose)
      fprintf(stderr, "  stage %d GN %d: cost %.6e -> %.6e (f %g, |y| %.3g, rhoend %.3g)\n", s, it, S->cw, cg, f, S->rb, S->re);
    if (!(cg < 0.5 * S->cw) || f * S->rb <= 10 * S->re) {
      /* slow progress, or a step within the tolerance: BOBYQA from here in the same metric,
         its first radius a tenth of the step just taken */
      memcpy(P->xc, S->x, sizeof(double) * P->np);
      S->rb = fmax(0.1 * f * S->rb, 10 * S->re);
      S->cw = cg;
      break;
    }
    S->fresh = 0;
  }
  P->xf_on = 0;
}

/* The local method's start y, box and steps: whitened (the box's image), or in the parameters. */
static void local_start(const search *S, int s, int pass, double *y, double *ylo, double *yhi, double *step) {
  const problem *P = S->P;
  const double *x = S->x;
  if (S->wh) {
    for (int k = 0; k < P->np; k++) { /* the box's image, bounded: x is clamped to the box */
      double l = 0, h = 0;
      for (int i = 0; i < P->np; i++) {
        double t = P->Ti[k * P->np + i], u = t * (P->lo[i] - x[i]), v = t * (P->hi[i] - x[i]);
        l += fmin(u, v), h += fmax(u, v);
      }
      /* BOBYQA wants 2 rhobeg of room each way; beyond the image, x is clamped */
      y[k] = 0, ylo[k] = fmin(l, -2 * S->rb), yhi[k] = fmax(h, 2 * S->rb), step[k] = S->rb;
    }
    return;
  }
  for (int j = 0; j < P->np; j++) {
    y[j] = x[j], ylo[j] = P->lo[j], yhi[j] = P->hi[j];
    double sc = fmax(fabs(x[j]), 1e-3 * (P->hi[j] - P->lo[j]));
    /* 10 % of the start at the first stage, 1 % later, within the box */
    step[j] = fmin((s == S->first && pass == 0 ? 0.1 : 0.01) * sc, 0.25 * (P->hi[j] - P->lo[j]));
    if (!(step[j] > 0)) step[j] = 1e-6 * fmax(1.0, fabs(x[j]));
  }
}

/* One local pass: whitened at x (unless fresh), the local method for at most INNER_CAP
   evaluations. 1: run again (the cap, not the tolerance, ended it), 0: the stage's passes end. */
static int local_pass(search *S, int s, int pass) {
  problem *P = S->P;
  stage_info *st = &S->st[s];
  const int algo = S->opt->algo;
  long long e1 = P->nevals;
  double y[MAX_FIT], ylo[MAX_FIT], yhi[MAX_FIT], step[MAX_FIT];
  nlopt_opt o = nlopt_create(algo == 1 ? NLOPT_LN_SBPLX : NLOPT_LN_BOBYQA, (unsigned)P->np);
  if (!S->fresh)
    S->wh = S->opt->whitening && stage_budget(S, s) >= P->np + 2 && fit_whiten(P, S->x, stage_xtol(S, s), &S->rb, &S->re, &S->cw, &S->cond) == 0;
  P->xf_on = S->wh;
  S->fresh = 0;
  st->whiten_evals += P->nevals - e1;
  local_start(S, s, pass, y, ylo, yhi, step);
  if (S->wh) nlopt_set_xtol_abs1(o, S->re);
  else nlopt_set_xtol_rel(o, stage_xtol(S, s));
  long long left = stage_budget(S, s), cap = left;
  if (S->wh && cap > INNER_CAP) cap = INNER_CAP;
  if (cap < 1) { /* the Gauss-Newton steps used the budget up */
    nlopt_destroy(o);
    P->xf_on = 0;
    S->res = NLOPT_MAXEVAL_REACHED;
    return 0;
  }
  nlopt_set_lower_bounds(o, ylo);
  nlopt_set_upper_bounds(o, yhi);
  nlopt_set_min_objective(o, objective, P);
  nlopt_set_maxeval(o, (int)cap);
  nlopt_set_initial_step(o, step);
  long long e2 = P->nevals;
  const double cost_in = S->wh ? S->cw : INFINITY;
  S->res = nlopt_optimize(o, y, &S->cost);
  st->local_evals += P->nevals - e2;
  nlopt_destroy(o);
  fit_to_params(P, y, S->x);
  P->xf_on = 0;
  st->passes++;
  if (pass == 0) st->rhobeg = S->rb;
  st->rhoend = S->re;
  if (S->opt->verbose) {
    fprintf(stderr, "  stage %d pass %d: %lld evals, rho %.3g -> %.3g, cost %.6e, %s, x", s, pass, P->nevals - e1, S->rb, S->re,
            S->cost, fit_result_name(S->res));
    for (int j = 0; j < P->np; j++) fprintf(stderr, " %.15g", S->x[j]);
    fprintf(stderr, "\n");
  }
  if (!(S->res == NLOPT_MAXEVAL_REACHED && cap < left)) return 0;
  /* a capped run that gained nothing: the cost is at its round-off, the tolerance out of reach
     (SBPLX does not stop by itself there); reported as such, not as the cap */
  if (!(S->cost < (1 - 1e-6) * cost_in)) {
    S->res = NLOPT_ROUNDOFF_LIMITED;
    return 0;
  }
  return 1;
}

/* Continuation stage s: its window, the global search (first stage), the Gauss-Newton start,
   the local passes; its figures in st[s]. */
static void run_stage(search *S, int s) {
  problem *P = S->P;
  stage_info *st = &S->st[s];
  P->nwin = st->rows;
  S->e0 = P->nevals;
  const long long p0 = P->nplant;
  /* each stage its share of what is left, the last stage all of it: one slow stage (a short
     window fitted to a tolerance it cannot reach) cannot starve the whole log's fit, and what a
     stage leaves over goes to the next */
  S->share = s + 1 == S->nst ? budget(S) : budget(S) / (S->nst - s);
  if (s == S->first && S->opt->algo == 2) global_search(S, s);
  /* fresh: P's transform is the whitening at x (at first: the probe of this window, if last) */
  S->fresh = s == S->first && S->probed == s && S->probe_ok && S->opt->algo != 2;
  S->wh = S->fresh;
  S->rb = S->prb, S->re = S->pre, S->cw = S->pcw, S->cond = S->pcond;
  gn_warm_start(S, s);
  for (int pass = 0; pass < MAX_PASSES; pass++)
    if (!local_pass(S, s, pass)) break;
  st->evals = P->nevals - S->e0;
  st->done = 1;
  st->steps += P->nplant - p0;
  st->cost = S->cost;
  st->res = S->res;
  memcpy(st->x, S->x, sizeof st->x);
  if (S->opt->verbose) {
    fprintf(stderr, "stage %d: %.3f s (%d rows), %lld evals (%lld whiten, %d passes), cost %.6e, %s, x", s, st->t_end, st->rows,
            st->evals, st->whiten_evals, st->passes, S->cost, fit_result_name(S->res));
    for (int j = 0; j < P->np; j++) fprintf(stderr, " %.15g", S->x[j]);
    fprintf(stderr, "\n");
  }
}

static int fit_search(problem *P, const fit_opts *opt, fit_result *R) {
  memset(R, 0, sizeof *R);
  int fail0;
  P->nwin = P->nrows;
  const double cost0 = fit_replay(P, P->x0, NULL, &fail0);
  if (fail0) return 1;
  static const search kFresh;
  search S = kFresh;
  S.P = P, S.opt = opt, S.cost = cost0, S.res = S.res_global = NLOPT_SUCCESS;
  S.probed = -1, S.pcond = NAN;
  memcpy(S.x, P->x0, sizeof S.x);
  /* the continuation schedule: windows of the log's first W0, 2 W0, 4 W0, ... seconds, then the
     whole log; each stage starts where the previous one ended */
  S.st = R->st;
  S.nst = make_schedule(P, opt->window0, S.st);
  const int nst_all = S.nst;
  if (S.nst > 1 && opt->whitening) probe_windows(&S);
  P->xf_on = 0;
  for (int s = S.first; s < S.nst; s++) {
    run_stage(&S, s);
    if (budget(&S) <= 0) { /* the cap: the rest of the schedule is skipped */
      S.nst = s + 1 < S.nst ? s + 1 : S.nst;
      break;
    }
  }
  P->nwin = P->nrows;
  R->nevals = P->nevals;
  R->budget_cut = S.nst < nst_all || S.res == NLOPT_MAXEVAL_REACHED;
  memcpy(R->x, S.x, sizeof R->x);
  R->cost0 = cost0, R->cost = S.cost, R->res = S.res, R->res_global = S.res_global;
  R->nst = S.nst, R->first = S.first;
  return 0;
}

/* The result at R->x over the whole log: the replay (R->simv, R->cost recomputed), the
   covariance, the bounds hit and the assessment. 0, or -1 (out of memory). */
static int fit_finish(problem *P, fit_result *R) {
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  const double *x = R->x;
  P->nwin = P->nrows;
  double *simv = malloc(sizeof(double) * (nres ? nres : 1)); /* the replay at the optimum */
  if (!simv) return -1;
  for (size_t i = 0; i < nres; i++) simv[i] = NAN; /* rows after a plant failure */
  R->cost = fit_replay_sim(P, x, NULL, simv, &R->failed); /* the cost at the returned point, recomputed */
  double *J = NULL;
  fit_gauss_newton(P, x, R->cost, &R->gn, &J);
  for (int j = 0; j < P->np; j++) {
    const double tol = 1e-9 * fmax(1.0, fmax(fabs(P->lo[j]), fabs(P->hi[j])));
    R->bound[j] = x[j] <= P->lo[j] + tol ? -1 : x[j] >= P->hi[j] - tol ? 1 : 0;
  }
  if (!R->failed && R->gn.ok && J && fit_assess(P, x, simv, J, &R->gn, R->bound, R->budget_cut, &R->qa) != 0) {
    free(J);
    free(simv);
    return -1;
  }
  free(J);
  R->simv = simv;
  return 0;
}

int fit_run(problem *P, const fit_opts *opt, fit_result *R) {
  const double t0 = now_s();
  int rc = fit_search(P, opt, R);
  if (rc == 0) rc = fit_finish(P, R);
  R->wall = now_s() - t0;
  return rc;
}

/* splitmix64: a start's draws depend on the seed, the start and the parameter only */
static double unit_draw(unsigned long seed, int k, int j) {
  uint64_t z = (uint64_t)seed * 0x9E3779B97F4A7C15ull + (uint64_t)k * 0xBF58476D1CE4E5B9ull + (uint64_t)j * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * 0x1.0p-53; /* [0, 1) */
}

void fit_start_points(const problem *P, const fit_opts *opt, int n, start_info *si) {
  for (int k = 0; k < n; k++) {
    memset(&si[k], 0, sizeof si[k]);
    for (int j = 0; j < P->np; j++) {
      const double lo = P->lo[j], hi = P->hi[j], u = unit_draw(opt->seed, k, j);
      if (k == 0 || P->pinit[j]) si[k].x0[j] = P->x0[j];
      else if (lo > 0 && hi > 10 * lo) si[k].x0[j] = lo * pow(hi / lo, u);
      else si[k].x0[j] = lo + (hi - lo) * u;
    }
  }
}

typedef struct {
  problem *Q;         /* the starts' copies of P */
  fit_result *R;
  start_info *si;
  const fit_opts *opt;
  int n, next;        /* the next start to run */
  pthread_mutex_t lock;
} starts_work;

/* Takes the next start while there is one: the starts differ in length (one fails at once, another
   takes hundreds of replays), so a fixed share per thread would leave one idle. Each start writes
   only its own slots, so the results do not depend on which thread ran it. */
static void *run_starts(void *arg) {
  starts_work *w = arg;
  for (;;) {
    pthread_mutex_lock(&w->lock);
    const int k = w->next < w->n ? w->next++ : -1;
    pthread_mutex_unlock(&w->lock);
    if (k < 0) break;
    problem *Q = &w->Q[k];
    start_info *si = &w->si[k];
    memcpy(Q->x0, si->x0, sizeof Q->x0);
    const int rc = fit_search(Q, w->opt, &w->R[k]);
    si->cost = INFINITY;
    if (rc != 0) {
      si->failed = 1;
      continue;
    }
    int f;
    Q->nwin = Q->nrows;
    const double c = fit_replay(Q, w->R[k].x, NULL, &f); /* the starts compare over the whole log */
    if (!f) si->cost = c;
    memcpy(si->x, w->R[k].x, sizeof si->x);
    si->res = w->R[k].res;
  }
  return NULL;
}

int fit_run_starts(problem *P, const fit_opts *opt, int n, start_info *si, fit_result *R) {
  const double t0 = now_s();
  if (n < 1 || n > MAX_STARTS) return -1;
  const int nt = P->nthreads < n ? P->nthreads : n;
  problem *Q = malloc(sizeof(problem) * (size_t)n);
  fit_result *Rs = malloc(sizeof(fit_result) * (size_t)n);
  pthread_t *th = malloc(sizeof(pthread_t) * (size_t)nt);
  int *started = calloc((size_t)nt, sizeof(int));
  starts_work w = {.Q = Q, .R = Rs, .si = si, .opt = opt, .n = n, .next = 0};
  if (!Q || !Rs || !th || !started || pthread_mutex_init(&w.lock, NULL) != 0) {
    free(Q), free(Rs), free(th), free(started);
    return -1;
  }
  for (int k = 0; k < n; k++) {
    Q[k] = *P; /* the log's arrays shared, read only */
    Q[k].nevals = Q[k].nplant = 0;
    Q[k].nthreads = P->nthreads / nt > 1 ? P->nthreads / nt : 1; /* the rest of the threads within a start */
  }
  for (int t = 1; t < nt; t++) started[t] = pthread_create(&th[t], NULL, run_starts, &w) == 0;
  run_starts(&w); /* a thread that could not start leaves its starts to this one */
  for (int t = 1; t < nt; t++)
    if (started[t]) pthread_join(th[t], NULL);
  pthread_mutex_destroy(&w.lock);
  int best = -1;
  for (int k = 0; k < n; k++) {
    si[k].evals = Q[k].nevals;
    P->nevals += Q[k].nevals, P->nplant += Q[k].nplant;
    if (!si[k].failed && (best < 0 || si[k].cost < si[best].cost)) best = k;
  }
  int rc = 1;
  if (best >= 0) {
    *R = Rs[best];
    R->starts = si, R->nstarts = n, R->start_best = best;
    R->cost0 = si[0].failed ? Rs[best].cost0 : Rs[0].cost0; /* at the guess, as the table's initial values */
    R->nevals = P->nevals; /* every start's replays: the report counts those after as the Jacobian's */
    rc = fit_finish(P, R);
  }
  R->wall = now_s() - t0;
  free(Q), free(Rs), free(th), free(started);
  return rc;
}
