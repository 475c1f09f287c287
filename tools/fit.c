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
 * The fit (long logs: the open-loop replay over many seconds makes the cost surface narrow, curved
 * and ill-conditioned, where BOBYQA in the raw parameters crawls):
 *   - continuation: windows of the log's first W0, 2 W0, 4 W0, ... seconds, then the whole log,
 *     each stage warm-started from the previous one; the first window is the shortest on which the
 *     Gauss-Newton metric at the guess is conditioned at most START_COND (the shorter ones are only
 *     probed: a window that does not excite every parameter cannot start the fit);
 *   - whitened variables: in each stage the local method (BOBYQA, or SBPLX) runs in variables y
 *     with x = x_c + D^-1 V lam^-1/2 y (see whiten()), where the cost is round near x_c;
 *   - a Gauss-Newton warm start: from the same forward-difference Jacobian, Gauss-Newton steps
 *     (halved until the cost decreases) while they at least halve the cost; the local method then
 *     polishes to the tolerance and decides the result.
 * Everything is deterministic (no threads, no clocks in the arithmetic; ISRES with --seed).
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
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <nlopt.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "scenario.h"
#include "setup.h"
#include "trajlog.h"
#include "wmr.h"
#include "wmr_state_t.h" /* lcm-gen, from lcmtypes/wmr_state_t.lcm */
#include <lcm/eventlog.h>

#define MAX_FIT 16      /* fitted parameters */
#define MAX_CH 64       /* channels */
#define MAX_COLS 512    /* CSV columns */
#define FAIL_COST 1e12  /* see the header */
#define RES_TOL 1e-8    /* constraint residuals of the first row */

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-fit SCENARIO (TRAJECTORY.csv | --lcm-log FILE [--prefix P]) [--param NAME=LO:HI[:INIT]]...\n"
          "               [--channel NAME[:WEIGHT]]... [--algo bobyqa|sbplx|isres+bobyqa] [--maxeval N] [--xtol R]\n"
          "               [--seed S] [--window0 S] [--precondition gn|whiten|none] [--out DIR] [--set KEY=VALUE]...\n"
          "               [--verbose]\n"
          "  Fits model parameters (default k_1, k_2 in [1, 100], c_1, c_2 in [0.01, 10], initial guess\n"
          "  from the static sizing rule) so that replaying the log's torques from its first state\n"
          "  reproduces the channels (default delta_1, delta_2). The log: a wmr-sim / wmr-rig trajectory.csv,\n"
          "  or an lcm-logger log of wmr-rig (wmr.state_t on channel P\"STATE\", default prefix WMR_; every\n"
          "  step: the rig in lockstep, or with --state-rate = --rate). Continuation over windows of the log's\n"
          "  first S, 2 S, 4 S, ... seconds (--window0, default 1; 0: the whole log at once), the local method\n"
          "  in Gauss-Newton-whitened variables from a Gauss-Newton warm start (--precondition, default gn).\n"
          "  Writes DIR/fit.json, DIR/fit_channels.csv and DIR/scenario_fitted.toml (default DIR: out/fit).\n");
}

/* ------------------------------------------------------------------ the problem */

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
  double *obs;             /* nrows x nch logged values */
  /* parameters */
  int np;
  char pname[MAX_FIT][256];
  int pidx[MAX_FIT];
  double lo[MAX_FIT], hi[MAX_FIT], x0[MAX_FIT];
  int nwin;                /* rows of the current window (continuation stage): 0..nwin-1 */
  /* the optimizer's variables y (whitened, see whiten()): x = xc + T y, clamped to the box */
  int xf_on;
  double xc[MAX_FIT], T[MAX_FIT * MAX_FIT], Ti[MAX_FIT * MAX_FIT], ygn[MAX_FIT];
  long long lcm_events, lcm_dups, lcm_step0, lcm_event0, lcm_other; /* an LCM log's events, repeated states, first step, other channels' events */
  long long nevals;        /* replays */
  long long nplant;        /* plant steps over all replays */
} problem;

/* Residual vector r (size (nrows-1) * nch, may be NULL) and cost at parameters x; sim (same size,
 * may be NULL) receives the replayed channel values (unweighted).
 * *failed (may be NULL) is set when the plant or the model rejected x. */
