/* wmr-fit's driver: the continuation over windows of the log and the NLopt runs in whitened
 * variables from a Gauss-Newton warm start (see fit_drive.c), then the cost and the covariance at
 * the optimum over the whole log. */
#ifndef WMR_TOOLS_FIT_DRIVE_H
#define WMR_TOOLS_FIT_DRIVE_H

#include <nlopt.h>

#include "fit_problem.h"
#include "fit_assess.h"
#include "fit_ident.h"

#define MAX_STAGES 40
#define START_COND 1e6   /* the first window: the shortest whose scaled J^T J at the guess is conditioned at most this */

typedef struct {
  int algo;                /* 0 bobyqa, 1 sbplx, 2 isres+bobyqa (fit_algo_names) */
  long maxeval;            /* the replays of the fit, from the cost at the guess (ISRES: as many again) */
  double xtol, window0;    /* relative tolerance of the last stage; the first window [s] (0: the whole log) */
  int whitening, gn_start; /* --precondition: gn 1 1, whiten 1 0, none 0 0 */
  int verbose;             /* progress of the stages on stderr */
  unsigned long seed;      /* ISRES; the starts' points */
  int starts;              /* --starts: local fits from this many initial points (1: the guess only) */
} fit_opts;

#define MAX_STARTS 64

typedef struct {
  double x0[MAX_FIT];      /* the start: the guess (start 0), else drawn in the box (fit_start_points) */
  double x[MAX_FIT];       /* where its fit ended */
  double cost;             /* there, over the whole log (INFINITY: the plant failed) */
  long long evals;         /* its replays */
  nlopt_result res;
  int failed;              /* the plant fails at its initial point */
} start_info;

typedef struct {
  int rows;                /* rows of the window: 0..rows-1 */
  double t_end;            /* its length [s] from the first row */
  long long evals, global_evals, whiten_evals, gn_evals, local_evals, probe_evals, steps;
  int passes, gn_steps, done;
  double cost, rhobeg, rhoend, probe_cond;
  nlopt_result res;
  double x[MAX_FIT];
} stage_info;

typedef struct {
  double x[MAX_FIT];       /* the fitted parameters */
  double cost0, cost;      /* at the guess; at x (recomputed over the whole log) */
  int failed;              /* the plant failed when replaying x */
  nlopt_result res, res_global;
  stage_info st[MAX_STAGES];
  int nst, first;          /* stages; the first fitted (the ones before it only probed) */
  long long nevals;        /* replays of the fit (P->nevals then is this + 1 + the Jacobian's) */
  double *simv;            /* (nrows - 1) x nch: the replay at x (NAN after a plant failure); free() it */
  gn_result gn;            /* the covariance at x */
  int bound[MAX_FIT];      /* x at its lower (-1) or upper (1) bound, or not (0): within 1e-9 of the bounds' magnitude, at least 1 */
  int budget_cut;          /* --maxeval ran out before the whole log was fitted */
  fit_assessment qa;       /* does the model explain the log (fit_assess) */
  const start_info *starts; /* --starts: each start (not owned), NULL with one */
  int nstarts, start_best; /* how many; the one reported */
  double wall;             /* seconds */
} fit_result;

#ifdef __cplusplus
extern "C" {
#endif

/* Fits P's parameters to its log (P->nwin, xf_on are the driver's) into R. 0 done; 1 the plant
   fails at the initial guess P->x0 (nothing fitted); -1 out of memory. */
int fit_run(problem *P, const fit_opts *opt, fit_result *R);

/* The starts' initial points into si[0..n-1].x0: start 0 the guess P->x0, start k >= 1 each model
   parameter drawn in its box from opt->seed and k (log-uniformly when the box is positive and
   spans more than a decade, else uniformly), the initial-state parameters at their guess. */
void fit_start_points(const problem *P, const fit_opts *opt, int n, start_info *si);

/* --starts: fit_run's search from each of si[0..n-1].x0 (n <= MAX_STARTS), the starts on up to
   P->nthreads threads (each on its own copy of P), then the result at the start that ended
   lowest over the whole log (the first of equal ones: the same on any number of threads) into R.
   Every start's replays count in P. 0; 1 the plant fails at every start; -1 out of memory. */
int fit_run_starts(problem *P, const fit_opts *opt, int n, start_info *si, fit_result *R);

#ifdef __cplusplus
}
#endif
#endif
