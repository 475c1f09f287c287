/* Fixtures of inputs_suite (test_inputs.c: polynomials, tables, limits; test_inputs_errors.c:
   what is refused): one temporary scenario file per test, readers that check the result. The
   state is each file's own (each file's tests are a TCase of their own, with this fixture). */
#ifndef WMR_TEST_INPUTS_H
#define WMR_TEST_INPUTS_H

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "inputs.h"
#include "scenario.h"

/* ------------------------------------------------------------ fixtures: one temp file per test */

static __attribute__((unused)) char g_path[64];
static __attribute__((unused)) char err[1024];
static __attribute__((unused)) const char *const k_names[] = {"tau_1", "tau_2", "tau_3"};
static __attribute__((unused)) wmr_input g_in[3];

static __attribute__((unused)) void setup(void) {
  strcpy(g_path, "/tmp/wmr_inputs_XXXXXX");
  int fd = mkstemp(g_path);
  ck_assert_int_ge(fd, 0);
  ck_assert_int_eq(close(fd), 0);
  err[0] = '\0';
}

static __attribute__((unused)) void teardown(void) { unlink(g_path); }

static __attribute__((unused)) void load_text(wmr_scn *s, const char *text) {
  FILE *f = fopen(g_path, "wb");
  ck_assert_ptr_nonnull(f);
  size_t len = strlen(text);
  ck_assert_uint_eq(fwrite(text, 1, len, f), len);
  ck_assert_int_eq(fclose(f), 0);
  int rc = wmr_scn_load(s, g_path, err, sizeof err);
  ck_assert_msg(rc == 0, "scenario did not load: %s", err);
}

/* Loads text, reads tau_1..tau_3 into g_in, which must succeed with every key used. */
static __attribute__((unused)) void read_ok(const char *text) {
  wmr_scn s;
  load_text(&s, text);
  int rc = wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err);
  ck_assert_msg(rc == 0, "unexpected error: %s", err);
  rc = wmr_scn_check_unused(&s, err, sizeof err);
  ck_assert_msg(rc == 0, "unexpected unused key: %s", err);
  wmr_scn_free(&s);
}

/* Reading must fail with exactly "g_path:LINE: key 'KEY': MSG" (LINE 0: "g_path: key ..."). */
static __attribute__((unused)) void expect_error_at(const char *text, int line, const char *key, const char *msg,
                            int lineno) {
  wmr_scn s;
  load_text(&s, text);
  err[0] = '\0';
  int rc = wmr_inputs_read(&s, k_names, 3, g_in, err, sizeof err);
  wmr_scn_free(&s);
  char want[1024];
  if (line > 0)
    snprintf(want, sizeof want, "%s:%d: key '%s': %s", g_path, line, key, msg);
  else
    snprintf(want, sizeof want, "%s: key '%s': %s", g_path, key, msg);
  ck_assert_msg(rc == -1, "test line %d: expected an error for <<%s>>", lineno, text);
  ck_assert_msg(strcmp(err, want) == 0, "test line %d: got '%s', want '%s'", lineno, err, want);
  ck_assert_msg(strchr(err, '\n') == NULL, "message is not one line: '%s'", err);
}
#define expect_error(text, line, key, msg) expect_error_at(text, line, key, msg, __LINE__)

/* The parser itself must reject the file at LINE (non-finite numbers never reach inputs.c). */
static __attribute__((unused)) void expect_load_error_at(const char *text, int line, int lineno) {
  wmr_scn s;
  FILE *f = fopen(g_path, "wb");
  ck_assert_ptr_nonnull(f);
  fputs(text, f);
  ck_assert_int_eq(fclose(f), 0);
  int rc = wmr_scn_load(&s, g_path, err, sizeof err);
  wmr_scn_free(&s);
  char want[128];
  snprintf(want, sizeof want, "%s:%d: ", g_path, line);
  ck_assert_msg(rc != 0, "test line %d: expected a load error for <<%s>>", lineno, text);
  ck_assert_msg(strncmp(err, want, strlen(want)) == 0, "test line %d: got '%s', want '%s...'",
                lineno, err, want);
}
#define expect_load_error(text, line) expect_load_error_at(text, line, __LINE__)

/* Bitwise equality (distinguishes nothing that == would accept except NaN, which never occurs
   here): the evaluation is exact at table points, so compare with ==. */
#define ck_assert_exact(a, b)                                                              \
  do {                                                                                     \
    double a_ = (a), b_ = (b);                                                             \
    ck_assert_msg(a_ == b_, "%s = %.17g, want %s = %.17g", #a, a_, #b, b_);                \
  } while (0)

/* inputs_suite's TCase of test_inputs_errors.c */
TCase *inputs_errors_tcase(void);

#endif
