#include "trajlog.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void wmr_traj_header(FILE *f, const wmr_model *m) {
  fprintf(f, "t");
  for (int i = 0; i < m->nq; i++) fprintf(f, ",%s", wmr_coord_name(m, i));
  for (int i = 0; i < m->nq; i++) fprintf(f, ",%s_dot", wmr_coord_name(m, i));
  for (int k = 0; k < m->ncontact; k++) {
    const char *sfx = "";
    char b[16];
    if (m->ncontact > 1) {
      snprintf(b, sizeof b, "%d", k + 1);
      sfx = b;
    }
    fprintf(f, ",xw%s,yw%s,zw%s,xc%s,yc%s,zc%s,slip_x%s,slip_y%s,slip_z%s", sfx, sfx, sfx, sfx, sfx, sfx, sfx, sfx, sfx);
  }
  fprintf(f, ",ke,pe,energy,work,residual_velocity,residual_holonomic");
  for (int i = 0; i < m->nu; i++) fprintf(f, ",tau_%d", i + 1);
  fprintf(f, "\n");
}

void wmr_traj_row(FILE *f, const wmr_model *m, const wmr_data *d) {
  fprintf(f, "%.17g", d->t);
  for (int i = 0; i < m->nq; i++) fprintf(f, ",%.17g", d->q[i]);
  for (int i = 0; i < m->nq; i++) fprintf(f, ",%.17g", d->qd[i]);
  for (int k = 0; k < m->ncontact; k++) {
    for (int i = 0; i < 3; i++) fprintf(f, ",%.17g", d->center[k][i]);
    for (int i = 0; i < 3; i++) fprintf(f, ",%.17g", d->contact[k][i]);
    for (int i = 0; i < 3; i++) fprintf(f, ",%.17g", d->slip[k][i]);
  }
  fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", d->ke, d->pe, d->energy, d->work, d->residual_velocity,
          d->residual_holonomic);
  for (int i = 0; i < m->nu; i++) fprintf(f, ",%.17g", d->u[i]);
  fprintf(f, "\n");
}

void wmr_cmds_header(FILE *f, int nu) {
  fprintf(f, "step");
  for (int i = 0; i < nu; i++) fprintf(f, ",tau_%d", i + 1);
  fprintf(f, "\n");
}

void wmr_cmds_row(FILE *f, long long step, int nu, const double *u) {
  fprintf(f, "%lld", step);
  for (int i = 0; i < nu; i++) fprintf(f, ",%.17g", u[i]);
  fprintf(f, "\n");
}

/* A number as %.17g writes it: [-]digits[.digits][e[+-]digits], or [-]digits.digits...; nothing
   else (no spaces, '+', hex, inf/nan), so that a hand-edited or damaged file fails loudly instead
   of being read as something strtod happens to accept. Returns the end of the number or NULL. */
static const char *strict_number(const char *p, double *v) {
  const char *s = p;
  if (*p == '-') p++;
  const char *d = p;
  while (*p >= '0' && *p <= '9') p++;
  int nd = (int)(p - d);
  if (*p == '.') {
    p++;
    const char *f = p;
    while (*p >= '0' && *p <= '9') p++;
    nd += (int)(p - f);
  }
  if (nd == 0) return NULL;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    const char *x = p;
    while (*p >= '0' && *p <= '9') p++;
    if (p == x) return NULL;
  }
  char *e;
  errno = 0;
  *v = strtod(s, &e);
  if (e != p || !isfinite(*v)) return NULL;
  return p;
}

int wmr_cmds_read(const char *path, int nu, double **u, long long *n, char *err, size_t errlen) {
  *u = NULL;
  *n = 0;
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
    return -1;
  }
  char *line = NULL;
  size_t lcap = 0;
  ssize_t len;
  long long cap = 0, rows = 0, lineno = 0;
  double *buf = NULL;
  char want[512];
  size_t wl = (size_t)snprintf(want, sizeof want, "step");
  for (int i = 0; i < nu && wl < sizeof want; i++) wl += (size_t)snprintf(want + wl, sizeof want - wl, ",tau_%d", i + 1);
  while ((len = getline(&line, &lcap, f)) > 0) {
    lineno++;
    /* a NUL would end every string function's view of the line early: the rest unread */
    if (memchr(line, '\0', (size_t)len)) {
      snprintf(err, errlen, "%s:%lld: NUL byte in line (not a text file?)", path, lineno);
      goto fail;
    }
    if (line[len - 1] != '\n') {
      snprintf(err, errlen, "%s:%lld: line cut short (no end of line)", path, lineno);
      goto fail;
    }
    line[--len] = '\0';
    if (len > 0 && line[len - 1] == '\r') line[--len] = '\0';
    if (lineno == 1) {
      if (strcmp(line, want) != 0) {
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
        goto fail;
      }
      continue;
    }
    if (rows == cap) {
      cap = cap ? 2 * cap : 4096;
      double *nb = realloc(buf, (size_t)cap * (size_t)(nu ? nu : 1) * sizeof *buf);
      if (!nb) {
        snprintf(err, errlen, "%s:%lld: out of memory", path, lineno);
        goto fail;
      }
      buf = nb;
    }
    if (line[0] == '\0') {
      snprintf(err, errlen, "%s:%lld: empty line (expected step %lld)", path, lineno, rows);
      goto fail;
    }
    const char *p = line;
    long long k = 0;
    int nd = 0;
    while (*p >= '0' && *p <= '9' && nd < 19) k = k * 10 + (*p++ - '0'), nd++;
    if (nd == 0 || (*p >= '0' && *p <= '9') || k != rows) {
      snprintf(err, errlen, "%s:%lld: field 'step': expected %lld", path, lineno, rows);
      goto fail;
    }
    for (int i = 0; i < nu; i++) {
      if (*p != ',') {
        snprintf(err, errlen, "%s:%lld: field 'tau_%d' missing", path, lineno, i + 1);
        goto fail;
      }
      p++;
      double v;
      const char *e = strict_number(p, &v);
      if (!e || (*e != ',' && *e != '\0')) {
        snprintf(err, errlen, "%s:%lld: field 'tau_%d' is not a finite decimal number", path, lineno, i + 1);
        goto fail;
      }
      buf[rows * nu + i] = v;
      p = e;
    }
    if (*p != '\0') {
      if (nu) snprintf(err, errlen, "%s:%lld: trailing characters after tau_%d", path, lineno, nu);
      else snprintf(err, errlen, "%s:%lld: trailing characters after step", path, lineno);
      goto fail;
    }
    rows++;
  }
  if (ferror(f)) {
    snprintf(err, errlen, "%s: read error: %s", path, strerror(errno));
    goto fail;
  }
  if (lineno == 0) {
    snprintf(err, errlen, "%s:1: expected the header '%s' (empty file)", path, want);
    goto fail;
  }
  free(line);
  fclose(f);
  if (rows == 0) {
    free(buf);
    snprintf(err, errlen, "%s: no command rows", path);
    return -1;
  }
  *u = buf;
  *n = rows;
  return 0;
fail:
  free(line);
  free(buf);
  fclose(f);
  return -1;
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

int wmr_fclose_checked(FILE *f) {
  int werr = ferror(f);
  return (fclose(f) != 0 || werr) ? -1 : 0;
}