static double replay_sim(problem *P, const double *x, double *r, double *sim, int *failed) {
  wmr_model m = P->m0;
  P->nevals++;
  if (failed) *failed = 0;
  for (int j = 0; j < P->np; j++) m.param[P->pidx[j]] = x[j];
  int reached = 0;
  const int nr = P->nwin - 1;
  wmr_data d;
  int ok = wmr_model_check(&m) == WMR_OK && wmr_data_reset(&m, &d, P->q, P->qd) == WMR_OK &&
           d.residual_holonomic <= RES_TOL && d.residual_velocity <= RES_TOL;
  double cost = 0.0;
  for (int k = 0; ok && k < nr; k++) {
    for (int i = 0; i < P->nu; i++) d.u[i] = P->u[(size_t)k * P->nu + i];
    for (int s = 0; s < P->nsteps[k]; s++) {
      P->nplant++;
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
  if (!ok || !isfinite(cost)) {
    if (failed) *failed = 1;
    return FAIL_COST * (2.0 - (double)reached / nr);
  }
  return cost;
}

static double replay(problem *P, const double *x, double *r, int *failed) { return replay_sim(P, x, r, NULL, failed); }

/* The optimizer's variables to the parameters: x = xc + T y, clamped to [lo, hi]; returns the
   penalty |Ti (x - clamped)|^2 (the whitened distance outside the box; 0 inside). */
static double to_params(const problem *P, const double *y, double *x) {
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

static double objective(unsigned n, const double *y, double *grad, void *data) {
  (void)n;
  (void)grad; /* derivative-free algorithms only */
  problem *P = data;
  double x[MAX_FIT];
  double pen = to_params(P, y, x);
  return replay(P, x, NULL, NULL) + pen;
}

/* ------------------------------------------------------------------ continuation */

#define MAX_STAGES 40
#define STAGE_XTOL 1e-6  /* the relative tolerance of the stages before the last (at least --xtol) */
#define START_COND 1e6   /* the first window: the shortest whose scaled J^T J at the guess is conditioned at most this */
#define INNER_CAP 40     /* evaluations of one whitened local run; then it is whitened anew where it stopped */
#define MAX_PASSES 50
#define MAX_GN 30
#define GN_HALVINGS 5

typedef struct {
  int rows;                /* rows of the window: 0..rows-1 */
  double t_end;            /* its length [s] from the first row */
  long long evals, global_evals, whiten_evals, gn_evals, local_evals, probe_evals, steps;
  int passes, gn_steps, done;
  double cost, rhobeg, rhoend, probe_cond;
  nlopt_result res;
  double x[MAX_FIT];
} stage_info;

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

/* ------------------------------------------------------------------ small helpers */

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A finite number filling the whole of s. */
static int parse_num(const char *s, double *out) {
  char *end;
  errno = 0;
  if (!*s) return -1;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

static const char *algo_names[] = {"bobyqa", "sbplx", "isres+bobyqa"};

static const char *result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_UNKNOWN";
  }
}

/* ------------------------------------------------------------------ the log */

/* Splits line (modified in place) at commas into f[0..max-1]; returns the field count (all of
   them, also beyond max). */
static int split_csv(char *line, char **f, int max) {
  int n = 0;
  char *p = line;
  for (;;) {
    if (n < max) f[n] = p;
    n++;
    char *c = strchr(p, ',');
    if (!c) break;
    *c = '\0';
    p = c + 1;
  }
  return n;
}

static int col_of(char **hdr, int ncol, const char *name) {
  for (int i = 0; i < ncol; i++)
    if (strcmp(hdr[i], name) == 0) return i;
  return -1;
}

static int fail(char *err, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(char *err, size_t n, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, n, fmt, ap);
  va_end(ap);
  return -1;
}

#define LCM_MAGIC 0xEDA1DA01u
#define LCM_HDR 28 /* magic, event number, timestamp (8 + 8), channel and data lengths (4 + 4) */

static uint32_t be32(const unsigned char *b) { return (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3]; }

/* Reads the trajectory into P (the channels and the model must be set). 0 or -1 with err. */
static int read_log(problem *P, const char *path, double dt, char *err, size_t errlen) {
  FILE *f = fopen(path, "r");
  if (!f) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  char *line = NULL, *hline = NULL;
  size_t cap = 0;
  ssize_t len;
  int rc = -1, lineno = 1;
  char *hdr[MAX_COLS + 1], *fld[MAX_COLS + 1];
  int ncol = 0, cap_rows = 0;
  int *qcol = NULL;
  len = getline(&hline, &cap, f);
  if (len <= 0) {
    fail(err, errlen, "%s: empty file (no header row)", path);
    goto out;
  }
  if (len >= 4 && be32((const unsigned char *)hline) == LCM_MAGIC) {
    fail(err, errlen, "%s: an LCM log, not a trajectory CSV: give it as --lcm-log %s", path, path);
    goto out;
  }
  if (hline[len - 1] != '\n') {
    fail(err, errlen, "%s:1: truncated header row (no end of line)", path);
    goto out;
  }
  hline[--len] = '\0';
  if (len > 0 && hline[len - 1] == '\r') hline[--len] = '\0';
  ncol = split_csv(hline, hdr, MAX_COLS);
  if (ncol > MAX_COLS) {
    fail(err, errlen, "%s:1: more than %d columns", path, MAX_COLS);
    goto out;
  }
  /* col_of takes the first of two equal names: which one the writer meant is unknowable */
  for (int a = 0; a < ncol; a++)
    for (int b = a + 1; b < ncol; b++)
      if (strcmp(hdr[a], hdr[b]) == 0) {
        fail(err, errlen, "%s:1: duplicate column '%s' (columns %d and %d)", path, hdr[a], a + 1, b + 1);
        goto out;
      }
  /* columns: t, every coordinate and rate (the initial state), tau_1..nu, the channels */
  const int nq = P->nq, nu = P->nu;
  qcol = malloc(sizeof(int) * (size_t)(1 + 2 * nq + nu + P->nch));
  int *ccol = qcol + 1 + 2 * nq + nu;
  char name[80];
  for (int c = 0; c < P->nch; c++) {
    if ((ccol[c] = col_of(hdr, ncol, P->chname[c])) < 0) {
      fail(err, errlen, "%s:1: no column '%s' (channel)", path, P->chname[c]);
      goto out;
    }
  }
  if ((qcol[0] = col_of(hdr, ncol, "t")) < 0) {
    fail(err, errlen, "%s:1: no column 't'", path);
    goto out;
  }
  for (int i = 0; i < 2 * nq; i++) {
    snprintf(name, sizeof name, "%s%s", wmr_coord_name(&P->m0, i % nq), i < nq ? "" : "_dot");
    if ((qcol[1 + i] = col_of(hdr, ncol, name)) < 0) {
      fail(err, errlen, "%s:1: no column '%s' (needed for the initial state)", path, name);
      goto out;
    }
  }
  for (int i = 0; i < nu; i++) {
    snprintf(name, sizeof name, "tau_%d", i + 1);
    if ((qcol[1 + 2 * nq + i] = col_of(hdr, ncol, name)) < 0) {
      fail(err, errlen, "%s:1: no column '%s' (the logged torques)", path, name);
      goto out;
    }
  }
  P->nrows = 0;
  while ((len = getline(&line, &cap, f)) > 0) {
    lineno++;
    if (memchr(line, '\0', (size_t)len)) { /* would end a field early: the rest unread */
      fail(err, errlen, "%s:%d: NUL byte in line (not a text file?)", path, lineno);
      goto out;
    }
    if (line[len - 1] != '\n') {
      fail(err, errlen, "%s:%d: truncated row (no end of line)", path, lineno);
      goto out;
    }
    line[--len] = '\0';
    if (len > 0 && line[len - 1] == '\r') line[--len] = '\0';
    int nf = split_csv(line, fld, MAX_COLS);
    if (nf != ncol) {
      fail(err, errlen, "%s:%d: %d fields, the header has %d (truncated row?)", path, lineno, nf, ncol);
      goto out;
    }
    if (P->nrows == cap_rows) {
      cap_rows = cap_rows ? 2 * cap_rows : 1024;
      P->t = realloc(P->t, sizeof(double) * (size_t)cap_rows);
      P->q = realloc(P->q, sizeof(double) * (size_t)cap_rows * nq);
      P->qd = realloc(P->qd, sizeof(double) * (size_t)cap_rows * nq);
      P->u = realloc(P->u, sizeof(double) * (size_t)cap_rows * (nu ? nu : 1));
      P->obs = realloc(P->obs, sizeof(double) * (size_t)cap_rows * P->nch);
      if (!P->t || !P->q || !P->qd || !P->u || !P->obs) {
        fail(err, errlen, "%s: out of memory", path);
        goto out;
      }
    }
    const int r = P->nrows;
    int need = 1 + 2 * nq + nu + P->nch;
    for (int k = 0; k < need; k++) {
      double v;
      const char *cn = hdr[qcol[k]];
      if (parse_num(fld[qcol[k]], &v) != 0) {
        fail(err, errlen, "%s:%d: column '%s': not a finite number: '%s'", path, lineno, cn, fld[qcol[k]]);
        goto out;
      }
      if (k == 0) P->t[r] = v;
      else if (k <= nq) P->q[(size_t)r * nq + k - 1] = v;
      else if (k <= 2 * nq) P->qd[(size_t)r * nq + k - 1 - nq] = v;
      else if (k <= 2 * nq + nu) P->u[(size_t)r * nu + k - 1 - 2 * nq] = v;
      else P->obs[(size_t)r * P->nch + k - 1 - 2 * nq - nu] = v;
    }
    if (r > 0 && !(P->t[r] > P->t[r - 1])) {
      fail(err, errlen, "%s:%d: column 't': %.17g does not increase", path, lineno, P->t[r]);
      goto out;
    }
    P->nrows++;
  }
  if (P->nrows < 2) {
    fail(err, errlen, "%s: %s", path, P->nrows ? "only one data row (need at least 2)" : "no data rows");
    goto out;
  }
  P->nsteps = malloc(sizeof(int) * (size_t)P->nrows);
  for (int k = 0; k + 1 < P->nrows; k++) {
    double h = P->t[k + 1] - P->t[k];
    double n = nearbyint(h / dt);
    if (n < 1 || n > INT_MAX || fabs(h - n * dt) > 1e-6 * dt + 1e-12 * fabs(P->t[k + 1])) {
      fail(err, errlen, "%s:%d: column 't': %.17g s after the previous row is not a whole number of steps of dt = %g s",
           path, k + 3, h, dt);
      goto out;
    }
    P->nsteps[k] = (int)n;
  }
  rc = 0;
out:
  free(qcol);
  free(line);
  free(hline);
  fclose(f);
  return rc;
}

/* ------------------------------------------------------------------ the LCM log */

/* Checks the event header at the log's position (and seeks back) so that a cut or corrupt file
   gets its own message: 0 ok (the whole event is in the file), -1 with err. */
static int lcm_check_event(FILE *f, long long pos, long long size, long long nev, const char *path, char *err, size_t errlen) {
  unsigned char h[LCM_HDR];
  size_t got = fread(h, 1, LCM_HDR, f);
  if (fseeko(f, (off_t)pos, SEEK_SET) != 0) return fail(err, errlen, "%s: cannot seek to byte %lld: %s", path, pos, strerror(errno));
  if (got >= 4 && be32(h) != LCM_MAGIC) {
    if (pos == 0) return fail(err, errlen, "%s: not an LCM log (no event marker at byte 0)", path);
    return fail(err, errlen, "%s: corrupt LCM log: no event marker at byte %lld (after event %lld)", path, pos, nev - 1);
  }
  if (got < LCM_HDR)
    return fail(err, errlen, "%s: truncated LCM log: event %lld at byte %lld is cut short in its header (%zu of %d bytes)", path, nev,
                pos, got, LCM_HDR);
  int32_t clen = (int32_t)be32(h + 20), dlen = (int32_t)be32(h + 24);
  if (clen <= 0 || clen >= 1000 || dlen < 0)
    return fail(err, errlen, "%s: corrupt LCM log: event %lld at byte %lld: channel length %d, data length %d", path, nev, pos,
                (int)clen, (int)dlen);
  long long need = LCM_HDR + (long long)clen + dlen;
  if (pos + need > size)
    return fail(err, errlen, "%s: truncated LCM log: event %lld at byte %lld is cut short (%lld of %lld bytes)", path, nev, pos,
                size - pos, need);
  /* liblcm (1.3) also wants a marker (or the end) right after the event, and says so on stderr */
  if (pos + need + 4 <= size) {
    unsigned char m[4];
    int ok = fseeko(f, (off_t)(pos + need), SEEK_SET) == 0 && fread(m, 1, 4, f) == 4 && be32(m) == LCM_MAGIC;
    if (fseeko(f, (off_t)pos, SEEK_SET) != 0) return fail(err, errlen, "%s: cannot seek to byte %lld: %s", path, pos, strerror(errno));
    if (!ok) return fail(err, errlen, "%s: corrupt LCM log: no event marker at byte %lld (after event %lld)", path, pos + need, nev);
  }
  return 0;
}

typedef struct {
  long long step, event;
  double t;
  double q[27], qd[27], tau[3];
} lcm_state;

/* Reads the rig's wmr.state_t messages on channel PREFIX"STATE" of an lcm-logger log into P (the
   channels and the model must be set): one row per plant step (a state repeated with the same step,
   as the rig does before the first command, after a late command and at exit, counts once), the
   torques of row k those of the state of step k + 1 (state_t.tau: held over the step that ended
   there). Needs consecutive steps, plant status ok and t advancing by dt per step. 0 or -1. */
static int read_lcm_log(problem *P, const char *path, const char *prefix, double dt, char *err, size_t errlen) {
  struct stat sb;
  if (stat(path, &sb) != 0) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  if (P->m0.kind != WMR_MODEL_ROBOT || P->nq != 27 || P->nu != 3)
    return fail(err, errlen, "%s: wmr.state_t carries the robot's state; the scenario is not the robot", path);
  const long long size = (long long)sb.st_size;
  if (size == 0) return fail(err, errlen, "%s: empty file (no LCM events)", path);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
  if (!log) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  char chan[256];
  snprintf(chan, sizeof chan, "%sSTATE", prefix);
  enum { MAXCH = 16 };
  char seen[MAXCH][64];
  long long seen_n[MAXCH];
  int nseen = 0, more_ch = 0;
  lcm_state *S = NULL;
  int ns = 0, cap = 0, rc = -1;
  long long nev = 0, ndup = 0;
  for (;;) {
    long long pos = (long long)ftello(log->f);
    if (pos >= size) break;
    if (lcm_check_event(log->f, pos, size, nev, path, err, errlen) != 0) goto out;
    lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
    if (!ev) {
      fail(err, errlen, "%s: corrupt LCM log: event %lld at byte %lld cannot be read", path, nev, pos);
      goto out;
    }
    long long evno = nev++;
    int is_state = strcmp(ev->channel, chan) == 0, k;
    for (k = 0; k < nseen && strcmp(seen[k], ev->channel) != 0; k++) {
    }
    if (k < nseen) seen_n[k]++;
    else if (nseen < MAXCH) snprintf(seen[nseen], sizeof seen[nseen], "%.63s", ev->channel), seen_n[nseen++] = 1;
    else more_ch = 1;
    if (!is_state) {
      lcm_eventlog_free_event(ev);
      continue;
    }
    wmr_state_t msg;
    /* lcm-gen 1.3 may fail after allocating status_name (then only cleanup can free it), and
       takes the string's length field on trust: check that it stays inside the message and ends
       in the NUL it counts, or the name would be read past its end */
    memset(&msg, 0, sizeof msg);
    const int name_at = 8 + (int)(sizeof msg.utime + sizeof msg.t + sizeof msg.step + sizeof msg.cmd_seq + sizeof msg.status);
    const unsigned char *db = ev->data;
    const long long name_len = ev->datalen >= name_at + 4 ? (long long)(int32_t)be32(db + name_at) : -1;
    const int name_ok = name_len >= 1 && name_at + 4 + name_len <= ev->datalen && db[name_at + 4 + name_len - 1] == '\0';
    int used = name_ok ? wmr_state_t_decode(ev->data, 0, ev->datalen, &msg) : -1;
    int dlen = ev->datalen;
    lcm_eventlog_free_event(ev);
    if (used < 0 || used != dlen) {
      wmr_state_t_decode_cleanup(&msg);
      fail(err, errlen, "%s: event %lld at byte %lld on %s: not a wmr.state_t (%s)", path, evno, pos, chan,
           used < 0 ? "decoding failed: another type, or corrupt" : "trailing bytes");
      goto out;
    }
    lcm_state cur;
    cur.step = msg.step, cur.event = evno, cur.t = msg.t;
    memcpy(cur.q, msg.q, sizeof cur.q);
    memcpy(cur.qd, msg.qd, sizeof cur.qd);
    memcpy(cur.tau, msg.tau, sizeof cur.tau);
    /* the CSV reader refuses non-finite numbers; a state message is the same log in another
       format (a NaN tau or delta once surfaced as a plant failure at the initial guess) */
    const char *badf = NULL;
    int badi = 0;
    double badv = 0;
    if (!isfinite(msg.t)) badf = "t", badv = msg.t;
    for (int i = 0; !badf && i < 27; i++)
      if (!isfinite(msg.q[i])) badf = "q", badi = i, badv = msg.q[i];
    for (int i = 0; !badf && i < 27; i++)
      if (!isfinite(msg.qd[i])) badf = "qd", badi = i, badv = msg.qd[i];
    for (int i = 0; !badf && i < 3; i++)
      if (!isfinite(msg.tau[i])) badf = "tau", badi = i, badv = msg.tau[i];
    if (badf) {
      char what[96];
      if (badf[0] == 't' && badf[1] == '\0') snprintf(what, sizeof what, "t");
      else if (badf[0] == 't') snprintf(what, sizeof what, "tau[%d] (tau_%d)", badi, badi + 1);
      else snprintf(what, sizeof what, "%s[%d] (%s%s)", badf, badi, wmr_coord_name(&P->m0, badi), badf[1] == 'd' ? "_dot" : "");
      fail(err, errlen, "%s: event %lld: the state of step %lld: field %s is not finite (%g)", path, evno, (long long)msg.step, what, badv);
      wmr_state_t_decode_cleanup(&msg);
      goto out;
    }
    int status = msg.status;
    char sname[64];
    snprintf(sname, sizeof sname, "%s", msg.status_name ? msg.status_name : "?");
    wmr_state_t_decode_cleanup(&msg);
    if (status != 0) {
      fail(err, errlen, "%s: event %lld: the state of step %lld (t = %.6f s) has plant status %d '%s': the run failed there; "
           "a replay needs states of a plant that ran ok", path, evno, cur.step, cur.t, status, sname);
      goto out;
    }
    if (ns > 0 && cur.step == S[ns - 1].step) { /* the same step published again */
      const lcm_state *p = &S[ns - 1];
      if (memcmp(p->q, cur.q, sizeof cur.q) != 0 || memcmp(p->qd, cur.qd, sizeof cur.qd) != 0 || p->t != cur.t) {
        fail(err, errlen, "%s: event %lld: step %lld published again with a different state (first at event %lld)", path, evno,
             cur.step, p->event);
        goto out;
      }
      ndup++;
      continue;
    }
    if (ns > 0 && cur.step < S[ns - 1].step) {
      fail(err, errlen, "%s: event %lld: state step %lld after step %lld (event %lld): steps go backwards (two runs in one log?)",
           path, evno, cur.step, S[ns - 1].step, S[ns - 1].event);
      goto out;
    }
    if (ns == cap) {
      cap = cap ? 2 * cap : 4096;
      lcm_state *n = realloc(S, sizeof *S * (size_t)cap);
      if (!n) {
        fail(err, errlen, "%s: out of memory", path);
        goto out;
      }
      S = n;
    }
    S[ns++] = cur;
  }
  if (ns == 0) {
    char list[900] = "";
    size_t off = 0;
    for (int k = 0; k < nseen && off < sizeof list; k++)
    {
      char esc[300];  /* channel names come from the log: control characters escaped, one line */
      wmr_scn_escape(seen[k], esc, sizeof esc);
      off += (size_t)snprintf(list + off, sizeof list - off, "%s%s (%lld)", k ? ", " : "", esc, seen_n[k]);
    }
    if (more_ch && off < sizeof list) snprintf(list + off, sizeof list - off, ", ...");
    fail(err, errlen, "%s: no state messages on channel '%s' in %lld events (channels: %s)%s", path, chan, nev,
         nseen ? list : "none", nseen ? "; another --prefix?" : "");
    goto out;
  }
  if (ns < 2) {
    fail(err, errlen, "%s: only one state (step %lld) on '%s': need at least 2", path, S[0].step, chan);
    goto out;
  }
  /* consecutive steps: decimated states (the rig in real time with --state-rate < --rate) cannot
     be replayed, a few missing ones are lost messages */
  int ngap = 0, first_gap = -1;
  for (int k = 1; k < ns; k++)
    if (S[k].step != S[k - 1].step + 1) {
      ngap++;
      if (first_gap < 0) first_gap = k;
    }
  if (ngap > 0 && 2 * ngap >= ns - 1) {
    fail(err, errlen, "%s: the states on '%s' are every %lld steps (steps %lld, %lld, ...), not every step: the rig ran in real time "
         "with --state-rate below --rate, and the torques between states are unknown; record in lockstep (--clock lockstep) "
         "or with --state-rate equal to --rate", path, chan, S[first_gap].step - S[first_gap - 1].step, S[first_gap - 1].step,
         S[first_gap].step);
    goto out;
  }
  if (ngap > 0) {
    fail(err, errlen, "%s: event %lld: state step %lld follows step %lld (event %lld): %lld states missing (%d gaps; lost messages?), "
         "a replay needs every step", path, S[first_gap].event, S[first_gap].step, S[first_gap - 1].step, S[first_gap - 1].event,
         S[first_gap].step - S[first_gap - 1].step - 1, ngap);
    goto out;
  }
  for (int k = 1; k < ns; k++) {
    double h = S[k].t - S[k - 1].t;
    if (!(fabs(h - dt) <= 1e-6 * dt + 1e-12 * fabs(S[k].t))) {
      fail(err, errlen, "%s: event %lld: step %lld is %.17g s after step %lld, the scenario's solver.dt is %g s "
           "(the rig's --rate sets dt = 1/rate: --set solver.dt=%g?)", path, S[k].event, S[k].step, h, S[k - 1].step, dt, h);
      goto out;
    }
  }
  const int nq = P->nq, nu = P->nu;
  P->t = malloc(sizeof(double) * (size_t)ns);
  P->q = malloc(sizeof(double) * (size_t)ns * nq);
  P->qd = malloc(sizeof(double) * (size_t)ns * nq);
  P->u = malloc(sizeof(double) * (size_t)ns * nu);
  P->obs = malloc(sizeof(double) * (size_t)ns * P->nch);
  P->nsteps = malloc(sizeof(int) * (size_t)ns);
  if (!P->t || !P->q || !P->qd || !P->u || !P->obs || !P->nsteps) {
    fail(err, errlen, "%s: out of memory", path);
    goto out;
  }
  for (int k = 0; k < ns; k++) {
    P->t[k] = S[k].t;
    memcpy(P->q + (size_t)k * nq, S[k].q, sizeof(double) * nq);
    memcpy(P->qd + (size_t)k * nq, S[k].qd, sizeof(double) * nq);
    /* row k holds the torques of step k -> k + 1, the last row those of the step that ended it */
    memcpy(P->u + (size_t)k * nu, S[k + 1 < ns ? k + 1 : k].tau, sizeof(double) * nu);
    for (int c = 0; c < P->nch; c++) {
      int ix = P->chidx[c];
      P->obs[(size_t)k * P->nch + c] = ix < nq ? S[k].q[ix] : S[k].qd[ix - nq];
    }
    P->nsteps[k] = 1;
  }
  P->nrows = ns;
  P->lcm_events = nev;
  P->lcm_dups = ndup;
  P->lcm_step0 = S[0].step;
  P->lcm_event0 = S[0].event;
  for (int k = 0; k < nseen; k++)
    if (strcmp(seen[k], chan) != 0) P->lcm_other += seen_n[k];
  rc = 0;
out:
  free(S);
  lcm_eventlog_destroy(log);
  return rc;
}

/* ------------------------------------------------------------------ identifiability */

/* Eigen-decomposition of the symmetric n x n matrix a (destroyed) by cyclic Jacobi: eigenvalues in
   w, eigenvectors in the columns of v. */
static void jacobi_eig(int n, double *a, double *w, double *v) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) v[i * n + j] = i == j;
  for (int sweep = 0; sweep < 100; sweep++) {
    double off = 0;
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) off += a[i * n + j] * a[i * n + j];
    if (off == 0) break;
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        if (a[p * n + q] == 0) continue;
        double th = (a[q * n + q] - a[p * n + p]) / (2 * a[p * n + q]);
        double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
        double c = 1 / sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; k++) { /* columns p, q */
          double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; k++) { /* rows p, q */
          double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; k++) {
          double vkp = v[k * n + p], vkq = v[k * n + q];
          v[k * n + p] = c * vkp - s * vkq;
          v[k * n + q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < n; i++) w[i] = a[i * n + i];
}

