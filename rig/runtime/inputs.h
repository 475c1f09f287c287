/* Actuator inputs as functions of time, read from a scenario.
 *
 * Each input NAME (the caller chooses the names, e.g. "tau_1", "tau_2", "tau_3") is described by
 * the optional table [inputs.NAME] in one of two forms:
 *
 *   polynomial   constant = C, slope = S        u(t) = C + S t   (each number, default 0)
 *   table        table_t = [t0, t1, ...]        piecewise-linear through (t_i, v_i), held at v_0
 *                table_v = [v0, v1, ...]        before t_0 and at v_{n-1} after t_{n-1}
 *
 * plus, in either form, the optional key
 *
 *   limit = L    (number > 0) the result is clamped to [-L, L]; default: no limit.
 *
 * The paper's inputs: [inputs.tau_1] constant = -0.35; [inputs.tau_2] constant = -0.5;
 * [inputs.tau_3] slope = -0.001.
 *
 * Rules: a missing [inputs.NAME] (or one with only `limit`) means u = 0. table_t and table_v come
 * together, hold the same number of elements, 1 <= n <= WMR_INPUT_MAX_POINTS; table_t is
 * strictly increasing; successive differences of table_t and of table_v must be finite (so the
 * interpolation cannot overflow). Non-finite numbers are already rejected by the parser. Mixing
 * the polynomial keys (constant, slope) with the table keys (table_t, table_v) is an error.
 * Only these five keys are read; any other key under [inputs.NAME], and any [inputs.OTHER]
 * section, is left to the caller's wmr_scn_check_unused, which reports it as unknown.
 *
 * Evaluation is pure and deterministic (no state, no allocation): O(1) for a polynomial,
 * O(log n) (binary search) for a table, exact at table points (u(t_i) == v_i bit for bit, before
 * clamping) and exactly v_i on a flat segment. Tables are held for t = +-inf; a NaN t gives NaN;
 * a polynomial may overflow to +-inf for huge t (clamped when a limit is set). */
#ifndef WMR_RIG_INPUTS_H
#define WMR_RIG_INPUTS_H

#include <stddef.h>

#include "scenario.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_INPUT_MAX_POINTS 256

enum { WMR_INPUT_POLY = 1, WMR_INPUT_TABLE = 2 };

typedef struct {
  int kind;      /* WMR_INPUT_POLY or WMR_INPUT_TABLE */
  double c0, c1; /* poly: u(t) = c0 + c1 t  (keys: constant, slope) */
  int n;         /* table: n points, t strictly increasing, piecewise-linear, held outside */
  double t[WMR_INPUT_MAX_POINTS], v[WMR_INPUT_MAX_POINTS];
  double limit;  /* > 0: |u| is clamped to limit; 0: no limit (key: limit) */
} wmr_input;

/* u(t) = 0, no limit (what a missing section gives). */
void wmr_input_zero(wmr_input *in);

/* Reads [inputs.NAME] for names[0..n-1] into out[0..n-1] (see above). 0 on success; -1 with a
   one-line message "FILE:LINE: key 'inputs.NAME.k': ..." (or "--set: key ...") on error, in which
   case out[] holds zero inputs or partially read ones. A name must be a non-empty bare key
   [A-Za-z0-9_-]+. */
int wmr_inputs_read(wmr_scn *s, const char *const *names, int n, wmr_input *out, char *err,
                    size_t errlen);

/* u(t) of one input. */
double wmr_input_eval(const wmr_input *in, double t);

/* u[i] = wmr_input_eval(&in[i], t) for i in 0..n-1. */
void wmr_inputs_eval(const wmr_input *in, int n, double t, double *u);

#ifdef __cplusplus
}
#endif
#endif
