/* wmr-fit's command line (fit_args.h). */
#include "fit_args.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "fit_names.h"
#include "fit_read.h"

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-fit SCENARIO (TRAJECTORY.csv | --lcm-log FILE [--prefix P]) [--param NAME=LO:HI[:INIT]]...\n"
          "               [--channel NAME[:WEIGHT]]... [--algo bobyqa|sbplx|isres+bobyqa] [--maxeval N] [--xtol R]\n"
          "               [--seed S] [--window0 S] [--precondition gn|whiten|none] [--out DIR] [--set KEY=VALUE]...\n"
          "               [--hold zero|linear] [--first-state strict|project|fit] [--noise [CHANNEL=]SIGMA]...\n"
          "               [--threads N] [--starts N] [--verbose]\n"
          "  Fits model parameters (default k_1, k_2 in [1, 100], c_1, c_2 in [0.01, 10], initial guess\n"
          "  from the static sizing rule) so that replaying the log's torques from its first state\n"
          "  reproduces the channels (default delta_1, delta_2). The log: a wmr-sim / wmr-rig trajectory.csv,\n"
          "  or an lcm-logger log of wmr-rig (wmr.state_t on channel P\"STATE\", default prefix WMR_; every\n"
          "  step: the rig in lockstep, or with --state-rate = --rate). Continuation over windows of the log's\n"
          "  first S, 2 S, 4 S, ... seconds (--window0, default 1; 0: the whole log at once), the local method\n"
          "  in Gauss-Newton-whitened variables from a Gauss-Newton warm start (--precondition, default gn).\n"
          "  The logged torques are held from row to row (--hold zero, default: as a controller's commands);\n"
          "  --hold linear ramps them, as wmr-sim applies a scenario's inputs under inputs.hold = \"linear\".\n"
          "  A first state off the constraints (a measured one) is refused (--first-state strict, default),\n"
          "  projected onto them with the correction reported (project), or projected with the channels'\n"
          "  initial values fitted as nuisance parameters init.NAME (fit). A partial log (not every coordinate\n"
          "  and rate: encoders, an IMU) takes the rest from the scenario's [initial] (project or fit).\n"
          "  The fit's quality: the residual against the noise (--noise, else estimated from the log), its\n"
          "  whiteness, sandwich standard errors, the parameters not fitted ranked; warnings when the model\n"
          "  does not explain the log. --threads: replays at once (default: the online processors).\n"
          "  --starts N: N local fits, from the guess and N - 1 points drawn in the box (--seed), in parallel;\n"
          "  the one that ends lowest over the whole log is reported.\n"
          "  Writes DIR/fit.json, DIR/fit_channels.csv and DIR/scenario_fitted.toml (default DIR: out/fit).\n");
}

/* ------------------------------------------------------------------ the command line */

enum { OPT_OUT = 256, OPT_LCM_LOG, OPT_PREFIX, OPT_SET, OPT_PARAM, OPT_CHANNEL, OPT_ALGO, OPT_MAXEVAL, OPT_SEED, OPT_VERBOSE,
       OPT_WINDOW0, OPT_PRECONDITION, OPT_XTOL, OPT_HOLD, OPT_FIRST_STATE, OPT_THREADS, OPT_NOISE, OPT_STARTS };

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
    {"threads", required_argument, NULL, OPT_THREADS},
    {"noise", required_argument, NULL, OPT_NOISE},
    {"starts", required_argument, NULL, OPT_STARTS},
    {NULL, 0, NULL, 0},
};

/* "unexpected argument", the usage, exit 2 */
static int unexpected(const char *a) {
  fprintf(stderr, "wmr-fit: unexpected argument '%s'\n", a);
  usage();
  return 2;
}

/* The options in the order given, each spelled out as its own argument with its value as the next
   one (rig/runtime/cli.h); the other forms getopt_long knows (--NAME=VALUE, abbreviations, -hh) are refused
   as unexpected arguments, as they were before getopt_long parsed them, and so are an unknown
   option, one without its value, and "--". -1 to go on, else the exit status. */
enum { NOT_MINE = -2 }; /* an option of the other group */

/* The search's options (into A->o). -1 to go on, 2 for bad input, NOT_MINE. */
static int search_option(args *A, int c, const char *a, const char *v) {
  fit_opts *o = &A->o;
  switch (c) {
  case OPT_ALGO:
    o->algo = -1;
    for (int k = 0; k < 3; k++)
      if (strcmp(v, fit_algo_names[k]) == 0) o->algo = k;
    if (o->algo < 0) return fprintf(stderr, "wmr-fit: --algo '%s': expected bobyqa, sbplx or isres+bobyqa\n", v), 2;
    return -1;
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
    return -1;
  }
  case OPT_VERBOSE:
    o->verbose = 1;
    return -1;
  case OPT_WINDOW0:
    if (fit_parse_num(v, &o->window0) != 0 || !(o->window0 >= 0))
      return fprintf(stderr, "wmr-fit: --window0 '%s': expected a finite number >= 0 (seconds; 0: no continuation)\n", v), 2;
    return -1;
  case OPT_PRECONDITION:
    if (strcmp(v, "gn") == 0) o->whitening = 1, o->gn_start = 1;
    else if (strcmp(v, "whiten") == 0) o->whitening = 1, o->gn_start = 0;
    else if (strcmp(v, "none") == 0) o->whitening = 0, o->gn_start = 0;
    else return fprintf(stderr, "wmr-fit: --precondition '%s': expected gn, whiten or none\n", v), 2;
    return -1;
  case OPT_XTOL:
    if (fit_parse_num(v, &o->xtol) != 0 || !(o->xtol > 0))
      return fprintf(stderr, "wmr-fit: --xtol '%s': expected a finite number > 0\n", v), 2;
    return -1;
  case OPT_THREADS:
  case OPT_STARTS: {
    const int hi = c == OPT_THREADS ? 256 : MAX_STARTS;
    char *end;
    errno = 0;
    long n = strtol(v, &end, 10);
    if (end == v || *end || errno || n < 1 || n > hi) return fprintf(stderr, "wmr-fit: %s '%s': expected an integer in [1, %d]\n", a, v, hi), 2;
    if (c == OPT_THREADS) A->threads = (int)n;
    else o->starts = (int)n;
    return -1;
  }
  }
  return NOT_MINE;
}