#define COND_MAX 1e12 /* of the scaled J^T J; beyond it the fit is poorly identified */
#define REL_SE_MAX 1.0 /* standard error / |fitted value| beyond which a parameter is poorly identified */
#define SENS_FLOOR 1e-9 /* RMS output change per residual for a 100 % parameter change, relative to
                           max(1, RMS of the weighted channels): below it, the replay's round-off */

typedef struct {
  int ok;                  /* the Jacobian could be computed (the plant ran at every offset) */
  double sigma2, cond;
  double se[MAX_FIT];      /* NAN when poorly identified */
  double sens[MAX_FIT];    /* RMS change of the weighted channels per residual for a 100 % change */
  int poor[MAX_FIT];
} gn_result;

/* Gauss-Newton covariance at x: J by central differences (step 1e-5 max(|x|, 1e-3 (hi - lo))),
   sigma^2 = cost / (nres - np), cov = sigma^2 (J^T J)^-1 from the eigen-decomposition of the
   column-scaled J^T J. A parameter is poorly identified when
     - its column of J vanishes relative to the largest (1e-24 of the squared norm), or
     - it takes part (|component| > 0.1) in an eigenvector whose eigenvalue is below max / COND_MAX
       (the scaled J^T J is near singular: a combination of parameters is not determined), or
     - its relative standard error exceeds REL_SE_MAX (100 %): the data do not tell the value from
       zero. This catches weak but not collinear columns, which the eigenvalue ratio cannot, or
     - a 100 % change of it (|x| ||J_a||, |x| at least 1e-3 of its range) changes the channels by
       less than SENS_FLOOR max(1, RMS of the weighted channels) per residual (RMS): its effect is
       at the replay's round-off, so sigma^2 and J are noise and a standard error says nothing
       (noise-free logs that do not excite it, where sigma^2 ~ 0 makes any standard error small). */
