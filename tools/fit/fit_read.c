/* The logs wmr-fit reads (see fit_read.h): a trajectory CSV and an lcm-logger log of the rig. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "csv.h"
#include "fit_read.h"
#include "scenario.h"
#include "state_msg.h"
#include <lcm/eventlog.h>

int fit_parse_num(const char *s, double *out) { return wmr_csv_num(s, out); }

const char *fit_state_name(const wmr_model *m, int ix, char *buf, size_t n) {
  snprintf(buf, n, "%s%s", wmr_coord_name(m, ix % m->nq), ix < m->nq ? "" : "_dot");
  return buf;
}

int fit_split_csv(char *line, char **f, int max) { return wmr_csv_split(line, f, max); }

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

/* One trajectory CSV being read: its header, the columns of the problem's quantities. */
typedef struct {
  const char *path;
  wmr_csv c;
  char *hline;               /* the header row, split into hdr (the rows reuse the reader's line) */
  char *hdr[MAX_COLS + 1];
  int ncol, cap_rows;
  int *qcol;                 /* t, every coordinate and rate, tau_1..nu, the channels (-1: not logged) */
  char esc[1024];            /* text of the file in a message: control characters escaped, one line */
} csv_reader;

/* The header row: what it is, its columns, the problem's in it. 0, or -1 with the message. */
static int read_header(problem *P, csv_reader *R, char *err, size_t errlen) {
  const char *path = R->path;
  int a, b;
  if (!wmr_csv_next(&R->c)) return fail(err, errlen, "%s: empty file (no header row)", path);
  if (R->c.len >= 4 && be32((const unsigned char *)R->c.line) == LCM_MAGIC)
    return fail(err, errlen, "%s: an LCM log, not a trajectory CSV: give it as --lcm-log %s", path, path);
  if (R->c.flags & WMR_CSV_CUT) return fail(err, errlen, "%s:1: truncated header row (no end of line)", path);
  if (!(R->hline = strdup(R->c.line))) return fail(err, errlen, "%s: out of memory", path);
  R->ncol = wmr_csv_split(R->hline, R->hdr, MAX_COLS);
  if (R->ncol > MAX_COLS) return fail(err, errlen, "%s:1: more than %d columns", path, MAX_COLS);
  /* wmr_csv_col takes the first of two equal names: which one the writer meant is unknowable */
  if (wmr_csv_dup(R->hdr, R->ncol, &a, &b) == 0) {
    wmr_scn_escape(R->hdr[a], R->esc, sizeof R->esc);
    return fail(err, errlen, "%s:1: duplicate column '%s' (columns %d and %d)", path, R->esc, a + 1, b + 1);
  }
  const int nq = P->nq, nu = P->nu;
  if (!(R->qcol = malloc(sizeof(int) * (size_t)(1 + 2 * nq + nu + P->nch)))) return fail(err, errlen, "%s: out of memory", path);
  int *qcol = R->qcol, *ccol = qcol + 1 + 2 * nq + nu;
  char name[80];
  for (int k = 0; k < P->nch; k++)
    if ((ccol[k] = wmr_csv_col(R->hdr, R->ncol, P->chname[k])) < 0)
      return fail(err, errlen, "%s:1: no column '%s' (channel)", path, P->chname[k]);
  if ((qcol[0] = wmr_csv_col(R->hdr, R->ncol, "t")) < 0) return fail(err, errlen, "%s:1: no column 't'", path);
  /* a coordinate or rate the log lacks (a partial log: encoders, an IMU) is NAN: fit.c builds the
     first state from the scenario's instead */
  P->nmissing = 0;
  for (int i = 0; i < 2 * nq; i++) {
    fit_state_name(&P->m0, i, name, sizeof name);
    qcol[1 + i] = wmr_csv_col(R->hdr, R->ncol, name);
    P->logged[i] = qcol[1 + i] >= 0;
    P->nmissing += !P->logged[i];
  }
  for (int i = 0; i < nu; i++) {
    snprintf(name, sizeof name, "tau_%d", i + 1);
    if ((qcol[1 + 2 * nq + i] = wmr_csv_col(R->hdr, R->ncol, name)) < 0)
      return fail(err, errlen, "%s:1: no column '%s' (the logged torques)", path, name);
  }
  return 0;
}

