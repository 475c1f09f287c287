/* wmr-fit: fit run-time model parameters (default k_1, k_2, c_1, c_2) to a logged run with NLopt.
 *
 * Input: a trajectory.csv (wmr-sim, or wmr-rig --out: rows at %.17g with the torques held from
 * each row), or an lcm-logger log of wmr-rig (--lcm-log: the wmr.state_t messages on PREFIX"STATE",
 * one per step, deduplicated by step; the torques over step k are those of the state of step k + 1).
 * Both become the same internal log, so the same run gives the same fit bit for bit.
 *
 * Replay: the plant starts from the log's first row (checked against the constraints, or projected
 * onto them; a partial log's missing coordinates from the scenario; initial values fitted as
 * nuisance parameters with --first-state fit or --param init.NAME), applies the logged tau_k of each row, holds them for the steps up to the next
 * row (round((t_{k+1} - t_k) / dt) steps at the scenario's dt), and compares the chosen channels at
 * every later row: cost = sum over rows 1..N-1 and channels of w (sim - log)^2. The replay is
 * exact only when the logged torques were constant between rows (output.every = 1, or inputs that
 * change only at row times); otherwise it is a zero-order hold of the logged samples.
 *
 * The fit: continuation over windows of the log, the local method in Gauss-Newton-whitened
 * variables from a Gauss-Newton warm start (tools/fit/fit_drive.c); --starts: several such fits side
 * by side. Then the verdict (tools/fit/fit_assess.c): the residual against the noise, its whiteness,
 * sandwich standard errors, the parameters not fitted ranked. Everything is deterministic (replays
 * on threads write only their own results; no clocks in the arithmetic; ISRES with --seed).
 *
 * A parameter vector for which the plant stops (status not ok) or the model rejects the values
 * costs FAIL_COST * (2 - reached / rows): large, finite, and smaller the further the replay got.
 *
 * Writes DIR/fit.json (deterministic: no timings), DIR/fit_channels.csv (t, then NAME_measured,
 * NAME_fitted per channel: the log and the replay at the optimum) and DIR/scenario_fitted.toml (the scenario's
 * text with the fitted values written under [robot] / [wheel]).
 * Exit status: 0 fit done; 1 the plant fails at the initial guess; 2 bad command line, scenario or
 * log (a one-line message naming the file/line/key or event); 3 an output cannot be written (the
 * fit is printed; each file is whole, or keeps whole rows, or nothing, and the message says which).
 *
 * The parts: fit_read (the logs), fit_ident (replay, whitening, covariance), fit_drive (the fit),
 * fit_assess and fit_quality (the verdict and its statistics), fit_report (the table and the
 * files), fit_args (the command line); this file: the problem's setup, the first state, main.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fit_args.h"
#include "fit_problem.h"
#include "fit_drive.h"
#include "fit_ident.h"
#include "fit_read.h"
#include "fit_report.h"
#include "plant.h"
#include "wmr.h"

#define INIT_HALF 0.05 /* --first-state fit: the initial-state parameters' bounds, logged value +- this [rad, m, rad/s] */


/* ------------------------------------------------------------------ the problem */

/* A coordinate's (NAME: 0..nq-1) or a rate's (NAME_dot: nq..2 nq-1) index, or -1. */
static int state_index(const wmr_model *m, const char *name) {
  for (int i = 0; i < 2 * m->nq; i++) {
    char nm[80];
    if (strcmp(fit_state_name(m, i, nm, sizeof nm), name) == 0) return i;
  }
  return -1;
}

