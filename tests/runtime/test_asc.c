/* asc_suite: the ESRI ASCII grid reader (rig/runtime/dem_asc.c): round trip, origin conventions, every
   malformed case with the line it must name, and rig/terrains/hills.asc itself. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dem_asc.h"

/* Writes text to a fresh temp file; returns its path in buf. */
static void write_temp(char buf[64], const char *text) {
  strcpy(buf, "/tmp/wmr_asc_XXXXXX");
  int fd = mkstemp(buf);
  ck_assert_int_ge(fd, 0);
  FILE *f = fdopen(fd, "w");
  ck_assert_ptr_nonnull(f);
  ck_assert_int_eq(fputs(text, f) >= 0, 1);
  ck_assert_int_eq(fclose(f), 0);
}

/* 6 columns x 5 rows; value at file row r (north first), column c is 10 r + c + 0.25. */
#define GOOD_DATA                      \
  "0.25 1.25 2.25 3.25 4.25 5.25\n"    \
  "10.25 11.25 12.25 13.25 14.25 15.25\n" \
  "20.25 21.25 22.25 23.25 24.25 25.25\n" \
  "30.25 31.25 32.25 33.25 34.25 35.25\n" \
  "40.25 41.25 42.25 43.25 44.25 45.25\n"

static void check_good(const wmr_dem *d) {
  ck_assert_int_eq(d->nx, 6);
  ck_assert_int_eq(d->ny, 5);
  ck_assert_ptr_nonnull(d->z);
  for (int j = 0; j < 5; j++)     /* row j of z is south to north: file row 4 - j */
    for (int i = 0; i < 6; i++) ck_assert(d->z[j * 6 + i] == 10.0 * (4 - j) + i + 0.25);
}

START_TEST(test_round_trip_corner) {
  char path[64], err[256];
  write_temp(path, "ncols 6\nnrows 5\nxllcorner 100.0\nyllcorner -20\ncellsize 0.5\n"
                   "NODATA_value -9999\n" GOOD_DATA);
  wmr_dem d;
  ck_assert_msg(wmr_dem_read(path, &d, err, sizeof err) == 0, "%s", err);
  check_good(&d);
  ck_assert(d.x0 == 100.25 && d.y0 == -19.75 && d.h == 0.5); /* corner + cellsize / 2 */
  ck_assert(d.has_nodata && d.nodata == -9999.0);
  /* the terrain interpolates the nodes at the right places */
  wmr_terrain t;
  void *mem = NULL;
  ck_assert_msg(wmr_dem_to_terrain(&d, &t, &mem, err, sizeof err) == 0, "%s", err);
  ck_assert_ptr_nonnull(mem);
  double jet[WMR_JET_N];
  ck_assert_int_eq(wmr_terrain_jet(&t, 100.25 + 2 * 0.5, -19.75 + 4 * 0.5, jet), WMR_OK);
  ck_assert(fabs(jet[WMR_JET_F] - 2.25) < 1e-12); /* north row, column 3 */
  ck_assert_int_eq(wmr_terrain_jet(&t, 100.25 + 5 * 0.5, -19.75, jet), WMR_OK);
  ck_assert(fabs(jet[WMR_JET_F] - 45.25) < 1e-12); /* south-east corner */
  ck_assert(fabs(t.xmax - 102.75) < 1e-12 && fabs(t.ymax - (-17.75)) < 1e-12);
  free(mem);
  wmr_dem_free(&d);
  ck_assert_ptr_null(d.z);
  unlink(path);
}
END_TEST

