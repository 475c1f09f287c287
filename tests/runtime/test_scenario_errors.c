/* The scenario module's refusals, each a one-line "FILE:LINE: ..." on the line it names: TOML
   syntax (toml++'s description), the module's rules on top of TOML, the limits, unreadable files,
   control characters in messages. Part of scenario_suite (test_scenario.c). */
#include "test_scenario.h"

/* ------------------------------------------------------------ syntax errors, with their lines */

START_TEST(errors_values) {
  /* TOML syntax: toml++'s description, on the line it names */
  expect_toml_error("a = 1\n\n[solver]\ndt =\n", 4, "expected value");
  expect_toml_error("dt = # nothing\n", 1, "expected value");
  expect_toml_error("a = 1\nkind = plane\n", 2, "could not determine value type");
  expect_toml_error("s = \"abc\n", 1, "while parsing string");
  expect_toml_error("s = 'abc\n", 1, "while parsing literal string");
  expect_toml_error("s = \"abc\\\n\"\n", 1, "unknown escape sequence");
  expect_toml_error("\n\ns = \"a\\qb\"\n", 3, "unknown escape sequence '\\q'");
  expect_toml_error("s = \"\\u12\"\n", 1, "expected hex digit");
  expect_toml_error("s = \"\\uD800\"\n", 1, "surrogates");
  expect_toml_error("s = \"a\x01" "b\"\n", 1, "control characters");
  expect_toml_error("s = \"\\e\"\n", 1, "'\\e' is not supported"); /* TOML 1.1, not 1.0 */
  expect_toml_error("t = True\n", 1, "boolean");
  expect_toml_error("a = 1 2\n", 1, "saw '2'");
  expect_toml_error("a = \"x\" \"y\"\n", 1, "saw '\"'");
  expect_toml_error("a = 1,\n", 1, "saw ','");
  expect_toml_error("a = 1\r\n\rb = 2\n", 2, "after '\\r'");
  expect_toml_error("a = 1\nb = \"\xff\"\n", 2, "invalid utf-8");
  /* the module's own rules on top of TOML */
  expect_load_error("s = \"a\\u0000b\"\n", 1, "key 's': strings may not contain NUL characters (\\u0000)");
  expect_load_error("\nd = 1979-05-27\n", 2, "key 'd': dates and times are not supported");
  expect_load_error("t = 07:32:00\n", 1, "key 't': dates and times are not supported");
  expect_load_error("t = 1979-05-27T07:32:00-08:00\n", 1, "key 't': dates and times are not supported");
  expect_load_error("t = 1979-05-27 07:32:00\n", 1, "key 't': dates and times are not supported");
}
END_TEST