/* The fitted parameters from --param (default k_1, k_2, c_1, c_2 of the robot): 0, or 2. */
static int setup_params(problem *P, const wmr_model *m, args *A, const char *scenario, const char *section) {
  char **pspec = A->pspec;
  int npspec = A->npspec;
  if (npspec == 0) {
    static char defs[4][16] = {"k_1=1:100", "k_2=1:100", "c_1=0.01:10", "c_2=0.01:10"};
    if (m->kind != WMR_MODEL_ROBOT)
      return fprintf(stderr, "wmr-fit: %s: the default parameters (k_1, k_2, c_1, c_2) are the robot's; give --param\n", scenario), 2;
    for (int k = 0; k < 4; k++) pspec[npspec++] = defs[k];
  }
  double ksize = NAN;
  if (m->kind == WMR_MODEL_ROBOT) { /* the paper's static sizing: delta_max = pi/4 under W/3 (r1 + r2) */
    const double *pp = m->param;
    ksize = (pp[WMR_ROBOT_P_PLATFORM_MASS] + 3 * pp[WMR_ROBOT_P_WHEEL_MASS]) * pp[WMR_ROBOT_P_G] *
            (pp[WMR_ROBOT_P_TUBE_RADIUS] + pp[WMR_ROBOT_P_RIM_RADIUS]) / 3.0 / (3.14159265358979323846 / 4.0);
  }
  for (int j = 0; j < npspec; j++) {
    char buf[256], *f[4];
    snprintf(buf, sizeof buf, "%s", pspec[j]);
    char *eq = strchr(buf, '=');
    int nf = 0;
    if (eq) {
      *eq = '\0';
      f[nf++] = eq + 1;
      for (char *c = eq + 1; *c && nf < 4; c++)
        if (*c == ':') *c = '\0', f[nf++] = c + 1;
    }
    if (!eq || nf < 2 || nf > 3)
      return fprintf(stderr, "wmr-fit: --param '%s': expected NAME=LO:HI[:INIT]\n", pspec[j]), 2;
    const int init = strncmp(buf, "init.", 5) == 0;
    int idx = init ? state_index(m, buf + 5) : wmr_param_index(m, buf);
    if (idx < 0 && init)
      return fprintf(stderr, "wmr-fit: --param '%s': '%s' is not a coordinate or a rate (init.NAME or init.NAME_dot) of the %s\n", pspec[j], buf + 5, section), 2;
    if (idx < 0) return fprintf(stderr, "wmr-fit: --param '%s': unknown parameter '%s' of the %s\n", pspec[j], buf, section), 2;
    for (int k = 0; k < j; k++)
      if (P->pidx[k] == idx && P->pinit[k] == init) return fprintf(stderr, "wmr-fit: --param '%s': parameter '%s' given twice\n", pspec[j], buf), 2;
    P->pinit[j] = init;
    P->ninit += init;
    snprintf(P->pname[j], sizeof P->pname[j], "%s", buf);
    P->pidx[j] = idx;
    if (fit_parse_num(f[0], &P->lo[j]) || fit_parse_num(f[1], &P->hi[j]) || (nf == 3 && fit_parse_num(f[2], &P->x0[j])))
      return fprintf(stderr, "wmr-fit: --param '%s': bounds and initial value must be finite numbers\n", pspec[j]), 2;
    if (P->lo[j] > P->hi[j]) return fprintf(stderr, "wmr-fit: --param '%s': lower bound %g > upper bound %g\n", pspec[j], P->lo[j], P->hi[j]), 2;
    if (init) { /* the first state's value when not given: known once the log is read */
      if (nf < 3) P->x0[j] = NAN;
      continue;
    }
    if (nf < 3) {
      if (idx == WMR_ROBOT_P_K1 || idx == WMR_ROBOT_P_K2) P->x0[j] = ksize;
      else if (idx == WMR_ROBOT_P_C1 || idx == WMR_ROBOT_P_C2) P->x0[j] = 0.05 * ksize;
      else P->x0[j] = m->param[idx];
      if (m->kind != WMR_MODEL_ROBOT) P->x0[j] = m->param[idx];
    }
    if (!(P->x0[j] >= P->lo[j] && P->x0[j] <= P->hi[j]))
      return fprintf(stderr, "wmr-fit: --param '%s': initial value %.17g outside [%g, %g]\n", pspec[j], P->x0[j], P->lo[j], P->hi[j]), 2;
  }
  P->np = npspec;
  return 0;
}

