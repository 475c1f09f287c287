/* Helpers of terrain_suite (lib/terrain.cpp), whose TCases are in test_terrain.c (accuracy),
   test_terrain_errors.c and test_terrain_smooth.c: a portable random generator, spline and grid
   makers, a polynomial reference with exact derivatives. Set WMR_TERRAIN_VERBOSE=1 to print the
   measured figures (errors, convergence ratios). */
#ifndef WMR_TEST_TERRAIN_H
#define WMR_TEST_TERRAIN_H

#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wmr_terrain.h"
#include "heap_guard.h"

/* ---------------------------------------------------------------- helpers */

static __attribute__((unused)) int verbose(void) {
  const char *v = getenv("WMR_TERRAIN_VERBOSE");
  return v && *v && *v != '0';
}

typedef struct { uint64_t s; } lcg_t;
static __attribute__((unused)) double lcg_u01(lcg_t *g) { /* Knuth MMIX LCG, top 53 bits */
  g->s = g->s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(g->s >> 11) * (1.0 / 9007199254740992.0);
}
static __attribute__((unused)) double lcg_range(lcg_t *g, double a, double b) { return a + (b - a) * lcg_u01(g); }

static __attribute__((unused)) const char *const comp_name[WMR_JET_N] = {"f",   "fx",   "fy",   "fxx",  "fxy",
                                                 "fyy", "fxxx", "fxxy", "fxyy", "fyyy"};
/* derivative orders (in x, in y) of each jet component */
static __attribute__((unused)) const int comp_px[WMR_JET_N] = {0, 1, 0, 2, 1, 0, 3, 2, 1, 0};
static __attribute__((unused)) const int comp_py[WMR_JET_N] = {0, 0, 1, 0, 1, 2, 0, 1, 2, 3};

/* The component with orders (px, py), or -1 if it is beyond the jet. */
static __attribute__((unused)) int comp_index(int px, int py) {
  for (int k = 0; k < WMR_JET_N; k++)
    if (comp_px[k] == px && comp_py[k] == py) return k;
  return -1;
}

typedef struct {
  wmr_terrain t;
  void *mem;
} spline_t;

static __attribute__((unused)) wmr_status spline_make(spline_t *s, int nx, int ny, double x0, double y0, double hx,
                              double hy, const double *z) {
  size_t n = wmr_terrain_spline_size(nx, ny);
  ck_assert_uint_gt(n, 0);
  s->mem = malloc(n);
  ck_assert_ptr_nonnull(s->mem);
  return wmr_terrain_spline_assign(&s->t, s->mem, n, nx, ny, x0, y0, hx, hy, z);
}
static __attribute__((unused)) void spline_free(spline_t *s) { free(s->mem); s->mem = NULL; }

static __attribute__((unused)) void jet_ok(const wmr_terrain *t, double x, double y, double *jet) {
  wmr_status st = wmr_terrain_jet(t, x, y, jet);
  ck_assert_msg(st == WMR_OK, "jet(%.17g, %.17g) -> %s", x, y, wmr_status_name(st));
}

/* Random grid heights in [lo, hi]. */
static __attribute__((unused)) double *random_grid(int nx, int ny, uint64_t seed, double lo, double hi) {
  double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  ck_assert_ptr_nonnull(z);
  lcg_t g = {seed};
  for (int k = 0; k < nx * ny; k++) z[k] = lcg_range(&g, lo, hi);
  return z;
}

/* Bivariate polynomial sum a[i][j] x^i y^j (i + j <= deg <= 5) and its jet. */
typedef struct { double a[6][6]; } poly_t;

static __attribute__((unused)) double falling(int n, int k) { /* n (n-1) ... (n-k+1) */
  double r = 1.0;
  for (int i = 0; i < k; i++) r *= (double)(n - i);
  return r;
}
static __attribute__((unused)) double ipow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; i++) r *= x;
  return r;
}
static __attribute__((unused)) double poly_d(const poly_t *p, int px, int py, double x, double y) {
  double v = 0.0;
  for (int i = px; i < 6; i++)
    for (int j = py; j < 6; j++)
      if (p->a[i][j] != 0.0)
        v += p->a[i][j] * falling(i, px) * falling(j, py) * ipow(x, i - px) * ipow(y, j - py);
  return v;
}
static __attribute__((unused)) void poly_jet(const poly_t *p, double x, double y, double *jet) {
  for (int k = 0; k < WMR_JET_N; k++) jet[k] = poly_d(p, comp_px[k], comp_py[k], x, y);
}

/* The analytic reference terrain used for convergence: two sines and two bumps. */
static __attribute__((unused)) void reference_terrain(wmr_terrain *t) {
  const wmr_sine_term s[2] = {{0.30, 1.3, 0.4, 0.2}, {0.15, -0.7, 1.9, 1.0}};
  const wmr_bump_term b[2] = {{0.25, 1.1, 1.4, 0.6}, {-0.2, 3.0, 0.8, 0.45}};
  ck_assert_int_eq(wmr_terrain_sines(t, 2.0, 2, s, 2, b), WMR_OK);
}

/* terrain_suite's TCases in the other files */
TCase *terrain_errors_tcase(void);
TCase *terrain_smooth_tcase(void);

#endif
