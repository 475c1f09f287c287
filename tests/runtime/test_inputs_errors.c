/* inputs_suite's refusals: unequal lengths, order, missing partners, mixed kinds, limits, types,
   non-finite numbers, unknown keys, bad arguments. Part of inputs_suite (test_inputs.c). */
#include "test_inputs.h"

/* ------------------------------------------------------------ errors */

START_TEST(error_lengths_differ) {
  expect_error("# x\n[inputs.tau_2]\ntable_t = [0, 1, 2, 3]\ntable_v = [1, 2, 3]\n", 4,
               "inputs.tau_2.table_v", "has 3 numbers but 'inputs.tau_2.table_t' has 4");
  expect_error("[inputs.tau_3]\ntable_v = [1, 2]\ntable_t = [0]\n", 2, "inputs.tau_3.table_v",
               "has 2 numbers but 'inputs.tau_3.table_t' has 1");
  expect_error("[inputs.tau_1]\ntable_t = [0, 1]\ntable_v = []\n", 3, "inputs.tau_1.table_v",
               "has 0 numbers but 'inputs.tau_1.table_t' has 2");
}
END_TEST

START_TEST(error_not_increasing) {
  expect_error("[inputs.tau_1]\ntable_t = [0, 1, 1]\ntable_v = [1, 2, 3]\n", 2,
               "inputs.tau_1.table_t",
               "must be strictly increasing: element 3 (1) is not greater than element 2 (1)");
  expect_error("[inputs.tau_1]\n\ntable_t = [0, 2, 1.5, 3]\ntable_v = [1, 2, 3, 4]\n", 3,
               "inputs.tau_1.table_t",
               "must be strictly increasing: element 3 (1.5) is not greater than element 2 (2)");
  expect_error("[inputs.tau_2]\ntable_t = [-0.0, 0.0]\ntable_v = [1, 2]\n", 2,
               "inputs.tau_2.table_t",
               "must be strictly increasing: element 2 (0) is not greater than element 1 (-0)");
}
END_TEST

START_TEST(error_empty_and_missing_partner) {
  expect_error("[inputs.tau_1]\ntable_t = []\ntable_v = []\n", 2, "inputs.tau_1.table_t",
               "must hold at least 1 number");
  expect_error("[inputs.tau_2]\ntable_t = [0, 1]\n", 2, "inputs.tau_2.table_t",
               "needs 'inputs.tau_2.table_v' as well");
  expect_error("[inputs.tau_3]\nlimit = 1\ntable_v = [0, 1]\n", 3, "inputs.tau_3.table_v",
               "needs 'inputs.tau_3.table_t' as well");
}
END_TEST

START_TEST(error_mixed_kinds) {
  expect_error("[inputs.tau_1]\nconstant = 1\ntable_t = [0]\ntable_v = [1]\n", 3,
               "inputs.tau_1.table_t",
               "cannot be combined with 'inputs.tau_1.constant': use either constant/slope or "
               "table_t/table_v");
  expect_error("[inputs.tau_2]\ntable_v = [1]\nslope = 1\n", 2, "inputs.tau_2.table_v",
               "cannot be combined with 'inputs.tau_2.slope': use either constant/slope or "
               "table_t/table_v");
  /* dotted keys from the top level count the same */
  expect_error("inputs.tau_3.slope = 0\ninputs.tau_3.table_t = [0]\n", 2, "inputs.tau_3.table_t",
               "cannot be combined with 'inputs.tau_3.slope': use either constant/slope or "
               "table_t/table_v");
}
END_TEST

START_TEST(error_limit) {
  expect_error("[inputs.tau_1]\nconstant = 1\nlimit = 0\n", 3, "inputs.tau_1.limit",
               "must be a finite number > 0, got 0");
  expect_error("[inputs.tau_2]\nlimit = -0.5\ntable_t = [0]\ntable_v = [1]\n", 2,
               "inputs.tau_2.limit", "must be a finite number > 0, got -0.5");
  expect_error("[inputs.tau_3]\nlimit = -0.0\n", 2, "inputs.tau_3.limit",
               "must be a finite number > 0, got -0");
  expect_error("[inputs.tau_3]\nlimit = \"big\"\n", 2, "inputs.tau_3.limit",
               "expected a number, got a string");
}
END_TEST

START_TEST(error_types) {
  expect_error("[inputs.tau_1]\nconstant = [1, 2]\n", 2, "inputs.tau_1.constant",
               "expected a number, got an array of numbers");
  expect_error("[inputs.tau_1]\nslope = true\n", 2, "inputs.tau_1.slope",
               "expected a number, got a boolean");
  expect_error("[inputs.tau_2]\ntable_t = 0\ntable_v = [1]\n", 2, "inputs.tau_2.table_t",
               "expected an array of numbers, got a number");
  expect_error("[inputs.tau_2]\ntable_t = [0]\ntable_v = [\"a\"]\n", 3, "inputs.tau_2.table_v",
               "expected an array of numbers, got an array of strings");
  expect_error("inputs.tau_3 = -0.001\n", 1, "inputs.tau_3",
               "expected a table [inputs.tau_3] (constant/slope or table_t/table_v)");
}
END_TEST

