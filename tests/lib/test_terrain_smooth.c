/* terrain_suite's smoothing spline (wmr_terrain_smooth_assign): lambda 0, quartics, monotony in lambda, GCV, errors. */
#include "test_terrain.h"

/* ---------------------------------------------------------------- smoothing spline */

/* A block for wmr_terrain_smooth_assign. */
static wmr_status smooth_make(spline_t *s, int nx, int ny, double x0, double y0, double hx,
                              double hy, const double *z, double lambda,
                              wmr_terrain_smooth_info *info) {
  size_t n = wmr_terrain_smooth_size(nx, ny);
  ck_assert(n >= wmr_terrain_spline_size(nx, ny));
  s->mem = malloc(n);
  ck_assert_ptr_nonnull(s->mem);
  return wmr_terrain_smooth_assign(&s->t, s->mem, n, nx, ny, x0, y0, hx, hy, z, lambda, info);
}

/* The reference terrain sampled on a grid, plus uniform noise of standard deviation sigma. */
static double *noisy_grid(wmr_terrain *ref, int nx, int ny, double x0, double y0, double hx,
                          double hy, double sigma, uint64_t seed) {
  double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  lcg_t g = {seed};
  double jet[WMR_JET_N];
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      ck_assert_int_eq(wmr_terrain_jet(ref, x0 + i * hx, y0 + j * hy, jet), WMR_OK);
      z[j * nx + i] = jet[WMR_JET_F] + sigma * sqrt(3.0) * lcg_range(&g, -1.0, 1.0);
    }
  return z;
}

START_TEST(test_smooth_lambda0_is_interpolation) {
  const int nx = 19, ny = 26;
  double *z = random_grid(nx, ny, 777, -1.0, 2.0);
  spline_t a, b;
  wmr_terrain_smooth_info info;
  ck_assert_int_eq(spline_make(&a, nx, ny, 0.5, -1.0, 0.2, 0.15, z), WMR_OK);
  ck_assert_int_eq(smooth_make(&b, nx, ny, 0.5, -1.0, 0.2, 0.15, z, 0.0, &info), WMR_OK);
  const size_t nc = (size_t)(nx + 4) * (size_t)(ny + 4) + 2; /* coefficients and 1/h */
  ck_assert(memcmp(a.mem, b.mem, nc * sizeof(double)) == 0);
  ck_assert(a.t.xmax == b.t.xmax && a.t.ymax == b.t.ymax && b.t.coef == b.mem);
  ck_assert(info.lambda == 0.0 && info.by_gcv == 0 && info.dof == (double)(nx * ny));
  /* and a tiny lambda is continuous with it (the same not-a-knot space) */
  /* the jet's distance to the interpolant is linear in lambda (random data are rough: ~7e-5
     relative at lambda / h^10 = 1e-12 in fxyy, measured) */
  double worst[2] = {0.0, 0.0};
  for (int e = 0; e < 2; e++) {
    spline_t c;
    ck_assert_int_eq(smooth_make(&c, nx, ny, 0.5, -1.0, 0.2, 0.15, z,
                                 (e ? 1e-14 : 1e-12) * pow(0.2, 10), NULL),
                     WMR_OK);
    double ja[WMR_JET_N], jc[WMR_JET_N];
    for (int k = 0; k < 200; k++) {
      const double x = 0.5 + 3.6 * (k % 20) / 19.0, y = -1.0 + 3.75 * (k / 20) / 9.0;
      ck_assert_int_eq(wmr_terrain_jet(&a.t, x, y, ja), WMR_OK);
      ck_assert_int_eq(wmr_terrain_jet(&c.t, x, y, jc), WMR_OK);
      for (int q = 0; q < WMR_JET_N; q++) {
        const double d = fabs(ja[q] - jc[q]) / (1.0 + fabs(ja[q]));
        if (d > worst[e]) worst[e] = d;
      }
    }
    spline_free(&c);
  }
  ck_assert_msg(worst[0] < 1e-3 && worst[1] > 0.0 && fabs(worst[0] / worst[1] - 100.0) < 5.0,
                "lambda -> 0 does not tend to the interpolant: %g, %g", worst[0], worst[1]);
  spline_free(&a);
  spline_free(&b);
  free(z);
}
END_TEST

/* The penalty (5th differences of the coefficients) vanishes on quartics: a product of quartics
   in x and y is reproduced for every lambda. */
