/* wmr-fit: the fitting problem its parts share (tools/fit/fit.c: main, options, the first state;
 * fit_read: the logs; fit_ident: replay, Gauss-Newton, whitening, replays on threads; fit_drive:
 * continuation, NLopt, starts; fit_assess and fit_quality: the fit's verdict; fit_report: the
 * printed table and the output files, fit.json by fit_json, fit_channels.csv, scenario_fitted.toml
 * by fit_fitted). C and C++ (fit_ident.cpp). */
#ifndef WMR_TOOLS_FIT_PROBLEM_H
#define WMR_TOOLS_FIT_PROBLEM_H

#include "wmr.h"

#define MAX_FIT 16      /* fitted parameters */
#define MAX_CH 64       /* channels */
#define RES_TOL 1e-8    /* constraint residuals of the first row */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  wmr_model m0;            /* the scenario's model */
  int nq, nu;
  /* log */
  int nrows;
  double *t;               /* nrows */
  double *q, *qd;          /* nrows x nq */
  double *u;               /* nrows x nu */
  int *nsteps;             /* nrows - 1: steps from row k to row k+1 */
  /* channels */
  int nch;
  char chname[MAX_CH][128];
  int chidx[MAX_CH];       /* index into (q, qd): 0..nq-1 coordinates, nq..2nq-1 rates */
  double chw[MAX_CH], chsw[MAX_CH];
  double chnoise[MAX_CH];  /* --noise: the channel's measurement noise (sd, its units); 0: estimated from the log */
  double *obs;             /* nrows x nch logged values */
  /* parameters */
  int np;
  char pname[MAX_FIT][256];
  int pidx[MAX_FIT];       /* a model parameter's index; for an initial-state one (pinit), its coordinate
                              (0..nq-1) or rate (nq..2nq-1) */
  int pinit[MAX_FIT];      /* 1: "init.NAME", a nuisance parameter: the replay's initial NAME */
  int ninit;               /* how many of them */
  double lo[MAX_FIT], hi[MAX_FIT], x0[MAX_FIT];
  int nwin;                /* rows of the current window (continuation stage): 0..nwin-1 */
  /* the optimizer's variables y (whitened, see fit_whiten()): x = xc + T y, clamped to the box */
  int xf_on;
  double xc[MAX_FIT], T[MAX_FIT * MAX_FIT], Ti[MAX_FIT * MAX_FIT], ygn[MAX_FIT];
  long long lcm_events, lcm_dups, lcm_step0, lcm_event0, lcm_other; /* an LCM log's events, repeated states, first step, other channels' events */
  /* the replay's initial state (fit.c estimate_first_state): the log's first row, or, when that
     is off the constraints, its projection onto them; with initial-state parameters, each replay
     sets them in it and projects again (fit_initial_data) */
  int logged[2 * WMR_MAX_NQ]; /* 1: the log has that coordinate (0..nq-1) or rate (nq..) column; a
                                 partial log's others are NAN in q, qd (fit_read_csv) */
  int nmissing;               /* coordinates and rates not logged: taken from the scenario's [initial] */
  int nunknown, unknown[WMR_MAX_NQ]; /* the coordinates the closure is solved for */
  int ngiven, given[WMR_MAX_NQ];     /* the rates the others are solved from */
  int first_projected;        /* 1: projected */
  double first_hres, first_vres; /* the logged first state's holonomic and velocity residuals */
  double first_dq, first_dqd; /* largest |correction| of a coordinate, of a rate */
  int first_dq_i, first_dqd_i; /* their coordinates (-1: none) */
  long long nevals;        /* replays */
  long long nplant;        /* plant steps over all replays */
  int nthreads;            /* replays that do not depend on each other run on up to this many threads */
} problem;

#ifdef __cplusplus
}
#endif
#endif
