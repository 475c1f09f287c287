#include "trajlog.h"

#include "csv.h"
#include "fmt.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int wmr_out_open(wmr_out *o, const char *path, int header) {
  memset(o, 0, sizeof *o);
  o->fd = -1;
  o->header = header;
  o->batch = WMR_OUT_BATCH;
  o->cap = 2 * WMR_OUT_BATCH;
  o->buf = malloc(o->cap);
  if (!o->buf) {
    errno = ENOMEM;
    return -1;
  }
  o->fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (o->fd < 0) {
    int e = errno;
    free(o->buf);
    o->buf = NULL;
    errno = e;
    return -1;
  }
  return 0;
}

/* Writes the whole rows in buf; on a failure cuts the file back to the last whole row written. */
int wmr_out_flush(wmr_out *o) {
  if (o->err || !o->buf) return -1;
  size_t off = 0;
  while (off < o->done) {
    ssize_t n = write(o->fd, o->buf + off, o->done - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      o->err = n < 0 ? errno : EIO;
      break;
    }
    off += (size_t)n;
  }
  /* the rows that reached the file whole: up to the last newline within what was written */
  size_t keep = off;
  while (keep > 0 && o->buf[keep - 1] != '\n') keep--;
  /* rows and the last row's key: comment lines ('#', a gap mark) are neither */
  size_t b = SIZE_MAX;
  for (size_t i = 0, start = 0; i < keep; i++)
    if (o->buf[i] == '\n') {
      if (o->buf[start] != '#') o->rows++, b = start;
      start = i + 1;
    }
  if (b != SIZE_MAX) {
    size_t k = 0;
    while (b + k < keep && k + 1 < sizeof o->last && o->buf[b + k] != ',' && o->buf[b + k] != ' ' && o->buf[b + k] != '\n') {
      o->last[k] = o->buf[b + k];
      k++;
    }
    o->last[k] = '\0';
  }
  o->bytes += (long long)keep;
  if (o->err) {
    /* a row cut by the full disk would be read as a shorter, wrong row */
    if (keep < off && ftruncate(o->fd, (off_t)o->bytes) != 0) o->bytes = (long long)-1;
    return -1;
  }
  memmove(o->buf, o->buf + o->done, o->len - o->done);
  o->len -= o->done;
  o->done = 0;
  return 0;
}

/* room for `need` more bytes in the current row; 0, or -1 with the error kept */
static int out_reserve(wmr_out *o, size_t need) {
  if (o->cap - o->len > need) return 0;
  char *nb = realloc(o->buf, 2 * o->cap + need); /* a row longer than the batch */
  if (!nb) {
    o->err = ENOMEM;
    return -1;
  }
  o->buf = nb;
  o->cap = 2 * o->cap + need;
  return 0;
}

void wmr_out_printf(wmr_out *o, const char *fmt, ...) {
  if (o->err || !o->buf) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(o->buf + o->len, o->cap - o->len, fmt, ap);
    va_end(ap);
    if (n < 0) {
      o->err = EINVAL;
      return;
    }
    if ((size_t)n < o->cap - o->len) {
      o->len += (size_t)n;
      return;
    }
    if (out_reserve(o, (size_t)n) != 0) return;
  }
}

void wmr_out_doubles(wmr_out *o, const double *v, int n, int comma) {
  if (o->err || !o->buf || n <= 0 || out_reserve(o, (size_t)n * (WMR_FMT_DOUBLE_MAX + 1)) != 0) return;
  char *p = o->buf + o->len;
  for (int i = 0; i < n; i++) {
    if (comma || i > 0) *p++ = ',';
    p += wmr_fmt_double(p, v[i]);
  }
  o->len = (size_t)(p - o->buf);
}

int wmr_out_row(wmr_out *o) {
  if (o->err || !o->buf) return -1;
  o->done = o->len;
  return o->done >= o->batch ? wmr_out_flush(o) : 0;
}

int wmr_out_close(wmr_out *o) {
  if (!o->buf && o->fd < 0) return o->err ? -1 : 0;
  if (!o->err && o->fd >= 0) {
    wmr_out_flush(o); /* a row never ended is dropped */
  }
  if (o->fd >= 0 && close(o->fd) != 0 && !o->err) o->err = errno;
  o->fd = -1;
  free(o->buf);
  o->buf = NULL;
  return o->err ? -1 : 0;
}