START_TEST(test_smooth_reproduces_quartics) {
  const int nx = 14, ny = 11;
  const double x0 = -0.6, y0 = 0.3, hx = 0.1, hy = 0.13;
  double *z = malloc(sizeof(double) * nx * ny);
  poly_t pxy = {{{0}}};
  /* (1 + x - x^2/2 + 0.3 x^4) (2 - y + 0.5 y^3 - 0.1 y^4) */
  const double cx[5] = {1.0, 1.0, -0.5, 0.0, 0.3}, cy[5] = {2.0, -1.0, 0.0, 0.5, -0.1};
  for (int i = 0; i < 5; i++)
    for (int j = 0; j < 5; j++) pxy.a[i][j] = cx[i] * cy[j];
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) z[j * nx + i] = poly_d(&pxy, 0, 0, x0 + i * hx, y0 + j * hy);
  const double lams[] = {1e-3, 1.0, 1e3, 1e6};
  for (int l = 0; l < 4; l++) {
    spline_t s;
    wmr_terrain_smooth_info info;
    ck_assert_int_eq(smooth_make(&s, nx, ny, x0, y0, hx, hy, z, lams[l] * pow(hx * hy, 5), &info),
                     WMR_OK);
    double jet[WMR_JET_N], ref[WMR_JET_N], worst = 0.0;
    for (int k = 0; k < 300; k++) {
      const double x = x0 + (nx - 1) * hx * (k % 17) / 16.0;
      const double y = y0 + (ny - 1) * hy * (k / 17) / 17.0;
      ck_assert_int_eq(wmr_terrain_jet(&s.t, x, y, jet), WMR_OK);
      poly_jet(&pxy, x, y, ref);
      for (int q = 0; q < WMR_JET_N; q++) {
        const double e = fabs(jet[q] - ref[q]) / (1.0 + fabs(ref[q]));
        if (e > worst) worst = e;
      }
    }
    if (verbose()) printf("terrain: smoothing lambda/h^10 = %g reproduces the quartic to %.3g\n", lams[l], worst);
    ck_assert_msg(worst < 1e-6, "lambda/h^10 = %g: quartic off by %g", lams[l], worst);
    spline_free(&s);
  }
  free(z);
}
END_TEST

/* Along lambda the fit to the data loosens and the surface straightens, monotonically. */
START_TEST(test_smooth_monotone_in_lambda) {
  const int nx = 41, ny = 37;
  const double h = 0.1;
  wmr_terrain ref;
  reference_terrain(&ref);
  double *z = noisy_grid(&ref, nx, ny, 0.0, 0.0, h, h, 2e-3, 99);
  wmr_terrain_nodes prev = {0, 0, HUGE_VAL, HUGE_VAL};
  double prev_dof = HUGE_VAL;
  for (int l = -2; l <= 8; l++) {
    spline_t s;
    wmr_terrain_smooth_info info;
    wmr_terrain_nodes st;
    ck_assert_int_eq(smooth_make(&s, nx, ny, 0, 0, h, h, z, pow(10.0, l) * pow(h, 10), &info),
                     WMR_OK);
    ck_assert_int_eq(wmr_terrain_node_stats(&s.t, z, &st), WMR_OK);
    if (verbose())
      printf("terrain: lambda/h^10 1e%d: dof %.1f rms dev %.3e lap %.4f third %.4f\n", l,
             info.dof, st.rms_dev, st.rms_laplacian, st.rms_third);
    ck_assert_msg(st.rms_dev > prev.rms_dev, "1e%d: residual did not grow", l);
    /* the penalty is the 4th derivative's jumps, so the curvature falls while what is removed
       is noise (up to about GCV's lambda, 10^1.7 here); beyond, the smoother bends the surface
       itself (third partials grow again from 1e3 on, measured) */
    if (l <= 2) {
      ck_assert_msg(st.rms_third < prev.rms_third, "1e%d: third partials did not fall", l);
      ck_assert_msg(st.rms_laplacian < prev.rms_laplacian, "1e%d: curvature did not fall", l);
    }
    ck_assert_msg(info.dof < prev_dof && info.dof > 25.0 - 1e-6, "1e%d: tr S = %g", l, info.dof);
    prev = st;
    prev_dof = info.dof;
    spline_free(&s);
  }
  free(z);
}
END_TEST

/* A smooth surface plus noise of known size: GCV's lambda is within a decade of the one that is
   truly best (smallest error against the noise-free surface at the nodes), its residual is about
   the noise, and it is found without touching the heap. */