START_TEST(error_overflowing_steps) {
  expect_error("[inputs.tau_1]\ntable_t = [-1e308, 1e308]\ntable_v = [0, 1]\n", 2,
               "inputs.tau_1.table_t", "the step from element 1 to 2 overflows");
  expect_error("[inputs.tau_1]\ntable_t = [0, 1, 2]\ntable_v = [0, 1.7e308, -1.7e308]\n", 3,
               "inputs.tau_1.table_v", "the step from element 2 to 3 overflows");
}
END_TEST

START_TEST(non_finite_rejected_by_parser) {
  expect_load_error("[inputs.tau_1]\ntable_t = [0, 1]\ntable_v = [0, inf]\n", 3);
  expect_load_error("[inputs.tau_1]\ntable_t = [nan]\ntable_v = [0]\n", 2);
  expect_load_error("[inputs.tau_1]\nconstant = -inf\n", 2);
  expect_load_error("[inputs.tau_1]\nslope = 1e999\n", 2);
  expect_load_error("[inputs.tau_1]\nlimit = +inf\n", 2);
  wmr_scn s;
  wmr_scn_init(&s);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.table_v=[0, nan]", err, sizeof err), -1);
  ck_assert_int_eq(wmr_scn_set(&s, "inputs.tau_1.constant=inf", err, sizeof err), -1);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(unknown_keys_left_to_caller) {
  wmr_scn s;
  load_text(&s, "[inputs.tau_1]\nconstant = 1\nslop = 2\n[inputs.tau_9]\nconstant = 3\n");
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), 0);
  ck_assert_exact(wmr_input_eval(&g_in[0], 1.0), 1.0);
  ck_assert_exact(wmr_input_eval(&g_in[1], 1.0), 0.0); /* tau_9 is not tau_2 */
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  char want[256];
  snprintf(want, sizeof want, "%s:3: unknown key 'inputs.tau_1.slop' (did you mean 'inputs.tau_1.slope'?)",
           g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
  /* with the typo fixed, the foreign section is what remains */
  load_text(&s, "[inputs.tau_1]\nconstant = 1\n[inputs.tau_9]\nconstant = 3\n");
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, ":4: unknown key 'inputs.tau_9.constant'"));
  wmr_scn_free(&s);
}
END_TEST

START_TEST(bad_arguments) {
  wmr_scn s;
  wmr_scn_init(&s);
  const char *dotted[] = {"tau.1"}, *empty[] = {""}, *twice[] = {"a", "b", "a"},
             *null_name[] = {NULL};
  wmr_input in[3];
  ck_assert_int_eq(wmr_inputs_read(&s, dotted, 1, in, err, sizeof err), -1);
  ck_assert_str_eq(err, "wmr_inputs_read: input name 1 is not a bare key [A-Za-z0-9_-]+");
  ck_assert_int_eq(wmr_inputs_read(&s, empty, 1, in, err, sizeof err), -1);
  ck_assert_int_eq(wmr_inputs_read(&s, null_name, 1, in, err, sizeof err), -1);
  ck_assert_int_eq(wmr_inputs_read(&s, twice, 3, in, err, sizeof err), -1);
  ck_assert_str_eq(err, "wmr_inputs_read: input name 'a' given twice");
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, -1, in, err, sizeof err), -1);
  ck_assert_int_eq(wmr_inputs_read(&s, NULL, 1, in, err, sizeof err), -1);
  ck_assert_int_eq(wmr_inputs_read(&s, k_names, 3, NULL, NULL, 0), -1); /* no err buffer: ok */
  ck_assert_int_eq(wmr_inputs_read(&s, NULL, 0, NULL, err, sizeof err), 0);
  char longname[300];
  memset(longname, 'x', sizeof longname - 1);
  longname[sizeof longname - 1] = '\0';
  const char *lng[] = {longname};
  ck_assert_int_eq(wmr_inputs_read(&s, lng, 1, in, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "is too long"));
  wmr_scn_free(&s);
  /* wmr_input_zero */
  in[0].kind = WMR_INPUT_TABLE;
  in[0].limit = 3;
  wmr_input_zero(&in[0]);
  ck_assert_int_eq(in[0].kind, WMR_INPUT_POLY);
  ck_assert_exact(wmr_input_eval(&in[0], 2.0), 0.0);
  ck_assert_exact(in[0].limit, 0.0);
}
END_TEST

TCase *inputs_errors_tcase(void) {
  TCase *tc = tcase_create("errors");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, error_lengths_differ);
  tcase_add_test(tc, error_not_increasing);
  tcase_add_test(tc, error_empty_and_missing_partner);
  tcase_add_test(tc, error_mixed_kinds);
  tcase_add_test(tc, error_limit);
  tcase_add_test(tc, error_types);
  tcase_add_test(tc, error_overflowing_steps);
  tcase_add_test(tc, non_finite_rejected_by_parser);
  tcase_add_test(tc, unknown_keys_left_to_caller);
  tcase_add_test(tc, bad_arguments);
  return tc;
}