/* The inputs' and outputs' options and the two arguments. -1 to go on, 2 for bad input, NOT_MINE. */
static int input_option(args *A, int c, const char *a, const char *v) {
  switch (c) {
  case OPT_OUT:
    A->outdir = v;
    return -1;
  case OPT_LCM_LOG:
    if (A->lcmpath) return fprintf(stderr, "wmr-fit: --lcm-log given twice\n"), 2;
    A->lcmpath = v;
    return -1;
  case OPT_PREFIX:
    A->prefix = v;
    if (strlen(v) > 200) return fprintf(stderr, "wmr-fit: --prefix '%.40s...': longer than 200 characters\n", v), 2;
    return -1;
  case OPT_SET:
    if (A->nsets == 256) return fprintf(stderr, "wmr-fit: too many --set options (max 256)\n"), 2;
    A->sets[A->nsets++] = optarg;
    return -1;
  case OPT_PARAM:
    if (A->npspec == MAX_FIT) return fprintf(stderr, "wmr-fit: too many --param options (max %d)\n", MAX_FIT), 2;
    A->pspec[A->npspec++] = optarg;
    return -1;
  case OPT_CHANNEL:
    if (A->ncspec == MAX_CH) return fprintf(stderr, "wmr-fit: too many --channel options (max %d)\n", MAX_CH), 2;
    A->cspec[A->ncspec++] = optarg;
    return -1;
  case OPT_HOLD:
    if (strcmp(v, "zero") == 0) A->hold = WMR_HOLD_ZERO;
    else if (strcmp(v, "linear") == 0) A->hold = WMR_HOLD_LINEAR;
    else return fprintf(stderr, "wmr-fit: --hold '%s': expected zero or linear\n", v), 2;
    return -1;
  case OPT_FIRST_STATE:
    if (strcmp(v, "project") == 0) A->first_mode = FIRST_PROJECT;
    else if (strcmp(v, "strict") == 0) A->first_mode = FIRST_STRICT;
    else if (strcmp(v, "fit") == 0) A->first_mode = FIRST_FIT;
    else return fprintf(stderr, "wmr-fit: --first-state '%s': expected strict, project or fit\n", v), 2;
    return -1;
  case OPT_NOISE:
    if (A->nnspec == MAX_CH + 1) return fprintf(stderr, "wmr-fit: too many --noise options (max %d)\n", MAX_CH + 1), 2;
    A->nspec[A->nnspec++] = optarg;
    return -1;
  case WMR_CLI_ARG: /* SCENARIO, then TRAJECTORY.csv */
    if (v[0] == '-' || (A->scenario && (A->logpath || A->lcmpath))) return unexpected(v);
    if (!A->scenario) A->scenario = v;
    else A->logpath = v;
    return -1;
  }
  return NOT_MINE;
}

/* What the options say together. -1 to go on, or 2 (message out). */
static int check_args(args *A) {
  const fit_opts *o = &A->o;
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
  /* ISRES draws from NLopt's one random generator: a global search of its own, not one per start */
  if (o->starts > 1 && o->algo == 2) return fprintf(stderr, "wmr-fit: --starts with --algo isres+bobyqa: ISRES is a global search of its own; use one or the other\n"), 2;
  if (!A->prefix) A->prefix = "WMR_";
  return -1;
}

int parse_args(int argc, char **argv, args *A) {
  fit_opts *o = &A->o;
  A->outdir = "out/fit";
  o->algo = 0, o->maxeval = 400, o->xtol = 1e-10, o->window0 = 1.0;
  o->whitening = 1, o->gn_start = 1, o->verbose = 0, o->seed = 1, o->starts = 1;
  optind = 1;
  int at, c;
  const char *v;
  while ((c = wmr_cli_next(argc, argv, long_opts, &at, &v)) != WMR_CLI_END) {
    const char *a = argv[at];
    if (c == WMR_CLI_BAD || c == WMR_CLI_NOVAL) return unexpected(a);
    if (c == 'h') {
      usage();
      return 0;
    }
    int rc = search_option(A, c, a, v);
    if (rc == NOT_MINE) rc = input_option(A, c, a, v);
    if (rc >= 0) return rc;
  }
  return check_args(A);
}