static void gauss_newton(problem *P, const double *x, double cost, gn_result *g) {
  const int np = P->np;
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  double *J = calloc(nres * np, sizeof(double));
  double *rp = malloc(nres * sizeof(double)), *rm = malloc(nres * sizeof(double));
  double xx[MAX_FIT];
  memset(g, 0, sizeof *g);
  g->ok = J && rp && rm;
  for (int j = 0; g->ok && j < np; j++) {
    double h = 1e-5 * fmax(fabs(x[j]), 1e-3 * (P->hi[j] - P->lo[j]));
    if (!(h > 0)) h = 1e-8;
    int f1, f2;
    memcpy(xx, x, sizeof(double) * np);
    xx[j] = x[j] + h;
    replay(P, xx, rp, &f1);
    xx[j] = x[j] - h;
    replay(P, xx, rm, &f2);
    if (f1 || f2) g->ok = 0;
    for (size_t i = 0; i < nres; i++) J[i * np + j] = (rp[i] - rm[i]) / (2 * h);
  }
  if (g->ok) {
    double A[MAX_FIT * MAX_FIT], V[MAX_FIT * MAX_FIT], w[MAX_FIT], s[MAX_FIT];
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
    jacobi_eig(np, A, w, V);
    double wmax = 0, wmin = INFINITY;
    for (int k = 0; k < np; k++) wmax = fmax(wmax, w[k]), wmin = fmin(wmin, w[k]);
    g->cond = wmin > 0 ? wmax / wmin : INFINITY;
    for (int k = 0; k < np; k++)
      if (!(w[k] > wmax / COND_MAX))
        for (int a = 0; a < np; a++)
          if (fabs(V[a * np + k]) > 0.1) g->poor[a] = 1;
    g->sigma2 = nres > (size_t)np ? cost / (double)(nres - np) : NAN;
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
    for (int a = 0; a < np; a++) {
      if (g->poor[a]) {
        g->se[a] = NAN;
        continue;
      }
      double inv = 0; /* (scaled A)^-1 diagonal over well-conditioned eigenpairs */
      for (int k = 0; k < np; k++) inv += V[a * np + k] * V[a * np + k] / w[k];
      g->se[a] = sqrt(g->sigma2 * inv) / s[a];
      if (!(g->se[a] <= REL_SE_MAX * fabs(x[a]))) g->poor[a] = 1;
    }
  }
  free(J);
  free(rp);
  free(rm);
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
static int whiten(problem *P, const double *x, double xtol, double *rhobeg, double *rhoend, double *cost, double *cond) {
  const int np = P->np;
  const size_t nres = (size_t)(P->nwin - 1) * P->nch;
  double *r0 = malloc(nres * sizeof(double)), *J = malloc(nres * np * sizeof(double)), *r1 = malloc(nres * sizeof(double));
  int rc = -1, f;
  P->xf_on = 0;
  if (!r0 || !J || !r1) goto out;
  *cost = replay(P, x, r0, &f);
  if (f) goto out;
  double xx[MAX_FIT], xs[MAX_FIT];
  for (int j = 0; j < np; j++) {
    xs[j] = fmax(fabs(x[j]), 1e-3 * (P->hi[j] - P->lo[j]));
    if (!(xs[j] > 0)) xs[j] = 1e-6;
    double h = 1e-6 * xs[j];
    if (x[j] + h > P->hi[j]) h = -h;
    memcpy(xx, x, sizeof(double) * np);
    xx[j] = x[j] + h;
    replay(P, xx, r1, &f);
    if (f) goto out;
    for (size_t i = 0; i < nres; i++) J[i * np + j] = (r1[i] - r0[i]) / h;
  }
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
  jacobi_eig(np, A, w, V);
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
  rc = 0;
out:
  free(r0);
  free(J);
  free(r1);
  return rc;
}

/* ------------------------------------------------------------------ the fitted scenario */

/* Copies the scenario's text, replacing the lines that define SECTION.NAME of a fitted parameter
   (in [SECTION] or as a dotted key) and a relative terrain.file (made absolute, since the copy
   lives elsewhere); inserts the parameters not found right after the [SECTION] header, or
   appends the section. */
static int write_fitted(const problem *P, const char *scenario, const char *section, const char *terrain_abs,
                        const double *x, int nsets, char **sets, const char *path) {
  FILE *in = fopen(scenario, "r");
  if (!in) return -1;
  /* built in memory and written whole: a full disk leaves no half scenario behind */
  char *text = NULL;
  size_t tlen = 0;
  FILE *out = open_memstream(&text, &tlen);
  if (!out) {
    fclose(in);
    return -1;
  }
  int done[MAX_FIT] = {0}, header_seen = 0;
  char cur[256] = "";
  char *line = NULL;
  size_t cap = 0;
  ssize_t len;
  fprintf(out, "# %s with the parameters fitted by wmr-fit written in\n", scenario);
  for (int i = 0; i < nsets; i++) fprintf(out, "# (wmr-fit ran with --set %s, not written here)\n", sets[i]);
  while ((len = getline(&line, &cap, in)) > 0) {
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '[' && p[1] != '[') { /* a table header */
      const char *e = strchr(p, ']');
      char nm[256];
      int k = 0;
      for (const char *c = p + 1; e && c < e && k < 255; c++)
        if (*c != ' ' && *c != '\t') nm[k++] = *c;
      nm[k] = '\0';
      snprintf(cur, sizeof cur, "%s", nm);
      fputs(line, out);
      if (len > 0 && line[len - 1] != '\n') fputc('\n', out);
      if (strcmp(cur, section) == 0) header_seen = 1;
      continue;
    }
    /* key = value ? */
    char key[256];
    int k = 0;
    const char *c = p;
    while (*c && *c != '=' && *c != '#' && *c != '"' && *c != '\'' && *c != '\n' && k < 255) {
      if (*c != ' ' && *c != '\t') key[k++] = *c;
      c++;
    }
    key[k] = '\0';
    int replaced = 0;
    if (*c == '=' && k > 0) {
      char full[600];
      if (cur[0]) snprintf(full, sizeof full, "%s.%s", cur, key);
      else snprintf(full, sizeof full, "%s", key);
      for (int j = 0; j < P->np; j++) {
        char want[300];
        snprintf(want, sizeof want, "%s.%s", section, P->pname[j]);
        if (strcmp(full, want) == 0) {
          fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", key, x[j]);
          done[j] = replaced = 1;
        }
      }
      if (!replaced && terrain_abs && strcmp(full, "terrain.file") == 0) {
        fprintf(out, "%s = \"%s\"  # made absolute by wmr-fit\n", key, terrain_abs);
        replaced = 1;
      }
    }
    if (!replaced) {
      fputs(line, out);
      if (len > 0 && line[len - 1] != '\n') fputc('\n', out);
    }
  }
  free(line);
  /* the second pass below reuses line/cap: getline must see a fresh buffer, not the freed one */
  line = NULL;
  cap = 0;
  fclose(in);
  /* Parameters the file did not define: a dotted key at the end would land in the last table and
     a table may not be opened twice, so: append a [SECTION] table when there is none, else a
     second pass inserts them right after its header. */
  int missing = 0;
  for (int j = 0; j < P->np; j++) missing |= !done[j];
  if (missing && !header_seen) {
    fprintf(out, "\n[%s]  # added by wmr-fit\n", section);
    for (int j = 0; j < P->np; j++)
      if (!done[j]) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
  }
  if (fclose(out) != 0) {
    free(text);
    return -1;
  }
  if (!missing || !header_seen) {
    int rc = wmr_write_whole(path, text, tlen);
    free(text);
    return rc;
  }
  /* insert after the [SECTION] header line of the copy */
  FILE *f = fmemopen(text, tlen, "r");
  char *text2 = NULL;
  size_t tlen2 = 0;
  FILE *mem = f ? open_memstream(&text2, &tlen2) : NULL;
  if (!mem) {
    if (f) fclose(f);
    free(text);
    return -1;
  }
  cur[0] = '\0';
  while ((len = getline(&line, &cap, f)) > 0) {
    fputs(line, mem);
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '[' && p[1] != '[') {
      const char *e = strchr(p, ']');
      char nm[256];
      int k = 0;
      for (const char *c = p + 1; e && c < e && k < 255; c++)
        if (*c != ' ' && *c != '\t') nm[k++] = *c;
      nm[k] = '\0';
      if (strcmp(nm, section) == 0)
        for (int j = 0; j < P->np; j++)
          if (!done[j]) fprintf(mem, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
    }
  }
  free(line);
  fclose(f);
  free(text);
  if (fclose(mem) != 0) {
    free(text2);
    return -1;
  }
  int rc = wmr_write_whole(path, text2, tlen2);
  free(text2);
  return rc;
}