long long wmr_out_data_rows(const wmr_out *o) {
  long long n = o->rows - (o->header ? 1 : 0);
  return n > 0 ? n : 0;
}

void wmr_out_report(const char *prog, const char *path, const wmr_out *o, const char *key) {
  long long n = wmr_out_data_rows(o);
  if (o->bytes < 0)
    fprintf(stderr, "%s: error writing '%s': %s; the last row may be cut (the file could not be truncated)\n", prog, path,
            strerror(o->err));
  else if (n > 0)
    fprintf(stderr, "%s: error writing '%s': %s; kept %lld whole row%s (the last at %s = %s)\n", prog, path, strerror(o->err), n,
            n == 1 ? "" : "s", key, o->last);
  else
    fprintf(stderr, "%s: error writing '%s': %s; kept %s\n", prog, path, strerror(o->err),
            o->rows > 0 ? "the header only, 0 rows" : "nothing (0 rows)");
}

int wmr_write_whole(const char *path, const char *text, size_t len) {
  int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return -1;
  size_t off = 0;
  int e = 0;
  while (off < len && !e) {
    ssize_t n = write(fd, text + off, len - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) e = n < 0 ? errno : EIO;
    else off += (size_t)n;
  }
  const int cut = e ? ftruncate(fd, 0) : 0; /* half a document is worse than none */
  (void)cut;
  if (close(fd) != 0 && !e) e = errno;
  if (e) errno = e;
  return e ? -1 : 0;
}

int wmr_reserve(const char *path, size_t bytes) {
  static const char ph[] = "{\"status\": \"running\"}\n";
  char *text = malloc(bytes > sizeof ph ? bytes : sizeof ph);
  if (!text) return errno = ENOMEM, -1;
  size_t n = bytes > sizeof ph ? bytes : sizeof ph - 1;
  memset(text, ' ', n);
  memcpy(text, ph, sizeof ph - 1);
  text[n - 1] = '\n';
  int rc = wmr_write_whole(path, text, n);
  int e = errno;
  free(text);
  errno = e;
  return rc;
}

int wmr_write_reserved(const char *path, const char *text, size_t len) {
  int fd = open(path, O_WRONLY | O_CREAT | O_CLOEXEC, 0666); /* no O_TRUNC: over the reserved bytes */
  if (fd < 0) return -1;
  size_t off = 0;
  int e = 0;
  while (off < len && !e) {
    ssize_t n = pwrite(fd, text + off, len - off, (off_t)off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) e = n < 0 ? errno : EIO;
    else off += (size_t)n;
  }
  if (!e && ftruncate(fd, (off_t)len) != 0) e = errno;
  if (close(fd) != 0 && !e) e = errno;
  if (e) errno = e;
  return e ? -1 : 0;
}

