/* The scenario's typed getters, the --set overrides (wmr_scn_set: the key, its conflicts with
   the table; scenario.cpp reads the VALUE), wmr_scn_errorf, and the unknown-key check with its
   "did you mean" hints (scenario.h). */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "scenario.h"
#include "scenario_int.h"

static const char *scn_file(const wmr_scn *s) { return s->path ? s->path : "scenario"; }

/* "FILE:LINE" of an entry, or "--set". */
static void entry_loc(const wmr_scn_entry *e, char *buf, size_t len) {
  if (e->line > 0)
    snprintf(buf, len, "%s:%d", e->file, e->line);
  else
    snprintf(buf, len, "--set");
}

/* ---------------------------------------------------------------- overrides */

/* Dotted bare key at *p into out (segments joined by '.'). 0 ok, -1 error (message in msg). The
   key of an override is not TOML text: it names an entry, so it stays a plain dotted name. */
static int parse_set_key(const char **pp, char *out, size_t outlen, char *msg, size_t msglen) {
  const char *p = *pp;
  size_t k = 0;
  for (;;) {
    while (scn_is_ws(*p)) p++;
    if (!scn_is_bare((unsigned char)*p)) {
      char ex[64];
      scn_excerpt(p, ex, sizeof ex);
      if (*p == '"' || *p == '\'')
        snprintf(msg, msglen, "quoted keys are not supported (use bare keys [A-Za-z0-9_-])");
      else if (k == 0)
        snprintf(msg, msglen, "expected a key before '=', found '%s'", ex);
      else
        snprintf(msg, msglen, "expected a key segment after '.', found '%s'", ex);
      return -1;
    }
    if (k > 0) out[k++] = '.';
    while (scn_is_bare((unsigned char)*p)) {
      if (k + 1 >= outlen) {
        snprintf(msg, msglen, "key is too long (at most %zu characters)", outlen - 1);
        return -1;
      }
      out[k++] = *p++;
    }
    out[k] = '\0';
    const char *save = p;
    while (scn_is_ws(*p)) p++;
    if (*p != '.') {
      *pp = save;
      return 0;
    }
    p++;
    if (k + 1 >= outlen) {
      snprintf(msg, msglen, "key is too long (at most %zu characters)", outlen - 1);
      return -1;
    }
  }
}

/* Does `full` lie under the table `prefix` (prefix + '.' + ...)? */
static int under(const char *full, const char *prefix) {
  size_t n = strlen(prefix);
  return strncmp(full, prefix, n) == 0 && full[n] == '.';
}

/* Message if the override `key` conflicts with what exists (toml++ checks the file itself).
   0 ok, -1 conflict (message in buf). */
static int conflict(const wmr_scn *s, const char *key, char *buf, size_t len) {
  for (int i = 0; i < s->n; i++) {
    const wmr_scn_entry *e = &s->e[i];
    if (under(key, e->key)) {
      if (e->line)
        snprintf(buf, len, "'%s' is already a value (line %d), it cannot hold '%s'", e->key, e->line, key);
      else
        snprintf(buf, len, "'%s' is already a value (--set), it cannot hold '%s'", e->key, key);
      return -1;
    }
    if (under(e->key, key)) {
      if (e->line)
        snprintf(buf, len, "'%s' is already a table (it holds '%s', line %d)", key, e->key, e->line);
      else
        snprintf(buf, len, "'%s' is already a table (it holds '%s')", key, e->key);
      return -1;
    }
  }
  for (int i = 0; i < s->ntables; i++) {
    if (strcmp(s->tables[i].name, key) == 0) {
      snprintf(buf, len, "'%s' is already a table (line %d)", key, s->tables[i].line);
      return -1;
    }
  }
  return 0;
}