START_TEST(test_smooth_gcv) {
  const int nx = 61, ny = 55;
  const double h = 0.08, sigma = 1e-3;
  wmr_terrain ref;
  reference_terrain(&ref);
  double *z = noisy_grid(&ref, nx, ny, 0.0, 0.0, h, h, sigma, 4242);
  double *z0 = noisy_grid(&ref, nx, ny, 0.0, 0.0, h, h, 0.0, 1);
  double best_err = HUGE_VAL, best_l = 0.0;
  for (double l = -2.0; l <= 9.0; l += 0.25) {
    spline_t s;
    wmr_terrain_nodes st;
    ck_assert_int_eq(smooth_make(&s, nx, ny, 0, 0, h, h, z, pow(10.0, l) * pow(h, 10), NULL),
                     WMR_OK);
    ck_assert_int_eq(wmr_terrain_node_stats(&s.t, z0, &st), WMR_OK);
    if (st.rms_dev < best_err) { best_err = st.rms_dev; best_l = l; }
    spline_free(&s);
  }
  const size_t need = wmr_terrain_smooth_size(nx, ny);
  void *mem = malloc(need);
  wmr_terrain t;
  wmr_terrain_smooth_info info;
  wmr_terrain_nodes st, st0;
  wmr_test_heap_arm(1);
  const wmr_status rc = wmr_terrain_smooth_assign(&t, mem, need, nx, ny, 0, 0, h, h, z,
                                                  WMR_TERRAIN_SMOOTH_GCV, &info);
  const wmr_status rs = wmr_terrain_node_stats(&t, z, &st);
  wmr_test_heap_arm(0);
  ck_assert_int_eq(wmr_test_heap_count(), 0);
  ck_assert_int_eq(rc, WMR_OK);
  ck_assert_int_eq(rs, WMR_OK);
  ck_assert_int_eq(wmr_terrain_node_stats(&t, z0, &st0), WMR_OK);
  const double l_gcv = log10(info.lambda / pow(h, 10));
  if (verbose())
    printf("terrain: GCV lambda/h^10 = 10^%.2f (best 10^%.2f), %d evaluations, dof %.1f, "
           "residual %.3e, error %.3e (best %.3e, noise %.1e)\n",
           l_gcv, best_l, info.evaluations, info.dof, st.rms_dev, st0.rms_dev, best_err, sigma);
  ck_assert(info.by_gcv == 1 && info.evaluations > 20);
  ck_assert_msg(fabs(l_gcv - best_l) <= 1.0, "GCV 10^%g, best 10^%g", l_gcv, best_l);
  ck_assert(st.rms_dev > 0.8 * sigma && st.rms_dev < 1.05 * sigma);
  ck_assert(st0.rms_dev < 1.3 * best_err && st0.rms_dev < 0.5 * sigma);
  /* deterministic */
  wmr_terrain t2;
  void *mem2 = malloc(need);
  ck_assert_int_eq(wmr_terrain_smooth_assign(&t2, mem2, need, nx, ny, 0, 0, h, h, z,
                                             WMR_TERRAIN_SMOOTH_GCV, NULL),
                   WMR_OK);
  ck_assert(memcmp(mem, mem2, sizeof(double) * (size_t)((nx + 4) * (ny + 4) + 2)) == 0);
  free(mem2);
  free(mem);
  free(z);
  free(z0);
}
END_TEST

START_TEST(test_smooth_errors) {
  const int nx = 8, ny = 9;
  double *z = random_grid(nx, ny, 5, 0.0, 1.0);
  const size_t need = wmr_terrain_smooth_size(nx, ny);
  ck_assert(need > 0);
  ck_assert_uint_eq(wmr_terrain_smooth_size(4, 9), 0);
  void *mem = malloc(need);
  wmr_terrain t, t0;
  memset(&t, 0x5a, sizeof t);
  t0 = t;
  const double bad[] = {-2.0, -1e-300, NAN, INFINITY};
  for (int k = 0; k < 4; k++)
    ck_assert_int_eq(wmr_terrain_smooth_assign(&t, mem, need, nx, ny, 0, 0, 0.1, 0.1, z, bad[k], NULL),
                     WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_smooth_assign(&t, mem, need - 8, nx, ny, 0, 0, 0.1, 0.1, z, 1.0, NULL),
                   WMR_ERR_MEMORY);
  ck_assert_int_eq(wmr_terrain_smooth_assign(&t, mem, need - 8, nx, ny, 0, 0, 0.1, 0.1, z, 0.0, NULL),
                   WMR_ERR_MEMORY);
  ck_assert_int_eq(wmr_terrain_smooth_assign(&t, mem, need, nx, ny, 0, 0, -0.1, 0.1, z, 1.0, NULL),
                   WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_smooth_assign(NULL, mem, need, nx, ny, 0, 0, 0.1, 0.1, z, 1.0, NULL),
                   WMR_ERR_ARG);
  z[7] = NAN;
  ck_assert_int_eq(wmr_terrain_smooth_assign(&t, mem, need, nx, ny, 0, 0, 0.1, 0.1, z, 1.0, NULL),
                   WMR_ERR_NONFINITE);
  ck_assert(memcmp(&t, &t0, sizeof t) == 0);
  wmr_terrain_nodes st;
  wmr_terrain plane;
  ck_assert_int_eq(wmr_terrain_plane(&plane, 0, 0, 0), WMR_OK);
  ck_assert_int_eq(wmr_terrain_node_stats(&plane, z, &st), WMR_ERR_ARG);
  ck_assert_int_eq(wmr_terrain_node_stats(NULL, z, &st), WMR_ERR_ARG);
  free(mem);
  free(z);
}
END_TEST

TCase *terrain_smooth_tcase(void) {
  TCase *tc = tcase_create("smooth");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_smooth_lambda0_is_interpolation);
  tcase_add_test(tc, test_smooth_reproduces_quartics);
  tcase_add_test(tc, test_smooth_monotone_in_lambda);
  tcase_add_test(tc, test_smooth_gcv);
  tcase_add_test(tc, test_smooth_errors);
  return tc;
}
