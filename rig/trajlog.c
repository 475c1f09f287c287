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

int wmr_cmds_read(const char *path, int nu, double **u, long long *n, char *err, size_t errlen) {
  *u = NULL;
  *n = 0;
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
    return -1;
  }
  char line[4096];
  long long cap = 0, rows = 0, lineno = 1;
  double *buf = NULL;
  if (!fgets(line, sizeof line, f) || strncmp(line, "step,", 5) != 0) {
    snprintf(err, errlen, "%s:1: expected the header 'step,tau_1,...'", path);
    fclose(f);
    return -1;
  }
  while (fgets(line, sizeof line, f)) {
    lineno++;
    if (line[0] == '\n' || line[0] == '\0') continue;
    if (rows == cap) {
      cap = cap ? 2 * cap : 4096;
      double *nb = realloc(buf, (size_t)cap * (size_t)nu * sizeof *buf);
      if (!nb) {
        snprintf(err, errlen, "%s:%lld: out of memory", path, lineno);
        goto fail;
      }
      buf = nb;
    }
    char *p = line, *e;
    errno = 0;
    long long k = strtoll(p, &e, 10);
    if (e == p || errno || k != rows) {
      snprintf(err, errlen, "%s:%lld: field 'step': expected %lld", path, lineno, rows);
      goto fail;
    }
    p = e;
    for (int i = 0; i < nu; i++) {
      if (*p != ',') {
        snprintf(err, errlen, "%s:%lld: field 'tau_%d' missing", path, lineno, i + 1);
        goto fail;
      }
      p++;
      double v = strtod(p, &e);
      if (e == p || !isfinite(v)) {
        snprintf(err, errlen, "%s:%lld: field 'tau_%d' is not a finite number", path, lineno, i + 1);
        goto fail;
      }
      buf[rows * nu + i] = v;
      p = e;
    }
    if (*p != '\n' && *p != '\0' && *p != '\r') {
      snprintf(err, errlen, "%s:%lld: trailing characters after tau_%d", path, lineno, nu);
      goto fail;
    }
    rows++;
  }
  if (ferror(f)) {
    snprintf(err, errlen, "%s: read error", path);
    goto fail;
  }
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
  free(buf);
  fclose(f);
  return -1;
}

int wmr_mkdir_p(const char *path) {
  char buf[4096];
  size_t n = strlen(path);
  if (n == 0 || n >= sizeof buf) return -1;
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
