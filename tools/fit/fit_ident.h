/* wmr-fit's identification: the replay of the log at parameters x (residuals, cost), the
 * optimizer's whitened variables (the Gauss-Newton metric of a window), and the Gauss-Newton
 * covariance at the optimum (standard errors, condition, identifiability). Every replay counts in
 * P->nevals and its plant steps in P->nplant. Implemented in C++ (Eigen), callable from C. */
#ifndef WMR_TOOLS_FIT_IDENT_H
#define WMR_TOOLS_FIT_IDENT_H

#include "fit_problem.h"

#define FAIL_COST 1e12  /* the cost of a failed replay: FAIL_COST (2 - reached / rows) */
#define COND_MAX 1e12   /* of the scaled J^T J; beyond it the fit is poorly identified */

#ifdef __cplusplus
extern "C" {
#endif

/* The replay of rows 0..P->nwin-1 at parameters x: returns the cost (sum of the squared weighted
   residuals); r (P->nwin - 1) * nch, may be NULL) gets the residuals, sim (same size, may be NULL)
   the replayed channel values (unweighted); *failed (may be NULL) is set when the plant or the
   model rejected x, and the cost is then FAIL_COST * (2 - reached / rows). */
double fit_replay_sim(problem *P, const double *x, double *r, double *sim, int *failed);
double fit_replay(problem *P, const double *x, double *r, int *failed); /* sim = NULL */

/* n replays that do not depend on each other, on up to P->nthreads threads: replay k at the
   parameters xs + k MAX_FIT gets its cost in costs[k], its residuals in rs[k] (rs or rs[k] may be
   NULL) and its failure flag in fails[k]; the same results, bit for bit, on any number of threads.
   models: NULL (every replay under P->m0), or replay k under models[k] (its parameters, x's set
   over them): the effect of a parameter that is not fitted (fit_assess).
   Returns the number of threads that ran (a thread that cannot be started leaves its share to
   the caller's). */
int fit_replay_batch(problem *P, const wmr_model *models, int n, const double *xs, double *const *rs, double *costs, int *fails);

/* The projection of (q, qd) onto the constraints of m into d: the closure solved for P->unknown
   (when closure is set; q is updated), then the rates other than P->given from Psi qd = 0.
   WMR_OK, the status of the step that failed, or WMR_ERR_NO_CONVERGENCE when a residual stays
   above RES_TOL. The one projection of wmr-fit: of the log's first state (fit.c) and of each
   replay's (fit_initial_data). */
wmr_status fit_project(const problem *P, const wmr_model *m, double *q, const double *qd, int closure, wmr_data *d);

/* The replay's initial state at parameters x into d: P's first state (the first rows of P->q,
   P->qd) with the initial-state parameters (P->pinit) of x set in it and, when there are any or
   the state is off the constraints of m (x's model parameters: a fitted geometry), projected onto
   them (the closure for P->unknown, the rates from P->given). 0, or -1 when it cannot be. */
int fit_initial_data(const problem *P, const wmr_model *m, const double *x, wmr_data *d);

/* The optimizer's variables y to the parameters x (x = y while P->xf_on is 0); returns the
   penalty of the box (0 inside). */
double fit_to_params(const problem *P, const double *y, double *x);

/* The whitened variables at x over the current window (P->xc, T, Ti, ygn; P->xf_on = 1): rhobeg,
   rhoend for the local method in y, *cost the cost at x, *cond the condition of the scaled J^T J.
   np + 1 replays. 0, or -1 when the plant failed at a difference point (P->xf_on = 0). */
int fit_whiten(problem *P, const double *x, double xtol, double *rhobeg, double *rhoend, double *cost, double *cond);

/* The eigen-decomposition of the symmetric n x n matrix a (row-major, n <= MAX_FIT; its lower
   triangle is read) by Eigen's SelfAdjointEigenSolver: the eigenvalues ascending in w, the
   orthonormal eigenvectors in the columns of v (row-major, v[i * n + k]: component i of vector k),
   each signed so that its component largest in magnitude (the first of equal ones) is positive.
   No heap use. 0, or -1 when n is out of range or the solver did not converge (a not finite). */
int fit_eig_sym(int n, const double *a, double *w, double *v);

typedef struct {
  int ok;                  /* the Jacobian could be computed (the plant ran at every offset) */
  double sigma2, cond;
  double se[MAX_FIT];      /* NAN when poorly identified */
  double sens[MAX_FIT];    /* RMS change of the weighted channels per residual for a 100 % change */
  int poor[MAX_FIT];
  double ainv[MAX_FIT * MAX_FIT]; /* (np x np) (J^T J)^-1 over the identified parameters (rows and
                                     columns of the others zero): the covariance is sigma2 ainv */
} gn_result;

/* The Gauss-Newton covariance at x over the whole log (P->nrows rows), cost the cost there:
   2 np replays. J (may be NULL) gets the Jacobian ((nrows - 1) nch x np, row-major, malloc'd: the
   caller frees it; NULL when it could not be computed). */
void fit_gauss_newton(problem *P, const double *x, double cost, gn_result *g, double **J);

#ifdef __cplusplus
}
#endif
#endif