/* Room for one more row. 0, or -1 (out of memory). */
static int grow_rows(problem *P, csv_reader *R, char *err, size_t errlen) {
  if (P->nrows < R->cap_rows) return 0;
  const int nq = P->nq, nu = P->nu;
  R->cap_rows = R->cap_rows ? 2 * R->cap_rows : 1024;
  const size_t cap = (size_t)R->cap_rows;
  P->t = realloc(P->t, sizeof(double) * cap);
  P->q = realloc(P->q, sizeof(double) * cap * nq);
  P->qd = realloc(P->qd, sizeof(double) * cap * nq);
  P->u = realloc(P->u, sizeof(double) * cap * (nu ? nu : 1));
  P->obs = realloc(P->obs, sizeof(double) * cap * P->nch);
  if (!P->t || !P->q || !P->qd || !P->u || !P->obs) return fail(err, errlen, "%s: out of memory", R->path);
  return 0;
}

/* The reader's current line as the problem's next row. 0, or -1 with the message. */
static int read_row(problem *P, csv_reader *R, char *err, size_t errlen) {
  const char *path = R->path;
  const long long lineno = R->c.lineno;
  char *fld[MAX_COLS + 1];
  if (R->c.flags & WMR_CSV_NUL) /* would end a field early: the rest unread */
    return fail(err, errlen, "%s:%lld: NUL byte in line (not a text file?)", path, lineno);
  if (R->c.flags & WMR_CSV_CUT) return fail(err, errlen, "%s:%lld: truncated row (no end of line)", path, lineno);
  int nf = wmr_csv_split(R->c.line, fld, MAX_COLS);
  if (nf != R->ncol) return fail(err, errlen, "%s:%lld: %d fields, the header has %d (truncated row?)", path, lineno, nf, R->ncol);
  if (grow_rows(P, R, err, errlen) != 0) return -1;
  const int r = P->nrows, nq = P->nq, nu = P->nu;
  const int *qcol = R->qcol;
  int need = 1 + 2 * nq + nu + P->nch;
  for (int k = 0; k < need; k++) {
    double v;
    if (qcol[k] < 0) { /* not logged */
      if (k <= nq) P->q[(size_t)r * nq + k - 1] = NAN;
      else P->qd[(size_t)r * nq + k - 1 - nq] = NAN;
      continue;
    }
    const char *cn = R->hdr[qcol[k]];
    if (wmr_csv_num(fld[qcol[k]], &v) != 0) {
      wmr_scn_escape(fld[qcol[k]], R->esc, sizeof R->esc);
      return fail(err, errlen, "%s:%lld: column '%s': not a finite number: '%s'", path, lineno, cn, R->esc);
    }
    if (k == 0) P->t[r] = v;
    else if (k <= nq) P->q[(size_t)r * nq + k - 1] = v;
    else if (k <= 2 * nq) P->qd[(size_t)r * nq + k - 1 - nq] = v;
    else if (k <= 2 * nq + nu) P->u[(size_t)r * nu + k - 1 - 2 * nq] = v;
    else P->obs[(size_t)r * P->nch + k - 1 - 2 * nq - nu] = v;
  }
  if (r > 0 && !(P->t[r] > P->t[r - 1]))
    return fail(err, errlen, "%s:%lld: column 't': %.17g does not increase", path, lineno, P->t[r]);
  P->nrows++;
  return 0;
}

/* At least two rows, each a whole number of steps of dt after the one before (P->nsteps). */
static int row_steps(problem *P, const char *path, double dt, char *err, size_t errlen) {
  if (P->nrows < 2) return fail(err, errlen, "%s: %s", path, P->nrows ? "only one data row (need at least 2)" : "no data rows");
  if (!(P->nsteps = malloc(sizeof(int) * (size_t)P->nrows))) return fail(err, errlen, "%s: out of memory", path);
  for (int k = 0; k + 1 < P->nrows; k++) {
    double h = P->t[k + 1] - P->t[k];
    double n = nearbyint(h / dt);
    if (n < 1 || n > INT_MAX || fabs(h - n * dt) > 1e-6 * dt + 1e-12 * fabs(P->t[k + 1]))
      return fail(err, errlen, "%s:%d: column 't': %.17g s after the previous row is not a whole number of steps of dt = %g s",
                  path, k + 3, h, dt);
    P->nsteps[k] = (int)n;
  }
  return 0;
}