START_TEST(errors_numbers) {
  /* inf and nan are TOML floats, refused here */
  expect_load_error("x = inf\n", 1, "key 'x': non-finite number 'inf' is not allowed");
  expect_load_error("x = 1\ny = -inf\n", 2, "key 'y': non-finite number '-inf' is not allowed");
  expect_load_error("x = +inf\n", 1, "key 'x': non-finite number '+inf' is not allowed");
  expect_load_error("x = nan\n", 1, "key 'x': non-finite number 'nan' is not allowed");
  expect_load_error("x = -nan\n", 1, "key 'x': non-finite number '-nan' is not allowed");
  expect_load_error("[t]\nx = {y = +nan}\n", 2, "key 't.x.y': non-finite number '+nan' is not allowed");
  /* the rest is TOML syntax */
  expect_toml_error("x = -NaN\n", 1, "expected 'nan'");
  expect_toml_error("x = Infinity\n", 1, "expected 'inf'");
  expect_toml_error("x = 1e999\n", 1, "'1e999' could not be interpreted as a value");
  expect_toml_error("x = -2e400\n", 1, "could not be interpreted as a value");
  expect_toml_error("x = 9223372036854775808\n", 1, "is not representable in 64 bits");
  expect_toml_error("x = 0x8000000000000000\n", 1, "is not representable in 64 bits");
  expect_toml_error("x = 007\n", 1, "leading zeroes are prohibited");
  expect_toml_error("x = .5\n", 1, "saw '.'");
  expect_toml_error("x = -.5\n", 1, "saw '.'");
  expect_toml_error("x = 5.\n", 1, "expected decimal digit");
  expect_toml_error("x = 1e\n", 1, "expected decimal digit");
  expect_toml_error("x = 1__0\n", 1, "underscores");
  expect_toml_error("x = 1_\n", 1, "saw '_'");
  expect_toml_error("x = _1\n", 1, "underscores");
  expect_toml_error("x = 1.2.3\n", 1, "saw '.'");
  expect_toml_error("x = 0xZZ\n", 1, "saw 'Z'");
  expect_toml_error("x = 12abc\n", 1, "saw 'a'");
  expect_toml_error("x = 0x1p3\n", 1, "hexadecimal"); /* hex floats: not TOML 1.0 */
  /* the extremes that are TOML, exactly */
  wmr_scn s;
  expect_ok(&s, "a = -9223372036854775808\nb = 0x7FFFFFFFFFFFFFFF\nc = 5e-324\nd = 1.7976931348623157e308\n");
  ck_assert(wmr_scn_find(&s, "a")->is_int && wmr_scn_find(&s, "a")->ival == LLONG_MIN);
  ck_assert(wmr_scn_find(&s, "b")->ival == LLONG_MAX);
  ck_assert(wmr_scn_find(&s, "c")->num == 4.9406564584124654e-324);
  ck_assert(wmr_scn_find(&s, "d")->num == 1.7976931348623157e308);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(errors_arrays) {
  /* the module's rules: arrays of numbers or of strings only, the element's line */
  expect_load_error("a = [[1, 2]]\n", 1, "key 'a': nested arrays are not supported");
  expect_load_error("a = [1, \"x\"]\n", 1, "key 'a': array mixes numbers and strings");
  expect_load_error("a = [\n\"x\",\n 2]\n", 3, "key 'a': array mixes numbers and strings");
  expect_load_error("a = [true]\n", 1, "key 'a': arrays may hold only numbers or strings, not booleans");
  expect_load_error("a = [\n 1,\n inf]\n", 3, "key 'a': non-finite number 'inf' is not allowed");
  expect_load_error("a = [1979-05-27]\n", 1, "key 'a': dates and times are not supported");
  expect_load_error("a = [\"a\\u0000\"]\n", 1, "key 'a': strings may not contain NUL characters (\\u0000)");
  expect_load_error("a = [{b = 1}]\n", 1, "key 'a': arrays of tables are not supported");
  expect_load_error("a = [1, {b = 1}]\n", 1,
                    "key 'a': arrays may hold only numbers or strings, not inline tables");
  expect_load_error("\n[[wheel]]\nr = 1\n", 2, "key 'wheel': arrays of tables are not supported");
  expect_load_error("[s]\n[[s.t]]\n[[s.t]]\n", 2, "key 's.t': arrays of tables are not supported");
  /* TOML syntax */
  expect_toml_error("a = [1 2]\n", 1, "expected comma or closing ']'");
  expect_toml_error("a = [1,\n 2\n 3]\n", 3, "expected comma or closing ']'");
  expect_toml_error("x = 0\na = [1,\n2,\n", 3, "end-of-file");
  expect_toml_error("a = [1, , 2]\n", 1, "expected value or closing ']'");
  expect_toml_error("a = [plane]\n", 1, "could not determine value type");
  expect_toml_error("a = [1,\n2]\nb =\n", 3, "expected value");
}
END_TEST

START_TEST(errors_keys) {
  /* TOML's own rules: toml++'s description */
  expect_toml_error("a = 1\nb = 2\na = 3\n", 3, "cannot redefine existing integer 'a'");
  expect_toml_error("s.x = 1\n[s]\nx = 2\n", 2, "cannot redefine existing table 's'");
  expect_toml_error("[s]\nx = 1\n\n[s]\n", 4, "cannot redefine existing table 's'");
  expect_toml_error("s = 1\n[s]\n", 2, "cannot redefine existing integer 's' as table");
  expect_toml_error("s = 1\n[s.t]\n", 2, "as table");
  expect_toml_error("a = 1\na.b = 2\n", 2, "cannot redefine existing integer");
  expect_toml_error("a.b = 1\na = 2\n", 2, "cannot redefine existing table 'a'");
  expect_toml_error("[a.b]\n[a]\nb = 1\n", 3, "cannot redefine existing table 'b'");
  expect_toml_error("a = {b = 1}\na.c = 2\n", 2, "cannot redefine"); /* an inline table is closed */
  /* an empty inline table sets no key: refused rather than dropped (a misspelt name with it) */
  expect_load_error("x = 1\nrobot = {}\n", 2, "key 'robot': empty inline tables are not supported (they set no key)");
  expect_load_error("[t]\na = {b = {}, c = 1}\n", 2, "key 't.a.b': empty inline tables are not supported (they set no key)");
  expect_toml_error("a 1\n", 1, "expected '='");
  expect_toml_error("a\n", 1, "expected '='");
  expect_toml_error("a$ = 1\n", 1, "saw '$'");
  expect_toml_error("= 1\n", 1, "saw '='");
  expect_toml_error("a. = 1\n", 1, "saw '='");
  expect_toml_error("\n[solver\ndt = 1\n", 2, "expected ']'");
  expect_toml_error("[]\n", 1, "blank bare keys");
  expect_toml_error("[a..b]\n", 1, "saw '.'");
  expect_toml_error("[solver] dt = 1\n", 1, "expected a comment or whitespace");
  /* quoted keys: only those that are bare keys; the table's keys stay dotted bare keys */
  expect_load_error("\"a.b\" = 1\n", 1,
                    "quoted key 'a.b' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
  expect_load_error("x = 1\n\"a b\".c = 1\n", 2,
                    "quoted key 'a b' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
  expect_load_error("[robot]\n\"\" = 1\n", 2,
                    "quoted key '' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
  expect_load_error("['t\xc3\xa9']\n", 1,
                    "quoted key 't\xc3\xa9' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
  expect_load_error("a = {\"b\\nc\" = 1}\n", 1,
                    "quoted key 'b\\nc' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
}
END_TEST

START_TEST(errors_limits) {
  /* 513 keys: the cap is 512 */
  size_t cap = 600 * 16;
  char *text = malloc(cap);
  ck_assert_ptr_nonnull(text);
  size_t k = 0;
  for (int i = 0; i < WMR_SCN_MAX_ENTRIES + 1; i++) k += (size_t)snprintf(text + k, cap - k, "k%d = %d\n", i, i);
  char msg[64];
  snprintf(msg, sizeof msg, "too many keys (at most %d)", WMR_SCN_MAX_ENTRIES);
  expect_load_error(text, WMR_SCN_MAX_ENTRIES + 1, msg);
  /* exactly 512 is fine */
  text[k - strlen("k512 = 512\n")] = '\0';
  wmr_scn s;
  expect_ok(&s, text);
  ck_assert_int_eq(s.n, WMR_SCN_MAX_ENTRIES);
  wmr_scn_free(&s);
  /* 257 [table] headers: the cap is 256 (an inline table is no header) */
  k = 0;
  for (int i = 0; i < WMR_SCN_MAX_TABLES + 1; i++) k += (size_t)snprintf(text + k, cap - k, "[t%d]\nx = {y = 1}\n", i);
  snprintf(msg, sizeof msg, "too many tables (at most %d)", WMR_SCN_MAX_TABLES);
  expect_load_error(text, 2 * WMR_SCN_MAX_TABLES + 1, msg);
  text[k - strlen("[t256]\nx = {y = 1}\n")] = '\0';
  expect_ok(&s, text);
  ck_assert_int_eq(s.ntables, WMR_SCN_MAX_TABLES);
  ck_assert_int_eq(s.n, WMR_SCN_MAX_TABLES);
  wmr_scn_free(&s);
  /* a key longer than WMR_SCN_MAX_KEY - 1 */
  memset(text, 'k', 300);
  strcpy(text + 300, " = 1\n");
  snprintf(msg, sizeof msg, "key is too long (at most %d characters)", WMR_SCN_MAX_KEY - 1);
  expect_load_error(text, 1, msg);
  free(text);
  /* a NUL byte */
  write_file(g_path, "a = 1\nb\0 = 2\n", 13);
  int rc = wmr_scn_load(&s, g_path, err, sizeof err);
  wmr_scn_free(&s);
  ck_assert_int_ne(rc, 0);
  char want[256];
  snprintf(want, sizeof want, "%s:2: NUL byte in file (not a text file?)", g_path);
  ck_assert_str_eq(err, want);
}
END_TEST

START_TEST(missing_file) {
  wmr_scn s;
  int rc = wmr_scn_load(&s, "/nonexistent/dir/x.toml", err, sizeof err);
  ck_assert_int_ne(rc, 0);
  ck_assert_str_eq(err, "cannot open '/nonexistent/dir/x.toml': No such file or directory");
  wmr_scn_free(&s);
  rc = wmr_scn_load(&s, g_dir, err, sizeof err); /* a directory */
  ck_assert_int_ne(rc, 0);
  char want[256];
  snprintf(want, sizeof want, "cannot read '%s': Is a directory", g_dir);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
  wmr_scn_free(&s); /* twice is fine */
  /* a tiny error buffer truncates but does not overflow */
  char small[8];
  rc = wmr_scn_load(&s, "/nonexistent/dir/x.toml", small, sizeof small);
  ck_assert_int_ne(rc, 0);
  ck_assert_str_eq(small, "cannot ");
  wmr_scn_free(&s);
  ck_assert_int_ne(wmr_scn_load(&s, "/nonexistent", NULL, 0), 0); /* no buffer at all */
  wmr_scn_free(&s);
}
END_TEST

/* A string value echoed in a message (here through wmr_scn_errorf, as setup.c does for model and
   terrain.kind) keeps the message on one line and sends no control character to the terminal. */
START_TEST(errors_escape_control_characters) {
  wmr_scn s;
  expect_ok(&s, "model = \"wh\\u001b[2Jeel\\nx\\t\\r\\u007f\"\n");
  const char *model = NULL;
  ck_assert_int_eq(wmr_scn_str(&s, "model", &model, 1, err, sizeof err), 0);
  ck_assert_str_eq(model, "wh\x1b[2Jeel\nx\t\r\x7f");
  wmr_scn_errorf(&s, "model", err, sizeof err, "expected \"wheel\" or \"robot\", got \"%s\"", model);
  char want[512];
  snprintf(want, sizeof want, "%s:1: key 'model': expected \"wheel\" or \"robot\", got \"wh\\x1b[2Jeel\\nx\\t\\r\\x7f\"", g_path);
  ck_assert_str_eq(err, want);
  /* the same through the parser's own messages: an override echoed whole */
  ck_assert_int_eq(wmr_scn_set(&s, "a\nb", err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: expected KEY=VALUE, got 'a\\nb'");
  /* escaping never overruns the caller's buffer */
  char small[8];
  wmr_scn_escape("ab\ncdef", small, sizeof small);
  ck_assert_str_eq(small, "ab\\ncde");
  wmr_scn_escape("abcdef\n", small, sizeof small);
  ck_assert_str_eq(small, "abcdef");
  wmr_scn_free(&s);
}
END_TEST
TCase *scenario_errors_tcase(void) {
  TCase *tc = tcase_create("errors");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, errors_values);
  tcase_add_test(tc, errors_numbers);
  tcase_add_test(tc, errors_arrays);
  tcase_add_test(tc, errors_keys);
  tcase_add_test(tc, errors_limits);
  tcase_add_test(tc, missing_file);
  tcase_add_test(tc, errors_escape_control_characters);
  return tc;
}
