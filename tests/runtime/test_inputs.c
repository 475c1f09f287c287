/* Check suite for the actuator inputs (rig/runtime/inputs.c): polynomials, tables, limits (this
   file) and the refusals (test_inputs_errors.c), sharing test_inputs.h. */
#include "test_inputs.h"

/* ------------------------------------------------------------ polynomial */

START_TEST(paper_inputs) {
  read_ok("[inputs.tau_1]\nconstant = -0.35\n"
          "[inputs.tau_2]\nconstant = -0.5\n"
          "[inputs.tau_3]\nslope = -0.001\n");
  for (int i = 0; i < 3; i++) {
    ck_assert_int_eq(g_in[i].kind, WMR_INPUT_POLY);
    ck_assert_exact(g_in[i].limit, 0.0);
  }
  ck_assert_exact(g_in[0].c0, -0.35);
  ck_assert_exact(g_in[0].c1, 0.0);
  ck_assert_exact(g_in[2].c0, 0.0);
  ck_assert_exact(g_in[2].c1, -0.001);
  const double ts[] = {0.0, 0.001, 1.0, 2.5, 10.0, 123.456};
  for (size_t j = 0; j < sizeof ts / sizeof ts[0]; j++) {
    double t = ts[j];
    ck_assert_exact(wmr_input_eval(&g_in[0], t), -0.35);
    ck_assert_exact(wmr_input_eval(&g_in[1], t), -0.5);
    ck_assert_exact(wmr_input_eval(&g_in[2], t), -0.001 * t);
    double u[3];
    wmr_inputs_eval(g_in, 3, t, u);
    ck_assert_exact(u[0], -0.35);
    ck_assert_exact(u[1], -0.5);
    ck_assert_exact(u[2], -0.001 * t);
  }
  ck_assert_exact(wmr_input_eval(&g_in[2], 10.0), -0.01);
}
END_TEST

START_TEST(poly_both_keys_and_integers) {
  read_ok("[inputs.tau_1]\nconstant = 2\nslope = -3   # integers are numbers too\n"
          "[inputs.tau_2]\nconstant = 1.5e-1\nslope = 0.25\n");
  ck_assert_exact(wmr_input_eval(&g_in[0], 0.0), 2.0);
  ck_assert_exact(wmr_input_eval(&g_in[0], 1.0), -1.0);
  ck_assert_exact(wmr_input_eval(&g_in[0], -2.0), 8.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 4.0), 0.15 + 0.25 * 4.0);
  /* tau_3 absent: zero */
  ck_assert_int_eq(g_in[2].kind, WMR_INPUT_POLY);
  ck_assert_exact(wmr_input_eval(&g_in[2], 7.0), 0.0);
}
END_TEST

START_TEST(missing_sections_are_zero) {
  read_ok("[inputs.tau_2]\n# an empty table is a missing one\n");
  for (int i = 0; i < 3; i++) {
    ck_assert_int_eq(g_in[i].kind, WMR_INPUT_POLY);
    ck_assert_exact(g_in[i].limit, 0.0);
    ck_assert_exact(wmr_input_eval(&g_in[i], 0.0), 0.0);
    ck_assert_exact(wmr_input_eval(&g_in[i], 1e6), 0.0);
  }
  /* keys that are not ours stay unused, for the caller's check to report */
  wmr_scn s;
  load_text(&s, "other = 1\n");
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  char want[256];
  snprintf(want, sizeof want, "%s:1: unknown key 'other'", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(empty_scenario_and_overrides) {
  /* No file at all, only --set overrides. */
  wmr_scn s;
  wmr_scn_init(&s);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_3.slope=-0.001", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.table_t=[0, 1]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.table_v=[0, 4]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  ck_assert_exact(wmr_input_eval(&g_in[0], 0.25), 1.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 0.25), 0.0);
  ck_assert_exact(wmr_input_eval(&g_in[2], 3.0), -0.001 * 3.0);
  /* an override that breaks a rule is reported as --set */
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_2.limit=-2", err, sizeof err), 0);
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'inputs.tau_2.limit': must be a finite number > 0, got -2");
  wmr_scn_free(&s);
}
END_TEST

START_TEST(override_replaces_file_value) {
  wmr_scn s;
  load_text(&s, "[inputs.tau_1]\nconstant = -0.35\n");
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.constant=0.125", err, sizeof err), 0);
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), 0);
  ck_assert_exact(wmr_input_eval(&g_in[0], 5.0), 0.125);
  /* turning a poly input into a table by --set is mixing, reported at the override */
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.table_t=[0]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.table_v=[1]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'inputs.tau_1.table_t': cannot be combined with "
                        "'inputs.tau_1.constant': use either constant/slope or table_t/table_v");
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ tables */

