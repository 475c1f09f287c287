/* wmr-fit's driver: the continuation over windows of the log and the NLopt runs in whitened
 * variables from a Gauss-Newton warm start (see fit_drive.c), then the cost and the covariance at
 * the optimum over the whole log. */
#ifndef WMR_TOOLS_FIT_DRIVE_H
#define WMR_TOOLS_FIT_DRIVE_H

#include <nlopt.h>

#include "fit.h"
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
  unsigned long seed;      /* ISRES */
} fit_opts;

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
  int bound[MAX_FIT];      /* x at its lower (-1) or upper (1) bound, or not (0) */
  int budget_cut;          /* --maxeval ran out before the whole log was fitted */
  fit_assessment qa;       /* does the model explain the log (fit_assess) */
  double wall;             /* seconds */
} fit_result;

#ifdef __cplusplus
extern "C" {
#endif

/* Fits P's parameters to its log (P->nwin, xf_on are the driver's) into R. 0 done; 1 the plant
   fails at the initial guess P->x0 (nothing fitted); -1 out of memory. */
int fit_run(problem *P, const fit_opts *opt, fit_result *R);

#ifdef __cplusplus
}
#endif
#endif