int wmr_scn_set(wmr_scn *s, const char *assignment, char *err, size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq) {
    scn_seterr(err, errlen, "--set: expected KEY=VALUE, got '%s'", assignment);
    return -1;
  }
  char keytext[WMR_SCN_MAX_KEY + 8];
  size_t kl = (size_t)(eq - assignment);
  if (kl >= sizeof keytext) {
    scn_seterr(err, errlen, "--set: key is too long (at most %d characters)", WMR_SCN_MAX_KEY - 1);
    return -1;
  }
  memcpy(keytext, assignment, kl);
  keytext[kl] = '\0';
  char key[WMR_SCN_MAX_KEY];
  char msg[384];
  const char *kp = keytext;
  if (parse_set_key(&kp, key, sizeof key, msg, sizeof msg) != 0) {
    scn_seterr(err, errlen, "--set: %s in '%s'", msg, assignment);
    return -1;
  }
  while (scn_is_ws(*kp)) kp++;
  if (*kp) {
    char ex[64];
    scn_excerpt(kp, ex, sizeof ex);
    scn_seterr(err, errlen, "--set: invalid key '%s' (unexpected '%s')", keytext, ex);
    return -1;
  }

  const char *vt = eq + 1;
  while (scn_is_ws(*vt)) vt++;
  size_t vl = strlen(vt);
  while (vl > 0 && (scn_is_ws(vt[vl - 1]) || vt[vl - 1] == '\n' || vt[vl - 1] == '\r')) vl--;
  if (vl == 0) {
    scn_seterr(err, errlen, "--set: key '%s': expected a value after '='", key);
    return -1;
  }
  char *vcopy = scn_strndup(s, vt, vl);
  if (!vcopy) {
    scn_seterr(err, errlen, "--set: out of memory");
    return -1;
  }
  scn_value v;
  if (scn_set_value(s, key, vcopy, &v, err, errlen) != 0) return -1;

  wmr_scn_entry *e = scn_find(s, key);
  if (!e) {
    if (conflict(s, key, msg, sizeof msg) != 0) {
      scn_seterr(err, errlen, "--set: key '%s': %s", key, msg);
      return -1;
    }
    if (s->n >= WMR_SCN_MAX_ENTRIES) {
      scn_seterr(err, errlen, "--set: too many keys (at most %d)", WMR_SCN_MAX_ENTRIES);
      return -1;
    }
    e = &s->e[s->n];
    memset(e, 0, sizeof *e);
    e->key = scn_strndup(s, key, strlen(key));
    if (!e->key) {
      scn_seterr(err, errlen, "--set: out of memory");
      return -1;
    }
    s->n++;
  }
  e->file = "--set";
  e->line = 0;
  e->last_line = 0;
  e->in_inline = 0;
  e->used = 0;
  scn_store(e, &v);
  return 0;
}

/* ---------------------------------------------------------------- getters */

static void remember(wmr_scn *s, const char *key) {
  for (int i = 0; i < s->nasked; i++)
    if (strcmp(s->asked[i], key) == 0) return;
  if (s->nasked >= WMR_SCN_MAX_ENTRIES) return;
  const char *k = scn_strndup(s, key, strlen(key));
  if (k) s->asked[s->nasked++] = k;
}

/* The entry (marked used) or NULL with *rc = 1 (absent) or -1 (missing required). */
static wmr_scn_entry *lookup(wmr_scn *s, const char *key, int required, char *err, size_t errlen, int *rc) {
  remember(s, key);
  wmr_scn_entry *e = scn_find(s, key);
  if (e) {
    e->used = 1;
    *rc = 0;
    return e;
  }
  if (required) {
    scn_seterr(err, errlen, "%s: missing key '%s'", scn_file(s), key);
    *rc = -1;
  } else {
    *rc = 1;
  }
  return NULL;
}

static const char *type_desc(const wmr_scn_entry *e) {
  switch (e->type) {
  case WMR_SCN_NUMBER: return "a number";
  case WMR_SCN_STRING: return "a string";
  case WMR_SCN_BOOL: return "a boolean";
  case WMR_SCN_NUMBERS: return "an array of numbers";
  case WMR_SCN_STRINGS: return "an array of strings";
  case WMR_SCN_EMPTY_ARRAY: return "an empty array";
  }
  return "a value";
}

static int vkey_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, va_list ap)
    __attribute__((format(printf, 4, 0)));
static int vkey_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, va_list ap) {
  char loc[WMR_SCN_MAX_KEY + 64];
  char msg[512];
  entry_loc(e, loc, sizeof loc);
  vsnprintf(msg, sizeof msg, fmt, ap);
  scn_seterr(err, errlen, "%s: key '%s': %s", loc, e->key, msg);
  return -1;
}

static int key_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int key_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int rc = vkey_error(e, err, errlen, fmt, ap);
  va_end(ap);
  return rc;
}

static int type_error(const wmr_scn_entry *e, const char *want, char *err, size_t errlen) {
  return key_error(e, err, errlen, "expected %s, got %s", want, type_desc(e));
}

int wmr_scn_num(wmr_scn *s, const char *key, double *out, int required, char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBER) return type_error(e, "a number", err, errlen);
  *out = e->num;
  return 0;
}

int wmr_scn_int(wmr_scn *s, const char *key, long *out, int required, char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBER) return type_error(e, "an integer", err, errlen);
  if (e->is_int) {
    if (e->ival < LONG_MIN || e->ival > LONG_MAX)
      return key_error(e, err, errlen, "integer %lld does not fit in a long", e->ival);
    *out = (long)e->ival;
    return 0;
  }
  if (e->num != floor(e->num)) return key_error(e, err, errlen, "expected an integer, got %.17g", e->num);
  if (e->num < (double)LONG_MIN || e->num >= -(double)LONG_MIN)
    return key_error(e, err, errlen, "integer %g does not fit in a long", e->num);
  *out = (long)e->num;
  return 0;
}