/* ------------------------------------------------------------------ main */

static void json_str(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
    else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
    else fputc(*s, f);
  }
  fputc('"', f);
}

static void json_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fprintf(f, "null");
}

int main(int argc, char **argv) {
  const char *scenario = NULL, *logpath = NULL, *lcmpath = NULL, *prefix = NULL, *outdir = "out/fit";
  static char *sets[256], *pspec[MAX_FIT], *cspec[MAX_CH];
  int nsets = 0, npspec = 0, ncspec = 0, algo = 0;
  long maxeval = 400;
  double xtol = 1e-10, window0 = 1.0;
  int whitening = 1, gn_start = 1, verbose = 0;
  unsigned long seed = 1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    int has = i + 1 < argc;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return 0;
    } else if (has && strcmp(a, "--out") == 0) {
      outdir = argv[++i];
    } else if (has && strcmp(a, "--lcm-log") == 0) {
      if (lcmpath) return fprintf(stderr, "wmr-fit: --lcm-log given twice\n"), 2;
      lcmpath = argv[++i];
    } else if (has && strcmp(a, "--prefix") == 0) {
      prefix = argv[++i];
      if (strlen(prefix) > 200) return fprintf(stderr, "wmr-fit: --prefix '%.40s...': longer than 200 characters\n", prefix), 2;
    } else if (has && strcmp(a, "--set") == 0) {
      if (nsets == 256) return fprintf(stderr, "wmr-fit: too many --set options (max 256)\n"), 2;
      sets[nsets++] = argv[++i];
    } else if (has && strcmp(a, "--param") == 0) {
      if (npspec == MAX_FIT) return fprintf(stderr, "wmr-fit: too many --param options (max %d)\n", MAX_FIT), 2;
      pspec[npspec++] = argv[++i];
    } else if (has && strcmp(a, "--channel") == 0) {
      if (ncspec == MAX_CH) return fprintf(stderr, "wmr-fit: too many --channel options (max %d)\n", MAX_CH), 2;
      cspec[ncspec++] = argv[++i];
    } else if (has && strcmp(a, "--algo") == 0) {
      const char *v = argv[++i];
      algo = -1;
      for (int k = 0; k < 3; k++)
        if (strcmp(v, algo_names[k]) == 0) algo = k;
      if (algo < 0) return fprintf(stderr, "wmr-fit: --algo '%s': expected bobyqa, sbplx or isres+bobyqa\n", v), 2;
    } else if (has && (strcmp(a, "--maxeval") == 0 || strcmp(a, "--seed") == 0)) {
      const char *v = argv[++i];
      char *end;
      errno = 0;
      long long n = strtoll(v, &end, 10);
      if (end == v || *end || errno || n < (a[2] == 'm' ? 1 : 0) || n > INT_MAX)
        return fprintf(stderr, "wmr-fit: %s '%s': expected an integer in [%d, %d]\n", a, v, a[2] == 'm', INT_MAX), 2;
      if (a[2] == 'm') maxeval = (long)n;
      else seed = (unsigned long)n;
    } else if (strcmp(a, "--verbose") == 0) {
      verbose = 1;
    } else if (has && strcmp(a, "--window0") == 0) {
      const char *v = argv[++i];
      if (parse_num(v, &window0) != 0 || !(window0 >= 0))
        return fprintf(stderr, "wmr-fit: --window0 '%s': expected a finite number >= 0 (seconds; 0: no continuation)\n", v), 2;
    } else if (has && strcmp(a, "--precondition") == 0) {
      const char *v = argv[++i];
      if (strcmp(v, "gn") == 0) whitening = 1, gn_start = 1;
      else if (strcmp(v, "whiten") == 0) whitening = 1, gn_start = 0;
      else if (strcmp(v, "none") == 0) whitening = 0, gn_start = 0;
      else return fprintf(stderr, "wmr-fit: --precondition '%s': expected gn, whiten or none\n", v), 2;
    } else if (has && strcmp(a, "--xtol") == 0) {
      const char *v = argv[++i];
      if (parse_num(v, &xtol) != 0 || !(xtol > 0))
        return fprintf(stderr, "wmr-fit: --xtol '%s': expected a finite number > 0\n", v), 2;
    } else if (a[0] == '-' || (scenario && (logpath || lcmpath))) {
      fprintf(stderr, "wmr-fit: unexpected argument '%s'\n", a);
      usage();
      return 2;
    } else if (!scenario) {
      scenario = a;
    } else {
      logpath = a;
    }
  }
  if (scenario && logpath && lcmpath) {
    fprintf(stderr, "wmr-fit: give either TRAJECTORY.csv or --lcm-log FILE, not both\n");
    return 2;
  }
  if (!scenario || !(logpath || lcmpath)) {
    usage();
    return 2;
  }
  if (prefix && !lcmpath) return fprintf(stderr, "wmr-fit: --prefix applies to --lcm-log only\n"), 2;
  if (!outdir[0]) return fprintf(stderr, "wmr-fit: option --out: empty directory name\n"), 2;
  if (!prefix) prefix = "WMR_";
  const char *input = lcmpath ? lcmpath : logpath;

  char err[1024] = "";
  static wmr_scn scn;
  static wmr_setup su;
  static problem P;
  if (wmr_scn_load(&scn, scenario, err, sizeof err) != 0) return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  for (int i = 0; i < nsets; i++)
    if (wmr_scn_set(&scn, sets[i], err, sizeof err) != 0) return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  long every = 1;
  char terrain_abs[4096] = "", *terrain_absp = NULL;
  int rc = wmr_setup_from_scenario(&scn, &su, err, sizeof err);
  if (rc == 0 && wmr_scn_int(&scn, "output.every", &every, 0, err, sizeof err) < 0) rc = -1;
  if (rc == 0 && wmr_scn_check_unused(&scn, err, sizeof err) != 0) rc = -1;
  if (rc == 0) { /* a relative terrain.file written in the file: absolute in the fitted copy */
    const wmr_scn_entry *e = wmr_scn_find(&scn, "terrain.file");
    char p[4096];
    if (e && e->line > 0 && e->type == WMR_SCN_STRING && e->str[0] != '/' &&
        wmr_scn_path(&scn, "terrain.file", p, sizeof p, 0, err, sizeof err) == 0 && realpath(p, terrain_abs))
      terrain_absp = terrain_abs;
  }
  if (rc != 0) return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  P.m0 = su.model;
  P.nq = su.model.nq;
  P.nu = su.model.nu;
  const wmr_model *m = &su.model;
  const char *section = m->kind == WMR_MODEL_ROBOT ? "robot" : "wheel";

  /* parameters */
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
      if (P.pidx[k] == idx) return fprintf(stderr, "wmr-fit: --param '%s': parameter '%s' given twice\n", pspec[j], buf), 2;
    snprintf(P.pname[j], sizeof P.pname[j], "%s", buf);
    P.pidx[j] = idx;
    if (parse_num(f[0], &P.lo[j]) || parse_num(f[1], &P.hi[j]) || (nf == 3 && parse_num(f[2], &P.x0[j])))
      return fprintf(stderr, "wmr-fit: --param '%s': bounds and initial value must be finite numbers\n", pspec[j]), 2;
    if (P.lo[j] > P.hi[j]) return fprintf(stderr, "wmr-fit: --param '%s': lower bound %g > upper bound %g\n", pspec[j], P.lo[j], P.hi[j]), 2;
    if (nf < 3) {
      if (idx == WMR_ROBOT_P_K1 || idx == WMR_ROBOT_P_K2) P.x0[j] = ksize;
      else if (idx == WMR_ROBOT_P_C1 || idx == WMR_ROBOT_P_C2) P.x0[j] = 0.05 * ksize;
      else P.x0[j] = m->param[idx];
      if (m->kind != WMR_MODEL_ROBOT) P.x0[j] = m->param[idx];
    }
    if (!(P.x0[j] >= P.lo[j] && P.x0[j] <= P.hi[j]))
      return fprintf(stderr, "wmr-fit: --param '%s': initial value %.17g outside [%g, %g]\n", pspec[j], P.x0[j], P.lo[j], P.hi[j]), 2;
  }
  P.np = npspec;

  /* channels */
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
      if (parse_num(colon + 1, &w) != 0 || !(w > 0))
        return fprintf(stderr, "wmr-fit: --channel '%s': weight must be a finite number > 0\n", cspec[c]), 2;
    }
    int ix = -1;
    for (int i = 0; i < 2 * P.nq && ix < 0; i++) {
      char nm[80];
      snprintf(nm, sizeof nm, "%s%s", wmr_coord_name(m, i % P.nq), i < P.nq ? "" : "_dot");
      if (strcmp(nm, buf) == 0) ix = i;
    }
    if (ix < 0)
      return fprintf(stderr, "wmr-fit: --channel '%s': '%s' is not a coordinate or a rate (NAME or NAME_dot) of the %s\n",
                     cspec[c], buf, section), 2;
    for (int k = 0; k < c; k++)
      if (P.chidx[k] == ix) return fprintf(stderr, "wmr-fit: --channel '%s': channel '%s' given twice\n", cspec[c], buf), 2;
    snprintf(P.chname[c], sizeof P.chname[c], "%s", buf);
    P.chidx[c] = ix;
    P.chw[c] = w;
    P.chsw[c] = sqrt(w);
  }
  P.nch = ncspec;

  if ((lcmpath ? read_lcm_log(&P, lcmpath, prefix, m->dt, err, sizeof err) : read_log(&P, logpath, m->dt, err, sizeof err)) != 0)
    return fprintf(stderr, "wmr-fit: %s\n", err), 2;
  {
    wmr_data d;
    wmr_status st = wmr_data_reset(m, &d, P.q, P.qd);
    char where[600];
    if (lcmpath) snprintf(where, sizeof where, "%s: event %lld: the first state (step %lld)", lcmpath, P.lcm_event0, P.lcm_step0);
    else snprintf(where, sizeof where, "%s:2: the first row", logpath);
    if (st != WMR_OK) /* d is not set then: no residuals to print */
      return fprintf(stderr, "wmr-fit: %s is not a state of the scenario's model: %s\n", where, wmr_status_name(st)), 2;
    if (!(d.residual_holonomic <= RES_TOL) || !(d.residual_velocity <= RES_TOL))
      return fprintf(stderr,
                     "wmr-fit: %s is not a consistent state of the scenario's model (%s; holonomic residual %.3g, velocity residual %.3g, limit %g)\n",
                     where, wmr_status_name(st), d.residual_holonomic, d.residual_velocity, RES_TOL), 2;
  }
  const size_t nres = (size_t)(P.nrows - 1) * P.nch;
  if (nres <= (size_t)P.np)
    return fprintf(stderr, "wmr-fit: %s: %zu residuals for %d parameters: need more rows or channels\n", input, nres, P.np), 2;

  /* the fit */
  double t0 = now_s();
  int fail0;
  P.nwin = P.nrows;
  double cost0 = replay(&P, P.x0, NULL, &fail0);
  if (fail0) {
    fprintf(stderr, "wmr-fit: the plant fails when replaying %s at the initial guess; nothing fitted\n", input);
    return 1;
  }
  /* --maxeval caps the replays of the fit (probes, whitening, Gauss-Newton steps, the local
     method; not the standard errors'), counted from the cost at the guess; ISRES gets as many
     again (global_evals) */
  long long global_evals = 0;
