/* The scenario module's Check suite (scenario_suite) is in three files: test_scenario.c (values,
   structure, the TOML forms and the file order), test_scenario_errors.c (what is refused, with its
   line), test_scenario_access.c (getters, --set, unknown keys, paths). Each includes these
   fixtures (one temporary directory per test; the state is each file's own, so each file's
   tests are a TCase of their own, with the fixture of their file). */
#ifndef WMR_TEST_SCENARIO_H
#define WMR_TEST_SCENARIO_H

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

static __attribute__((unused)) void setup(void) {
  strcpy(g_dir, "/tmp/wmr_scn_XXXXXX");
  ck_assert_ptr_nonnull(mkdtemp(g_dir));
  snprintf(g_path, sizeof g_path, "%s/scn.toml", g_dir);
  err[0] = '\0';
}

static __attribute__((unused)) void teardown(void) {
  unlink(g_path);
  rmdir(g_dir);
}

static __attribute__((unused)) void write_file(const char *path, const char *text, size_t len) {
  FILE *f = fopen(path, "wb");
  ck_assert_ptr_nonnull(f);
  ck_assert_uint_eq(fwrite(text, 1, len, f), len);
  ck_assert_int_eq(fclose(f), 0);
}

/* Writes text to g_path and loads it. */
static __attribute__((unused)) int load_text(wmr_scn *s, const char *text) {
  write_file(g_path, text, strlen(text));
  err[0] = '\0';
  return wmr_scn_load(s, g_path, err, sizeof err);
}

/* The file must fail to load with exactly "g_path:LINE: msg" (msg may be a prefix of the rest when
   it ends in '*'). */
static __attribute__((unused)) void expect_load_error_at(const char *text, int line, const char *msg, int lineno) {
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
static __attribute__((unused)) void expect_toml_error_at(const char *text, int line, const char *part, int lineno) {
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

static __attribute__((unused)) void expect_ok(wmr_scn *s, const char *text) {
  int rc = load_text(s, text);
  ck_assert_msg(rc == 0, "unexpected error: %s", err);
}


/* scenario_suite's cases of test_scenario_errors.c and test_scenario_access.c, each with the
   fixtures of its own file */
TCase *scenario_errors_tcase(void);
TCase *scenario_access_tcase(void);

#endif
