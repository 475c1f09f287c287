/* wmr-fit's verdict on a fit (issue 16): does the model explain the log? The residual against
 * the noise level (given with --noise, or estimated from the log itself), its whiteness
 * (Ljung-Box), standard errors that stay honest when the residual is correlated (the Newey-West
 * sandwich), the run-time parameters left out ranked by how much of the remaining cost each could
 * remove, and the warnings that follow. The statistics are tools/fit_quality's. */
#ifndef WMR_TOOLS_FIT_ASSESS_H
#define WMR_TOOLS_FIT_ASSESS_H

#include "fit_problem.h"
#include "fit_ident.h"

#define MAX_CAND WMR_MAX_NP /* candidate parameters */
#define MAX_WARN 12
#define NOISE_RATIO 1.5   /* residual RMS / noise beyond which the model does not explain the channel */
#define WHITE_P 0.01      /* Ljung-Box p-value below which the residual is structured */
#define CAND_SHARE 0.1    /* a candidate worth naming in a warning removes at least this share of the cost */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int done;                    /* 0: not assessed (the plant failed at the optimum, or no Jacobian) */
  double rms[MAX_CH];          /* the residual's RMS per channel over the whole log, the channel's units */
  double noise[MAX_CH];        /* its noise level (sd): --noise, or estimated (noise_given 0) */
  int noise_given[MAX_CH];
  int roundoff[MAX_CH];        /* the residual is at the replay's round-off (a noise-free log the model
                                  reproduces): no verdict on its whiteness */
  int lags;                    /* of the Ljung-Box test */
  double lb_q[MAX_CH], lb_p[MAX_CH];
  int hac_lag;                 /* the sandwich's bandwidth [rows] */
  double se_robust[MAX_FIT];   /* sandwich standard errors (NAN: not identified) */
  int ncand;                   /* candidates, best first */
  int cand[MAX_CAND];          /* their model parameter index */
  double cand_gain[MAX_CAND];  /* the share of the cost one Gauss-Newton step of it would remove */
  double cand_value[MAX_CAND]; /* where that step goes */
  int cand_failed;             /* candidates whose replay failed (left out of the ranking) */
  long long evals;             /* the candidates' replays */
  int nwarn;
  char warn[MAX_WARN][320];
} fit_assessment;

/* The assessment of the fit at x (the whole log: P->nwin = P->nrows) from the replayed channels sim
   ((nrows - 1) x nch, as fit_replay_sim gives them), the Jacobian J there and the Gauss-Newton
   result g (fit_gauss_newton's), the fitted parameters' bounds hit (at_bound: -1, 0, 1 per
   parameter) and whether the budget ran out before the whole log was fitted (budget_cut). One
   replay per candidate (a forward difference), on P->nthreads threads. 0, or -1 (out of memory). */
int fit_assess(problem *P, const double *x, const double *sim, const double *J, const gn_result *g, const int *at_bound,
               int budget_cut, fit_assessment *A);

#ifdef __cplusplus
}
#endif
#endif