int fit_read_csv(problem *P, const char *path, double dt, char *err, size_t errlen) {
  csv_reader R;
  memset(&R, 0, sizeof R);
  R.path = path;
  if (wmr_csv_open(&R.c, path) != 0) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  int ok = read_header(P, &R, err, errlen) == 0;
  if (ok) P->nrows = 0;
  while (ok && wmr_csv_next(&R.c)) ok = read_row(P, &R, err, errlen) == 0;
  ok = ok && row_steps(P, path, dt, err, errlen) == 0;
  free(R.qcol);
  free(R.hline);
  wmr_csv_close(&R.c);
  return ok ? 0 : -1;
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
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ], tau[WMR_MAX_NU];
} lcm_state;

/* One LCM log being read: the channels seen, the states kept. */
enum { MAXCH = 16 };
typedef struct {
  const char *path;
  char chan[256];          /* PREFIX STATE */
  char seen[MAXCH][64];
  long long seen_n[MAXCH];
  int nseen, more_ch;
  lcm_state *S;
  int ns, cap;
  long long nev, ndup;
} lcm_reader;

static void count_channel(lcm_reader *R, const char *ch) {
  int k;
  for (k = 0; k < R->nseen && strcmp(R->seen[k], ch) != 0; k++) {
  }
  if (k < R->nseen) R->seen_n[k]++;
  else if (R->nseen < MAXCH) snprintf(R->seen[R->nseen], sizeof R->seen[R->nseen], "%.63s", ch), R->seen_n[R->nseen++] = 1;
  else R->more_ch = 1;
}

/* The first non-finite field of a decoded state, as "t", "tau[i] (name)" or "q[i] (name)". */
static int nonfinite_field(const wmr_model *m, const wmr_data *d, char *what, size_t n, double *badv) {
  const char *badf = NULL;
  int badi = 0;
  if (!isfinite(d->t)) badf = "t", *badv = d->t;
  for (int i = 0; !badf && i < m->nq; i++)
    if (!isfinite(d->q[i])) badf = "q", badi = i, *badv = d->q[i];
  for (int i = 0; !badf && i < m->nq; i++)
    if (!isfinite(d->qd[i])) badf = "qd", badi = i, *badv = d->qd[i];
  for (int i = 0; !badf && i < m->nu; i++)
    if (!isfinite(d->u[i])) badf = "tau", badi = i, *badv = d->u[i];
  if (!badf) return 0;
  if (badf[0] == 't' && badf[1] == '\0') snprintf(what, n, "t");
  else if (badf[0] == 't') snprintf(what, n, "tau[%d] (%s)", badi, wmr_input_name(m, badi));
  else snprintf(what, n, "%s[%d] (%s%s)", badf, badi, wmr_coord_name(m, badi), badf[1] == 'd' ? "_dot" : "");
  return 1;
}

/* Event evno (at byte pos) of the state channel into cur: a whole wmr.state_t of the scenario's
   model, finite, of a plant that ran ok. Frees ev. 0, or -1 with the message. */
static int decode_state(const problem *P, lcm_reader *R, lcm_eventlog_event_t *ev, long long evno, long long pos,
                        lcm_state *cur, char *err, size_t errlen) {
  /* lcm-gen 1.3 takes the lengths on trust (the string's, and the arrays', which it mallocs):
     wmr_state_msg_read walks the message first, and decodes only one of the scenario's model with
     all its bytes, of any version of the type (state_msg.h) */
  char why[160] = "";
  const wmr_model *m = &P->m0;
  static wmr_data d; /* static: a wmr_data is a few kB */
  wmr_state_msg_meta meta;
  const int rc = wmr_state_msg_read(m, ev->data, (size_t)ev->datalen, &d, &meta, why, sizeof why);
  lcm_eventlog_free_event(ev);
  if (rc != 0)
    return fail(err, errlen, "%s: event %lld at byte %lld on %s: not a wmr.state_t of the scenario's model (%s)", R->path, evno,
                pos, R->chan, why[0] ? why : "decoding failed: another type, or corrupt");
  cur->step = d.step, cur->event = evno, cur->t = d.t;
  memcpy(cur->q, d.q, sizeof cur->q);
  memcpy(cur->qd, d.qd, sizeof cur->qd);
  memcpy(cur->tau, d.u, sizeof cur->tau);
  /* the CSV reader refuses non-finite numbers; a state message is the same log in another
     format (a NaN tau or delta once surfaced as a plant failure at the initial guess) */
  char what[96];
  double badv = 0;
  if (nonfinite_field(m, &d, what, sizeof what, &badv))
    return fail(err, errlen, "%s: event %lld: the state of step %lld: field %s is not finite (%g)", R->path, evno, (long long)d.step, what, badv);
  if (d.status != 0)
    return fail(err, errlen, "%s: event %lld: the state of step %lld (t = %.6f s) has plant status %d '%s': the run failed there; "
                "a replay needs states of a plant that ran ok", R->path, evno, cur->step, cur->t, d.status, meta.status_name);
  return 0;
}