/* The channels from --channel (default delta_1, delta_2 of the robot): 0, or 2. */
static int setup_channels(problem *P, const wmr_model *m, args *A, const char *scenario, const char *section) {
  char **cspec = A->cspec;
  int ncspec = A->ncspec;
  if (ncspec == 0) {
    static char defc[2][16] = {"delta_1", "delta_2"};
    if (m->kind != WMR_MODEL_ROBOT) return fprintf(stderr, "wmr-fit: %s: the default channels are the robot's; give --channel\n", scenario), 2;
    cspec[ncspec++] = defc[0];
    cspec[ncspec++] = defc[1];
  }
  for (int c = 0; c < ncspec; c++) {
    char buf[128];
    snprintf(buf, sizeof buf, "%s", cspec[c]);
    char *colon = strchr(buf, ':');
    double w = 1.0;
    if (colon) {
      *colon = '\0';
      if (fit_parse_num(colon + 1, &w) != 0 || !(w > 0))
        return fprintf(stderr, "wmr-fit: --channel '%s': weight must be a finite number > 0\n", cspec[c]), 2;
    }
    const int ix = state_index(m, buf);
    if (ix < 0)
      return fprintf(stderr, "wmr-fit: --channel '%s': '%s' is not a coordinate or a rate (NAME or NAME_dot) of the %s\n",
                     cspec[c], buf, section), 2;
    for (int k = 0; k < c; k++)
      if (P->chidx[k] == ix) return fprintf(stderr, "wmr-fit: --channel '%s': channel '%s' given twice\n", cspec[c], buf), 2;
    snprintf(P->chname[c], sizeof P->chname[c], "%s", buf);
    P->chidx[c] = ix;
    P->chw[c] = w;
    P->chsw[c] = sqrt(w);
  }
  P->nch = ncspec;
  /* --noise SIGMA (every channel) or NAME=SIGMA, later ones over earlier ones */
  for (int k = 0; k < A->nnspec; k++) {
    char buf[160];
    snprintf(buf, sizeof buf, "%s", A->nspec[k]);
    char *eq = strchr(buf, '=');
    double sd;
    if (fit_parse_num(eq ? eq + 1 : buf, &sd) != 0 || !(sd > 0))
      return fprintf(stderr, "wmr-fit: --noise '%s': expected SIGMA or CHANNEL=SIGMA, SIGMA a finite number > 0\n", A->nspec[k]), 2;
    if (eq) *eq = '\0';
    int hit = 0;
    for (int c = 0; c < P->nch; c++)
      if (!eq || strcmp(P->chname[c], buf) == 0) P->chnoise[c] = sd, hit = 1;
    if (!hit) return fprintf(stderr, "wmr-fit: --noise '%s': '%s' is not a fitted channel (--channel)\n", A->nspec[k], buf), 2;
  }
  return 0;
}

/* Why the replay's initial coordinate or rate ix (P's layout) cannot be an initial-state parameter:
   the projection would overwrite it. NULL when it can. */
static const char *init_refused(const problem *P, int ix) {
  if (ix < P->nq) {
    for (int k = 0; k < P->nunknown; k++)
      if (P->unknown[k] == ix) return "solved from the closure (the placement's unknowns)";
    return NULL;
  }
  for (int k = 0; k < P->ngiven; k++)
    if (P->given[k] == ix - P->nq) return NULL;
  return "solved from the driven rates";
}

/* The replay starts from the log's first state, which must satisfy the constraints to 1e-8. A
   measured state never does (noise on the tilts alone leaves the closure off by the noise), and a
   partial log (encoders, an IMU: not every coordinate) has no whole state at all. By default an
   inconsistent first state is refused; with --first-state project or fit it is projected: the
   closure is solved for the coordinates that are not measured (the robot's contact coordinates,
   alpha, beta, z_c: the placement's unknowns, wmr_robot_place), and the rates for all but the
   ones the plant is driven by (theta_1, theta_2, phi_3; the wheel's u_w, v_w, psi), as [initial]
   solves them. The measured joints, pose and driven rates are kept as logged; those a partial log
   lacks come from the scenario's [initial] (x_c, y_c, say, which no onboard sensor gives). P->q,
   P->qd become the projection. --first-state fit also fits the initial value of every channel
   that the projection keeps (init.NAME: delta_1, delta_2 by default) as a nuisance parameter, so
   that the replay does not start from the noise of one sample. 0, or 2 with the message. */
