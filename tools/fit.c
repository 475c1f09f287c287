/* wmr-fit: fit run-time model parameters (default k_1, k_2, c_1, c_2) to a logged run with NLopt.
 *
 * Input: a trajectory.csv (wmr-sim, or wmr-rig --out: rows at %.17g with the torques held from
 * each row), or an lcm-logger log of wmr-rig (--lcm-log: the wmr.state_t messages on PREFIX"STATE",
 * one per step, deduplicated by step; the torques over step k are those of the state of step k + 1).
 * Both become the same internal log, so the same run gives the same fit bit for bit.
 *
 * Replay: the plant starts from the log's first row (all coordinates and rates, checked against
 * the constraints), applies the logged tau_k of each row, holds them for the steps up to the next
 * row (round((t_{k+1} - t_k) / dt) steps at the scenario's dt), and compares the chosen channels at
 * every later row: cost = sum over rows 1..N-1 and channels of w (sim - log)^2. The replay is
 * exact only when the logged torques were constant between rows (output.every = 1, or inputs that
 * change only at row times); otherwise it is a zero-order hold of the logged samples.
 *
 * The fit: continuation over windows of the log, the local method in Gauss-Newton-whitened
 * variables from a Gauss-Newton warm start (tools/fit_drive.c). Everything is deterministic (no
 * threads, no clocks in the arithmetic; ISRES with --seed).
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
 * fit_report (the table and the files); this file: the command line and the problem's setup.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "fit.h"
#include "fit_drive.h"
#include "fit_ident.h"
#include "fit_read.h"
#include "fit_report.h"
#include "plant.h"
#include "wmr.h"

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-fit SCENARIO (TRAJECTORY.csv | --lcm-log FILE [--prefix P]) [--param NAME=LO:HI[:INIT]]...\n"
          "               [--channel NAME[:WEIGHT]]... [--algo bobyqa|sbplx|isres+bobyqa] [--maxeval N] [--xtol R]\n"
          "               [--seed S] [--window0 S] [--precondition gn|whiten|none] [--out DIR] [--set KEY=VALUE]...\n"
          "               [--hold zero|linear] [--first-state strict|project] [--verbose]\n"
          "  Fits model parameters (default k_1, k_2 in [1, 100], c_1, c_2 in [0.01, 10], initial guess\n"
          "  from the static sizing rule) so that replaying the log's torques from its first state\n"
          "  reproduces the channels (default delta_1, delta_2). The log: a wmr-sim / wmr-rig trajectory.csv,\n"
          "  or an lcm-logger log of wmr-rig (wmr.state_t on channel P\"STATE\", default prefix WMR_; every\n"
          "  step: the rig in lockstep, or with --state-rate = --rate). Continuation over windows of the log's\n"
          "  first S, 2 S, 4 S, ... seconds (--window0, default 1; 0: the whole log at once), the local method\n"
          "  in Gauss-Newton-whitened variables from a Gauss-Newton warm start (--precondition, default gn).\n"
          "  The logged torques are held from row to row (--hold zero, default: as a controller's commands);\n"
          "  --hold linear ramps them, as wmr-sim applies a scenario's inputs under inputs.hold = \"linear\".\n"
          "  A first state off the constraints (a measured one) is refused (--first-state strict, default) or\n"
          "  projected onto them with the correction reported (--first-state project).\n"
          "  Writes DIR/fit.json, DIR/fit_channels.csv and DIR/scenario_fitted.toml (default DIR: out/fit).\n");
}

/* ------------------------------------------------------------------ the command line */

typedef struct {
  const char *scenario, *logpath, *lcmpath, *prefix, *outdir;
  char *sets[256], *pspec[MAX_FIT], *cspec[MAX_CH];
  int nsets, npspec, ncspec;
  int hold; /* wmr_input_hold of the replay */
  int project_first; /* project a first state off the constraints instead of refusing it */
  fit_opts o;
} args;

enum { OPT_OUT = 256, OPT_LCM_LOG, OPT_PREFIX, OPT_SET, OPT_PARAM, OPT_CHANNEL, OPT_ALGO, OPT_MAXEVAL, OPT_SEED, OPT_VERBOSE,
       OPT_WINDOW0, OPT_PRECONDITION, OPT_XTOL, OPT_HOLD, OPT_FIRST_STATE };

