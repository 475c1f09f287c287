/* Check suite for the scenario file parser (rig/scenario.c). */
#include <check.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scenario.h"

/* ------------------------------------------------------------ fixtures: one temp dir per test */

static char g_dir[64];
static char g_path[128]; /* g_dir/scn.toml */
static char err[1024];

static void setup(void) {
  strcpy(g_dir, "/tmp/wmr_scn_XXXXXX");
  ck_assert_ptr_nonnull(mkdtemp(g_dir));
  snprintf(g_path, sizeof g_path, "%s/scn.toml", g_dir);
  err[0] = '\0';
}

static void teardown(void) {
  unlink(g_path);
  rmdir(g_dir);
}

static void write_file(const char *path, const char *text, size_t len) {
  FILE *f = fopen(path, "wb");
  ck_assert_ptr_nonnull(f);
  ck_assert_uint_eq(fwrite(text, 1, len, f), len);
  ck_assert_int_eq(fclose(f), 0);
}

/* Writes text to g_path and loads it. */
static int load_text(wmr_scn *s, const char *text) {
  write_file(g_path, text, strlen(text));
  err[0] = '\0';
  return wmr_scn_load(s, g_path, err, sizeof err);
}

/* The file must fail to load with exactly "g_path:LINE: msg" (msg may be a prefix of the rest when
   it ends in '*'). */
static void expect_load_error_at(const char *text, int line, const char *msg, int lineno) {
  wmr_scn s;
  int rc = load_text(&s, text);
  wmr_scn_free(&s);
  char want[1024];
  snprintf(want, sizeof want, "%s:%d: %s", g_path, line, msg);
  size_t wl = strlen(want);
  ck_assert_msg(rc != 0, "test line %d: expected an error for <<%s>>", lineno, text);
  if (wl > 0 && want[wl - 1] == '*')
    ck_assert_msg(strncmp(err, want, wl - 1) == 0, "test line %d: got '%s', want '%s'", lineno,
                  err, want);
  else
    ck_assert_msg(strcmp(err, want) == 0, "test line %d: got '%s', want '%s'", lineno, err, want);
  ck_assert_msg(strchr(err, '\n') == NULL, "message is not one line: '%s'", err);
}
#define expect_load_error(text, line, msg) expect_load_error_at(text, line, msg, __LINE__)

static void expect_ok(wmr_scn *s, const char *text) {
  int rc = load_text(s, text);
  ck_assert_msg(rc == 0, "unexpected error: %s", err);
}

/* ------------------------------------------------------------ values */