/* The replay's first state: the log's first row (or state), checked, or projected onto the
   constraints (--first-state project, fit), or built from the logged placement and the
   scenario's [initial] (a partial log). 0, or exit 2 with the message out. */
static int first_state(problem *P, const wmr_model *m, const args *A, const wmr_data *scn0) {
  const int nq = P->nq;
  char where[600];
  if (A->lcmpath) snprintf(where, sizeof where, "%s: event %lld: the first state (step %lld)", A->lcmpath, P->lcm_event0, P->lcm_step0);
  else snprintf(where, sizeof where, "%s:2: the first row", A->logpath);
  P->nunknown = 0;
  if (m->kind == WMR_MODEL_ROBOT) {
    for (int i = 0; i < WMR_GEN_ROBOT_IPLAT; i++) P->unknown[P->nunknown++] = i;
    P->unknown[P->nunknown++] = WMR_ROBOT_ALPHA, P->unknown[P->nunknown++] = WMR_ROBOT_BETA, P->unknown[P->nunknown++] = WMR_ROBOT_ZC;
  }
  P->ngiven = wmr_setup_default_given(m, P->given);
  int first_missing = -1;
  for (int i = 0; i < 2 * nq; i++)
    if (!P->logged[i] && first_missing < 0) first_missing = i;
  char mname[80] = "";
  if (first_missing >= 0)
    fit_state_name(m, first_missing, mname, sizeof mname);
  if (P->nmissing > 0 && m->kind != WMR_MODEL_ROBOT)
    return fprintf(stderr, "wmr-fit: %s:1: no column '%s': a log of the wheel needs every coordinate and rate\n", A->logpath, mname), 2;
  if (P->nmissing > 0 && A->first_mode == FIRST_STRICT)
    return fprintf(stderr,
                   "wmr-fit: %s:1: a partial log (no column '%s'%s): its first state is built from the logged columns and the scenario's [initial]; give --first-state project or fit\n",
                   A->logpath, mname, P->nmissing > 1 ? " and others" : ""), 2;
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ];
  for (int i = 0; i < nq; i++) {
    q[i] = P->logged[i] ? P->q[i] : scn0->q[i];
    qd[i] = P->logged[nq + i] ? P->qd[i] : scn0->qd[i];
  }
  wmr_data d;
  wmr_status st = WMR_OK;
  P->first_dq_i = P->first_dqd_i = -1;
  if (P->nmissing == 0) {
    st = wmr_data_reset(m, &d, q, qd);
    if (st != WMR_OK) /* d is not set then: no residuals to print */
      return fprintf(stderr, "wmr-fit: %s is not a state of the scenario's model: %s\n", where, wmr_status_name(st)), 2;
    P->first_hres = d.residual_holonomic, P->first_vres = d.residual_velocity;
    if (d.residual_holonomic > RES_TOL || d.residual_velocity > RES_TOL) {
      if (A->first_mode == FIRST_STRICT)
        return fprintf(stderr,
                       "wmr-fit: %s is not a consistent state of the scenario's model (%s; holonomic residual %.3g, velocity residual %.3g, limit %g; --first-state project projects it)\n",
                       where, wmr_status_name(st), d.residual_holonomic, d.residual_velocity, RES_TOL), 2;
      P->first_projected = 1;
      st = fit_project(P, m, q, qd, 1, &d);
    }
  } else { /* the logged placement, the rest from the scenario: placed anew (its own guess), as [initial] is */
    P->first_hres = P->first_vres = NAN;
    const double joints[6] = {q[WMR_ROBOT_THETA1], q[WMR_ROBOT_THETA2], q[WMR_ROBOT_THETA3],
                              q[WMR_ROBOT_DELTA1], q[WMR_ROBOT_DELTA2], q[WMR_ROBOT_PHI3]};
    st = wmr_robot_place(m, q[WMR_ROBOT_XC], q[WMR_ROBOT_YC], q[WMR_ROBOT_GAMMA], joints, q);
    P->first_projected = 1;
    if (st == WMR_OK) st = fit_project(P, m, q, qd, 0, &d); /* the placement solved the closure */
  }
  if (P->first_projected) {
    if (st != WMR_OK)
      return fprintf(stderr,
                     "wmr-fit: %s is off the constraints (holonomic residual %.3g, velocity residual %.3g) and cannot be projected onto them: %s\n",
                     where, P->first_hres, P->first_vres, wmr_status_name(st)), 2;
    for (int i = 0; i < nq; i++) { /* the corrections of what was logged */
      const double eq = P->logged[i] ? fabs(d.q[i] - P->q[i]) : 0, ev = P->logged[nq + i] ? fabs(d.qd[i] - P->qd[i]) : 0;
      if (eq > P->first_dq) P->first_dq = eq, P->first_dq_i = i;
      if (ev > P->first_dqd) P->first_dqd = ev, P->first_dqd_i = i;
      P->q[i] = d.q[i], P->qd[i] = d.qd[i];
    }
  }
  return 0;
}

