/* fit_report_suite: wmr-fit's report: the names of NLopt's results, and scenario_fitted.toml
   (tools/fit/fit_fitted.c: a fitted key replaced in its table, one missing inserted after the table's
   header, a dotted key, the table appended when missing). fit.json's writer: test_json.c. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fit_fitted.h"
#include "fit_report.h"

START_TEST(test_result_names) {
  ck_assert_str_eq(fit_result_name(NLOPT_XTOL_REACHED), "NLOPT_XTOL_REACHED");
  ck_assert_str_eq(fit_result_name(NLOPT_ROUNDOFF_LIMITED), "NLOPT_ROUNDOFF_LIMITED");
  ck_assert_str_eq(fit_result_name((nlopt_result)42), "NLOPT_UNKNOWN");
  ck_assert_str_eq(fit_algo_names[2], "isres+bobyqa");
}
END_TEST

static char *slurp(const char *path) {
  FILE *f = fopen(path, "r");
  ck_assert_ptr_nonnull(f);
  static char text[4096];
  size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = '\0';
  fclose(f);
  return text;
}

/* scenario_fitted.toml of the scenario text with k_1 = 11.5, c_2 = 0.25 fitted; NULL when
   refused, with the message in fit_err */
static char fit_err[1024];
static const char *fitted(const char *scenario_text, const char *terrain_abs) {
  char in[64] = "/tmp/wmr_fit_XXXXXX", out[80];
  int fd = mkstemp(in);
  ck_assert_int_ge(fd, 0);
  ck_assert_int_eq(write(fd, scenario_text, strlen(scenario_text)), (ssize_t)strlen(scenario_text));
  close(fd);
  snprintf(out, sizeof out, "%s.out", in);
  static problem P;
  memset(&P, 0, sizeof P);
  P.np = 2;
  strcpy(P.pname[0], "k_1");
  strcpy(P.pname[1], "c_2");
  const double x[2] = {11.5, 0.25};
  char *sets[1] = {(char *)"solver.dt=0.002"};
  fit_err[0] = '\0';
  const int rc = fit_write_fitted(&P, in, "robot", terrain_abs, x, 1, sets, out, fit_err, sizeof fit_err);
  unlink(in);
  if (rc == -2) {
    ck_assert_msg(access(out, F_OK) != 0, "a refused scenario_fitted.toml was written");
    ck_assert_msg(fit_err[0] && !strchr(fit_err, '\n'), "refused without a one-line message: '%s'", fit_err);
    return NULL;
  }
  ck_assert_msg(rc == 0, "fit_write_fitted: %d (%s)", rc, fit_err);
  const char *text = slurp(out);
  unlink(out);
  return strstr(text, "written in\n# (wmr-fit ran with --set solver.dt=0.002, not written here)\n") + 11;
}

START_TEST(test_fitted_scenario) {
  /* k_1 in the table, c_2 missing: replaced in place, inserted after the header */
  ck_assert_str_eq(fitted("model = \"robot\"\n[robot]\nk_1 = 3  # old\nwheel_mass = 1\n[solver]\ndt = 0.001\n", NULL),
                   "# (wmr-fit ran with --set solver.dt=0.002, not written here)\n"
                   "model = \"robot\"\n[robot]\nc_2 = 0.25  # fitted by wmr-fit\nk_1 = 11.5  # fitted by wmr-fit\n"
                   "wheel_mass = 1\n[solver]\ndt = 0.001\n");
  /* dotted keys, no [robot] table: replaced in place, the rest added as dotted keys after them
     (TOML opens no [robot] after dotted keys defined it); a relative terrain.file made absolute */
  ck_assert_str_eq(fitted("robot.c_2 = 1\n[terrain]\nfile = \"hills.asc\"\n", "/abs/hills.asc"),
                   "# (wmr-fit ran with --set solver.dt=0.002, not written here)\n"
                   "robot.c_2 = 0.25  # fitted by wmr-fit\nrobot.k_1 = 11.5  # fitted by wmr-fit\n"
                   "[terrain]\nfile = \"/abs/hills.asc\"  # made absolute by wmr-fit\n");
  /* no robot table at all (only [robot.sub]): the missing ones in a [robot] appended; a header with
     spaces and a comment, a quoted key, the last line without its newline */
  ck_assert_str_eq(fitted("[ robot . sub ]  # x\n\"a\" = 1\n[solver]\ndt = 0.001", NULL),
                   "# (wmr-fit ran with --set solver.dt=0.002, not written here)\n"
                   "[ robot . sub ]  # x\n\"a\" = 1\n[solver]\ndt = 0.001\n"
                   "\n[robot]  # added by wmr-fit\nk_1 = 11.5  # fitted by wmr-fit\nc_2 = 0.25  # fitted by wmr-fit\n");
  /* the lines of a multi-line value are replaced by the one line; a quoted key is written bare; a
     text that looks like a header inside a multi-line string is no header */
  ck_assert_str_eq(fitted("note = \"\"\"\n[robot]\nk_1 = 5\n\"\"\"\n[ robot ]\n\"k_1\" = [\n  1,\n]  # odd\nc_2 = 2\n", NULL),
                   "# (wmr-fit ran with --set solver.dt=0.002, not written here)\n"
                   "note = \"\"\"\n[robot]\nk_1 = 5\n\"\"\"\n[ robot ]\nk_1 = 11.5  # fitted by wmr-fit\n"
                   "c_2 = 0.25  # fitted by wmr-fit\n");
  /* a fitted key, or terrain.file, inside an inline table: refused, nothing written */
  ck_assert_ptr_null(fitted("robot = {k_1 = 3, c_2 = 1}\n", NULL));
  ck_assert_ptr_nonnull(strstr(fit_err, "key 'robot.k_1' ("));
  ck_assert_ptr_nonnull(strstr(fit_err, ":1) is inside an inline table"));
  ck_assert_ptr_null(fitted("terrain = {kind = \"dem\", file = \"h.asc\"}\n[robot]\nk_1 = 1\nc_2 = 1\n", "/abs/h.asc"));
  ck_assert_ptr_nonnull(strstr(fit_err, "key 'terrain.file' ("));
  /* [robot] only as an inline table, missing parameters: refused (they cannot be added to it) */
  ck_assert_ptr_null(fitted("robot = {mass = 3}\n", NULL));
  ck_assert_str_eq(fit_err, "[robot] is an inline table, to which wmr-fit cannot add the parameters it does not set");
  /* a scenario the module refuses (an empty inline table sets no key) is not edited */
  ck_assert_ptr_null(fitted("robot = {}\n", NULL));
  ck_assert_ptr_nonnull(strstr(fit_err, "reading the scenario again: "));
  ck_assert_ptr_nonnull(strstr(fit_err, ":1: key 'robot': empty inline tables are not supported"));
}
END_TEST

Suite *fit_report_suite(void) {
  Suite *s = suite_create("fit_report");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_result_names);
  tcase_add_test(tc, test_fitted_scenario);
  suite_add_tcase(s, tc);
  return s;
}