int wmr_traj_header(wmr_out *o, const wmr_model *m) {
  wmr_out_printf(o, "t");
  for (int i = 0; i < m->nq; i++) wmr_out_printf(o, ",%s", wmr_coord_name(m, i));
  for (int i = 0; i < m->nq; i++) wmr_out_printf(o, ",%s_dot", wmr_coord_name(m, i));
  for (int k = 0; k < m->ncontact; k++) {
    const char *sfx = "";
    char b[16];
    if (m->ncontact > 1) {
      snprintf(b, sizeof b, "%d", k + 1);
      sfx = b;
    }
    wmr_out_printf(o, ",xw%s,yw%s,zw%s,xc%s,yc%s,zc%s,slip_x%s,slip_y%s,slip_z%s", sfx, sfx, sfx, sfx, sfx, sfx, sfx, sfx, sfx);
  }
#define CSV_NAME_(field, unit, in_csv, meaning) \
  if (in_csv) wmr_out_printf(o, "," #field);
  WMR_OBSERVABLES(CSV_NAME_)
#undef CSV_NAME_
  for (int i = 0; i < m->nu; i++) wmr_out_printf(o, ",tau_%d", i + 1);
  wmr_out_printf(o, "\n");
  return wmr_out_row(o);
}

#define CSV_COUNT_(field, unit, in_csv, meaning) +(in_csv)
enum { NOBS_CSV = 0 WMR_OBSERVABLES(CSV_COUNT_) };
#undef CSV_COUNT_

int wmr_traj_width(const wmr_model *m) { return 1 + 2 * m->nq + 9 * m->ncontact + NOBS_CSV + m->nu; }

static double *put(double *v, const double *x, int n) {
  memcpy(v, x, (size_t)n * sizeof *v);
  return v + n;
}

void wmr_traj_pack(const wmr_model *m, const wmr_data *d, double *v) {
  v = put(v, &d->t, 1);
  v = put(v, d->q, m->nq);
  v = put(v, d->qd, m->nq);
  for (int k = 0; k < m->ncontact; k++) {
    v = put(v, d->center[k], 3);
    v = put(v, d->contact[k], 3);
    v = put(v, d->slip[k], 3);
  }
#define CSV_VALUE_(field, unit, in_csv, meaning) \
  if (in_csv) *v++ = d->field;
  WMR_OBSERVABLES(CSV_VALUE_)
#undef CSV_VALUE_
  put(v, d->u, m->nu);
}

int wmr_traj_row_packed(wmr_out *o, const double *v, int n) {
  wmr_out_doubles(o, v, n, 0);
  wmr_out_printf(o, "\n");
  return wmr_out_row(o);
}

int wmr_traj_row(wmr_out *o, const wmr_model *m, const wmr_data *d) {
  double v[WMR_TRAJ_MAX_WIDTH];
  wmr_traj_pack(m, d, v);
  return wmr_traj_row_packed(o, v, wmr_traj_width(m));
}

int wmr_cmds_header(wmr_out *o, int nu) {
  wmr_out_printf(o, "step");
  for (int i = 0; i < nu; i++) wmr_out_printf(o, ",tau_%d", i + 1);
  wmr_out_printf(o, "\n");
  return wmr_out_row(o);
}

int wmr_cmds_row(wmr_out *o, long long step, int nu, const double *u) {
  wmr_out_printf(o, "%lld", step);
  wmr_out_doubles(o, u, nu, 1);
  wmr_out_printf(o, "\n");
  return wmr_out_row(o);
}

/* commands.csv's header line: "step,tau_1,...,tau_nu", or a message naming the mismatch. */
static int cmds_header(const char *path, const char *line, const char *want, int nu, char *err, size_t errlen) {
  if (strcmp(line, want) == 0) return 0;
  int k = 0; /* torque columns of a well-formed header: name the model mismatch */
  const char *p = line;
  if (strncmp(p, "step", 4) == 0) {
    p += 4;
    char col[32];
    while (*p == ',' && (snprintf(col, sizeof col, ",tau_%d", k + 1), strncmp(p, col, strlen(col)) == 0)) {
      p += strlen(col);
      k++;
    }
  }
  if (*p == '\0' && k != nu)
    snprintf(err, errlen, "%s:1: the header has %d torque column%s (tau_1..tau_%d), the scenario's model takes %d", path, k,
             k == 1 ? "" : "s", k, nu);
  else
    snprintf(err, errlen, "%s:1: expected the header '%s'", path, want);
  return -1;
}

/* Data row `rows` (line lineno): its step and nu torques into u. 0, or -1 with the message. */
static int cmds_row(const char *path, long long lineno, char *line, int nu, long long rows, double *u, char *err, size_t errlen) {
  char *fld[WMR_MAX_NU + 2];
  const int maxf = nu + 2 < (int)(sizeof fld / sizeof fld[0]) ? nu + 2 : (int)(sizeof fld / sizeof fld[0]);
  if (line[0] == '\0') return snprintf(err, errlen, "%s:%lld: empty line (expected step %lld)", path, lineno, rows), -1;
  const int nf = wmr_csv_split(line, fld, maxf);
  /* the step: the row's index, in at most 19 digits; what follows them in its field is a
     missing separator, told as the torque field (or the end) it keeps from being read */
  const char *p = fld[0];
  long long k = 0;
  int nd = 0;
  while (*p >= '0' && *p <= '9' && nd < 19) k = k * 10 + (*p++ - '0'), nd++;
  if (nd == 0 || (*p >= '0' && *p <= '9') || k != rows)
    return snprintf(err, errlen, "%s:%lld: field 'step': expected %lld", path, lineno, rows), -1;
  const int junk = *p != '\0';
  for (int i = 0; i < nu; i++) {
    if (junk || i + 1 >= nf) return snprintf(err, errlen, "%s:%lld: field 'tau_%d' missing", path, lineno, i + 1), -1;
    if (wmr_csv_decimal(fld[i + 1], &u[i]) != 0)
      return snprintf(err, errlen, "%s:%lld: field 'tau_%d' is not a finite decimal number", path, lineno, i + 1), -1;
  }
  if (junk || nf > nu + 1) {
    if (nu) snprintf(err, errlen, "%s:%lld: trailing characters after tau_%d", path, lineno, nu);
    else snprintf(err, errlen, "%s:%lld: trailing characters after step", path, lineno);
    return -1;
  }
  return 0;
}

/* Every line after the header into *buf (rows of nu). 0, or -1 with the message. */
static int cmds_rows(wmr_csv *c, const char *path, const char *want, int nu, double **buf, long long *rows, char *err, size_t errlen) {
  long long cap = 0;
  while (wmr_csv_next(c)) {
    const long long lineno = c->lineno;
    if (c->flags & WMR_CSV_NUL) return snprintf(err, errlen, "%s:%lld: NUL byte in line (not a text file?)", path, lineno), -1;
    if (c->flags & WMR_CSV_CUT) return snprintf(err, errlen, "%s:%lld: line cut short (no end of line)", path, lineno), -1;
    if (lineno == 1) {
      if (cmds_header(path, c->line, want, nu, err, errlen) != 0) return -1;
      continue;
    }
    if (*rows == cap) {
      cap = cap ? 2 * cap : 4096;
      double *nb = realloc(*buf, (size_t)cap * (size_t)(nu ? nu : 1) * sizeof **buf);
      if (!nb) return snprintf(err, errlen, "%s:%lld: out of memory", path, lineno), -1;
      *buf = nb;
    }
    if (cmds_row(path, lineno, c->line, nu, *rows, *buf + *rows * nu, err, errlen) != 0) return -1;
    (*rows)++;
  }
  if (wmr_csv_error(c)) return snprintf(err, errlen, "%s: read error: %s", path, strerror(errno)), -1;
  if (c->lineno == 0) return snprintf(err, errlen, "%s:1: expected the header '%s' (empty file)", path, want), -1;
  return 0;
}

int wmr_cmds_read(const char *path, int nu, double **u, long long *n, char *err, size_t errlen) {
  *u = NULL;
  *n = 0;
  if (nu < 0 || nu > WMR_MAX_NU) {
    snprintf(err, errlen, "%s: wmr_cmds_read: %d inputs, at most %d", path, nu, WMR_MAX_NU);
    return -1;
  }
  wmr_csv c;
  if (wmr_csv_open(&c, path) != 0) {
    snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
    return -1;
  }
  char want[512];
  size_t wl = (size_t)snprintf(want, sizeof want, "step");
  for (int i = 0; i < nu && wl < sizeof want; i++) wl += (size_t)snprintf(want + wl, sizeof want - wl, ",tau_%d", i + 1);
  double *buf = NULL;
  long long rows = 0;
  const int rc = cmds_rows(&c, path, want, nu, &buf, &rows, err, errlen);
  wmr_csv_close(&c);
  if (rc == 0 && rows == 0) snprintf(err, errlen, "%s: no command rows", path);
  if (rc != 0 || rows == 0) {
    free(buf);
    return -1;
  }
  *u = buf;
  *n = rows;
  return 0;
}

int wmr_mkdir_p(const char *path) {
  char buf[4096];
  size_t n = strlen(path);
  if (n == 0 || n >= sizeof buf) {
    errno = n ? ENAMETOOLONG : ENOENT; /* the caller's message prints strerror(errno) */
    return -1;
  }
  memcpy(buf, path, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (buf[i] == '/' || buf[i] == '\0') {
      char c = buf[i];
      buf[i] = '\0';
      if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
      buf[i] = c;
    }
  }
  return 0;
}