int wmr_scn_str(wmr_scn *s, const char *key, const char **out, int required, char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_STRING) return type_error(e, "a string", err, errlen);
  *out = e->str;
  return 0;
}

int wmr_scn_bool(wmr_scn *s, const char *key, int *out, int required, char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_BOOL) return type_error(e, "a boolean (true or false)", err, errlen);
  *out = e->boolean;
  return 0;
}

int wmr_scn_nums(wmr_scn *s, const char *key, double *out, int max, int *n, int required, char *err,
                            size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBERS && e->type != WMR_SCN_EMPTY_ARRAY) return type_error(e, "an array of numbers", err, errlen);
  if (e->count > max) return key_error(e, err, errlen, "expected at most %d numbers, got %d", max, e->count);
  for (int i = 0; i < e->count; i++) out[i] = e->nums[i];
  *n = e->count;
  return 0;
}

int wmr_scn_strs(wmr_scn *s, const char *key, const char **out, int max, int *n, int required, char *err,
                            size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_STRINGS && e->type != WMR_SCN_EMPTY_ARRAY) return type_error(e, "an array of strings", err, errlen);
  if (e->count > max) return key_error(e, err, errlen, "expected at most %d strings, got %d", max, e->count);
  for (int i = 0; i < e->count; i++) out[i] = e->strs[i];
  *n = e->count;
  return 0;
}

int wmr_scn_path(wmr_scn *s, const char *key, char *out, size_t outlen, int required, char *err,
                            size_t errlen) {
  const char *str = NULL;
  int rc = wmr_scn_str(s, key, &str, required, err, errlen);
  if (rc != 0) return rc;
  const wmr_scn_entry *e = scn_find(s, key);
  if (str[0] == '\0') return key_error(e, err, errlen, "empty path");
  int n;
  if (str[0] == '/' || e->line == 0 || strcmp(s->dir, ".") == 0)
    n = snprintf(out, outlen, "%s", str);
  else if (strcmp(s->dir, "/") == 0)
    n = snprintf(out, outlen, "/%s", str);
  else
    n = snprintf(out, outlen, "%s/%s", s->dir, str);
  if (n < 0 || (size_t)n >= outlen)
    return key_error(e, err, errlen, "path '%s' is too long (at most %zu characters)", str, outlen ? outlen - 1 : 0);
  return 0;
}

/* ---------------------------------------------------------------- messages about keys */

int wmr_scn_errorf(const wmr_scn *s, const char *key, char *err, size_t errlen, const char *fmt, ...) {
  const wmr_scn_entry *e = scn_find(s, key);
  va_list ap;
  va_start(ap, fmt);
  if (e) {
    vkey_error(e, err, errlen, fmt, ap);
  } else {
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    scn_seterr(err, errlen, "%s: key '%s': %s", scn_file(s), key, msg);
  }
  va_end(ap);
  return -1;
}

/* Levenshtein distance, capped (returns cap + 1 when larger). */
static int edit_distance(const char *a, const char *b, int cap) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 63 || lb > 63) return cap + 1;
  if ((la > lb ? la - lb : lb - la) > (size_t)cap) return cap + 1;
  int row[64];
  for (size_t j = 0; j <= lb; j++) row[j] = (int)j;
  for (size_t i = 1; i <= la; i++) {
    int diag = row[0];
    row[0] = (int)i;
    for (size_t j = 1; j <= lb; j++) {
      int up = row[j];
      int best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

static const char *last_segment(const char *k) {
  const char *d = strrchr(k, '.');
  return d ? d + 1 : k;
}

int wmr_scn_check_unused(const wmr_scn *s, char *err, size_t errlen) {
  for (int i = 0; i < s->n; i++) {
    const wmr_scn_entry *e = &s->e[i];
    if (e->used) continue;
    char loc[WMR_SCN_MAX_KEY + 64];
    entry_loc(e, loc, sizeof loc);
    /* Hint: a key some getter asked for that is not defined (so the user may have meant it). */
    const char *hint = NULL;
    int best = 3;
    for (int j = 0; j < s->nasked; j++) {
      if (scn_find(s, s->asked[j])) continue;
      int d = edit_distance(e->key, s->asked[j], 2);
      if (d < best) {
        best = d;
        hint = s->asked[j];
      }
    }
    if (!hint) {
      for (int j = 0; j < s->nasked; j++) {
        if (scn_find(s, s->asked[j])) continue;
        if (strcmp(last_segment(s->asked[j]), last_segment(e->key)) == 0) {
          hint = s->asked[j];
          break;
        }
      }
    }
    if (hint)
      scn_seterr(err, errlen, "%s: unknown key '%s' (did you mean '%s'?)", loc, e->key, hint);
    else
      scn_seterr(err, errlen, "%s: unknown key '%s'", loc, e->key);
    return -1;
  }
  return 0;
}
