/* The scenario module's getters, overrides (wmr_scn_set), unknown keys with their hints, paths
   and wmr_scn_errorf. Part of scenario_suite (test_scenario.c). */
#include "test_scenario.h"

/* ------------------------------------------------------------ getters */

/* getters_types' scalar keys: a number, an integer (and one too big for a long), a boolean, a
   string, each asked for as another type; the output is left as it was */
static void scalar_getters_types(wmr_scn *s) {
  char want[512];
  double d = 99;
  long l = 99;
  int b = 99;
  const char *str = "unchanged";

  ck_assert_int_eq(wmr_scn_num(s, "solver.dt", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:2: key 'solver.dt': expected a number, got a string", g_path);
  ck_assert_str_eq(err, want);
  ck_assert(d == 99);

  ck_assert_int_eq(wmr_scn_int(s, "solver.steps", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:3: key 'solver.steps': expected an integer, got 2.5", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_int(s, "solver.big", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:4: key 'solver.big': integer 1e+30 does not fit in a long",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(l, 99);
  ck_assert_int_eq(wmr_scn_int(s, "solver.n", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, 1000);
  ck_assert_int_eq(wmr_scn_int(s, "solver.neg", &l, 1, err, sizeof err), 0);
  ck_assert_int_eq(l, -4);
  ck_assert_int_eq(wmr_scn_int(s, "solver.dt", &l, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:2: key 'solver.dt': expected an integer, got a string", g_path);
  ck_assert_str_eq(err, want);

  ck_assert_int_eq(wmr_scn_bool(s, "solver.flag", &b, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:6: key 'solver.flag': expected a boolean (true or false), got a number", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(b, 99);

  ck_assert_int_eq(wmr_scn_str(s, "solver.arr", &str, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:7: key 'solver.arr': expected a string, got an array of numbers",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_str_eq(str, "unchanged");

  ck_assert_int_eq(wmr_scn_num(s, "solver.arr", &d, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:7: key 'solver.arr': expected a number, got an array of numbers",
           g_path);
  ck_assert_str_eq(err, want);
}

/* getters_types' arrays: of numbers and of strings, each asked for as another type */
static void array_getters_types(wmr_scn *s) {
  char want[512];
  double v[4];
  const char *sv[4];
  int b = 99, n = 99;

  ck_assert_int_eq(wmr_scn_nums(s, "solver.names", v, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:8: key 'solver.names': expected an array of numbers, got an array of strings",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(n, 99);
  ck_assert_int_eq(wmr_scn_strs(s, "solver.arr", sv, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:7: key 'solver.arr': expected an array of strings, got an array of numbers", g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_nums(s, "solver.neg", v, 4, &n, 1, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:9: key 'solver.neg': expected an array of numbers, got a number",
           g_path);
  ck_assert_str_eq(err, want);
  ck_assert_int_eq(wmr_scn_bool(s, "solver.names", &b, 1, err, sizeof err), -1);
  snprintf(want, sizeof want,
           "%s:8: key 'solver.names': expected a boolean (true or false), got an array of strings",
           g_path);
  ck_assert_str_eq(err, want);
}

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
  scalar_getters_types(&s);
  array_getters_types(&s);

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

TCase *scenario_access_tcase(void) {
  TCase *tc = tcase_create("access");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, getters_types);
  tcase_add_test(tc, getters_missing);
  tcase_add_test(tc, set_each_type);
  tcase_add_test(tc, set_type_change_and_unknown);
  tcase_add_test(tc, set_errors);
  tcase_add_test(tc, set_without_file);
  tcase_add_test(tc, unknown_keys);
  tcase_add_test(tc, paths);
  tcase_add_test(tc, errorf_locations);
  return tc;
}