START_TEST(test_round_trip_center_case_crlf) {
  char path[64], err[256];
  /* keys in any case and order, no NODATA, CRLF endings, blank lines, tabs */
  write_temp(path, "CELLSIZE 0.5\r\nNRows\t5\r\nncols 6\r\nXLLCENTER 100.0\r\n"
                   "yllCenter -20\r\n\r\n"
                   "0.25 1.25 2.25 3.25 4.25 5.25\r\n"
                   "10.25\t11.25 12.25 13.25 14.25 15.25   \r\n"
                   "20.25 21.25 22.25 23.25 24.25 25.25\r\n\r\n"
                   "30.25 31.25 32.25 33.25 34.25 35.25\r\n"
                   "40.25 41.25 42.25 43.25 44.25 45.25\r\n\r\n");
  wmr_dem d;
  ck_assert_msg(wmr_dem_read(path, &d, err, sizeof err) == 0, "%s", err);
  check_good(&d);
  ck_assert(d.x0 == 100.0 && d.y0 == -20.0 && d.h == 0.5); /* centres as given */
  ck_assert(!d.has_nodata);
  wmr_dem_free(&d);
  unlink(path);
}
END_TEST

typedef struct {
  const char *text;
  int line;           /* the line the message must name */
  const char *needle; /* and a piece of it */
} bad_case;

#define HDR "ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n"
#define R1 "0 1 2 3 4 5\n"

static const bad_case bad_cases[] = {
    /* data */
    {HDR R1 R1 "0 -9999 2 3 4 5\n" R1 R1, 9, "row 3, column 2: NODATA value (-9999) not allowed"},
    {HDR R1 R1 R1 R1 "0 1 2 3 4 -9999.0\n", 11, "row 5, column 6: NODATA value (-9999)"},
    {HDR R1 "0 1 2 3 4\n" R1 R1 R1, 8, "row 2 too short: 5 values, ncols is 6"},
    {HDR R1 R1 R1 "0 1 2 3 4 5 6 7\n" R1, 10, "row 4: too many values (8, ncols is 6)"},
    {HDR R1 R1 R1 R1, 10, "too few rows: 4 at end of file, nrows is 5"},
    {HDR R1 R1 R1 R1 R1 R1, 12, "too many rows: row 6, nrows is 5"},
    {HDR R1 R1 "0 1 abc 3 4 5\n" R1 R1, 9, "row 3, column 3: not a number 'abc'"},
    {HDR R1 "0 1 2 3 4 1.5x\n" R1 R1 R1, 8, "row 2, column 6: not a number '1.5x'"},
    {HDR "inf 1 2 3 4 5\n" R1 R1 R1 R1, 7, "row 1, column 1: non-finite value 'inf'"},
    {HDR R1 R1 R1 "0 1 2 nan 4 5\n" R1, 10, "row 4, column 4: non-finite value 'nan'"},
    {HDR R1 R1 R1 R1 "0 1 2 3 1e999 5\n", 11, "row 5, column 5: non-finite value '1e999'"},
    {HDR R1 R1 "cellsize 2\n" R1 R1, 9, "header key cellsize after the data rows"},
    /* header */
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\n" R1, 5, "missing header key cellsize"},
    {"nrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\n" R1, 5, "missing header key ncols"},
    {"ncols 6\nnrows 5\nyllcorner 0\ncellsize 1\n\n" R1, 6, "missing header key xllcorner or"},
    {"ncols 6\nnrows 5\nxllcenter 0\ncellsize 1\n" R1, 5, "missing header key yllcorner or"},
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 0\n" R1, 5, "cellsize: must be > 0"},
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize -1\n" R1, 5, "cellsize: must be > 0"},
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize inf\n" R1, 5, "cellsize: non-finite"},
    {"ncols 6.5\nnrows 5\n", 1, "ncols: not a positive integer '6.5'"},
    {"ncols 6\nnrows 0\n", 2, "nrows: not a positive integer '0'"},
    {"ncols 6\nnrows\n", 2, "nrows: missing value"},
    {"ncols 6\nnrows 5 7\n", 2, "nrows: unexpected text '7' after the value"},
    {"ncols 6\nnrows 5\nxllcorner x1\n", 3, "xllcorner: not a number 'x1'"},
    {"ncols 6\nnrows 5\nncols 6\n", 3, "ncols: duplicate header key"},
    {"ncols 6\nnrows 5\nxllcorner 0\nxllcenter 0\n", 4, "xllcenter: duplicate header key (xllcorner"},
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata 3\n" R1, 6,
     "unknown header key 'nodata'"},
    {"ncols 6\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value none\n", 6,
     "NODATA_value: not a number 'none'"},
    {"", 1, "no data rows"},
    {"ncols 6\nnrows 5\n", 2, "no data rows"},
};

