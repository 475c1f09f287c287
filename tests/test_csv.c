/* csv_suite: the CSV reader under commands.csv and trajectory.csv (rig/csv.c): lines with their
   end of line removed and NUL bytes and a cut last line flagged, fields counted beyond the bound,
   the named columns, and the two number forms (strtod's, and the stricter one %.17g writes). */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "csv.h"

static char g_path[64];

static void write_file(const char *bytes, size_t n) {
  snprintf(g_path, sizeof g_path, "/tmp/wmr-test-csv-XXXXXX");
  int fd = mkstemp(g_path);
  ck_assert_int_ge(fd, 0);
  ck_assert_int_eq(write(fd, bytes, n), (ssize_t)n);
  close(fd);
}

START_TEST(test_lines) {
  static const char text[] = "a,b\r\n\n1,2\nx\0y\nlast";
  write_file(text, sizeof text - 1);
  wmr_csv c;
  ck_assert_int_eq(wmr_csv_open(&c, g_path), 0);
  ck_assert_int_eq(wmr_csv_next(&c), 1);
  ck_assert_str_eq(c.line, "a,b"); /* "\r\n" removed */
  ck_assert(c.lineno == 1 && c.len == 3 && c.flags == 0);
  ck_assert_int_eq(wmr_csv_next(&c), 1);
  ck_assert(c.len == 0 && c.flags == 0);
  ck_assert_int_eq(wmr_csv_next(&c), 1);
  ck_assert_str_eq(c.line, "1,2");
  ck_assert_int_eq(wmr_csv_next(&c), 1);
  ck_assert(c.lineno == 4 && c.len == 3 && c.flags == WMR_CSV_NUL);
  ck_assert_int_eq(wmr_csv_next(&c), 1);
  ck_assert(c.flags == WMR_CSV_CUT && c.len == 4 && memcmp(c.line, "last", 4) == 0);
  ck_assert_int_eq(wmr_csv_next(&c), 0);
  ck_assert_int_eq(wmr_csv_error(&c), 0);
  wmr_csv_close(&c);
  wmr_csv_close(&c); /* twice: harmless */
  unlink(g_path);
  ck_assert_int_eq(wmr_csv_open(&c, "/nonexistent/x.csv"), -1);
  wmr_csv_close(&c);
}
END_TEST

START_TEST(test_fields) {
  char line[] = "t,x,,t,y";
  char *f[3];
  ck_assert_int_eq(wmr_csv_split(line, f, 3), 5); /* all counted, 3 kept */
  ck_assert_str_eq(f[0], "t");
  ck_assert_str_eq(f[2], "");
  char hdr[] = "t,q,qd,q";
  char *h[8];
  const int n = wmr_csv_split(hdr, h, 8);
  ck_assert_int_eq(wmr_csv_col(h, n, "qd"), 2);
  ck_assert_int_eq(wmr_csv_col(h, n, "q"), 1); /* the first */
  ck_assert_int_eq(wmr_csv_col(h, n, "u"), -1);
  int a = -1, b = -1;
  ck_assert_int_eq(wmr_csv_dup(h, n, &a, &b), 0);
  ck_assert(a == 1 && b == 3);
  ck_assert_int_eq(wmr_csv_dup(h, 3, &a, &b), -1);
}
END_TEST

START_TEST(test_numbers) {
  double v = 0;
  /* both forms: what %.17g writes */
  const char *ok[] = {"0", "-0.5", "1.5e-300", "1E+10", ".5", "5."};
  for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
    ck_assert_msg(wmr_csv_decimal(ok[i], &v) == 0 && wmr_csv_num(ok[i], &v) == 0, "%s", ok[i]);
    ck_assert(v == strtod(ok[i], NULL));
  }
  /* strtod's other forms: the trajectory reader takes them, commands.csv does not */
  const char *loose[] = {"+1", " 1", "0x1p-2", "1e5"};
  for (size_t i = 0; i < 3; i++) ck_assert_msg(wmr_csv_num(loose[i], &v) == 0 && wmr_csv_decimal(loose[i], &v) == -1, "%s", loose[i]);
  /* neither: empty, partial, non-finite, overflow */
  const char *bad[] = {"", "-", "1x", "1,", "1e", "inf", "nan", "1e400", "."};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    ck_assert_msg(wmr_csv_num(bad[i], &v) == -1 && wmr_csv_decimal(bad[i], &v) == -1, "%s", bad[i]);
}
END_TEST

Suite *csv_suite(void) {
  Suite *s = suite_create("csv");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_lines);
  tcase_add_test(tc, test_fields);
  tcase_add_test(tc, test_numbers);
  suite_add_tcase(s, tc);
  return s;
}