static const struct option long_opts[] = {
    {"help", no_argument, NULL, 'h'},
    {"out", required_argument, NULL, OPT_OUT},
    {"lcm-log", required_argument, NULL, OPT_LCM_LOG},
    {"prefix", required_argument, NULL, OPT_PREFIX},
    {"set", required_argument, NULL, OPT_SET},
    {"param", required_argument, NULL, OPT_PARAM},
    {"channel", required_argument, NULL, OPT_CHANNEL},
    {"algo", required_argument, NULL, OPT_ALGO},
    {"maxeval", required_argument, NULL, OPT_MAXEVAL},
    {"seed", required_argument, NULL, OPT_SEED},
    {"verbose", no_argument, NULL, OPT_VERBOSE},
    {"window0", required_argument, NULL, OPT_WINDOW0},
    {"precondition", required_argument, NULL, OPT_PRECONDITION},
    {"xtol", required_argument, NULL, OPT_XTOL},
    {"hold", required_argument, NULL, OPT_HOLD},
    {"first-state", required_argument, NULL, OPT_FIRST_STATE},
    {NULL, 0, NULL, 0},
};

/* "unexpected argument", the usage, exit 2 */
static int unexpected(const char *a) {
  fprintf(stderr, "wmr-fit: unexpected argument '%s'\n", a);
  usage();
  return 2;
}

/* The options in the order given, each spelled out as its own argument with its value as the next
   one (rig/cli.h); the other forms getopt_long knows (--NAME=VALUE, abbreviations, -hh) are refused
   as unexpected arguments, as they were before getopt_long parsed them, and so are an unknown
   option, one without its value, and "--". -1 to go on, else the exit status. */
static int parse_args(int argc, char **argv, args *A) {
  fit_opts *o = &A->o;
  A->outdir = "out/fit";
  o->algo = 0, o->maxeval = 400, o->xtol = 1e-10, o->window0 = 1.0;
  o->whitening = 1, o->gn_start = 1, o->verbose = 0, o->seed = 1;
  optind = 1;
  int at, c;
  const char *v;
  while ((c = wmr_cli_next(argc, argv, long_opts, &at, &v)) != WMR_CLI_END) {
    const char *a = argv[at];
    if (c == WMR_CLI_BAD || c == WMR_CLI_NOVAL) return unexpected(a);
    switch (c) {
      case 'h':
        usage();
        return 0;
      case OPT_OUT:
        A->outdir = v;
        break;
      case OPT_LCM_LOG:
        if (A->lcmpath) return fprintf(stderr, "wmr-fit: --lcm-log given twice\n"), 2;
        A->lcmpath = v;
        break;
      case OPT_PREFIX:
        A->prefix = v;
        if (strlen(v) > 200) return fprintf(stderr, "wmr-fit: --prefix '%.40s...': longer than 200 characters\n", v), 2;
        break;
      case OPT_SET:
        if (A->nsets == 256) return fprintf(stderr, "wmr-fit: too many --set options (max 256)\n"), 2;
        A->sets[A->nsets++] = optarg;
        break;
      case OPT_PARAM:
        if (A->npspec == MAX_FIT) return fprintf(stderr, "wmr-fit: too many --param options (max %d)\n", MAX_FIT), 2;
        A->pspec[A->npspec++] = optarg;
        break;
      case OPT_CHANNEL:
        if (A->ncspec == MAX_CH) return fprintf(stderr, "wmr-fit: too many --channel options (max %d)\n", MAX_CH), 2;
        A->cspec[A->ncspec++] = optarg;
        break;
      case OPT_ALGO:
        o->algo = -1;
        for (int k = 0; k < 3; k++)
          if (strcmp(v, fit_algo_names[k]) == 0) o->algo = k;
        if (o->algo < 0) return fprintf(stderr, "wmr-fit: --algo '%s': expected bobyqa, sbplx or isres+bobyqa\n", v), 2;
        break;
      case OPT_MAXEVAL:
      case OPT_SEED: {
        const int m = c == OPT_MAXEVAL;
        char *end;
        errno = 0;
        long long n = strtoll(v, &end, 10);
        if (end == v || *end || errno || n < m || n > INT_MAX)
          return fprintf(stderr, "wmr-fit: %s '%s': expected an integer in [%d, %d]\n", a, v, m, INT_MAX), 2;
        if (m) o->maxeval = (long)n;
        else o->seed = (unsigned long)n;
        break;
      }
      case OPT_VERBOSE:
        o->verbose = 1;
        break;
      case OPT_WINDOW0:
        if (fit_parse_num(v, &o->window0) != 0 || !(o->window0 >= 0))
          return fprintf(stderr, "wmr-fit: --window0 '%s': expected a finite number >= 0 (seconds; 0: no continuation)\n", v), 2;
        break;
      case OPT_PRECONDITION:
        if (strcmp(v, "gn") == 0) o->whitening = 1, o->gn_start = 1;
        else if (strcmp(v, "whiten") == 0) o->whitening = 1, o->gn_start = 0;
        else if (strcmp(v, "none") == 0) o->whitening = 0, o->gn_start = 0;
        else return fprintf(stderr, "wmr-fit: --precondition '%s': expected gn, whiten or none\n", v), 2;
        break;
      case OPT_XTOL:
        if (fit_parse_num(v, &o->xtol) != 0 || !(o->xtol > 0))
          return fprintf(stderr, "wmr-fit: --xtol '%s': expected a finite number > 0\n", v), 2;
        break;
      case OPT_HOLD:
        if (strcmp(v, "zero") == 0) A->hold = WMR_HOLD_ZERO;
        else if (strcmp(v, "linear") == 0) A->hold = WMR_HOLD_LINEAR;
        else return fprintf(stderr, "wmr-fit: --hold '%s': expected zero or linear\n", v), 2;
        break;
      case OPT_FIRST_STATE:
        if (strcmp(v, "project") == 0) A->project_first = 1;
        else if (strcmp(v, "strict") == 0) A->project_first = 0;
        else return fprintf(stderr, "wmr-fit: --first-state '%s': expected strict or project\n", v), 2;
        break;
      case WMR_CLI_ARG: /* SCENARIO, then TRAJECTORY.csv */
        if (v[0] == '-' || (A->scenario && (A->logpath || A->lcmpath))) return unexpected(v);
        if (!A->scenario) A->scenario = v;
        else A->logpath = v;
        break;
    }
  }
  if (A->scenario && A->logpath && A->lcmpath) {
    fprintf(stderr, "wmr-fit: give either TRAJECTORY.csv or --lcm-log FILE, not both\n");
    return 2;
  }
  if (!A->scenario || !(A->logpath || A->lcmpath)) {
    usage();
    return 2;
  }
  if (A->prefix && !A->lcmpath) return fprintf(stderr, "wmr-fit: --prefix applies to --lcm-log only\n"), 2;
  /* wmr-rig holds every command over its step: a ramp between its states would replay another run */
  if (A->hold == WMR_HOLD_LINEAR && A->lcmpath)
    return fprintf(stderr, "wmr-fit: --hold linear: an LCM log of wmr-rig holds each command over its step (use --hold zero)\n"), 2;
  if (!A->outdir[0]) return fprintf(stderr, "wmr-fit: option --out: empty directory name\n"), 2;
  if (!A->prefix) A->prefix = "WMR_";
  return -1;
}