/* cur after the states so far: the same step again (the same state: counted), a later one (kept). */
static int add_state(const problem *P, lcm_reader *R, const lcm_state *cur, char *err, size_t errlen) {
  const lcm_state *last = R->ns > 0 ? &R->S[R->ns - 1] : NULL;
  if (last && cur->step == last->step) { /* the same step published again */
    const size_t qb = sizeof(double) * (size_t)P->m0.nq;
    if (memcmp(last->q, cur->q, qb) != 0 || memcmp(last->qd, cur->qd, qb) != 0 || last->t != cur->t)
      return fail(err, errlen, "%s: event %lld: step %lld published again with a different state (first at event %lld)", R->path,
                  cur->event, cur->step, last->event);
    R->ndup++;
    return 0;
  }
  if (last && cur->step < last->step)
    return fail(err, errlen, "%s: event %lld: state step %lld after step %lld (event %lld): steps go backwards (two runs in one log?)",
                R->path, cur->event, cur->step, last->step, last->event);
  if (R->ns == R->cap) {
    R->cap = R->cap ? 2 * R->cap : 4096;
    lcm_state *n = realloc(R->S, sizeof *R->S * (size_t)R->cap);
    if (!n) return fail(err, errlen, "%s: out of memory", R->path);
    R->S = n;
  }
  R->S[R->ns++] = *cur;
  return 0;
}

/* Every event: the channels counted, the states of chan kept. 0, or -1 with the message. */
static int read_events(const problem *P, lcm_reader *R, lcm_eventlog_t *log, long long size, char *err, size_t errlen) {
  for (;;) {
    long long pos = (long long)ftello(log->f);
    if (pos >= size) return 0;
    if (lcm_check_event(log->f, pos, size, R->nev, R->path, err, errlen) != 0) return -1;
    lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
    if (!ev) return fail(err, errlen, "%s: corrupt LCM log: event %lld at byte %lld cannot be read", R->path, R->nev, pos);
    long long evno = R->nev++;
    count_channel(R, ev->channel);
    if (strcmp(ev->channel, R->chan) != 0) {
      lcm_eventlog_free_event(ev);
      continue;
    }
    lcm_state cur;
    if (decode_state(P, R, ev, evno, pos, &cur, err, errlen) != 0 || add_state(P, R, &cur, err, errlen) != 0) return -1;
  }
}