START_TEST(test_malformed) {
  const bad_case *c = &bad_cases[_i];
  char path[64], err[256], want[128];
  write_temp(path, c->text);
  wmr_dem d;
  memset(&d, 0x5A, sizeof d);
  ck_assert_int_eq(wmr_dem_read(path, &d, err, sizeof err), -1);
  ck_assert_ptr_null(d.z); /* zeroed on error: wmr_dem_free is safe */
  ck_assert_int_eq(d.nx, 0);
  wmr_dem_free(&d);
  snprintf(want, sizeof want, "%s:%d: ", path, c->line);
  ck_assert_msg(strncmp(err, want, strlen(want)) == 0, "case %d: '%s' does not start with '%s'",
                _i, err, want);
  ck_assert_msg(strstr(err, c->needle) != NULL, "case %d: '%s' lacks '%s'", _i, err, c->needle);
  ck_assert_msg(strchr(err, '\n') == NULL, "case %d: message is not one line", _i);
  unlink(path);
}
END_TEST

START_TEST(test_misc_errors) {
  char err[256];
  wmr_dem d;
  ck_assert_int_eq(wmr_dem_read("/nonexistent/dir/x.asc", &d, err, sizeof err), -1);
  ck_assert(strstr(err, "/nonexistent/dir/x.asc: cannot open") == err);
  ck_assert_int_eq(wmr_dem_read(NULL, &d, err, sizeof err), -1);
  ck_assert_int_eq(wmr_dem_read("/nonexistent", NULL, NULL, 0), -1);
  /* a tiny buffer truncates, never overflows */
  char small[8];
  ck_assert_int_eq(wmr_dem_read("/nonexistent/dir/x.asc", &d, small, sizeof small), -1);
  ck_assert_int_eq((int)strlen(small), 7);
  /* a valid file that the spline cannot take (4 columns < 5) */
  char path[64];
  write_temp(path, "ncols 4\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\n"
                   "1 2 3 4\n1 2 3 4\n1 2 3 4\n1 2 3 4\n1 2 3 4\n");
  ck_assert_int_eq(wmr_dem_read(path, &d, err, sizeof err), 0);
  wmr_terrain t;
  void *mem = (void *)1;
  ck_assert_int_eq(wmr_dem_to_terrain(&d, &t, &mem, err, sizeof err), WMR_ERR_ARG);
  ck_assert_ptr_null(mem);
  ck_assert(strstr(err, "needs ncols, nrows >= 5") != NULL);
  ck_assert_int_eq(wmr_dem_to_terrain(NULL, &t, &mem, err, sizeof err), WMR_ERR_ARG);
  wmr_dem_free(&d);
  wmr_dem_free(NULL);
  unlink(path);
}
END_TEST

/* The shipped terrain: 101 x 101 nodes, x = -1, ..., 9 and y = -5, ..., 5 at 0.1 m; heights near
   2 m. Tests run from the repository root (as `make test` does). */
/* The grid's memory follows the values read, not the header: a few bytes claiming 10^8 cells
   are refused for what they are (too few rows), without asking for 0.8 GB first (found by
   tests/fuzz/fuzz_dem.c: libFuzzer's out-of-memory, an abort under ASan's defaults). And a
   header whose grid and spline could not fit in this machine's memory at all (10^10 cells,
   ~150 GB) is refused at its first data line, before anything is allocated. */
