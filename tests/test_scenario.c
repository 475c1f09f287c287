/* Check suite for the scenario module (rig/scenario.cpp): toml++ parses, the module flattens the
   document and keeps its own rules on top of TOML (rig/scenario.h). */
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

/* A TOML syntax error, reported by toml++: "g_path:LINE: <its description>", one line; the
   description must contain `part` (its wording is toml++'s, so only the telling part is pinned). */
static void expect_toml_error_at(const char *text, int line, const char *part, int lineno) {
  wmr_scn s;
  int rc = load_text(&s, text);
  wmr_scn_free(&s);
  char want[256];
  snprintf(want, sizeof want, "%s:%d: ", g_path, line);
  ck_assert_msg(rc != 0, "test line %d: expected an error for <<%s>>", lineno, text);
  ck_assert_msg(strncmp(err, want, strlen(want)) == 0 && strstr(err + strlen(want), part) != NULL,
                "test line %d: got '%s', want '%s...%s...'", lineno, err, want, part);
  ck_assert_msg(strchr(err, '\n') == NULL, "message is not one line: '%s'", err);
}
#define expect_toml_error(text, line, part) expect_toml_error_at(text, line, part, __LINE__)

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
                "f = \"\\u00e9\\U0001F600\\r\\b\\f\\u001b\"\n"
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

/* Valid TOML the former hand-written subset refused (inline tables, multi-line strings, quoted
   keys), accepted now and flattened into the same table. */