/* The initial-state parameters: --first-state fit's, then each one's check and initial value. */
static int init_params(problem *P, const wmr_model *m, const args *A) {
  const int nq = P->nq;
  /* fit: the channels the projection keeps, the driven rates (every replay starts from them, and an
     encoder's rate is its noisiest reading) and the steering angle (it sets the heading for the whole
     replay), where logged; not the rear wheels' rotation angles, which do not change the dynamics
     (a torus is symmetric about its axle) */
  int auto_ix[MAX_CH + 2 * WMR_MAX_NQ], nauto = 0;
  for (int c = 0; c < P->nch; c++) auto_ix[nauto++] = P->chidx[c];
  if (m->kind == WMR_MODEL_ROBOT && P->logged[WMR_ROBOT_PHI3]) auto_ix[nauto++] = WMR_ROBOT_PHI3;
  for (int k = 0; k < P->ngiven; k++)
    if (P->logged[nq + P->given[k]]) auto_ix[nauto++] = nq + P->given[k];
  if (A->first_mode == FIRST_FIT)
    for (int c = 0; c < nauto; c++) {
      const int ix = auto_ix[c];
      int dup = 0;
      for (int j = 0; j < P->np; j++) dup |= P->pinit[j] && P->pidx[j] == ix;
      if (init_refused(P, ix) || dup) continue;
      if (P->np == MAX_FIT)
        return fprintf(stderr, "wmr-fit: --first-state fit: more than %d parameters with the initial values to fit\n", MAX_FIT), 2;
      const int j = P->np++;
      char nm[80];
      snprintf(P->pname[j], sizeof P->pname[j], "init.%s", fit_state_name(m, ix, nm, sizeof nm));
      P->pidx[j] = ix, P->pinit[j] = 1, P->ninit++;
      const double v = ix < nq ? P->q[ix] : P->qd[ix - nq];
      P->lo[j] = v - INIT_HALF, P->hi[j] = v + INIT_HALF, P->x0[j] = NAN;
    }
  for (int j = 0; j < P->np; j++) {
    if (!P->pinit[j]) continue;
    const int ix = P->pidx[j];
    const char *why = init_refused(P, ix);
    if (why) return fprintf(stderr, "wmr-fit: --param '%s': %s is %s, not an initial value to fit\n", P->pname[j], P->pname[j] + 5, why), 2;
    if (isnan(P->x0[j])) P->x0[j] = ix < nq ? P->q[ix] : P->qd[ix - nq];
    if (!(P->x0[j] >= P->lo[j] && P->x0[j] <= P->hi[j]))
      return fprintf(stderr, "wmr-fit: --param '%s': initial value %.17g (the first state's) outside [%g, %g]\n", P->pname[j], P->x0[j], P->lo[j], P->hi[j]), 2;
  }
  return 0;
}