START_TEST(numbers) {
  wmr_scn s;
  expect_ok(&s, "i1 = 42\n"
                "i2 = -7\n"
                "i3 = +3\n"
                "i4 = 1_000_000\n"
                "i5 = 0x1F\n"
                "i6 = 0o17\n"
                "i7 = 0b101\n"
                "i8 = 0\n"
                "i9 = 9223372036854775807\n"
                "f1 = 1.5\n"
                "f2 = -0.25\n"
                "f3 = 3e8\n"
                "f4 = 6.02E+23\n"
                "f5 = 1e-3\n"
                "f6 = 1_000.5\n"
                "f7 = -0.0\n"
                "f8 = +2.5e-2\n"
                "f9 = 0.1\n");
  double d = -1;
  long l = -1;
  const struct { const char *k; double v; } want[] = {
      {"i1", 42}, {"i2", -7}, {"i3", 3}, {"i4", 1e6}, {"i5", 31}, {"i6", 15}, {"i7", 5},
      {"i8", 0}, {"f1", 1.5}, {"f2", -0.25}, {"f3", 3e8}, {"f4", 6.02e23}, {"f5", 1e-3},
      {"f6", 1000.5}, {"f7", -0.0}, {"f8", 0.025}, {"f9", 0.1}};
  for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
    ck_assert_int_eq(wmr_scn_num(&s, want[i].k, &d, 1, err, sizeof err), 0);
    ck_assert_msg(d == want[i].v, "%s = %.17g, want %.17g", want[i].k, d, want[i].v);
  }
  ck_assert(signbit(wmr_scn_find(&s, "f7")->num));
  ck_assert_int_eq(wmr_scn_int(&s, "i4", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 1000000);
  ck_assert_int_eq(wmr_scn_int(&s, "i9", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, LONG_MAX); /* exact, not rounded through a double */
  ck_assert_int_eq(wmr_scn_find(&s, "i9")->ival, 9223372036854775807LL);
  ck_assert_int_eq(wmr_scn_find(&s, "i1")->is_int, 1);
  ck_assert_int_eq(wmr_scn_find(&s, "f1")->is_int, 0);
  ck_assert_int_eq(wmr_scn_find(&s, "f3")->type, WMR_SCN_NUMBER);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(strings_and_escapes) {
  wmr_scn s;
  expect_ok(&s, "a = \"plain\"\n"
                "b = \"q\\\"uote \\\\ back\\nnew\\ttab\"\n"
                "c = \"\"\n"
                "d = \"has # hash\" # and a comment\n"
                "e = 'C:\\dir\\file' \n"
                "f = \"\\u00e9\\U0001F600\\r\\b\\f\\e\"\n"
                "g = \"tab\there\"\n");
  const char *v = NULL;
  ck_assert_int_eq(wmr_scn_str(&s, "a", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "plain");
  ck_assert_int_eq(wmr_scn_str(&s, "b", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "q\"uote \\ back\nnew\ttab");
  ck_assert_int_eq(wmr_scn_str(&s, "c", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "");
  ck_assert_int_eq(wmr_scn_str(&s, "d", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "has # hash");
  ck_assert_int_eq(wmr_scn_str(&s, "e", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "C:\\dir\\file");
  ck_assert_int_eq(wmr_scn_str(&s, "f", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "\xc3\xa9\xf0\x9f\x98\x80\r\b\f\x1b");
  ck_assert_int_eq(wmr_scn_str(&s, "g", &v, 1, err, sizeof err), 0);
  ck_assert_str_eq(v, "tab\there");
  ck_assert_int_eq(wmr_scn_find(&s, "a")->type, WMR_SCN_STRING);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(booleans) {
  wmr_scn s;
  expect_ok(&s, "t = true\nf = false # no\n");
  int b = -1;
  ck_assert_int_eq(wmr_scn_bool(&s, "t", &b, 1, err, sizeof err), 0);
  ck_assert_int_eq(b, 1);
  ck_assert_int_eq(wmr_scn_bool(&s, "f", &b, 1, err, sizeof err), 0);
  ck_assert_int_eq(b, 0);
  ck_assert_int_eq(wmr_scn_find(&s, "t")->type, WMR_SCN_BOOL);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(arrays) {
  wmr_scn s;
  expect_ok(&s, "a = [1, 2.5, -3e-2]\n"
                "b = [ \"x\", 'y' , \"z,]\" ]\n"
                "c = []\n"
                "d = [1, 2,]\n"
                "e = [  # a comment after '['\n"
                "  0.5,   # first\n"
                "\n"
                "  -1_0   # second\n"
                "]  # done\n"
                "f = 7\n"
                "g = [\"only\",]\n");
  double v[8] = {0};
  int n = -1;
  ck_assert_int_eq(wmr_scn_nums(&s, "a", v, 8, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 3);
  ck_assert(v[0] == 1 && v[1] == 2.5 && v[2] == -3e-2);
  const char *sv[4] = {0};
  ck_assert_int_eq(wmr_scn_strs(&s, "b", sv, 4, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 3);
  ck_assert_str_eq(sv[0], "x");
  ck_assert_str_eq(sv[1], "y");
  ck_assert_str_eq(sv[2], "z,]");
  ck_assert_int_eq(wmr_scn_nums(&s, "c", v, 8, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 0);
  ck_assert_int_eq(wmr_scn_strs(&s, "c", sv, 4, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 0);
  ck_assert_int_eq(wmr_scn_find(&s, "c")->type, WMR_SCN_EMPTY_ARRAY);
  ck_assert_int_eq(wmr_scn_nums(&s, "d", v, 8, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 2);
  ck_assert(v[0] == 1 && v[1] == 2);
  ck_assert_int_eq(wmr_scn_nums(&s, "e", v, 8, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 2);
  ck_assert(v[0] == 0.5 && v[1] == -10);
  /* line numbers keep counting through a multi-line array */
  ck_assert_int_eq(wmr_scn_find(&s, "e")->line, 5);
  ck_assert_int_eq(wmr_scn_find(&s, "f")->line, 10);
  ck_assert_int_eq(wmr_scn_strs(&s, "g", sv, 1, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 1);
  ck_assert_str_eq(sv[0], "only");
  /* too many elements for the caller's buffer */
  ck_assert_int_eq(wmr_scn_nums(&s, "a", v, 2, &n, 1, err, sizeof err), -1);
  char want[256];
  snprintf(want, sizeof want, "%s:1: key 'a': expected at most 2 numbers, got 3", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ structure */

START_TEST(sections_and_comments) {
  wmr_scn s;
  expect_ok(&s, "\xEF\xBB\xBF# leading comment\n"
                "top = 1   # trailing\n"
                "\n"
                "   # indented comment\n"
                "[solver]\n"
                "dt = 0.001\n"
                "  method = \"rk4\"\n"
                "[ robot . wheel ]  # spaced header\n"
                "radius = 0.3\n"
                "tire.r = 0.05\n"
                "[robot]\n"
                "mass = 10\r\n"
                "hub-2_x = 1\r\n"
                "terrain.kind = \"plane\"\n");
  ck_assert_int_eq(s.n, 8);
  const char *keys[] = {"top", "solver.dt", "solver.method", "robot.wheel.radius",
                        "robot.wheel.tire.r", "robot.mass", "robot.hub-2_x", "robot.terrain.kind"};
  const int lines[] = {2, 6, 7, 9, 10, 12, 13, 14};
  for (int i = 0; i < 8; i++) {
    ck_assert_str_eq(s.e[i].key, keys[i]);
    ck_assert_int_eq(s.e[i].line, lines[i]);
    ck_assert_str_eq(s.e[i].file, g_path);
    ck_assert(wmr_scn_has(&s, keys[i]));
  }
  ck_assert(!wmr_scn_has(&s, "solver"));
  ck_assert(!wmr_scn_has(&s, "dt"));
  ck_assert(wmr_scn_has_prefix(&s, "solver"));
  ck_assert(wmr_scn_has_prefix(&s, "solver."));
  ck_assert(wmr_scn_has_prefix(&s, "robot.wheel"));
  ck_assert(wmr_scn_has_prefix(&s, "robot.wheel.tire"));
  ck_assert(!wmr_scn_has_prefix(&s, "robot.whee"));
  ck_assert(!wmr_scn_has_prefix(&s, "top"));
  ck_assert(!wmr_scn_has_prefix(&s, "sol"));
  ck_assert(!wmr_scn_has_prefix(&s, "lcm"));
  double d = 0;
  ck_assert_int_eq(wmr_scn_num(&s, "robot.mass", &d, 1, err, sizeof err), 0);
  ck_assert(d == 10);
  /* has / has_prefix / find do not count as reading */
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  char want[256];
  snprintf(want, sizeof want, "%s:2: unknown key 'top'", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(empty_file) {
  wmr_scn s;
  expect_ok(&s, "");
  ck_assert_int_eq(s.n, 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);
  expect_ok(&s, "# only a comment, no newline at the end");
  ck_assert_int_eq(s.n, 0);
  wmr_scn_free(&s);
  expect_ok(&s, "x=1"); /* no spaces, no newline at EOF */
  ck_assert_int_eq(s.n, 1);
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ syntax errors, with their lines */

START_TEST(errors_values) {
  expect_load_error("a = 1\n\n[solver]\ndt =\n", 4, "key 'solver.dt': expected a value after '='");
  expect_load_error("dt = # nothing\n", 1, "key 'dt': expected a value after '='");
  expect_load_error("a = 1\nkind = plane\n", 2,
                    "key 'kind': invalid value 'plane' (strings must be quoted)");
  expect_load_error("s = \"abc\n", 1,
                    "key 's': unterminated string (missing closing \" on this line)");
  expect_load_error("s = 'abc\n", 1,
                    "key 's': unterminated string (missing closing ' on this line)");
  expect_load_error("s = \"abc\\\n\"\n", 1, "key 's': unterminated string*");
  expect_load_error("\n\ns = \"a\\qb\"\n", 3, "key 's': invalid escape '\\q' in string");
  expect_load_error("s = \"\\u12\"\n", 1,
                    "key 's': invalid escape '\\u' in string (expected 4 hex digits)");
  expect_load_error("s = \"\\uD800\"\n", 1, "key 's': invalid escape '\\uD800'*");
  expect_load_error("s = \"\"\"long\"\"\"\n", 1, "key 's': multi-line strings are not supported");
  expect_load_error("s = \"a\x01" "b\"\n", 1, "key 's': control character 0x01 in string*");
  expect_load_error("t = True\n", 1, "key 't': invalid value 'True' (strings must be quoted)");
  expect_load_error("t = {a = 1}\n", 1, "key 't': inline tables are not supported");
  expect_load_error("a = 1 2\n", 1, "unexpected text after the value of key 'a': '2'");
  expect_load_error("a = \"x\" \"y\"\n", 1, "unexpected text after the value of key 'a': '\"y\"'");
  expect_load_error("a = 1,\n", 1, "unexpected text after the value of key 'a': ','");
  expect_load_error("a = 1\r\n\rb = 2\n", 2, "expected a key or a [table] header, found '\\x0db = 2'");
}
END_TEST

START_TEST(errors_numbers) {
  expect_load_error("x = inf\n", 1, "key 'x': non-finite number 'inf' is not allowed");
  expect_load_error("x = 1\ny = -inf\n", 2, "key 'y': non-finite number '-inf' is not allowed");
  expect_load_error("x = +inf\n", 1, "key 'x': non-finite number '+inf' is not allowed");
  expect_load_error("x = nan\n", 1, "key 'x': non-finite number 'nan' is not allowed");
  expect_load_error("x = -NaN\n", 1, "key 'x': non-finite number '-NaN' is not allowed");
  expect_load_error("x = Infinity\n", 1, "key 'x': non-finite number 'Infinity' is not allowed");
  expect_load_error("x = 1e999\n", 1, "key 'x': number '1e999' is out of range (not finite)");
  expect_load_error("x = -2e400\n", 1, "key 'x': number '-2e400' is out of range (not finite)");
  expect_load_error("x = 9223372036854775808\n", 1,
                    "key 'x': integer '9223372036854775808' is out of range");
  expect_load_error("x = 007\n", 1, "key 'x': invalid number '007' (leading zeros are not allowed)");
  expect_load_error("x = .5\n", 1, "key 'x': invalid number '.5' (TOML needs a digit before '.')");
  expect_load_error("x = -.5\n", 1, "key 'x': invalid number '-.5' (TOML needs a digit before '.')");
  expect_load_error("x = 5.\n", 1, "key 'x': invalid number '5.' (TOML needs a digit after '.')");
  expect_load_error("x = 1e\n", 1, "key 'x': invalid number '1e' (expected digits in the exponent)");
  expect_load_error("x = 1__0\n", 1, "key 'x': invalid number '1__0' (misplaced '_')");
  expect_load_error("x = 1_\n", 1, "key 'x': invalid number '1_' (misplaced '_')");
  expect_load_error("x = _1\n", 1, "key 'x': invalid value '_1' (strings must be quoted)");
  expect_load_error("x = 1.2.3\n", 1, "key 'x': invalid number '1.2.3'");
  expect_load_error("x = 1979-05-27\n", 1, "key 'x': invalid number '1979-05-27'");
  expect_load_error("x = 0xZZ\n", 1, "key 'x': invalid number '0xZZ'");
  expect_load_error("x = 12abc\n", 1, "key 'x': invalid number '12abc'");
}
END_TEST

START_TEST(errors_arrays) {
  expect_load_error("a = [[1, 2]]\n", 1, "key 'a': nested arrays are not supported");
  expect_load_error("a = [1, \"x\"]\n", 1, "key 'a': array mixes numbers and strings");
  expect_load_error("a = [true]\n", 1,
                    "key 'a': arrays may hold only numbers or strings, not booleans");
  expect_load_error("a = [1 2]\n", 1, "key 'a': expected ',' or ']' in array, found '2]'");
  expect_load_error("a = [1,\n 2\n 3]\n", 3,
                    "key 'a': expected ',' or ']' in the array opened at line 1, found '3]'");
  expect_load_error("x = 0\na = [1,\n2,\n", 2,
                    "key 'a': unterminated array (no ']' before the end of the file)");
  expect_load_error("a = [\n 1,\n inf]\n", 3, "key 'a': non-finite number 'inf' is not allowed");
  expect_load_error("a = [1, , 2]\n", 1, "key 'a': expected a value, found ', 2]'");
  expect_load_error("a = [plane]\n", 1, "key 'a': invalid value 'plane' (strings must be quoted)");
  expect_load_error("a = [1,\n2]\nb =\n", 3, "key 'b': expected a value after '='");
}
END_TEST

START_TEST(errors_keys) {
  expect_load_error("a = 1\nb = 2\na = 3\n", 3, "duplicate key 'a' (first defined at line 1)");
  expect_load_error("s.x = 1\n[s]\nx = 2\n", 3, "duplicate key 's.x' (first defined at line 1)");
  expect_load_error("[s]\nx = 1\n\n[s]\n", 4, "table [s] is defined twice (first at line 1)");
  expect_load_error("s = 1\n[s]\n", 2,
                    "table [s]: 's' is already a value (line 1), it cannot be a table");
  expect_load_error("s = 1\n[s.t]\n", 2,
                    "table [s.t]: 's' is already a value (line 1), it cannot hold 's.t'");
  expect_load_error("a = 1\na.b = 2\n", 2,
                    "key 'a.b': 'a' is already a value (line 1), it cannot hold 'a.b'");
  expect_load_error("a.b = 1\na = 2\n", 2,
                    "key 'a': 'a' is already a table (it holds 'a.b', line 1)");
  expect_load_error("[a.b]\n[a]\nb = 1\n", 3, "key 'a.b': 'a.b' is already a table (line 1)");
  expect_load_error("a 1\n", 1, "key 'a': expected '=' after the key, found '1'");
  expect_load_error("a\n", 1, "key 'a': expected '=' after the key");
  expect_load_error("a$ = 1\n", 1, "key 'a': expected '=' after the key, found '$ = 1'");
  expect_load_error("= 1\n", 1, "expected a key or a [table] header, found '= 1'");
  expect_load_error("\"a\" = 1\n", 1,
                    "quoted keys are not supported (use bare keys [A-Za-z0-9_-])");
  expect_load_error("a. = 1\n", 1, "expected a key segment after '.', found '= 1'");
  expect_load_error("[[wheel]]\n", 1, "arrays of tables ([[...]]) are not supported");
  expect_load_error("\n[solver\ndt = 1\n", 2,
                    "expected ']' after table name 'solver', found ''");
  expect_load_error("[]\n", 1, "expected a table name after '[', found ']'");
  expect_load_error("[a..b]\n", 1, "expected a key segment after '.', found '.b]'");
  expect_load_error("[solver] dt = 1\n", 1, "unexpected text after the table header: 'dt = 1'");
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

/* ------------------------------------------------------------ getters */

START_TEST(getters_types) {
  wmr_scn s;
  expect_ok(&s, "[solver]\n"
                "dt = \"fast\"\n"
                "steps = 2.5\n"
                "big = 1e30\n"
                "n = 1e3\n"
                "flag = 1\n"
                "arr = [1, 2]\n"
                "names = [\"a\"]\n"
                "neg = -4\n");
  char want[512];
  double d = 99;
  long l = 99;
  int b = 99, n = 99;
  const char *str = "unchanged";
  double v[4];
  const char *sv[4];

  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:2: key 'solver.dt': expected a number, got a string", g_path);
  ck_assert_str_eq(err, want);
  ck_assert(d == 99);

  ck_assert_int_eq(wmr_scn_int(&s, "solver.steps", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:3: key 'solver.steps': expected an integer, got 2.5", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_int(&s, "solver.big", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:4: key 'solver.big': integer 1e+30 does not fit in a long",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(l, 99);
  ck_assert_int_eq(wmr_scn_int(&s, "solver.n", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 1000);
  ck_assert_int_eq(wmr_scn_int(&s, "solver.neg", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, -4);
  ck_assert_int_eq(wmr_scn_int(&s, "solver.dt", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:2: key 'solver.dt': expected an integer, got a string", g_path);
  ck_assert_str_eq(err, want);

  ck_assert_int_eq(wmr_scn_bool(&s, "solver.flag", &b, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:6: key 'solver.flag': expected a boolean (true or false), got a number", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(b, 99);

  ck_assert_int_eq(wmr_scn_str(&s, "solver.arr", &str, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:7: key 'solver.arr': expected a string, got an array of numbers",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_str_eq(str, "unchanged");

  ck_assert_int_eq(wmr_scn_num(&s, "solver.arr", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:7: key 'solver.arr': expected a number, got an array of numbers",
           g_path);
  ck_assert_str_eq(err, want);

  ck_assert_int_eq(wmr_scn_nums(&s, "solver.names", v, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:8: key 'solver.names': expected an array of numbers, got an array of strings",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(n, 99);
  ck_assert_int_eq(wmr_scn_strs(&s, "solver.arr", sv, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:7: key 'solver.arr': expected an array of strings, got an array of numbers", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_nums(&s, "solver.neg", v, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:9: key 'solver.neg': expected an array of numbers, got a number",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_bool(&s, "solver.names", &b, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:8: key 'solver.names': expected a boolean (true or false), got an array of strings",
           g_path);
  ck_assert_str_eq(err, want);

  /* a failed getter still counts as reading the key: no second "unknown key" report */
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(getters_missing) {
  wmr_scn s;
  expect_ok(&s, "[solver]\ndt = 0.01\n");
  char want[512];
  double d = 7;
  long l = 7;
  int b = 7, n = 7;
  const char *str = "default";
  double v[2] = {7, 7};
  const char *sv[2] = {"d", "d"};
  char path[64] = "default";

  ck_assert_int_eq(wmr_scn_num(&s, "solver.t_end", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s: missing key 'solver.t_end'", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_int(&s, "x", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s: missing key 'x'", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_str(&s, "x", &str, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_bool(&s, "x", &b, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_nums(&s, "x", v, 2, &n, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_strs(&s, "x", sv, 2, &n, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_path(&s, "x", path, sizeof path, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, want);
  /* a table name is not a key */
  ck_assert_int_eq(wmr_scn_num(&s, "solver", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s: missing key 'solver'", g_path);
  ck_assert_str_eq(err, want);

  /* optional and absent: 1, outputs untouched, err untouched */
  strcpy(err, "untouched");
  ck_assert_int_eq(wmr_scn_num(&s, "y", &d, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_int(&s, "y", &l, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_str(&s, "y", &str, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_bool(&s, "y", &b, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_nums(&s, "y", v, 2, &n, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_strs(&s, "y", sv, 2, &n, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_path(&s, "y", path, sizeof path, 0, err, sizeof err), 1);
  ck_assert_str_eq(err, "untouched");
  ck_assert(d == 7 && l == 7 && b == 7 && n == 7 && v[0] == 7 && v[1] == 7);
  ck_assert_str_eq(str, "default");
  ck_assert_str_eq(sv[0], "d");
  ck_assert_str_eq(path, "default");
  /* optional and present: 0 */
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 0, err, sizeof err), 0);
  ck_assert(d == 0.01);
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ overrides */

START_TEST(set_each_type) {
  wmr_scn s;
  expect_ok(&s, "[solver]\n"
                "dt = 0.01\n"
                "steps = 10\n"
                "method = \"rk4\"\n"
                "adaptive = false\n"
                "x0 = [0, 0, 0]\n"
                "[terrain]\n"
                "kind = \"hills\"\n");
  const char *old_method = NULL;
  ck_assert_int_eq(wmr_scn_str(&s, "solver.method", &old_method, 1, err, sizeof err), 0);

  ck_assert_int_eq(wmr_scn_set(&s, "solver.dt=1e-4", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, " solver . steps = 0x10 ", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.method=\"euler \\\"x\\\"\"", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.adaptive=true", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.x0=[1, -2.5, 3e1,]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.kind=plane", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.note=two words", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.ver=1.2.3", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.eq=a=b", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.names=['a', \"b\"]", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.empty=\"\"", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "new.key=5", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "new.key=6", err, sizeof err), 0); /* twice: last wins */

  double d = 0;
  long l = 0;
  int b = 0, n = 0;
  const char *str = NULL;
  double v[4];
  const char *sv[4];
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 1, err, sizeof err), 0);
  ck_assert(d == 1e-4);
  ck_assert_int_eq(wmr_scn_int(&s, "solver.steps", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 16);
  ck_assert_int_eq(wmr_scn_str(&s, "solver.method", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "euler \"x\"");
  ck_assert_str_eq(old_method, "rk4"); /* earlier strings stay valid */
  ck_assert_int_eq(wmr_scn_bool(&s, "solver.adaptive", &b, 1, err, sizeof err), 0);
  ck_assert_int_eq(b, 1);
  ck_assert_int_eq(wmr_scn_nums(&s, "solver.x0", v, 4, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 3);
  ck_assert(v[0] == 1 && v[1] == -2.5 && v[2] == 30);
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.kind", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "plane");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.note", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "two words");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.ver", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "1.2.3");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.eq", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "a=b");
  ck_assert_int_eq(wmr_scn_strs(&s, "terrain.names", sv, 4, &n, 1, err, sizeof err), 0);
  ck_assert_int_eq(n, 2);
  ck_assert_str_eq(sv[0], "a");
  ck_assert_str_eq(sv[1], "b");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.empty", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "");
  ck_assert_int_eq(wmr_scn_int(&s, "new.key", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 6);

  /* overridden entries keep their place, report "--set" and line 0 */
  ck_assert_str_eq(s.e[0].key, "solver.dt");
  ck_assert_str_eq(s.e[0].file, "--set");
  ck_assert_int_eq(s.e[0].line, 0);
  ck_assert_int_eq(s.n, 6 + 6);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(set_type_change_and_unknown) {
  wmr_scn s;
  expect_ok(&s, "[solver]\ndt = 0.01\nmethod = \"rk4\"\n");
  ck_assert_int_eq(wmr_scn_set(&s, "solver.dt=fast", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.method=4", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.dtt=0.1", err, sizeof err), 0);
  double d = 0;
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'solver.dt': expected a number, got a string");
  const char *str = NULL;
  ck_assert_int_eq(wmr_scn_str(&s, "solver.method", &str, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'solver.method': expected a string, got a number");
  ck_assert_int_eq(wmr_scn_num(&s, "solver.t_end", &d, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: unknown key 'solver.dtt'");
  ck_assert_int_eq(wmr_scn_set(&s, "solver.t_edn=3", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dtt", &d, 0, err, sizeof err), 0); /* now read */
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: unknown key 'solver.t_edn' (did you mean 'solver.t_end'?)");
  wmr_scn_free(&s);
}
END_TEST

START_TEST(set_errors) {
  wmr_scn s;
  expect_ok(&s, "[solver]\ndt = 0.01\n");
  const struct { const char *a, *msg; } cases[] = {
      {"solver.dt", "--set: expected KEY=VALUE, got 'solver.dt'"},
      {"=1", "--set: expected a key before '=', found '' in '=1'"},
      {"a..b=1", "--set: expected a key segment after '.', found '.b' in 'a..b=1'"},
      {"a b=1", "--set: invalid key 'a b' (unexpected 'b')"},
      {"\"a\"=1", "--set: quoted keys are not supported (use bare keys [A-Za-z0-9_-]) in '\"a\"=1'"},
      {"solver.dt=", "--set: key 'solver.dt': expected a value after '='"},
      {"solver.dt=   ", "--set: key 'solver.dt': expected a value after '='"},
      {"solver.dt=inf", "--set: key 'solver.dt': non-finite number 'inf' is not allowed"},
      {"solver.dt=-NAN", "--set: key 'solver.dt': non-finite number '-NAN' is not allowed"},
      {"solver.dt=1e999", "--set: key 'solver.dt': number '1e999' is out of range (not finite)"},
      {"solver.n=99999999999999999999", "--set: key 'solver.n': integer '99999999999999999999' is out of range"},
      {"solver.x0=[1, inf]", "--set: key 'solver.x0': non-finite number 'inf' is not allowed"},
      {"solver.x0=[1, 2", "--set: key 'solver.x0': unterminated array (no ']' before the end of the value)"},
      {"solver.x0=[1, plane]", "--set: key 'solver.x0': invalid value 'plane' (strings must be quoted)"},
      {"solver.x0=[1] x", "--set: key 'solver.x0': unexpected text after the value: 'x'"},
      {"solver.m=\"abc", "--set: key 'solver.m': unterminated string (missing closing \" on this line)"},
      {"solver.m=\"a\\qc\"", "--set: key 'solver.m': invalid escape '\\q' in string"},
      {"solver=1", "--set: key 'solver': 'solver' is already a table (it holds 'solver.dt', line 2)"},
      {"solver.dt.x=1", "--set: key 'solver.dt.x': 'solver.dt' is already a value (line 2), it cannot hold 'solver.dt.x'"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    err[0] = '\0';
    ck_assert_msg(wmr_scn_set(&s, cases[i].a, err, sizeof err) == -1, "'%s' accepted", cases[i].a);
    ck_assert_msg(strcmp(err, cases[i].msg) == 0, "'%s': got '%s', want '%s'", cases[i].a, err,
                  cases[i].msg);
  }
  /* nothing was changed by the failed overrides */
  ck_assert_int_eq(s.n, 1);
  double d = 0;
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 1, err, sizeof err), 0);
  ck_assert(d == 0.01);
  ck_assert_str_eq(s.e[0].file, g_path);
  wmr_scn_free(&s);
}
END_TEST

START_TEST(set_without_file) {
  wmr_scn s;
  wmr_scn_init(&s);
  ck_assert_str_eq(wmr_scn_dir(&s), ".");
  ck_assert_int_eq(wmr_scn_set(&s, "a.b=2", err, sizeof err), 0);
  ck_assert(wmr_scn_has(&s, "a.b"));
  ck_assert(wmr_scn_has_prefix(&s, "a"));
  double d = 0;
  ck_assert_int_eq(wmr_scn_num(&s, "a.c", &d, 1, err, sizeof err), -1);
  ck_assert_str_eq(err, "scenario: missing key 'a.c'");
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: unknown key 'a.b' (did you mean 'a.c'?)");
  wmr_scn_free(&s);
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ unknown keys */

START_TEST(unknown_keys) {
  wmr_scn s;
  expect_ok(&s, "[solver]\n"
                "dt = 0.01\n"
                "t_end = 5\n"
                "dtt = 0.02\n"
                "[wheel]\n"
                "radius = 0.3\n"
                "mass = 2\n");
  double d;
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 1, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_num(&s, "solver.t_end", &d, 1, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_num(&s, "wheel.radius", &d, 1, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_num(&s, "wheel.massx", &d, 0, err, sizeof err), 1);
  char want[512];
  /* solver.dt is defined, so it is not offered as the intended spelling of solver.dtt */
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:4: unknown key 'solver.dtt'", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dtt", &d, 0, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:7: unknown key 'wheel.mass' (did you mean 'wheel.massx'?)",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_num(&s, "wheel.mass", &d, 1, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);

  /* a key written outside its table: hint by its last segment */
  expect_ok(&s, "dt = 0.01\n[solver]\n");
  ck_assert_int_eq(wmr_scn_num(&s, "solver.dt", &d, 0, err, sizeof err), 1);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:1: unknown key 'dt' (did you mean 'solver.dt'?)", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
}
END_TEST

/* ------------------------------------------------------------ paths */

START_TEST(paths) {
  wmr_scn s;
  expect_ok(&s, "[terrain]\n"
                "file = \"terrains/hills.asc\"\n"
                "abs = \"/data/x.asc\"\n"
                "up = \"../t.asc\"\n"
                "num = 3\n"
                "empty = \"\"\n");
  ck_assert_str_eq(wmr_scn_dir(&s), g_dir);
  char out[256], want[512];
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.file", out, sizeof out, 1, err, sizeof err), 0);
  snprintf(want, sizeof want, "%s/terrains/hills.asc", g_dir);
  ck_assert_str_eq(out, want);
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.abs", out, sizeof out, 1, err, sizeof err), 0);
  ck_assert_str_eq(out, "/data/x.asc");
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.up", out, sizeof out, 1, err, sizeof err), 0);
  snprintf(want, sizeof want, "%s/../t.asc", g_dir);
  ck_assert_str_eq(out, want);
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.num", out, sizeof out, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:5: key 'terrain.num': expected a string, got a number", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.empty", out, sizeof out, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:6: key 'terrain.empty': empty path", g_path);
  ck_assert_str_eq(err, want);
  char tiny[8];
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.file", tiny, sizeof tiny, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:2: key 'terrain.file': path 'terrains/hills.asc' is too long (at most 7 characters)",
           g_path);
  ck_assert_str_eq(err, want);
  /* an override is relative to the working directory, as typed in the shell */
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.file=rig/terrains/plane.asc", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_path(&s, "terrain.file", out, sizeof out, 1, err, sizeof err), 0);
  ck_assert_str_eq(out, "rig/terrains/plane.asc");
  wmr_scn_free(&s);

  /* a scenario path without a directory part: dir is ".", relative paths unchanged */
  char cwd[PATH_MAX];
  ck_assert_ptr_nonnull(getcwd(cwd, sizeof cwd));
  ck_assert_int_eq(chdir(g_dir), 0);
  write_file("scn.toml", "f = \"a/b.asc\"\n", 14);
  ck_assert_int_eq(wmr_scn_load(&s, "scn.toml", err, sizeof err), 0);
  ck_assert_str_eq(wmr_scn_dir(&s), ".");
  ck_assert_int_eq(wmr_scn_path(&s, "f", out, sizeof out, 1, err, sizeof err), 0);
  ck_assert_str_eq(out, "a/b.asc");
  wmr_scn_free(&s);
  ck_assert_int_eq(chdir(cwd), 0);

  /* nested relative scenario path */
  char sub[128], subfile[160];
  snprintf(sub, sizeof sub, "%s/sub", g_dir);
  ck_assert_int_eq(mkdir(sub, 0700), 0);
  snprintf(subfile, sizeof subfile, "%s/w.toml", sub);
  write_file(subfile, "f = \"t.asc\"\n", 12);
  ck_assert_int_eq(wmr_scn_load(&s, subfile, err, sizeof err), 0);
  ck_assert_str_eq(wmr_scn_dir(&s), sub);
  ck_assert_int_eq(wmr_scn_path(&s, "f", out, sizeof out, 1, err, sizeof err), 0);
  snprintf(want, sizeof want, "%s/t.asc", sub);
  ck_assert_str_eq(out, want);
  wmr_scn_free(&s);
  unlink(subfile);
  rmdir(sub);
}
END_TEST

START_TEST(errorf_locations) {
  wmr_scn s;
  expect_ok(&s, "\n[solver]\ndt = -1\n");
  char want[512];
  ck_assert_int_eq(wmr_scn_errorf(&s, "solver.dt", err, sizeof err, "must be > 0, got %g", -1.0),
                   -1);
  snprintf(want, sizeof want, "%s:3: key 'solver.dt': must be > 0, got -1", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_errorf(&s, "solver.t_end", err, sizeof err, "needed when %s", "x");
  snprintf(want, sizeof want, "%s: key 'solver.t_end': needed when x", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_set(&s, "solver.dt=-2", err, sizeof err), 0);
  wmr_scn_errorf(&s, "solver.dt", err, sizeof err, "must be > 0");
  ck_assert_str_eq(err, "--set: key 'solver.dt': must be > 0");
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

Suite *scenario_suite(void) {
  Suite *su = suite_create("scenario");
  TCase *tc = tcase_create("parse");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, numbers);
  tcase_add_test(tc, strings_and_escapes);
  tcase_add_test(tc, booleans);
  tcase_add_test(tc, arrays);
  tcase_add_test(tc, sections_and_comments);
  tcase_add_test(tc, empty_file);
  tcase_add_test(tc, errors_values);
  tcase_add_test(tc, errors_numbers);
  tcase_add_test(tc, errors_arrays);
  tcase_add_test(tc, errors_keys);
  tcase_add_test(tc, errors_limits);
  tcase_add_test(tc, missing_file);
  tcase_add_test(tc, errors_escape_control_characters);
  suite_add_tcase(su, tc);
  TCase *tg = tcase_create("access");
  tcase_add_checked_fixture(tg, setup, teardown);
  tcase_add_test(tg, getters_types);
  tcase_add_test(tg, getters_missing);
  tcase_add_test(tg, set_each_type);
  tcase_add_test(tg, set_type_change_and_unknown);
  tcase_add_test(tg, set_errors);
  tcase_add_test(tg, set_without_file);
  tcase_add_test(tg, unknown_keys);
  tcase_add_test(tg, paths);
  tcase_add_test(tg, errorf_locations);
  suite_add_tcase(su, tg);
  return su;
}