START_TEST(table_points_between_and_outside) {
  read_ok("[inputs.tau_1]\n"
          "table_t = [0, 1, 3, 4]\n"
          "table_v = [0, 2.0, -2, 5]\n"
          "[inputs.tau_2]\n"
          "table_t = [\n  -1.5,  # a multi-line array\n  0.1,\n  0.7,\n]\n"
          "table_v = [0.3, 0.1, 0.7]\n");
  const wmr_input *a = &g_in[0], *b = &g_in[1];
  ck_assert_int_eq(a->kind, WMR_INPUT_TABLE);
  ck_assert_int_eq(a->n, 4);
  ck_assert_int_eq(b->n, 3);
  /* exactly at the points */
  ck_assert_exact(wmr_input_eval(a, 0.0), 0.0);
  ck_assert_exact(wmr_input_eval(a, 1.0), 2.0);
  ck_assert_exact(wmr_input_eval(a, 3.0), -2.0);
  ck_assert_exact(wmr_input_eval(a, 4.0), 5.0);
  ck_assert_exact(wmr_input_eval(b, -1.5), 0.3);
  ck_assert_exact(wmr_input_eval(b, 0.1), 0.1);
  ck_assert_exact(wmr_input_eval(b, 0.7), 0.7);
  /* between: linear (values chosen to be exact in binary) */
  ck_assert_exact(wmr_input_eval(a, 0.25), 0.5);
  ck_assert_exact(wmr_input_eval(a, 0.5), 1.0);
  ck_assert_exact(wmr_input_eval(a, 2.0), 0.0);
  ck_assert_exact(wmr_input_eval(a, 1.5), 1.0);
  ck_assert_exact(wmr_input_eval(a, 2.5), -1.0);
  ck_assert_exact(wmr_input_eval(a, 3.5), 1.5);
  ck_assert_exact(wmr_input_eval(a, 3.75), 3.25);
  /* between with inexact values: within rounding of the straight line, and between the ends */
  for (int i = 1; i < 100; i++) {
    double t = 0.1 + 0.006 * i, want = 0.1 + (t - 0.1) / 0.6 * 0.6;
    double u = wmr_input_eval(b, t);
    ck_assert_double_eq_tol(u, want, 1e-15);
    ck_assert(u >= 0.1 && u <= 0.7);
  }
  ck_assert_double_eq_tol(wmr_input_eval(b, -0.7), 0.3 - 0.2 * 0.8 / 1.6, 1e-15);
  /* held outside */
  ck_assert_exact(wmr_input_eval(a, -1e-300), 0.0);
  ck_assert_exact(wmr_input_eval(a, -1e9), 0.0);
  ck_assert_exact(wmr_input_eval(a, -INFINITY), 0.0);
  ck_assert_exact(wmr_input_eval(a, 4.0000001), 5.0);
  ck_assert_exact(wmr_input_eval(a, 1e300), 5.0);
  ck_assert_exact(wmr_input_eval(a, INFINITY), 5.0);
  ck_assert_exact(wmr_input_eval(b, -2.0), 0.3);
  ck_assert_exact(wmr_input_eval(b, 1.0), 0.7);
  /* NaN time propagates (tables and polynomials alike) */
  ck_assert(isnan(wmr_input_eval(a, NAN)));
  ck_assert(isnan(wmr_input_eval(&g_in[2], NAN)));
}
END_TEST

START_TEST(table_single_point_and_flat) {
  read_ok("[inputs.tau_1]\ntable_t = [2]\ntable_v = [-0.35]\n"
          "[inputs.tau_3]\ntable_t = [0, 0.3, 0.7, 1]\ntable_v = [0.1, 0.1, 0.1, -0.3]\n");
  const double ts[] = {-INFINITY, -5, 0, 1.999, 2, 2.001, 1e9, INFINITY};
  for (size_t j = 0; j < sizeof ts / sizeof ts[0]; j++)
    ck_assert_exact(wmr_input_eval(&g_in[0], ts[j]), -0.35);
  /* a flat segment gives its value bit for bit, not merely within rounding */
  for (int i = 0; i < 700; i++) ck_assert_exact(wmr_input_eval(&g_in[2], i * 0.001), 0.1);
  ck_assert_exact(wmr_input_eval(&g_in[2], 0.7), 0.1);
  ck_assert(wmr_input_eval(&g_in[2], nextafter(0.7, 1.0)) < 0.1); /* next segment starts */
}
END_TEST

/* Reference: linear scan, same interpolation formula. */
static double ref_eval(const wmr_input *in, double t) {
  if (t <= in->t[0]) return in->v[0];
  for (int i = 0; i + 1 < in->n; i++)
    if (t < in->t[i + 1]) {
      double w = (t - in->t[i]) / (in->t[i + 1] - in->t[i]);
      return in->v[i] + w * (in->v[i + 1] - in->v[i]);
    }
  return in->v[in->n - 1];
}