#define BUDGET(P) (maxeval - ((P).nevals - 1 - global_evals))
  double x[MAX_FIT], cost = cost0;
  memcpy(x, P.x0, sizeof x);
  nlopt_result res = NLOPT_SUCCESS, res_global = NLOPT_SUCCESS;
  /* the continuation schedule: windows of the log's first W0, 2 W0, 4 W0, ... seconds, then the
     whole log; each stage starts where the previous one ended */
  static stage_info st[MAX_STAGES];
  int nst = make_schedule(&P, window0, st), first = 0;
  /* the first window: the shortest whose Gauss-Newton metric at the guess is conditioned at most
     START_COND (else the best conditioned); the shorter ones are only probed */
  int probed = -1, probe_ok = 0; /* the last window probed; its whitening is P's transform */
  double prb = 0, pre = 0, pcw = 0, pcond = NAN;
  if (nst > 1 && whitening) {
    double best = INFINITY;
    for (int s = 0; s < nst && BUDGET(P) >= P.np + 1; s++) {
      double cond = INFINITY;
      P.nwin = st[s].rows;
      long long e0 = P.nevals, p0 = P.nplant;
      probe_ok = whiten(&P, x, s + 1 == nst ? xtol : fmax(xtol, STAGE_XTOL), &prb, &pre, &pcw, &cond) == 0;
      if (!probe_ok) cond = INFINITY;
      pcond = cond;
      probed = s;
      st[s].probe_cond = cond, st[s].probe_evals = P.nevals - e0, st[s].steps = P.nplant - p0;
      if (cond < best) best = cond, first = s;
      if (cond <= START_COND) break;
    }
  }
  P.xf_on = 0;
  for (int s = first; s < nst; s++) {
    P.nwin = st[s].rows;
    const int last = s + 1 == nst;
    const double sxtol = last ? xtol : fmax(xtol, STAGE_XTOL);
    long long e0 = P.nevals, p0 = P.nplant;
    if (s == first && algo == 2) { /* the global search on the first window, in the parameters */
      nlopt_srand(seed);
      nlopt_opt g = nlopt_create(NLOPT_GN_ISRES, (unsigned)P.np);
      nlopt_set_lower_bounds(g, P.lo);
      nlopt_set_upper_bounds(g, P.hi);
      nlopt_set_min_objective(g, objective, &P);
      nlopt_set_xtol_rel(g, xtol);
      nlopt_set_maxeval(g, (int)maxeval);
      res_global = nlopt_optimize(g, x, &cost);
      nlopt_destroy(g);
      st[s].global_evals = P.nevals - e0;
      global_evals = st[s].global_evals;
    }
    /* Gauss-Newton warm start: from the whitening at x, the Gauss-Newton point (halved up to
       GN_HALVINGS times until the cost decreases); again while each step at least halves the cost.
       fresh: P's transform is the whitening at x (at first: the probe of this window, if last) */
    int fresh = s == first && probed == s && probe_ok && algo != 2, wh = fresh;
    double rb = prb, re = pre, cw = pcw, cond = pcond;
    for (int it = 0; whitening && it < MAX_GN; it++) {
      if (!fresh) {
        if (BUDGET(P) < P.np + 2) break;
        long long e1 = P.nevals;
        wh = whiten(&P, x, sxtol, &rb, &re, &cw, &cond) == 0;
        st[s].whiten_evals += P.nevals - e1;
        fresh = wh;
      }
      P.xf_on = wh;
      if (!wh || !gn_start) break;
      double yg[MAX_FIT], xg[MAX_FIT], cg = INFINITY, f = 1.0;
      int h;
      for (h = 0; h <= GN_HALVINGS && BUDGET(P) > 0; h++, f *= 0.5) {
        for (int k = 0; k < P.np; k++) yg[k] = f * P.ygn[k];
        double pen = to_params(&P, yg, xg);
        int fl;
        cg = replay(&P, xg, NULL, &fl) + pen;
        st[s].gn_evals++;
        if (!fl && cg < cw) break;
      }
      if (!(cg < cw)) break; /* no decrease along the Gauss-Newton direction: BOBYQA from x */
      memcpy(x, xg, sizeof(double) * P.np);
      cost = cg;
      st[s].gn_steps++;
      if (verbose) fprintf(stderr, "  stage %d GN %d: cost %.6e -> %.6e (f %g, |y| %.3g, rhoend %.3g)\n", s, it, cw, cg, f, rb, re);
      if (!(cg < 0.5 * cw) || f * rb <= 10 * re) {
        /* slow progress, or a step within the tolerance: BOBYQA from here in the same metric,
           its first radius a tenth of the step just taken */
        memcpy(P.xc, x, sizeof(double) * P.np);
        rb = fmax(0.1 * f * rb, 10 * re);
        cw = cg;
        break;
      }
      fresh = 0;
    }
    P.xf_on = 0;
    /* local passes: whitened at x, the local method for at most INNER_CAP evaluations; again
       (whitened anew) from where it stopped while the cap, not the tolerance, ended it */
    for (int pass = 0; pass < MAX_PASSES; pass++) {
      long long e1 = P.nevals;
      double y[MAX_FIT], ylo[MAX_FIT], yhi[MAX_FIT], step[MAX_FIT];
      nlopt_opt o = nlopt_create(algo == 1 ? NLOPT_LN_SBPLX : NLOPT_LN_BOBYQA, (unsigned)P.np);
      if (!fresh) wh = whitening && BUDGET(P) >= P.np + 2 && whiten(&P, x, sxtol, &rb, &re, &cw, &cond) == 0;
      P.xf_on = wh;
      fresh = 0;
      st[s].whiten_evals += P.nevals - e1;
      if (wh) {
        for (int k = 0; k < P.np; k++) { /* the box's image, bounded: x is clamped to the box */
          double l = 0, h = 0;
          for (int i = 0; i < P.np; i++) {
            double t = P.Ti[k * P.np + i], u = t * (P.lo[i] - x[i]), v = t * (P.hi[i] - x[i]);
            l += fmin(u, v), h += fmax(u, v);
          }
          /* BOBYQA wants 2 rhobeg of room each way; beyond the image, x is clamped */
          y[k] = 0, ylo[k] = fmin(l, -2 * rb), yhi[k] = fmax(h, 2 * rb), step[k] = rb;
        }
        nlopt_set_xtol_abs1(o, re);
      } else {
        for (int j = 0; j < P.np; j++) {
          y[j] = x[j], ylo[j] = P.lo[j], yhi[j] = P.hi[j];
          double sc = fmax(fabs(x[j]), 1e-3 * (P.hi[j] - P.lo[j]));
          /* 10 % of the start at the first stage, 1 % later, within the box */
          step[j] = fmin((s == first && pass == 0 ? 0.1 : 0.01) * sc, 0.25 * (P.hi[j] - P.lo[j]));
          if (!(step[j] > 0)) step[j] = 1e-6 * fmax(1.0, fabs(x[j]));
        }
        nlopt_set_xtol_rel(o, sxtol);
      }
      long long left = BUDGET(P), cap = left;
      if (wh && cap > INNER_CAP) cap = INNER_CAP;
      if (cap < 1) { /* the Gauss-Newton steps used the budget up */
        nlopt_destroy(o);
        P.xf_on = 0;
        res = NLOPT_MAXEVAL_REACHED;
        break;
      }
      nlopt_set_lower_bounds(o, ylo);
      nlopt_set_upper_bounds(o, yhi);
      nlopt_set_min_objective(o, objective, &P);
      nlopt_set_maxeval(o, (int)cap);
      nlopt_set_initial_step(o, step);
      long long e2 = P.nevals;
      const double cost_in = wh ? cw : INFINITY;
      res = nlopt_optimize(o, y, &cost);
      st[s].local_evals += P.nevals - e2;
      nlopt_destroy(o);
      to_params(&P, y, x);
      P.xf_on = 0;
      st[s].passes++;
      if (pass == 0) st[s].rhobeg = rb;
      st[s].rhoend = re;
      if (verbose) {
        fprintf(stderr, "  stage %d pass %d: %lld evals, rho %.3g -> %.3g, cost %.6e, %s, x", s, pass, P.nevals - e1, rb, re, cost, result_name(res));
        for (int j = 0; j < P.np; j++) fprintf(stderr, " %.15g", x[j]);
        fprintf(stderr, "\n");
      }
      if (!(res == NLOPT_MAXEVAL_REACHED && cap < left)) break;
      /* a capped run that gained nothing: the cost is at its round-off, the tolerance out of reach
         (SBPLX does not stop by itself there); reported as such, not as the cap */
      if (!(cost < (1 - 1e-6) * cost_in)) {
        res = NLOPT_ROUNDOFF_LIMITED;
        break;
      }
    }
    st[s].evals = P.nevals - e0;
    st[s].done = 1;
    st[s].steps += P.nplant - p0;
    st[s].cost = cost;
    st[s].res = res;
    memcpy(st[s].x, x, sizeof st[s].x);
    if (verbose) {
      fprintf(stderr, "stage %d: %.3f s (%d rows), %lld evals (%lld whiten, %d passes), cost %.6e, %s, x", s, st[s].t_end, st[s].rows, st[s].evals,
              st[s].whiten_evals, st[s].passes, cost, result_name(res));
      for (int j = 0; j < P.np; j++) fprintf(stderr, " %.15g", x[j]);
      fprintf(stderr, "\n");
    }
    if (BUDGET(P) <= 0) { /* the cap: the rest of the schedule is skipped */
      nst = s + 1 < nst ? s + 1 : nst;
      break;
    }
  }
  P.nwin = P.nrows;
  long long nevals = P.nevals;
  int failed;
  double *simv = malloc(sizeof(double) * (nres ? nres : 1)); /* the replay at the optimum */
  if (!simv) return fprintf(stderr, "wmr-fit: out of memory\n"), 1;
  for (size_t i = 0; i < nres; i++) simv[i] = NAN; /* rows after a plant failure */
  cost = replay_sim(&P, x, NULL, simv, &failed); /* the cost at the returned point, recomputed */
  gn_result gn;
  gauss_newton(&P, x, cost, &gn);
  double wall = now_s() - t0;

  /* output */
  int at_bound[MAX_FIT];
  for (int j = 0; j < P.np; j++) {
    double tol = 1e-9 * fmax(1.0, fmax(fabs(P.lo[j]), fabs(P.hi[j])));
    at_bound[j] = x[j] <= P.lo[j] + tol ? -1 : x[j] >= P.hi[j] - tol ? 1 : 0;
  }
  char inputdesc[1200];
  if (lcmpath)
    snprintf(inputdesc, sizeof inputdesc, "%s (LCM log: %lld events, %d states on %sSTATE from step %lld, %lld repeated)", lcmpath,
             P.lcm_events, P.nrows, prefix, P.lcm_step0, P.lcm_dups);
  else
    snprintf(inputdesc, sizeof inputdesc, "%s", logpath);
  printf("wmr-fit: %s against %s: %d rows x %d channels, %d parameters, %s\n", scenario, inputdesc, P.nrows, P.nch, P.np,
         algo_names[algo]);
  printf("  %-14s %14s %20s %10s %10s %6s %12s\n", "name", "initial", "fitted", "lower", "upper", "bound", "std_error");
  for (int j = 0; j < P.np; j++) {
    char se[32];
    if (!gn.ok) snprintf(se, sizeof se, "n/a");
    else if (gn.poor[j]) snprintf(se, sizeof se, "poorly-ident.");
    else snprintf(se, sizeof se, "%.3e", gn.se[j]);
    printf("  %-14s %14.8g %20.15g %10g %10g %6s %12s\n", P.pname[j], P.x0[j], x[j], P.lo[j], P.hi[j],
           at_bound[j] < 0 ? "lower" : at_bound[j] > 0 ? "upper" : "-", se);
  }
  printf("  cost %.6e -> %.6e%s, %lld evaluations (+%lld for the Jacobian), %s%s%s\n", cost0, cost,
         failed ? " (plant failed at the optimum)" : "", nevals, P.nevals - nevals - 1, result_name(res),
         algo == 2 ? ", ISRES: " : "", algo == 2 ? result_name(res_global) : "");
  if (gn.ok)
    printf("  sigma^2 %.3e over %zu residuals, cond(scaled J^T J) %.3e%s\n", gn.sigma2, nres, gn.cond,
           gn.cond > COND_MAX ? " (poorly identified)" : "");
  else
    printf("  standard errors not available: the plant failed at a finite-difference point\n");
  /* the schedule */
  long long sims_total = P.nevals, steps_total = P.nplant;
  double simsec = (double)steps_total * m->dt;
  printf("  schedule: windows from %g s doubling to the whole log, %s %s\n", window0 > 0 ? window0 : P.t[P.nrows - 1] - P.t[0],
         algo_names[algo], !whitening ? "in the parameters" : gn_start ? "whitened, Gauss-Newton start" : "whitened");
  printf("    %-6s %9s %7s %6s %6s %6s %6s %6s %12s %12s  %s\n", "stage", "window_s", "rows", "evals", "probe", "gn", "whiten", "local",
         "plant_steps", "cost", "result / probe condition");
  for (int s = 0; s < nst; s++) {
    if (s < first) {
      if (st[s].probe_evals == 0) continue;
      printf("    %-6s %9.3f %7d %6lld %6lld %6s %6s %6s %12lld %12s  cond %.3e\n", "probe", st[s].t_end, st[s].rows, st[s].probe_evals,
             st[s].probe_evals, "-", "-", "-", st[s].steps, "-", st[s].probe_cond);
      continue;
    }
    if (!st[s].done) continue;
    char nm[16];
    snprintf(nm, sizeof nm, "%d", s - first + 1);
    printf("    %-6s %9.3f %7d %6lld %6lld %6lld %6lld %6lld %12lld %12.4e  %s%s%s", nm, st[s].t_end, st[s].rows,
           st[s].evals + st[s].probe_evals, st[s].probe_evals, st[s].gn_evals, st[s].whiten_evals, st[s].local_evals, st[s].steps,
           st[s].cost, result_name(st[s].res), st[s].global_evals ? ", ISRES " : "",
           st[s].global_evals ? result_name(res_global) : "");
    if (st[s].global_evals) printf(" (%lld evaluations)", st[s].global_evals);
    printf("\n");
  }
  printf("  %lld plant simulations, %lld plant steps (%.1f simulated s, %.1f x the log), wall %.2f s; output in %s/\n",
         sims_total, steps_total, simsec, simsec / (P.t[P.nrows - 1] - P.t[0]), wall, outdir);

  /* exit 3: an output that cannot be created or written (README, "Executables"); the fit is
     printed above, and each file is whole or says what it kept */
  char path[4200];
  if (wmr_mkdir_p(outdir) != 0) {
    fprintf(stderr, "wmr-fit: cannot create output directory '%s': %s\n", outdir, strerror(errno));
    free(simv);
    return 3;
  }
  snprintf(path, sizeof path, "%s/fit.json", outdir);
  char *jtext = NULL;
  size_t jlen = 0;
  FILE *js = open_memstream(&jtext, &jlen);
  if (!js) {
    fprintf(stderr, "wmr-fit: cannot write '%s': %s\n", path, strerror(errno));
    free(simv);
    return 3;
  }
  fprintf(js, "{\n  \"scenario\": ");
  json_str(js, scenario);
  /* the input on one line (the rest of the file does not depend on the input's format) */
  fprintf(js, ",\n  \"input\": {\"format\": \"%s\", \"path\": ", lcmpath ? "lcm" : "csv");
  json_str(js, input);
  if (lcmpath) {
    fprintf(js, ", \"channel\": ");
    char chn[256];
    snprintf(chn, sizeof chn, "%sSTATE", prefix);
    json_str(js, chn);
    fprintf(js, ", \"events\": %lld, \"other_channel_events\": %lld, \"repeated_states\": %lld, \"first_step\": %lld", P.lcm_events,
            P.lcm_other, P.lcm_dups, P.lcm_step0);
  }
  fprintf(js, "},\n");
  fprintf(js, "  \"algorithm\": \"%s\",\n  \"seed\": %lu,\n  \"maxeval\": %ld,\n  \"xtol_rel\": %.17g,\n", algo_names[algo],
          seed, maxeval, xtol);
  fprintf(js, "  \"rows\": %d,\n  \"residuals\": %zu,\n  \"channels\": [", P.nrows, nres);
  for (int c = 0; c < P.nch; c++) fprintf(js, "%s{\"name\": \"%s\", \"weight\": %.17g}", c ? ", " : "", P.chname[c], P.chw[c]);
  fprintf(js, "],\n  \"parameters\": [\n");
  for (int j = 0; j < P.np; j++) {
    fprintf(js, "    {\"name\": \"%s\", \"initial\": %.17g, \"fitted\": %.17g, \"lower\": %.17g, \"upper\": %.17g, ",
            P.pname[j], P.x0[j], x[j], P.lo[j], P.hi[j]);
    fprintf(js, "\"at_bound\": \"%s\", \"std_error\": ", at_bound[j] < 0 ? "lower" : at_bound[j] > 0 ? "upper" : "none");
    json_num(js, gn.ok && !gn.poor[j] ? gn.se[j] : NAN);
    fprintf(js, ", \"sensitivity\": ");
    json_num(js, gn.ok ? gn.sens[j] : NAN);
    fprintf(js, ", \"identified\": %s}%s\n", gn.ok && !gn.poor[j] ? "true" : "false", j + 1 < P.np ? "," : "");
  }
  fprintf(js, "  ],\n  \"initial_cost\": %.17g,\n  \"cost\": %.17g,\n  \"plant_failed_at_optimum\": %s,\n", cost0, cost,
          failed ? "true" : "false");
  fprintf(js, "  \"evaluations\": %lld,\n  \"jacobian_evaluations\": %lld,\n", nevals, P.nevals - nevals - 1);
  fprintf(js, "  \"nlopt_result\": \"%s\",\n", result_name(res));
  fprintf(js, "  \"simulations\": %lld,\n  \"plant_steps\": %lld,\n  \"simulated_seconds\": %.17g,\n", sims_total, steps_total, simsec);
  fprintf(js, "  \"schedule\": {\"window0\": %.17g, \"precondition\": \"%s\", \"start_condition\": %.17g, \"stages\": [\n",
          window0, !whitening ? "none" : gn_start ? "gn" : "whiten", (double)START_COND);
  {
    int firstline = 1;
    for (int s = 0; s < nst; s++) {
      if (s < first && st[s].probe_evals == 0) continue;
      if (s >= first && !st[s].done) continue;
      fprintf(js, "%s    {\"window_s\": %.17g, \"rows\": %d, \"role\": \"%s\", \"probe_condition\": ", firstline ? "" : ",\n", st[s].t_end,
              st[s].rows, s < first ? "probe" : "fit");
      firstline = 0;
      json_num(js, st[s].probe_evals ? st[s].probe_cond : NAN);
      fprintf(js, ", \"evaluations\": %lld, \"probe_evaluations\": %lld", (s < first ? 0 : st[s].evals) + st[s].probe_evals, st[s].probe_evals);
      if (s >= first) {
        fprintf(js, ", \"global_evaluations\": %lld, \"gauss_newton_evaluations\": %lld, \"gauss_newton_steps\": %d, \"whitening_evaluations\": %lld, "
                "\"local_evaluations\": %lld, \"local_runs\": %d, \"cost\": %.17g, \"nlopt_result\": \"%s\", \"x\": [",
                st[s].global_evals, st[s].gn_evals, st[s].gn_steps, st[s].whiten_evals, st[s].local_evals, st[s].passes, st[s].cost,
                result_name(st[s].res));
        for (int j = 0; j < P.np; j++) fprintf(js, "%s%.17g", j ? ", " : "", st[s].x[j]);
        fprintf(js, "]");
      }
      fprintf(js, ", \"plant_steps\": %lld}", st[s].steps);
    }
  }
  fprintf(js, "\n  ]},\n");
  if (algo == 2) fprintf(js, "  \"nlopt_result_global\": \"%s\",\n", result_name(res_global));
  fprintf(js, "  \"sigma2\": ");
  json_num(js, gn.ok ? gn.sigma2 : NAN);
  fprintf(js, ",\n  \"condition\": ");
  json_num(js, gn.ok ? gn.cond : NAN);
  int any_poor = !gn.ok || gn.cond > COND_MAX;
  for (int j = 0; j < P.np; j++) any_poor = any_poor || gn.poor[j];
  fprintf(js, ",\n  \"poorly_identified\": %s\n}\n", any_poor ? "true" : "false");
  if (fclose(js) != 0 || wmr_write_whole(path, jtext, jlen) != 0) {
    const int e = errno;
    free(jtext);
    free(simv);
    errno = e;
    fprintf(stderr, "wmr-fit: error writing '%s': %s; kept nothing of it (written whole or not at all), "
            "fit_channels.csv and scenario_fitted.toml not written; the fit is printed above\n", path, strerror(errno));
    return 3;
  }
  free(jtext);

  /* measured vs fitted channels: row 0 is the log's first state, where the replay starts */
  snprintf(path, sizeof path, "%s/fit_channels.csv", outdir);
  static wmr_out cf;
  if (wmr_out_open(&cf, path, 1) != 0) {
    fprintf(stderr, "wmr-fit: cannot write '%s': %s\n", path, strerror(errno));
    free(simv);
    return 3;
  }
  wmr_out_printf(&cf, "t");
  for (int c = 0; c < P.nch; c++) wmr_out_printf(&cf, ",%s_measured,%s_fitted", P.chname[c], P.chname[c]);
  wmr_out_printf(&cf, "\n");
  int io = wmr_out_row(&cf);
  for (int k = 0; io == 0 && k < P.nrows; k++) {
    wmr_out_printf(&cf, "%.17g", P.t[k]);
    for (int c = 0; c < P.nch; c++) {
      double ob = P.obs[(size_t)k * P.nch + c];
      double v = k == 0 ? ob : simv[(size_t)(k - 1) * P.nch + c];
      wmr_out_printf(&cf, ",%.17g,", ob);
      if (isfinite(v)) wmr_out_printf(&cf, "%.17g", v);
      else wmr_out_printf(&cf, "nan");
    }
    wmr_out_printf(&cf, "\n");
    io = wmr_out_row(&cf);
  }
  free(simv);
  if (wmr_out_close(&cf) != 0) {
    wmr_out_report("wmr-fit", path, &cf, "t");
    fprintf(stderr, "wmr-fit: scenario_fitted.toml not written; fit.json is complete\n");
    return 3;
  }

  snprintf(path, sizeof path, "%s/scenario_fitted.toml", outdir);
  if (write_fitted(&P, scenario, section, terrain_absp, x, nsets, sets, path) != 0)
    return fprintf(stderr, "wmr-fit: error writing '%s': %s; kept nothing of it (written whole or not at all); fit.json and "
                   "fit_channels.csv are complete\n", path, strerror(errno)), 3;
  free(P.t), free(P.q), free(P.qd), free(P.u), free(P.obs), free(P.nsteps);
  wmr_setup_free(&su);
  wmr_scn_free(&scn);
  return 0;
}
