/* The CSV reader (csv.h). */
#include "csv.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

int wmr_csv_open(wmr_csv *c, const char *path) {
  memset(c, 0, sizeof *c);
  c->f = fopen(path, "r");
  return c->f ? 0 : -1;
}

int wmr_csv_next(wmr_csv *c) {
  ssize_t n;
  /* a comment line (the rig's mark of a gap in its logs, trajlog.h) is skipped, but counted in
     lineno, so that messages name the line an editor shows */
  while ((n = getline(&c->line, &c->cap, c->f)) > 0 && c->line[0] == '#') c->lineno++;
  if (n <= 0) return 0;
  size_t len = (size_t)n;
  c->lineno++;
  c->flags = memchr(c->line, '\0', len) ? WMR_CSV_NUL : 0;
  if (c->line[len - 1] != '\n') {
    c->flags |= WMR_CSV_CUT;
  } else {
    c->line[--len] = '\0';
    if (len > 0 && c->line[len - 1] == '\r') c->line[--len] = '\0';
  }
  c->len = len;
  return 1;
}

int wmr_csv_error(const wmr_csv *c) { return c->f && ferror(c->f); }

void wmr_csv_close(wmr_csv *c) {
  if (c->f) fclose(c->f);
  free(c->line);
  c->f = NULL;
  c->line = NULL;
  c->cap = c->len = 0;
}

int wmr_csv_split(char *line, char **f, int max) {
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

int wmr_csv_col(char *const *names, int n, const char *name) {
  for (int i = 0; i < n; i++)
    if (strcmp(names[i], name) == 0) return i;
  return -1;
}

int wmr_csv_dup(char *const *names, int n, int *a, int *b) {
  for (int i = 0; i < n; i++)
    for (int k = i + 1; k < n; k++)
      if (strcmp(names[i], names[k]) == 0) {
        *a = i;
        *b = k;
        return 0;
      }
  return -1;
}

int wmr_csv_num(const char *s, double *v) {
  char *end;
  errno = 0;
  if (!*s) return -1;
  const double x = strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !isfinite(x)) return -1;
  *v = x;
  return 0;
}

int wmr_csv_decimal(const char *s, double *v) {
  const char *p = s;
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
  if (nd == 0) return -1;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    const char *x = p;
    while (*p >= '0' && *p <= '9') p++;
    if (p == x) return -1;
  }
  if (*p != '\0') return -1;
  char *e;
  errno = 0;
  const double x = strtod(s, &e);
  if (e != p || !isfinite(x)) return -1;
  *v = x;
  return 0;
}