/* ------------------------------------------------------------------ the problem */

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
    int idx = wmr_param_index(m, buf);
    if (idx < 0) return fprintf(stderr, "wmr-fit: --param '%s': unknown parameter '%s' of the %s\n", pspec[j], buf, section), 2;
    for (int k = 0; k < j; k++)
      if (P->pidx[k] == idx) return fprintf(stderr, "wmr-fit: --param '%s': parameter '%s' given twice\n", pspec[j], buf), 2;
    snprintf(P->pname[j], sizeof P->pname[j], "%s", buf);
    P->pidx[j] = idx;
    if (fit_parse_num(f[0], &P->lo[j]) || fit_parse_num(f[1], &P->hi[j]) || (nf == 3 && fit_parse_num(f[2], &P->x0[j])))
      return fprintf(stderr, "wmr-fit: --param '%s': bounds and initial value must be finite numbers\n", pspec[j]), 2;
    if (P->lo[j] > P->hi[j]) return fprintf(stderr, "wmr-fit: --param '%s': lower bound %g > upper bound %g\n", pspec[j], P->lo[j], P->hi[j]), 2;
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
    int ix = -1;
    for (int i = 0; i < 2 * P->nq && ix < 0; i++) {
      char nm[80];
      snprintf(nm, sizeof nm, "%s%s", wmr_coord_name(m, i % P->nq), i < P->nq ? "" : "_dot");
      if (strcmp(nm, buf) == 0) ix = i;
    }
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
  return 0;
}

