/* wmr-fit's scenario_fitted.toml (see fit_fitted.h): the scenario's text edited line by line. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_fitted.h"
#include "scenario.h"
#include "trajlog.h"

/* The edits go by the lines the scenario module gives for each key and each [table] header
   (scenario.h): no TOML is scanned here. */

static int refuse(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int refuse(char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return -2;
}

/* The key of e as written on its line: relative to the [table] it is written in. */
static const char *written_key(const wmr_scn *s, const wmr_scn_entry *e) {
  const char *t = wmr_scn_table_at(s, e->line);
  size_t n = strlen(t);
  return n && strncmp(e->key, t, n) == 0 && e->key[n] == '.' ? e->key + n + 1 : e->key;
}

static int under_table(const char *key, const char *table) {
  size_t n = strlen(table);
  return strncmp(key, table, n) == 0 && key[n] == '.';
}

/* What the copy changes: the lines replaced, and where the parameters not found go. */
typedef struct {
  /* the replacements: lines first..last become one line (j: a parameter, -1: terrain.file) */
  struct { int first, last, j; const char *key; } ed[MAX_FIT + 1];
  int ned, done[MAX_FIT];
  /* where the missing parameters go: after line ins (0: a [SECTION] appended), as keys prefix + NAME */
  int missing, ins;
  char prefix[300];
} fitted_edits;

/* The lines of each fitted parameter and of terrain.file (when terrain_abs) in s: 0, or -2 (refused). */
static int find_replacements(const problem *P, const wmr_scn *s, const char *scenario, const char *section,
                             const char *terrain_abs, fitted_edits *E, char *err, size_t errlen) {
  for (int j = 0; j <= P->np; j++) {
    char full[600];
    if (j < P->np && P->pinit[j]) { /* the log's initial state: not the scenario's */
      E->done[j] = 1;
      continue;
    }
    if (j < P->np) snprintf(full, sizeof full, "%s.%s", section, P->pname[j]);
    else if (terrain_abs) snprintf(full, sizeof full, "terrain.file");
    else break;
    const wmr_scn_entry *e = wmr_scn_find(s, full);
    if (!e) continue;
    if (e->in_inline)
      return refuse(err, errlen, "key '%s' (%s:%d) is inside an inline table, which wmr-fit cannot edit: write it as "
                    "a plain key", full, scenario, e->line);
    E->ed[E->ned].first = e->line;
    E->ed[E->ned].last = e->last_line;
    E->ed[E->ned].j = j < P->np ? j : -1;
    E->ed[E->ned].key = written_key(s, e);
    E->ned++;
    if (j < P->np) E->done[j] = 1;
  }
  return 0;
}

/* Where the parameters not found go: after the [SECTION] header, else after the last dotted key
   that defines SECTION, else a [SECTION] appended: 0, or -2 (SECTION an inline table). */
static int find_insertion(const problem *P, const wmr_scn *s, const char *section, fitted_edits *E, char *err,
                          size_t errlen) {
  for (int j = 0; j < P->np; j++) E->missing |= !E->done[j];
  if (E->missing && (E->ins = wmr_scn_table_line(s, section)) == 0) {
    const wmr_scn_entry *last = NULL;
    int inl = 0;
    for (int i = 0; i < s->n; i++) {
      const wmr_scn_entry *e = &s->e[i];
      if (!under_table(e->key, section)) continue;
      const char *scope = wmr_scn_table_at(s, e->line);
      if (e->in_inline) inl = 1;
      else if ((!scope[0] || under_table(section, scope)) && (!last || e->last_line > last->last_line)) last = e;
    }
    if (last) {
      const char *scope = wmr_scn_table_at(s, last->line);
      snprintf(E->prefix, sizeof E->prefix, "%s.", section + (scope[0] ? strlen(scope) + 1 : 0));
      E->ins = last->last_line;
    } else if (inl) {
      return refuse(err, errlen, "[%s] is an inline table, to which wmr-fit cannot add the parameters it does not set",
                    section);
    }
  }
  return 0;
}

/* The edited copy of s's text, with a header naming the scenario and the --set options. */
static void write_copy(FILE *out, const problem *P, const wmr_scn *s, const char *scenario, const char *section,
                       const char *terrain_abs, const double *x, int nsets, char **sets, const fitted_edits *E) {
  fprintf(out, "# %s with the parameters fitted by wmr-fit written in\n", scenario);
  for (int i = 0; i < nsets; i++) fprintf(out, "# (wmr-fit ran with --set %s, not written here)\n", sets[i]);
  const char *p = s->text;
  for (int line = 1; *p; line++) {
    const char *nl = strchr(p, '\n');
    const size_t len = nl ? (size_t)(nl - p) + 1 : strlen(p);
    int k = 0;
    while (k < E->ned && !(E->ed[k].first <= line && line <= E->ed[k].last)) k++;
    if (k == E->ned) {
      fwrite(p, 1, len, out);
      if (!nl) fputc('\n', out);
    } else if (line == E->ed[k].first) {
      if (E->ed[k].j >= 0) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", E->ed[k].key, x[E->ed[k].j]);
      else fprintf(out, "%s = \"%s\"  # made absolute by wmr-fit\n", E->ed[k].key, terrain_abs);
    }
    if (E->missing && line == E->ins)
      for (int j = 0; j < P->np; j++)
        if (!E->done[j]) fprintf(out, "%s%s = %.17g  # fitted by wmr-fit\n", E->prefix, P->pname[j], x[j]);
    p += len;
  }
  if (E->missing && E->ins == 0) {
    fprintf(out, "\n[%s]  # added by wmr-fit\n", section);
    for (int j = 0; j < P->np; j++)
      if (!E->done[j]) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
  }
}

/* The copy v, read back, holds the fitted values (and the absolute terrain file, when s has one):
   0, or -2. */
static int check_copy(const problem *P, const wmr_scn *s, const wmr_scn *v, const char *section,
                      const char *terrain_abs, const double *x, char *err, size_t errlen) {
  for (int j = 0; j <= P->np; j++) {
    char full[600];
    const wmr_scn_entry *e;
    if (j < P->np) {
      if (P->pinit[j]) continue;
      snprintf(full, sizeof full, "%s.%s", section, P->pname[j]);
      e = wmr_scn_find(v, full);
      if (e && e->type == WMR_SCN_NUMBER && e->num == x[j]) continue;
    } else {
      snprintf(full, sizeof full, "terrain.file");
      e = wmr_scn_find(v, full);
      if (!terrain_abs || !wmr_scn_find(s, full) || (e && e->type == WMR_SCN_STRING && strcmp(e->str, terrain_abs) == 0))
        continue;
    }
    return refuse(err, errlen, "the edited scenario would not hold the value of '%s'", full);
  }
  return 0;
}

/* Copies the scenario's text, replacing the lines of SECTION.NAME of each fitted parameter (a key
   of [SECTION] or a dotted key; every line of a multi-line value) and of a relative terrain.file
   (made absolute, since the copy lives elsewhere); adds the parameters not found right after the
   [SECTION] header, else after the dotted keys that define SECTION (TOML opens no [SECTION] after
   them), else in a [SECTION] appended. A key inside an inline table is not edited: refused. The
   result is parsed again and must hold the fitted values before it is written. */
int fit_write_fitted(const problem *P, const char *scenario, const char *section, const char *terrain_abs,
                     const double *x, int nsets, char **sets, const char *path, char *err, size_t errlen) {
  if (err && errlen) err[0] = '\0';
  char perr[512];
  char *text = NULL;
  size_t tlen = 0;
  int rc = -1;
  fitted_edits E;
  memset(&E, 0, sizeof E);
  wmr_scn *s = malloc(sizeof *s), *v = malloc(sizeof *v);
  if (s) wmr_scn_init(s);
  if (v) wmr_scn_init(v);
  if (!s || !v) goto out;
  /* the file as it is now, without the --set overrides: the lines are the file's */
  if (wmr_scn_load(s, scenario, perr, sizeof perr) != 0) {
    rc = refuse(err, errlen, "reading the scenario again: %s", perr);
    goto out;
  }
  if ((rc = find_replacements(P, s, scenario, section, terrain_abs, &E, err, errlen)) != 0 ||
      (rc = find_insertion(P, s, section, &E, err, errlen)) != 0)
    goto out;
  rc = -1;

  /* built in memory and written whole: a full disk leaves no half scenario behind */
  FILE *out = open_memstream(&text, &tlen);
  if (!out) goto out;
  write_copy(out, P, s, scenario, section, terrain_abs, x, nsets, sets, &E);
  if (fclose(out) != 0) goto out;

  /* the copy must read back with the fitted values (and the absolute terrain file) */
  if (wmr_scn_parse(v, path, text, tlen, perr, sizeof perr) != 0) {
    rc = refuse(err, errlen, "the edited scenario would not parse: %s", perr);
    goto out;
  }
  if ((rc = check_copy(P, s, v, section, terrain_abs, x, err, errlen)) != 0) goto out;
  rc = wmr_write_whole(path, text, tlen);
out:
  if (s) wmr_scn_free(s);
  if (v) wmr_scn_free(v);
  free(s);
  free(v);
  free(text);
  return rc;
}