/* Writes a table of n points: t_i = 0.01 i^2 - 3 (uneven spacing), v_i = sin(1.7 i). */
static void table_text(char *buf, size_t len, int n) {
  size_t off = (size_t)snprintf(buf, len, "[inputs.tau_2]\ntable_t = [");
  for (int i = 0; i < n; i++)
    off += (size_t)snprintf(buf + off, len - off, "%s%.17g", i ? ", " : "", 0.01 * i * i - 3);
  off += (size_t)snprintf(buf + off, len - off, "]\ntable_v = [");
  for (int i = 0; i < n; i++)
    off += (size_t)snprintf(buf + off, len - off, "%s%.17g", i ? ", " : "", sin(1.7 * i));
  snprintf(buf + off, len - off, "]\n");
}

START_TEST(table_full_size_binary_search) {
  static char text[32768];
  table_text(text, sizeof text, WMR_INPUT_MAX_POINTS);
  read_ok(text);
  const wmr_input *in = &g_in[1];
  ck_assert_int_eq(in->n, WMR_INPUT_MAX_POINTS);
  for (int i = 0; i < in->n; i++) {
    ck_assert_exact(in->t[i], 0.01 * i * i - 3); /* %.17g round-trips */
    ck_assert_exact(wmr_input_eval(in, in->t[i]), sin(1.7 * i));
  }
  /* everywhere else: agrees bit for bit with the linear-scan reference */
  double lo = in->t[0] - 1, hi = in->t[in->n - 1] + 1;
  for (int k = 0; k <= 20000; k++) {
    double t = lo + (hi - lo) * k / 20000.0;
    ck_assert_exact(wmr_input_eval(in, t), ref_eval(in, t));
  }
  for (int i = 0; i + 1 < in->n; i++) {
    double t = 0.5 * (in->t[i] + in->t[i + 1]);
    ck_assert_exact(wmr_input_eval(in, t), ref_eval(in, t));
    ck_assert_exact(wmr_input_eval(in, nextafter(in->t[i + 1], -INFINITY)),
                    ref_eval(in, nextafter(in->t[i + 1], -INFINITY)));
  }
  /* one point too many is the getter's error, naming the key and line */
  table_text(text, sizeof text, WMR_INPUT_MAX_POINTS + 1);
  expect_error(text, 2, "inputs.tau_2.table_t", "expected at most 256 numbers, got 257");
}
END_TEST

/* ------------------------------------------------------------ limit */

START_TEST(limit_clamps) {
  read_ok("[inputs.tau_1]\nslope = 1\nlimit = 0.5\n"
          "[inputs.tau_2]\ntable_t = [0, 1]\ntable_v = [-3, 3]\nlimit = 2\n"
          "[inputs.tau_3]\nlimit = 1e-3   # alone: still zero\n");
  ck_assert_exact(g_in[0].limit, 0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], 0.25), 0.25);
  ck_assert_exact(wmr_input_eval(&g_in[0], 0.5), 0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], 0.75), 0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], -0.5), -0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], -3.0), -0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], 1e308), 0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], INFINITY), 0.5);
  ck_assert_exact(wmr_input_eval(&g_in[0], -INFINITY), -0.5);
  ck_assert_exact(wmr_input_eval(&g_in[1], -1.0), -2.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 0.0), -2.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 0.25), -1.5);
  ck_assert_exact(wmr_input_eval(&g_in[1], 0.5), 0.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 0.75), 1.5);
  ck_assert_exact(wmr_input_eval(&g_in[1], 1.0), 2.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 9.0), 2.0);
  ck_assert_int_eq(g_in[2].kind, WMR_INPUT_POLY);
  ck_assert_exact(wmr_input_eval(&g_in[2], 5.0), 0.0);
  /* no limit: unbounded */
  read_ok("[inputs.tau_1]\nslope = 1e300\n");
  ck_assert_exact(wmr_input_eval(&g_in[0], 1e10), INFINITY);
}
END_TEST

Suite *inputs_suite(void) {
  Suite *su = suite_create("inputs");
  TCase *tc = tcase_create("read_eval");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, paper_inputs);
  tcase_add_test(tc, poly_both_keys_and_integers);
  tcase_add_test(tc, missing_sections_are_zero);
  tcase_add_test(tc, empty_scenario_and_overrides);
  tcase_add_test(tc, override_replaces_file_value);
  tcase_add_test(tc, table_points_between_and_outside);
  tcase_add_test(tc, table_single_point_and_flat);
  tcase_add_test(tc, table_full_size_binary_search);
  tcase_add_test(tc, limit_clamps);
  suite_add_tcase(su, tc);
  suite_add_tcase(su, inputs_errors_tcase());
  return su;
}