/* At least two states, one per step, dt apart. 0, or -1 with the message. */
static int check_states(const lcm_reader *R, double dt, char *err, size_t errlen) {
  const lcm_state *S = R->S;
  const int ns = R->ns;
  if (ns == 0) {
    char list[900] = "";
    size_t off = 0;
    for (int k = 0; k < R->nseen && off < sizeof list; k++) {
      char esc[300]; /* channel names come from the log: control characters escaped, one line */
      wmr_scn_escape(R->seen[k], esc, sizeof esc);
      off += (size_t)snprintf(list + off, sizeof list - off, "%s%s (%lld)", k ? ", " : "", esc, R->seen_n[k]);
    }
    if (R->more_ch && off < sizeof list) snprintf(list + off, sizeof list - off, ", ...");
    return fail(err, errlen, "%s: no state messages on channel '%s' in %lld events (channels: %s)%s", R->path, R->chan, R->nev,
                R->nseen ? list : "none", R->nseen ? "; another --prefix?" : "");
  }
  if (ns < 2) return fail(err, errlen, "%s: only one state (step %lld) on '%s': need at least 2", R->path, S[0].step, R->chan);
  /* consecutive steps: decimated states (the rig in real time with --state-rate < --rate) cannot
     be replayed, a few missing ones are lost messages */
  int ngap = 0, g = -1;
  for (int k = 1; k < ns; k++)
    if (S[k].step != S[k - 1].step + 1) {
      ngap++;
      if (g < 0) g = k;
    }
  if (ngap > 0 && 2 * ngap >= ns - 1)
    return fail(err, errlen, "%s: the states on '%s' are every %lld steps (steps %lld, %lld, ...), not every step: the rig ran in real time "
                "with --state-rate below --rate, and the torques between states are unknown; record in lockstep (--clock lockstep) "
                "or with --state-rate equal to --rate", R->path, R->chan, S[g].step - S[g - 1].step, S[g - 1].step, S[g].step);
  if (ngap > 0)
    return fail(err, errlen, "%s: event %lld: state step %lld follows step %lld (event %lld): %lld states missing (%d gaps; lost messages?), "
                "a replay needs every step", R->path, S[g].event, S[g].step, S[g - 1].step, S[g - 1].event,
                S[g].step - S[g - 1].step - 1, ngap);
  for (int k = 1; k < ns; k++) {
    double h = S[k].t - S[k - 1].t;
    if (!(fabs(h - dt) <= 1e-6 * dt + 1e-12 * fabs(S[k].t)))
      return fail(err, errlen, "%s: event %lld: step %lld is %.17g s after step %lld, the scenario's solver.dt is %g s "
                  "(the rig's --rate sets dt = 1/rate: --set solver.dt=%g?)", R->path, S[k].event, S[k].step, h, S[k - 1].step, dt, h);
  }
  return 0;
}

/* The states as the problem's rows. 0, or -1 (out of memory). */
static int fill_rows(problem *P, const lcm_reader *R, char *err, size_t errlen) {
  const lcm_state *S = R->S;
  const int ns = R->ns, nq = P->nq, nu = P->nu;
  P->t = malloc(sizeof(double) * (size_t)ns);
  P->q = malloc(sizeof(double) * (size_t)ns * nq);
  P->qd = malloc(sizeof(double) * (size_t)ns * nq);
  P->u = malloc(sizeof(double) * (size_t)ns * nu);
  P->obs = malloc(sizeof(double) * (size_t)ns * P->nch);
  P->nsteps = malloc(sizeof(int) * (size_t)ns);
  if (!P->t || !P->q || !P->qd || !P->u || !P->obs || !P->nsteps) return fail(err, errlen, "%s: out of memory", R->path);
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
  P->lcm_events = R->nev;
  P->nmissing = 0;
  for (int i = 0; i < 2 * P->nq; i++) P->logged[i] = 1;
  P->lcm_dups = R->ndup;
  P->lcm_step0 = S[0].step;
  P->lcm_event0 = S[0].event;
  for (int k = 0; k < R->nseen; k++)
    if (strcmp(R->seen[k], R->chan) != 0) P->lcm_other += R->seen_n[k];
  return 0;
}

int fit_read_lcm(problem *P, const char *path, const char *prefix, double dt, char *err, size_t errlen) {
  struct stat sb;
  if (stat(path, &sb) != 0) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  if (P->m0.kind != WMR_MODEL_ROBOT || P->nq != P->m0.nq || P->nu != P->m0.nu)
    return fail(err, errlen, "%s: wmr.state_t carries the robot's state; the scenario is not the robot", path);
  const long long size = (long long)sb.st_size;
  if (size == 0) return fail(err, errlen, "%s: empty file (no LCM events)", path);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
  if (!log) return fail(err, errlen, "cannot open '%s': %s", path, strerror(errno));
  static const lcm_reader kFresh;
  lcm_reader R = kFresh;
  R.path = path;
  snprintf(R.chan, sizeof R.chan, "%sSTATE", prefix);
  const int ok = read_events(P, &R, log, size, err, errlen) == 0 && check_states(&R, dt, err, errlen) == 0 &&
                 fill_rows(P, &R, err, errlen) == 0;
  free(R.S);
  lcm_eventlog_destroy(log);
  const int rc = ok ? 0 : -1;
  return rc;
}
