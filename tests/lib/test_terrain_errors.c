/* terrain_suite's error paths: off-terrain queries, the arguments of the spline and analytic set-ups. */
#include "test_terrain.h"

/* ---------------------------------------------------------------- errors */

static void assert_zeroed(const double *jet) {
  for (int k = 0; k < WMR_JET_N; k++) ck_assert_msg(jet[k] == 0.0, "jet[%d] = %g", k, jet[k]);
}

/* Off-domain queries return WMR_ERR_OFF_TERRAIN and zero the jet (documented choice). */
START_TEST(test_off_terrain) {
  const int nx = 8, ny = 6;
  double *z = random_grid(nx, ny, 3, 0.0, 1.0);
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, 2.0, -1.0, 0.5, 0.25, z), WMR_OK);
  const double x1 = s.t.xmax, y1 = s.t.ymax; /* 5.5, 0.25 */
  double jet[WMR_JET_N];
  const double out[][2] = {{2.0 - 1e-6, 0.0}, {x1 + 1e-6, 0.0}, {3.0, -1.0 - 1e-6},
                           {3.0, y1 + 1e-6},  {-1e300, 0.0},    {3.0, 1e300},
                           {x1 + 1e-10, y1}};
  for (size_t n = 0; n < sizeof out / sizeof out[0]; n++) {
    for (int k = 0; k < WMR_JET_N; k++) jet[k] = 7.0;
    ck_assert_int_eq(wmr_terrain_jet(&s.t, out[n][0], out[n][1], jet), WMR_ERR_OFF_TERRAIN);
    assert_zeroed(jet);
  }
  /* within the 1e-12 relative slack: accepted, evaluated on the boundary piece */
  jet_ok(&s.t, 2.0 - 1e-13, y1 + 1e-14, jet);
  ck_assert(isfinite(jet[WMR_JET_F]));
  const double bad[] = {NAN, INFINITY, -INFINITY};
  for (int n = 0; n < 3; n++) {
    for (int k = 0; k < WMR_JET_N; k++) jet[k] = 7.0;
    ck_assert_int_eq(wmr_terrain_jet(&s.t, bad[n], 0.0, jet), WMR_ERR_NONFINITE);
    assert_zeroed(jet);
    ck_assert_int_eq(wmr_terrain_jet(&s.t, 3.0, bad[n], jet), WMR_ERR_NONFINITE);
    assert_zeroed(jet);
  }
  ck_assert_int_eq(wmr_terrain_jet(NULL, 3.0, 0.0, jet), WMR_ERR_ARG);
  assert_zeroed(jet);
  ck_assert_int_eq(wmr_terrain_jet(&s.t, 3.0, 0.0, NULL), WMR_ERR_ARG);
  /* a corrupted kind */
  wmr_terrain bogus = s.t;
  bogus.kind = 42;
  ck_assert_int_eq(wmr_terrain_jet(&bogus, 3.0, 0.0, jet), WMR_ERR_ARG);

  /* analytic terrains: unbounded by default, a bounded domain set by the caller is honoured */
  wmr_terrain p;
  ck_assert_int_eq(wmr_terrain_plane(&p, 0, 0.1, 0.1), WMR_OK);
  jet_ok(&p, -1e12, 1e12, jet);
  p.xmax = 1.0;
  ck_assert_int_eq(wmr_terrain_jet(&p, 1.5, 0.0, jet), WMR_ERR_OFF_TERRAIN);
  assert_zeroed(jet);
  /* overflow is reported, never returned as inf/NaN */
  ck_assert_int_eq(wmr_terrain_plane(&p, 0, 1e300, 0), WMR_OK);
  ck_assert_int_eq(wmr_terrain_jet(&p, 1e10, 0.0, jet), WMR_ERR_NONFINITE);
  assert_zeroed(jet);
  spline_free(&s);
  free(z);
}
END_TEST

