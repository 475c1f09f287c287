/* csv_suite: the CSV reader under commands.csv and trajectory.csv (rig/runtime/csv.c): lines with their
   end of line removed and NUL bytes and a cut last line flagged, fields counted beyond the bound,
   the named columns, and the two number forms (strtod's, and the stricter one the logs are
   written in); the logs' shortest round-trip doubles (rig/runtime/fmt.h). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "csv.h"
#include "fmt.h"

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

/* the logs' number form (fmt.h): every double reads back to itself, in what the strict reader
   of commands.csv takes, never longer than %.17g's and never longer than WMR_FMT_DOUBLE_MAX */
START_TEST(test_shortest_doubles) {
  static const double special[] = {0.0, -0.0, 0.1, 1.0 / 3.0, -2.5, 1e-5, 1e16, 1e22, 123456789012345680.0, 5e-324,
                                   -2.2250738585072014e-308, 1.7976931348623157e308, 4.999999999999999, 100.0};
  unsigned long long x = 0x9E3779B97F4A7C15ull;
  char buf[WMR_FMT_DOUBLE_MAX + 1], ref[40];
  for (int k = 0; k < 200000; k++) {
    double v;
    if (k < (int)(sizeof special / sizeof special[0])) v = special[k];
    else { /* random bit patterns: every exponent and mantissa, the non-finite ones skipped */
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      memcpy(&v, &x, sizeof v);
      if (!isfinite(v)) continue;
    }
    const size_t n = wmr_fmt_double(buf, v);
    ck_assert(n >= 1 && n <= WMR_FMT_DOUBLE_MAX);
    buf[n] = '\0';
    double back = 1.0;
    ck_assert_msg(wmr_csv_decimal(buf, &back) == 0, "'%s' is not what the strict reader takes", buf);
    ck_assert_msg(memcmp(&back, &v, sizeof v) == 0, "'%s' reads back as %.17g, not %.17g", buf, back, v);
    ck_assert_msg(n <= (size_t)snprintf(ref, sizeof ref, "%.17g", v), "'%s' is longer than %%.17g's '%s'", buf, ref);
  }
  /* non-finite values as printf spells them */
  ck_assert_int_eq(wmr_fmt_double(buf, INFINITY), 3);
  ck_assert(memcmp(buf, "inf", 3) == 0);
  ck_assert_int_eq(wmr_fmt_double(buf, -INFINITY), 4);
  ck_assert(memcmp(buf, "-inf", 4) == 0);
  ck_assert_int_eq(wmr_fmt_double(buf, NAN), 3);
  ck_assert(memcmp(buf, "nan", 3) == 0);
}
END_TEST

Suite *csv_suite(void) {
  Suite *s = suite_create("csv");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_lines);
  tcase_add_test(tc, test_fields);
  tcase_add_test(tc, test_numbers);
  tcase_add_test(tc, test_shortest_doubles);
  /* 200,000 round trips: 1-2 s in the release build, 4-6 s under ASan on a loaded machine, past
     Check's default of 4 s */
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  return s;
}