static int estimate_first_state(problem *P, const wmr_model *m, const args *A, const wmr_data *scn0) {
  const int rc = first_state(P, m, A, scn0);
  return rc != 0 ? rc : init_params(P, m, A);
}

/* ------------------------------------------------------------------ main */

int main(int argc, char **argv) {
  static args A;
  int rc = parse_args(argc, argv, &A);
  if (rc >= 0) return rc;
  const char *scenario = A.scenario, *input = A.lcmpath ? A.lcmpath : A.logpath;

  char err[1024] = "";
  static wmr_scn scn;
  static wmr_setup su;
  static problem P;
  long every = 1; /* read, unused: the log's rows are whatever it holds */
  const wmr_plant_opts po = {.scenario = scenario, .sets = (const char *const *)A.sets, .nsets = A.nsets};
  if (wmr_plant_open(&scn, &su, &po, &every, err, sizeof err) != 0) return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  char terrain_abs[4096] = "", *terrain_absp = NULL;
  { /* a relative terrain.file written in the file: absolute in the fitted copy */
    const wmr_scn_entry *e = wmr_scn_find(&scn, "terrain.file");
    char p[4096];
    if (e && e->line > 0 && e->type == WMR_SCN_STRING && e->str[0] != '/' &&
        wmr_scn_path(&scn, "terrain.file", p, sizeof p, 0, err, sizeof err) == 0 && realpath(p, terrain_abs))
      terrain_absp = terrain_abs;
  }
  P.m0 = su.model;
  P.m0.input_hold = A.hold;
  P.nq = su.model.nq;
  P.nu = su.model.nu;
  P.nthreads = A.threads;
  if (P.nthreads == 0) { /* the online processors, at most the widest batch of replays (2 MAX_FIT) */
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    P.nthreads = n < 1 ? 1 : n > 2 * MAX_FIT ? 2 * MAX_FIT : (int)n;
  }
  const wmr_model *m = &su.model;
  const char *section = m->kind == WMR_MODEL_ROBOT ? "robot" : "wheel";
  if ((rc = setup_params(&P, m, &A, scenario, section)) != 0 || (rc = setup_channels(&P, m, &A, scenario, section)) != 0) return rc;

  if ((A.lcmpath ? fit_read_lcm(&P, A.lcmpath, A.prefix, m->dt, err, sizeof err) : fit_read_csv(&P, A.logpath, m->dt, err, sizeof err)) != 0)
    return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  if ((rc = estimate_first_state(&P, m, &A, &su.data0)) != 0) return rc;
  const size_t nres = (size_t)(P.nrows - 1) * P.nch;
  if (nres <= (size_t)P.np)
    return fprintf(stderr, "wmr-fit: %s: %zu residuals for %d parameters: need more rows or channels\n", input, nres, P.np), 2;

  static fit_result R;
  static start_info starts[MAX_STARTS];
  if (A.o.starts > 1) {
    fit_start_points(&P, &A.o, A.o.starts, starts);
    rc = fit_run_starts(&P, &A.o, A.o.starts, starts, &R);
  } else
    rc = fit_run(&P, &A.o, &R);
  if (rc > 0) {
    fprintf(stderr, "wmr-fit: the plant fails when replaying %s at the initial guess; nothing fitted\n", input);
    return 1;
  }
  if (rc < 0) return fprintf(stderr, "wmr-fit: out of memory\n"), 1;
  const fit_report_ctx ctx = {.scenario = scenario, .input = input, .lcm = A.lcmpath != NULL, .prefix = A.prefix,
                              .outdir = A.outdir, .section = section, .terrain_abs = terrain_absp, .nsets = A.nsets, .sets = A.sets};
  fit_print(stdout, &P, &A.o, &R, &ctx);
  rc = fit_write_outputs(&P, &A.o, &R, &ctx);
  free(R.simv);
  if (rc != 0) return rc;
  free(P.t), free(P.q), free(P.qd), free(P.u), free(P.obs), free(P.nsteps);
  wmr_plant_close(&scn, &su);
  return 0;
}