START_TEST(test_assign_errors) {
  const int nx = 9, ny = 7;
  double *z = random_grid(nx, ny, 17, 0.0, 1.0);
  const size_t need = wmr_terrain_spline_size(nx, ny);
  /* documented size: 8 ((nx+4)(ny+4) + 2 + 16 (nx+ny+8)) + 4 (nx+ny+8), rounded up to 8 */
  size_t expect = 8 * ((size_t)(nx + 4) * (ny + 4) + 2 + 16 * (nx + ny + 8)) + 4 * (nx + ny + 8);
  expect = (expect + 7) / 8 * 8;
  ck_assert_uint_eq(need, expect);
  ck_assert_uint_eq(wmr_terrain_spline_size(4, 10), 0);
  ck_assert_uint_eq(wmr_terrain_spline_size(10, 4), 0);
  ck_assert_uint_eq(wmr_terrain_spline_size(-5, 10), 0);
  ck_assert_uint_eq(wmr_terrain_spline_size(1 << 30, 1 << 30), 0);
  double *mem = malloc(need + 16);
  wmr_terrain t;
  memset(&t, 0xA5, sizeof t);
  wmr_terrain t0 = t;
#define ASSIGN(m, sz, nx_, ny_, hx_, hy_, zz) \
  wmr_terrain_spline_assign(&t, (m), (sz), (nx_), (ny_), 0.0, 0.0, (hx_), (hy_), (zz))
  ck_assert_int_eq(ASSIGN(mem, need - 1, nx, ny, 0.1, 0.1, z), WMR_ERR_MEMORY);
  ck_assert_int_eq(ASSIGN((char *)mem + 4, need, nx, ny, 0.1, 0.1, z), WMR_ERR_MEMORY);
  ck_assert_int_eq(ASSIGN(mem, need, 4, ny, 0.1, 0.1, z), WMR_ERR_ARG);
  ck_assert_int_eq(ASSIGN(mem, need, nx, 4, 0.1, 0.1, z), WMR_ERR_ARG);
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.0, 0.1, z), WMR_ERR_ARG);
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.1, -0.1, z), WMR_ERR_ARG);
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, NAN, 0.1, z), WMR_ERR_NONFINITE);
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.1, INFINITY, z), WMR_ERR_NONFINITE);
  ck_assert_int_eq(ASSIGN(NULL, need, nx, ny, 0.1, 0.1, z), WMR_ERR_ARG);
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.1, 0.1, NULL), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_spline_assign(NULL, mem, need, nx, ny, 0, 0, 0.1, 0.1, z),
                   WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_spline_assign(&t, mem, need, nx, ny, NAN, 0, 0.1, 0.1, z),
                   WMR_ERR_NONFINITE);
  const double badz[] = {NAN, INFINITY, -INFINITY};
  for (int n = 0; n < 3; n++) {
    z[nx * 3 + 5] = badz[n];
    ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.1, 0.1, z), WMR_ERR_NONFINITE);
  }
  ck_assert(memcmp(&t, &t0, sizeof t) == 0); /* *t untouched by every failed assign */
  z[nx * 3 + 5] = 0.5;
  ck_assert_int_eq(ASSIGN(mem, need, nx, ny, 0.1, 0.1, z), WMR_OK);
  /* huge alternating heights: the coefficients overflow => reported, not NaN */
  for (int k = 0; k < nx * ny; k++) z[k] = (k % 2 ? 1.0 : -1.0) * 1.7e308;
  wmr_status st = ASSIGN(mem, need, nx, ny, 0.1, 0.1, z);
  ck_assert(st == WMR_ERR_NONFINITE || st == WMR_OK);
  if (st == WMR_OK) {
    double jet[WMR_JET_N];
    st = wmr_terrain_jet(&t, 0.35, 0.25, jet);
    for (int k = 0; k < WMR_JET_N; k++) ck_assert(isfinite(jet[k]));
  }
#undef ASSIGN
  free(mem);
  free(z);
}
END_TEST

START_TEST(test_analytic_errors) {
  wmr_terrain t;
  wmr_sine_term s[WMR_TERRAIN_MAX_TERMS + 1];
  wmr_bump_term b[WMR_TERRAIN_MAX_TERMS + 1];
  memset(s, 0, sizeof s);
  for (int k = 0; k <= WMR_TERRAIN_MAX_TERMS; k++) b[k] = (wmr_bump_term){1.0, 0.0, 0.0, 1.0};
  ck_assert_int_eq(wmr_terrain_plane(NULL, 0, 0, 0), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_plane(&t, NAN, 0, 0), WMR_ERR_NONFINITE);
  ck_assert_int_eq(wmr_terrain_plane(&t, 0, INFINITY, 0), WMR_ERR_NONFINITE);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, WMR_TERRAIN_MAX_TERMS + 1, s, 0, NULL), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, WMR_TERRAIN_MAX_TERMS + 1, b), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, -1, s, 0, NULL), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 1, NULL, 0, NULL), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, 1, NULL), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, 0, NULL), WMR_OK); /* flat at z0 */
  b[0].sigma = 0.0;
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, 1, b), WMR_ERR_ARG);
  b[0].sigma = NAN;
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, 1, b), WMR_ERR_NONFINITE);
  b[0].sigma = 1.0;
  s[0].kx = INFINITY;
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 1, s, 0, NULL), WMR_ERR_NONFINITE);
  /* a corrupted term count is caught at evaluation */
  ck_assert_int_eq(wmr_terrain_sines(&t, 0, 0, NULL, 1, b), WMR_OK);
  t.nbumps = 1000;
  double jet[WMR_JET_N];
  ck_assert_int_eq(wmr_terrain_jet(&t, 0, 0, jet), WMR_ERR_ARG);
  assert_zeroed(jet);
}
END_TEST

TCase *terrain_errors_tcase(void) {
  TCase *tc = tcase_create("errors");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_off_terrain);
  tcase_add_test(tc, test_assign_errors);
  tcase_add_test(tc, test_analytic_errors);
  return tc;
}
