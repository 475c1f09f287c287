/* Check suite for the scenario module (rig/runtime/scenario.cpp: toml++ parses, the module flattens the
   document and keeps its own rules on top of TOML, rig/runtime/scenario.h): values, structure, the TOML
   forms accepted and the file order. The refusals are in test_scenario_errors.c, the getters and
   overrides in test_scenario_access.c. */
#include "test_scenario.h"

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
  tcase_add_test(tc, toml_forms_accepted);
  tcase_add_test(tc, file_order);
  tcase_add_test(tc, parse_from_memory);
  tcase_add_test(tc, unicode_outside_strings);
  suite_add_tcase(su, tc);
  suite_add_tcase(su, scenario_errors_tcase());
  suite_add_tcase(su, scenario_access_tcase());
  return su;
}