START_TEST(toml_forms_accepted) {
  wmr_scn s;
  expect_ok(&s, "a = {b = 1, c.d = [2, 3], e = {f = \"x\"}}\n"     /* 1 */
                "ml = \"\"\"\n"                                     /* 2 */
                "one\\\n"                                           /* 3 */
                "   two\n"                                          /* 4 */
                "three\"\"\"\n"                                     /* 5 */
                "lit = '''\n"                                       /* 6 */
                "C:\\raw\\'''\n"                                    /* 7 */
                "\"k_1\" = 5\n"                                     /* 8 */
                "[robot]\n"                                         /* 9 */
                "wheel = { r = 0.3 }  # inline in a table\n"        /* 10 */
                "'q'.\"r\" = true\n");                              /* 11 */
  const char *keys[] = {"a.b", "a.c.d", "a.e.f", "ml", "lit", "k_1", "robot.wheel.r", "robot.q.r"};
  const int lines[] = {1, 1, 1, 2, 6, 8, 10, 11};
  const int last[] = {1, 1, 1, 5, 7, 8, 10, 11};
  const int inl[] = {1, 1, 1, 0, 0, 0, 1, 0};
  ck_assert_int_eq(s.n, 8);
  for (int i = 0; i < 8; i++) {
    ck_assert_str_eq(s.e[i].key, keys[i]);
    ck_assert_int_eq(s.e[i].line, lines[i]);
    ck_assert_int_eq(s.e[i].last_line, last[i]);
    ck_assert_int_eq(s.e[i].in_inline, inl[i]);
  }
  long l = 0;
  double v[4];
  int n = 0, b = 0;
  const char *str = NULL;
  ck_assert_int_eq(wmr_scn_int(&s, "a.b", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 1);
  ck_assert_int_eq(wmr_scn_nums(&s, "a.c.d", v, 4, &n, 1, err, sizeof err), 0);
  ck_assert(n == 2 && v[0] == 2 && v[1] == 3);
  ck_assert_int_eq(wmr_scn_str(&s, "a.e.f", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "x");
  /* the newline right after the opening quotes is dropped, a line-ending backslash joins lines */
  ck_assert_int_eq(wmr_scn_str(&s, "ml", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "onetwo\nthree");
  ck_assert_int_eq(wmr_scn_str(&s, "lit", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "C:\\raw\\");
  ck_assert_int_eq(wmr_scn_int(&s, "k_1", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 5);
  ck_assert_int_eq(wmr_scn_bool(&s, "robot.q.r", &b, 1, err, sizeof err), 0);
  ck_assert_int_eq(b, 1);
  /* an inline table is no [header]; line 10 is written in [robot] */
  ck_assert_int_eq(s.ntables, 1);
  ck_assert_str_eq(wmr_scn_table_at(&s, 10), "robot");
  ck_assert_str_eq(wmr_scn_table_at(&s, 9), "robot");
  ck_assert_str_eq(wmr_scn_table_at(&s, 8), "");
  ck_assert_int_eq(wmr_scn_table_line(&s, "robot"), 9);
  ck_assert_int_eq(wmr_scn_table_line(&s, "robot.wheel"), 0);
  /* a getter's message names the line of the key inside the inline table */
  ck_assert_int_eq(wmr_scn_str(&s, "robot.wheel.r", &str, 1, err, sizeof err), -1);
  char want[512];
  snprintf(want, sizeof want, "%s:10: key 'robot.wheel.r': expected a string, got a number", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), 0);
  wmr_scn_free(&s);
  /* an override of a key of an inline table is an override like any other */
  expect_ok(&s, "t = {a = 1}\n");
  ck_assert_int_eq(wmr_scn_set(&s, "t.a=2", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "t=3", err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 't': 't' is already a table (it holds 't.a')");
  wmr_scn_free(&s);
}
END_TEST

/* toml++ keeps a table's keys sorted by name: the entries, the headers and the first unknown key
   or error are the file's order all the same. */
START_TEST(file_order) {
  wmr_scn s;
  expect_ok(&s, "zeta = 1\n"
                "alpha = {y = 1, x = 2}\n"
                "[mid . sub]\n"
                "c = 3\n"
                "b = 4\n"
                "[aa]\n"
                "z.b = 5\n"
                "z.a = 6\n"
                "[mid]\n");
  const char *keys[] = {"zeta", "alpha.y", "alpha.x", "mid.sub.c", "mid.sub.b", "aa.z.b", "aa.z.a"};
  const int lines[] = {1, 2, 2, 4, 5, 7, 8};
  ck_assert_int_eq(s.n, 7);
  for (int i = 0; i < 7; i++) {
    ck_assert_str_eq(s.e[i].key, keys[i]);
    ck_assert_int_eq(s.e[i].line, lines[i]);
  }
  /* the headers, as written ([mid] only once opened; the implicit "mid" of [mid.sub] is none) */
  ck_assert_int_eq(s.ntables, 3);
  ck_assert_str_eq(s.tables[0].name, "mid.sub");
  ck_assert_int_eq(s.tables[0].line, 3);
  ck_assert_str_eq(s.tables[1].name, "aa");
  ck_assert_int_eq(s.tables[1].line, 6);
  ck_assert_str_eq(s.tables[2].name, "mid");
  ck_assert_int_eq(s.tables[2].line, 9);
  ck_assert_str_eq(wmr_scn_table_at(&s, 5), "mid.sub");
  ck_assert_str_eq(wmr_scn_table_at(&s, 2), "");
  double d;
  ck_assert_int_eq(wmr_scn_num(&s, "zeta", &d, 1, err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_check_unused(&s, err, sizeof err), -1);
  char want[512];
  snprintf(want, sizeof want, "%s:2: unknown key 'alpha.y'", g_path);
  ck_assert_str_eq(err, want);
  wmr_scn_free(&s);
  /* the first offending value in the file is the one reported, whatever the names sort to */
  expect_load_error("b = [true]\na = nan\n", 1,
                    "key 'b': arrays may hold only numbers or strings, not booleans");
  expect_load_error("[z]\nx = 1979-05-27\n[a]\ny = inf\n", 2, "key 'z.x': dates and times are not supported");
}
END_TEST

/* Non-ASCII text where toml++ 3.3.0 asks "is this whitespace?" and once reached undefined
   behaviour (scenario.cpp, the include of toml++): strings and comments keep it, elsewhere it is
   a syntax error. Under UBSan (make asan) the old behaviour fails here. */
START_TEST(unicode_outside_strings) {
  wmr_scn s;
  expect_ok(&s, "# caf\xc3\xa9, \xd0\x96, \xef\xac\xb0\n"
                "s = \"\"\"\\\n  \xc2\xa7 \xd0\x96\"\"\"\n"
                "t = 'x\xe3\x81\x82'  # \xe3\x81\x82\n");
  const char *str = NULL;
  ck_assert_int_eq(wmr_scn_str(&s, "s", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "\xc2\xa7 \xd0\x96");
  ck_assert_int_eq(wmr_scn_str(&s, "t", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "x\xe3\x81\x82");
  wmr_scn_free(&s);
  expect_toml_error("terrain\xcd\x94kind = 1\n", 1, "expected '='");
  expect_toml_error("x = \xc3\xa9\n", 1, "could not determine value type");
  expect_toml_error("x = 1 \xef\xac\xb0\n", 1, "expected a comment or whitespace");
  expect_toml_error("x = \"\"\"\\\xd0\x96\"\"\"\n", 1, "unknown escape sequence");
  expect_toml_error("[t\xe3\x80\x81]\n", 1, "expected ']'");
  expect_load_error("\"\xc3\xa9\" = 1\n", 1,
                    "quoted key '\xc3\xa9' is not supported (quoted keys must be bare keys [A-Za-z0-9_-])");
}
END_TEST

/* wmr_scn_parse: the text need not end in a NUL; the path names it and gives the directory. */
START_TEST(parse_from_memory) {
  wmr_scn s;
  const char text[] = "[solver]\ndt = 0.5\nx = 12"; /* read up to the "1" */
  ck_assert_int_eq(wmr_scn_parse(&s, "/some/dir/m.toml", text, sizeof text - 2, err, sizeof err), 0);
  ck_assert_str_eq(wmr_scn_dir(&s), "/some/dir");
  ck_assert_int_eq(s.n, 2);
  ck_assert_str_eq(s.e[1].key, "solver.x");
  ck_assert_str_eq(s.e[1].file, "/some/dir/m.toml");
  ck_assert_int_eq(s.e[1].line, 3);
  ck_assert_int_eq(s.e[1].ival, 1);
  /* the text as parsed, for editors going by the lines */
  ck_assert_uint_eq(s.text_len, sizeof text - 2);
  ck_assert_str_eq(s.text, "[solver]\ndt = 0.5\nx = 1");
  wmr_scn_free(&s);
  ck_assert_ptr_null(s.text);
  ck_assert_int_eq(wmr_scn_parse(&s, "m.toml", "a = \n", 5, err, sizeof err), -1);
  ck_assert_str_eq(err, "m.toml:1: Error while parsing key-value pair: expected value, saw '\\n'");
  wmr_scn_free(&s);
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
  /* TOML values that are no number, boolean, string or array: taken as written, too */
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.tbl={b = 1}", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.date=1979-05-27", err, sizeof err), 0);
  ck_assert_int_eq(wmr_scn_set(&s, "terrain.hash=1 # c", err, sizeof err), 0);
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
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.tbl", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "{b = 1}");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.date", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "1979-05-27");
  ck_assert_int_eq(wmr_scn_str(&s, "terrain.hash", &str, 1, err, sizeof err), 0);
  ck_assert_str_eq(str, "1 # c");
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
  ck_assert_int_eq(s.n, 6 + 9);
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
      /* a quoted or bracketed VALUE is TOML: its syntax errors are toml++'s */
      {"solver.x0=[1, 2", "--set: key 'solver.x0': Error while parsing array: encountered end-of-file"},
      {"solver.x0=[1, plane]", "--set: key 'solver.x0': Error while parsing value: could not determine value type"},
      {"solver.x0=[1] x", "--set: key 'solver.x0': Error while parsing key-value pair: expected a comment or whitespace, saw 'x'"},
      {"solver.m=\"abc", "--set: key 'solver.m': Error while parsing string: encountered end-of-file"},
      {"solver.m=\"a\\qc\"", "--set: key 'solver.m': Error while parsing string: unknown escape sequence '\\q'"},
      {"solver.x0=[1, 1e999]", "--set: key 'solver.x0': Error while parsing floating-point: '1e999' could not be interpreted as a value"},
      {"solver.m=\"x\" # c", "--set: key 'solver.m': unexpected text after the value: '# c'"},
      /* and the module's rules */
      {"solver.x0=[true]", "--set: key 'solver.x0': arrays may hold only numbers or strings, not booleans"},
      {"solver.x0=[[1]]", "--set: key 'solver.x0': nested arrays are not supported"},
      {"solver.x0=[1, 'a']", "--set: key 'solver.x0': array mixes numbers and strings"},
      {"solver.x0=[{a = 1}]", "--set: key 'solver.x0': arrays of tables are not supported"},
      {"solver.m=\"\\u0000\"", "--set: key 'solver.m': strings may not contain NUL characters (\\u0000)"},
      {"solver.x0=[1,\n2]", "--set: key 'solver.x0': the value must be on one line"},
      {"solver.dt=+inf", "--set: key 'solver.dt': non-finite number '+inf' is not allowed"},
      {"solver.dt=Infinity", "--set: key 'solver.dt': non-finite number 'Infinity' is not allowed"},
      {"solver.dt=-1_0e999", "--set: key 'solver.dt': number '-1_0e999' is out of range (not finite)"},
      {"solver.n=0x8000000000000000", "--set: key 'solver.n': integer '0x8000000000000000' is out of range"},
      {"solver.m=a\xff" "b", "--set: key 'solver.m': the value is not valid UTF-8"},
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
  tcase_add_test(tc, toml_forms_accepted);
  tcase_add_test(tc, file_order);
  tcase_add_test(tc, parse_from_memory);
  tcase_add_test(tc, unicode_outside_strings);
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