/* The replay starts from the log's first state, which must satisfy the constraints to 1e-8. A
   measured state never does (noise on the tilts alone leaves the closure off by the noise). By
   default it is refused; with --first-state project it is projected: the closure is solved for the coordinates that
   are not measured (the robot's contact coordinates, alpha, beta, z_c: the placement's unknowns,
   wmr_robot_place), and the rates for all but the ones the plant is driven by (theta_1, theta_2,
   phi_3; the wheel's u_w, v_w, psi), as [initial] solves them. The measured joints, pose and
   driven rates are kept as logged; P->q, P->qd become the projection. 0, or 2 with the message. */
static int estimate_first_state(problem *P, const wmr_model *m, const args *A) {
  wmr_data d;
  wmr_status st = wmr_data_reset(m, &d, P->q, P->qd);
  char where[600];
  if (A->lcmpath) snprintf(where, sizeof where, "%s: event %lld: the first state (step %lld)", A->lcmpath, P->lcm_event0, P->lcm_step0);
  else snprintf(where, sizeof where, "%s:2: the first row", A->logpath);
  if (st != WMR_OK) /* d is not set then: no residuals to print */
    return fprintf(stderr, "wmr-fit: %s is not a state of the scenario's model: %s\n", where, wmr_status_name(st)), 2;
  P->first_hres = d.residual_holonomic, P->first_vres = d.residual_velocity;
  P->first_dq_i = P->first_dqd_i = -1;
  if (d.residual_holonomic <= RES_TOL && d.residual_velocity <= RES_TOL) return 0;
  if (!A->project_first)
    return fprintf(stderr,
                   "wmr-fit: %s is not a consistent state of the scenario's model (%s; holonomic residual %.3g, velocity residual %.3g, limit %g; --first-state project projects it)\n",
                   where, wmr_status_name(st), d.residual_holonomic, d.residual_velocity, RES_TOL), 2;
  double q[WMR_MAX_NQ];
  memcpy(q, P->q, sizeof(double) * (size_t)P->nq);
  int unknown[WMR_MAX_NQ], n = 0, given[WMR_MAX_NQ];
  if (m->kind == WMR_MODEL_ROBOT) {
    for (int i = 0; i < WMR_GEN_ROBOT_IPLAT; i++) unknown[n++] = i;
    unknown[n++] = WMR_ROBOT_ALPHA, unknown[n++] = WMR_ROBOT_BETA, unknown[n++] = WMR_ROBOT_ZC;
  }
  const int ngiven = wmr_setup_default_given(m, given);
  if (n > 0) st = wmr_solve_closure(m, q, unknown, n);
  if (st == WMR_OK) st = wmr_data_reset(m, &d, q, P->qd);
  if (st == WMR_OK) st = wmr_consistent_rates(m, &d, given, ngiven);
  if (st == WMR_OK && !(d.residual_holonomic <= RES_TOL && d.residual_velocity <= RES_TOL)) st = WMR_ERR_NO_CONVERGENCE;
  if (st != WMR_OK)
    return fprintf(stderr,
                   "wmr-fit: %s is off the constraints (holonomic residual %.3g, velocity residual %.3g) and cannot be projected onto them: %s\n",
                   where, P->first_hres, P->first_vres, wmr_status_name(st)), 2;
  P->first_projected = 1;
  for (int i = 0; i < P->nq; i++) {
    const double eq = fabs(d.q[i] - P->q[i]), ev = fabs(d.qd[i] - P->qd[i]);
    if (eq > P->first_dq) P->first_dq = eq, P->first_dq_i = i;
    if (ev > P->first_dqd) P->first_dqd = ev, P->first_dqd_i = i;
    P->q[i] = d.q[i], P->qd[i] = d.qd[i];
  }
  return 0;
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
  const wmr_model *m = &su.model;
  const char *section = m->kind == WMR_MODEL_ROBOT ? "robot" : "wheel";
  if ((rc = setup_params(&P, m, &A, scenario, section)) != 0 || (rc = setup_channels(&P, m, &A, scenario, section)) != 0) return rc;

  if ((A.lcmpath ? fit_read_lcm(&P, A.lcmpath, A.prefix, m->dt, err, sizeof err) : fit_read_csv(&P, A.logpath, m->dt, err, sizeof err)) != 0)
    return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  if ((rc = estimate_first_state(&P, m, &A)) != 0) return rc;
  const size_t nres = (size_t)(P.nrows - 1) * P.nch;
  if (nres <= (size_t)P.np)
    return fprintf(stderr, "wmr-fit: %s: %zu residuals for %d parameters: need more rows or channels\n", input, nres, P.np), 2;

  static fit_result R;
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