START_TEST(test_huge_header_small_file) {
  char path[64], err[256];
  write_temp(path, "ncols 10000\nnrows 10000\nxllcenter 0\nyllcenter 0\ncellsize 1\n1 2 3\n");
  wmr_dem d;
  ck_assert_int_eq(wmr_dem_read(path, &d, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "row 1 too short: 3 values, ncols is 10000"));
  ck_assert_ptr_null(d.z);
  unlink(path);
  write_temp(path, "ncols 100000\nnrows 100000\nxllcenter 0\nyllcenter 0\ncellsize 1\n1 2 3\n");
  ck_assert_int_eq(wmr_dem_read(path, &d, err, sizeof err), -1);
  ck_assert_msg(strstr(err, ":6: a 100000 x 100000 grid needs ") && strstr(err, "more than this machine's"), "%s", err);
  ck_assert_ptr_null(d.z);
  unlink(path);
}
END_TEST

START_TEST(test_hills_asc) {
  char err[256];
  wmr_dem d;
  const char *path = "rig/terrains/hills.asc";
  ck_assert_msg(wmr_dem_read(path, &d, err, sizeof err) == 0, "%s (run from the repo root)", err);
  ck_assert_int_eq(d.nx, 101);
  ck_assert_int_eq(d.ny, 101);
  ck_assert(d.x0 == -1.0 && d.y0 == -5.0 && d.h == 0.1);
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (int k = 0; k < 101 * 101; k++) {
    lo = fmin(lo, d.z[k]);
    hi = fmax(hi, d.z[k]);
  }
  ck_assert(lo > 1.6 && hi < 2.4 && hi - lo > 0.2);
  wmr_terrain t;
  void *mem;
  ck_assert_msg(wmr_dem_to_terrain(&d, &t, &mem, err, sizeof err) == 0, "%s", err);
  ck_assert(fabs(t.xmax - 9.0) < 1e-12 && fabs(t.ymax - 5.0) < 1e-12);
  double smax = 0.0, jet[WMR_JET_N];
  for (int j = 0; j <= 200; j++)
    for (int i = 0; i <= 200; i++) {
      ck_assert_int_eq(wmr_terrain_jet(&t, -1.0 + i * 0.05, -5.0 + j * 0.05, jet), WMR_OK);
      smax = fmax(smax, hypot(jet[WMR_JET_FX], jet[WMR_JET_FY]));
    }
  ck_assert_msg(smax > 0.15 && smax < 0.3, "max slope %g", smax);
  /* the formula of tools/make_dem.py at an off-node point, through the spline */
  const double x = 3.33, y = -2.77, pi = 3.14159265358979323846;
  const double zf = 2.0 + 0.16 * sin(2 * pi * x / 6 + 0.5) * cos(2 * pi * y / 7 - 0.3) +
                    0.04 * sin(2 * pi * (x + 0.6 * y) / 6.0 + 1.1) +
                    0.14 * exp(-((x - 6.5) * (x - 6.5) + (y - 4) * (y - 4)) / (2 * 1.2 * 1.2));
  ck_assert_int_eq(wmr_terrain_jet(&t, x, y, jet), WMR_OK);
  ck_assert_msg(fabs(jet[WMR_JET_F] - zf) < 2e-6, "spline %.9f formula %.9f", jet[WMR_JET_F], zf);
  free(mem);
  wmr_dem_free(&d);
}
END_TEST

Suite *asc_suite(void) {
  Suite *s = suite_create("asc");
  TCase *tc = tcase_create("asc");
  tcase_add_test(tc, test_round_trip_corner);
  tcase_add_test(tc, test_round_trip_center_case_crlf);
  tcase_add_loop_test(tc, test_malformed, 0, (int)(sizeof bad_cases / sizeof bad_cases[0]));
  tcase_add_test(tc, test_misc_errors);
  tcase_add_test(tc, test_huge_header_small_file);
  tcase_add_test(tc, test_hills_asc);
  suite_add_tcase(s, tc);
  return s;
}
