#include "inputs.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Getter results: 0 found, 1 absent, -1 error (scenario.h). */
#define TRY(expr)              \
  do {                         \
    if ((expr) < 0) return -1; \
  } while (0)

void wmr_input_zero(wmr_input *in) {
  memset(in, 0, sizeof *in);
  in->kind = WMR_INPUT_POLY;
}

static int bare_key(const char *name) {
  if (!name || !*name) return 0;
  for (const char *p = name; *p; p++)
    if (!((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') ||
          *p == '_' || *p == '-'))
      return 0;
  return 1;
}

/* The keys of one input, "inputs.NAME.k". */
typedef struct {
  char sec[WMR_SCN_MAX_KEY], constant[WMR_SCN_MAX_KEY], slope[WMR_SCN_MAX_KEY],
      table_t[WMR_SCN_MAX_KEY], table_v[WMR_SCN_MAX_KEY], limit[WMR_SCN_MAX_KEY];
} input_keys;

static int make_key(char *out, const char *name, const char *k) {
  int len = snprintf(out, WMR_SCN_MAX_KEY, "inputs.%s%s%s", name, *k ? "." : "", k);
  return len >= 0 && len < WMR_SCN_MAX_KEY;
}

static int read_table(wmr_scn *s, const input_keys *k, wmr_input *in, char *err, size_t errlen) {
  int nt = -1, nv = -1;
  TRY(wmr_scn_nums(s, k->table_t, in->t, WMR_INPUT_MAX_POINTS, &nt, 0, err, errlen));
  TRY(wmr_scn_nums(s, k->table_v, in->v, WMR_INPUT_MAX_POINTS, &nv, 0, err, errlen));
  if (nt < 0) return wmr_scn_errorf(s, k->table_v, err, errlen, "needs '%s' as well", k->table_t);
  if (nv < 0) return wmr_scn_errorf(s, k->table_t, err, errlen, "needs '%s' as well", k->table_v);
  if (nt == 0) return wmr_scn_errorf(s, k->table_t, err, errlen, "must hold at least 1 number");
  if (nv != nt)
    return wmr_scn_errorf(s, k->table_v, err, errlen, "has %d numbers but '%s' has %d", nv,
                          k->table_t, nt);
  for (int i = 0; i < nt; i++) {
    /* The parser rejects inf and nan; kept so the invariants hold whatever the source. */
    if (!isfinite(in->t[i]))
      return wmr_scn_errorf(s, k->table_t, err, errlen, "element %d is not finite", i + 1);
    if (!isfinite(in->v[i]))
      return wmr_scn_errorf(s, k->table_v, err, errlen, "element %d is not finite", i + 1);
  }
  for (int i = 1; i < nt; i++) {
    if (!(in->t[i] > in->t[i - 1]))
      return wmr_scn_errorf(s, k->table_t, err, errlen,
                            "must be strictly increasing: element %d (%g) is not greater than "
                            "element %d (%g)",
                            i + 1, in->t[i], i, in->t[i - 1]);
    if (!isfinite(in->t[i] - in->t[i - 1]))
      return wmr_scn_errorf(s, k->table_t, err, errlen,
                            "the step from element %d to %d overflows", i, i + 1);
    if (!isfinite(in->v[i] - in->v[i - 1]))
      return wmr_scn_errorf(s, k->table_v, err, errlen,
                            "the step from element %d to %d overflows", i, i + 1);
  }
  in->kind = WMR_INPUT_TABLE;
  in->n = nt;
  return 0;
}

static int read_one(wmr_scn *s, const char *name, wmr_input *in, char *err, size_t errlen) {
  input_keys k;
  if (!make_key(k.sec, name, "") || !make_key(k.constant, name, "constant") ||
      !make_key(k.slope, name, "slope") || !make_key(k.table_t, name, "table_t") ||
      !make_key(k.table_v, name, "table_v") || !make_key(k.limit, name, "limit")) {
    if (err && errlen)
      snprintf(err, errlen, "wmr_inputs_read: input name '%.64s...' is too long", name);
    return -1;
  }

  if (wmr_scn_find(s, k.sec))
    return wmr_scn_errorf(s, k.sec, err, errlen,
                          "expected a table [%s] (constant/slope or table_t/table_v)", k.sec);

  double limit = 0;
  int rc = wmr_scn_num(s, k.limit, &limit, 0, err, errlen);
  if (rc < 0) return -1;
  if (rc == 0 && !(limit > 0 && isfinite(limit)))
    return wmr_scn_errorf(s, k.limit, err, errlen, "must be a finite number > 0, got %g", limit);

  const char *poly = wmr_scn_has(s, k.constant) ? k.constant
                     : wmr_scn_has(s, k.slope)  ? k.slope
                                                : NULL;
  const char *table = wmr_scn_has(s, k.table_t) ? k.table_t
                      : wmr_scn_has(s, k.table_v) ? k.table_v
                                                  : NULL;
  if (poly && table)
    return wmr_scn_errorf(s, table, err, errlen,
                          "cannot be combined with '%s': use either constant/slope or "
                          "table_t/table_v",
                          poly);
  if (table) {
    TRY(read_table(s, &k, in, err, errlen));
  } else {
    in->kind = WMR_INPUT_POLY;
    TRY(wmr_scn_num(s, k.constant, &in->c0, 0, err, errlen));
    TRY(wmr_scn_num(s, k.slope, &in->c1, 0, err, errlen));
  }
  in->limit = limit;
  return 0;
}

int wmr_inputs_read(wmr_scn *s, const char *const *names, int n, wmr_input *out, char *err,
                    size_t errlen) {
  if (!s || n < 0 || (n > 0 && (!names || !out))) {
    if (err && errlen) snprintf(err, errlen, "wmr_inputs_read: invalid arguments");
    return -1;
  }
  for (int i = 0; i < n; i++) wmr_input_zero(&out[i]);
  for (int i = 0; i < n; i++) {
    if (!bare_key(names[i])) {
      if (err && errlen)
        snprintf(err, errlen, "wmr_inputs_read: input name %d is not a bare key [A-Za-z0-9_-]+",
                 i + 1);
      return -1;
    }
    for (int j = 0; j < i; j++)
      if (strcmp(names[j], names[i]) == 0) {
        if (err && errlen)
          snprintf(err, errlen, "wmr_inputs_read: input name '%s' given twice", names[i]);
        return -1;
      }
    TRY(read_one(s, names[i], &out[i], err, errlen));
  }
  return 0;
}

double wmr_input_eval(const wmr_input *in, double t) {
  double u;
  if (in->kind == WMR_INPUT_TABLE) {
    const int n = in->n;
    const double *tt = in->t, *v = in->v;
    if (isnan(t)) return t;
    if (t <= tt[0]) {
      u = v[0];
    } else if (t >= tt[n - 1]) {
      u = v[n - 1];
    } else {
      /* tt[lo] <= t < tt[hi]; narrow to adjacent points. */
      int lo = 0, hi = n - 1;
      while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (tt[mid] <= t)
          lo = mid;
        else
          hi = mid;
      }
      /* w in [0, 1): 0 <= t - tt[lo] <= tt[hi] - tt[lo], both finite (checked on reading). */
      double w = (t - tt[lo]) / (tt[hi] - tt[lo]);
      u = v[lo] + w * (v[hi] - v[lo]);
    }
  } else {
    u = in->c0 + in->c1 * t;
  }
  if (in->limit > 0) {
    if (u > in->limit)
      u = in->limit;
    else if (u < -in->limit)
      u = -in->limit;
  }
  return u;
}

void wmr_inputs_eval(const wmr_input *in, int n, double t, double *u) {
  for (int i = 0; i < n; i++) u[i] = wmr_input_eval(&in[i], t);
}
