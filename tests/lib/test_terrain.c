/* terrain_suite: the mathematics of lib/terrain.cpp (analytic jets, the degree-4 interpolating
 * B-spline, its boundary conditions, convergence order, continuity, and the error paths).
 *
 * Set WMR_TERRAIN_VERBOSE=1 to print the measured figures (errors, convergence ratios).
 */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wmr_terrain.h"
#include "heap_guard.h"

/* ---------------------------------------------------------------- helpers */

static int verbose(void) {
  const char *v = getenv("WMR_TERRAIN_VERBOSE");
  return v && *v && *v != '0';
}

typedef struct { uint64_t s; } lcg_t;
static double lcg_u01(lcg_t *g) { /* Knuth MMIX LCG, top 53 bits */
  g->s = g->s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(g->s >> 11) * (1.0 / 9007199254740992.0);
}
static double lcg_range(lcg_t *g, double a, double b) { return a + (b - a) * lcg_u01(g); }

static const char *const comp_name[WMR_JET_N] = {"f",   "fx",   "fy",   "fxx",  "fxy",
                                                 "fyy", "fxxx", "fxxy", "fxyy", "fyyy"};
/* derivative orders (in x, in y) of each jet component */
static const int comp_px[WMR_JET_N] = {0, 1, 0, 2, 1, 0, 3, 2, 1, 0};
static const int comp_py[WMR_JET_N] = {0, 0, 1, 0, 1, 2, 0, 1, 2, 3};

/* The component with orders (px, py), or -1 if it is beyond the jet. */
static int comp_index(int px, int py) {
  for (int k = 0; k < WMR_JET_N; k++)
    if (comp_px[k] == px && comp_py[k] == py) return k;
  return -1;
}

typedef struct {
  wmr_terrain t;
  void *mem;
} spline_t;

static wmr_status spline_make(spline_t *s, int nx, int ny, double x0, double y0, double hx,
                              double hy, const double *z) {
  size_t n = wmr_terrain_spline_size(nx, ny);
  ck_assert_uint_gt(n, 0);
  s->mem = malloc(n);
  ck_assert_ptr_nonnull(s->mem);
  return wmr_terrain_spline_assign(&s->t, s->mem, n, nx, ny, x0, y0, hx, hy, z);
}
static void spline_free(spline_t *s) { free(s->mem); s->mem = NULL; }

static void jet_ok(const wmr_terrain *t, double x, double y, double *jet) {
  wmr_status st = wmr_terrain_jet(t, x, y, jet);
  ck_assert_msg(st == WMR_OK, "jet(%.17g, %.17g) -> %s", x, y, wmr_status_name(st));
}

/* Random grid heights in [lo, hi]. */
static double *random_grid(int nx, int ny, uint64_t seed, double lo, double hi) {
  double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  ck_assert_ptr_nonnull(z);
  lcg_t g = {seed};
  for (int k = 0; k < nx * ny; k++) z[k] = lcg_range(&g, lo, hi);
  return z;
}

/* Bivariate polynomial sum a[i][j] x^i y^j (i + j <= deg <= 5) and its jet. */
typedef struct { double a[6][6]; } poly_t;

static double falling(int n, int k) { /* n (n-1) ... (n-k+1) */
  double r = 1.0;
  for (int i = 0; i < k; i++) r *= (double)(n - i);
  return r;
}
static double ipow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; i++) r *= x;
  return r;
}
static double poly_d(const poly_t *p, int px, int py, double x, double y) {
  double v = 0.0;
  for (int i = px; i < 6; i++)
    for (int j = py; j < 6; j++)
      if (p->a[i][j] != 0.0)
        v += p->a[i][j] * falling(i, px) * falling(j, py) * ipow(x, i - px) * ipow(y, j - py);
  return v;
}
static void poly_jet(const poly_t *p, double x, double y, double *jet) {
  for (int k = 0; k < WMR_JET_N; k++) jet[k] = poly_d(p, comp_px[k], comp_py[k], x, y);
}

/* The analytic reference terrain used for convergence: two sines and two bumps. */
static void reference_terrain(wmr_terrain *t) {
  const wmr_sine_term s[2] = {{0.30, 1.3, 0.4, 0.2}, {0.15, -0.7, 1.9, 1.0}};
  const wmr_bump_term b[2] = {{0.25, 1.1, 1.4, 0.6}, {-0.2, 3.0, 0.8, 0.45}};
  ck_assert_int_eq(wmr_terrain_sines(t, 2.0, 2, s, 2, b), WMR_OK);
}

/* ---------------------------------------------------------------- interpolation */

START_TEST(test_interpolates_nodes) {
  const int nx = 23, ny = 17;
  const double x0 = 1.25, y0 = -0.7, hx = 0.3, hy = 0.45;
  double *z = random_grid(nx, ny, 12345, -3.0, 5.0);
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (int k = 0; k < nx * ny; k++) {
    if (z[k] < lo) lo = z[k];
    if (z[k] > hi) hi = z[k];
  }
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, x0, y0, hx, hy, z), WMR_OK);
  ck_assert_int_eq(s.t.kind, WMR_TERRAIN_SPLINE);
  ck_assert(s.t.xmin == x0 && s.t.ymin == y0);
  ck_assert(fabs(s.t.xmax - (x0 + (nx - 1) * hx)) == 0.0);
  ck_assert(fabs(s.t.ymax - (y0 + (ny - 1) * hy)) == 0.0);
  double worst = 0.0, jet[WMR_JET_N];
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      jet_ok(&s.t, x0 + i * hx, y0 + j * hy, jet);
      double e = fabs(jet[WMR_JET_F] - z[j * nx + i]);
      if (e > worst) worst = e;
    }
  if (verbose()) printf("terrain: node interpolation error %.3g (range %.3g)\n", worst, hi - lo);
  ck_assert_msg(worst <= 1e-12 * (hi - lo), "node error %g", worst);
  spline_free(&s);
  free(z);
}
END_TEST

/* Random quartics (all monomials of total degree <= 4) are reproduced exactly, jet included,
   anywhere in the domain including the boundary band; a quintic is not (the test has teeth). */
static double poly_max_error(const poly_t *p, int nx, int ny, double x0, double y0, double hx,
                             double hy, uint64_t seed) {
  double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) z[j * nx + i] = poly_d(p, 0, 0, x0 + i * hx, y0 + j * hy);
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, x0, y0, hx, hy, z), WMR_OK);
  const double x1 = s.t.xmax, y1 = s.t.ymax;
  lcg_t g = {seed};
  double worst = 0.0;
  for (int n = 0; n < 600; n++) {
    double x, y;
    if (n < 200) { /* interior */
      x = lcg_range(&g, x0, x1);
      y = lcg_range(&g, y0, y1);
    } else if (n < 400) { /* within one cell of an edge */
      x = lcg_u01(&g) < 0.5 ? lcg_range(&g, x0, x0 + hx) : lcg_range(&g, x1 - hx, x1);
      y = lcg_u01(&g) < 0.5 ? lcg_range(&g, y0, y0 + hy) : lcg_range(&g, y1 - hy, y1);
    } else { /* on the edges and corners */
      const double ex[3] = {x0, x1, lcg_range(&g, x0, x1)};
      const double ey[3] = {y0, y1, lcg_range(&g, y0, y1)};
      x = ex[n % 3];
      y = ey[(n / 3) % 3];
    }
    double a[WMR_JET_N], b[WMR_JET_N];
    jet_ok(&s.t, x, y, a);
    poly_jet(p, x, y, b);
    for (int k = 0; k < WMR_JET_N; k++) {
      double e = fabs(a[k] - b[k]);
      if (e > worst) worst = e;
    }
  }
  spline_free(&s);
  free(z);
  return worst;
}

START_TEST(test_reproduces_quartics) {
  /* Coefficient a_ij is drawn in [-1, 1] / (Rx^i Ry^j), Rx, Ry = the largest |x|, |y| on the grid,
     so every monomial is O(1) on the domain: the test then measures the method, not the rounding
     floor of the representation (a B-spline holding values of size F has third derivatives
     accurate to ~ 50 eps F / h^3 at best: 1e-10 absolute for F = 1000 and h = 0.2). */
  lcg_t g = {777};
  const double x0 = -1.3, y0 = 0.6, hx = 0.37, hy = 0.21;
  double worst_all = 0.0;
  for (int trial = 0; trial < 6; trial++) {
    /* grids: hx != hy, non-zero origin, including the smallest allowed (5 x 5) */
    const int nx = trial == 0 ? 5 : 7 + 3 * trial, ny = trial == 0 ? 5 : 6 + 2 * trial;
    const double rx = fmax(fabs(x0), fabs(x0 + (nx - 1) * hx));
    const double ry = fmax(fabs(y0), fabs(y0 + (ny - 1) * hy));
    poly_t p;
    memset(&p, 0, sizeof p);
    for (int i = 0; i <= 4; i++)
      for (int j = 0; i + j <= 4; j++) p.a[i][j] = lcg_range(&g, -1.0, 1.0) / (ipow(rx, i) * ipow(ry, j));
    double e = poly_max_error(&p, nx, ny, x0, y0, hx, hy, 1000 + trial);
    if (e > worst_all) worst_all = e;
    ck_assert_msg(e <= 1e-10, "quartic %d on %dx%d: jet error %g", trial, nx, ny, e);
  }
  poly_t q;
  memset(&q, 0, sizeof q);
  q.a[5][0] = 1.0 / ipow(4.0, 5); /* (x/4)^5 is outside the reproduced space */
  double e5 = poly_max_error(&q, 12, 9, x0, y0, hx, hy, 99);
  if (verbose())
    printf("terrain: quartic reproduction max jet error %.3g; (x/4)^5 error %.3g\n", worst_all, e5);
  ck_assert_msg(e5 > 1e-6, "x^5 reproduced too well (%g): test lacks power", e5);
}
END_TEST

/* ---------------------------------------------------------------- jet vs finite differences */

/* 4th-order central difference of component `lower` along x (dir 0) or y (dir 1). */
static double fd4(const wmr_terrain *t, int lower, int dir, double x, double y, double d) {
  double j[4][WMR_JET_N];
  const double off[4] = {-2.0 * d, -d, d, 2.0 * d};
  for (int q = 0; q < 4; q++)
    jet_ok(t, dir == 0 ? x + off[q] : x, dir == 0 ? y : y + off[q], j[q]);
  return (j[0][lower] - 8.0 * j[1][lower] + 8.0 * j[2][lower] - j[3][lower]) / (12.0 * d);
}

/* For every component above f and every way to get it as d/dx or d/dy of a lower component,
   compare with the 4-point central difference. Error model: truncation d^4/30 |g^(5)| plus
   rounding ~ 3 eps |lower| / d; the tolerance is rel_tol * (scale of the component + scale of
   the lower one / d * 1e-16 * 10). Returns the worst error relative to the component scale. */
static double check_fd(const wmr_terrain *t, double x0, double x1, double y0, double y1, double d,
                       double hx, double hy, double rel_tol, uint64_t seed) {
  lcg_t g = {seed};
  double scale[WMR_JET_N] = {0};
  /* component scales from a sweep */
  for (int n = 0; n < 400; n++) {
    double jet[WMR_JET_N];
    jet_ok(t, lcg_range(&g, x0, x1), lcg_range(&g, y0, y1), jet);
    for (int k = 0; k < WMR_JET_N; k++)
      if (fabs(jet[k]) > scale[k]) scale[k] = fabs(jet[k]);
  }
  double worst = 0.0;
  int checked = 0;
  for (int n = 0; n < 300; n++) {
    double x = lcg_range(&g, x0 + 3 * d, x1 - 3 * d), y = lcg_range(&g, y0 + 3 * d, y1 - 3 * d);
    if (hx > 0) { /* spline: keep the stencil inside one polynomial piece (knots at half nodes) */
      double fx = (x - x0) / hx + 0.5 - floor((x - x0) / hx + 0.5);
      double fy = (y - y0) / hy + 0.5 - floor((y - y0) / hy + 0.5);
      if (fx * hx < 3 * d || (1 - fx) * hx < 3 * d || fy * hy < 3 * d || (1 - fy) * hy < 3 * d)
        continue;
    }
    double jet[WMR_JET_N];
    jet_ok(t, x, y, jet);
    for (int k = 1; k < WMR_JET_N; k++)
      for (int dir = 0; dir < 2; dir++) {
        int lower = comp_index(comp_px[k] - (dir == 0), comp_py[k] - (dir == 1));
        if (lower < 0) continue;
        double fd = fd4(t, lower, dir, x, y, d);
        double tol = rel_tol * scale[k] + 30.0 * 2.2e-16 * scale[lower] / d;
        double e = fabs(fd - jet[k]);
        ck_assert_msg(e <= tol, "%s vs d/d%c %s at (%g, %g): jet %.17g fd %.17g (tol %g)",
                      comp_name[k], dir == 0 ? 'x' : 'y', comp_name[lower], x, y, jet[k], fd,
                      tol);
        if (scale[k] > 0 && e / scale[k] > worst) worst = e / scale[k];
        checked++;
      }
  }
  ck_assert_int_gt(checked, 1000);
  return worst;
}

START_TEST(test_spline_jet_vs_fd) {
  /* rough data (random heights) on an anisotropic grid: large high derivatives */
  const int nx = 23, ny = 17;
  const double x0 = 1.25, y0 = -0.7, hx = 0.3, hy = 0.45;
  double *z = random_grid(nx, ny, 4242, -1.0, 1.0);
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, x0, y0, hx, hy, z), WMR_OK);
  /* Inside one piece the spline is a polynomial of degree 4 in each variable, so the 4-point
     stencil (exact through degree 4) has no truncation error: only rounding, ~eps |g| / d. */
  double w = check_fd(&s.t, s.t.xmin, s.t.xmax, s.t.ymin, s.t.ymax, 1e-3 * hx, hx, hy, 1e-9, 5);
  if (verbose()) printf("terrain: spline jet vs FD worst relative error %.3g\n", w);
  spline_free(&s);
  free(z);
}
END_TEST

START_TEST(test_analytic_jet_vs_fd) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 1.5, 0.2, -0.1), WMR_OK);
  double jet[WMR_JET_N];
  jet_ok(&t, 3.0, -2.0, jet);
  ck_assert(jet[WMR_JET_F] == 1.5 + 0.6 + 0.2);
  ck_assert(jet[WMR_JET_FX] == 0.2 && jet[WMR_JET_FY] == -0.1);
  for (int k = WMR_JET_FXX; k < WMR_JET_N; k++) ck_assert(jet[k] == 0.0);
  double w = check_fd(&t, -5, 5, -5, 5, 1e-3, 0, 0, 1e-9, 1);

  /* sines + bumps: truncation d^4/30 |g^(5)| with |k| <= 2, sigma >= 0.45: (1e-3 / 0.45)^4 ~ 3e-11 */
  reference_terrain(&t);
  double w2 = check_fd(&t, -1, 5, -1, 4, 1e-3, 0, 0, 1e-8, 2);
  /* many terms, large wavenumbers, unbounded domain far from the origin */
  wmr_sine_term s[WMR_TERRAIN_MAX_TERMS];
  wmr_bump_term b[WMR_TERRAIN_MAX_TERMS];
  lcg_t g = {31};
  for (int k = 0; k < WMR_TERRAIN_MAX_TERMS; k++) {
    s[k] = (wmr_sine_term){lcg_range(&g, -0.2, 0.2), lcg_range(&g, -3, 3), lcg_range(&g, -3, 3),
                           lcg_range(&g, 0, 6)};
    b[k] = (wmr_bump_term){lcg_range(&g, -0.5, 0.5), lcg_range(&g, 95, 105),
                           lcg_range(&g, -105, -95), lcg_range(&g, 0.5, 2)};
  }
  ck_assert_int_eq(
      wmr_terrain_sines(&t, -1.0, WMR_TERRAIN_MAX_TERMS, s, WMR_TERRAIN_MAX_TERMS, b), WMR_OK);
  ck_assert(t.xmin == -HUGE_VAL && t.xmax == HUGE_VAL && t.ymin == -HUGE_VAL &&
            t.ymax == HUGE_VAL);
  double w3 = check_fd(&t, 95, 105, -105, -95, 1e-3, 0, 0, 1e-8, 3);
  if (verbose())
    printf("terrain: analytic jet vs FD worst relative error plane %.3g, sines %.3g, 16+16 %.3g\n",
           w, w2, w3);
}
END_TEST

/* ---------------------------------------------------------------- convergence */

/* Max error of each jet component of the spline sampled from the reference terrain on
   [0, 4] x [0, 3] with hx = hy = 4/N. The points sit at the same relative positions in every cell
   (so the periodic part of the error is sampled alike at every level); errors are kept apart for
   the interior (>= 0.5 from the edges) and the boundary band. */
static void convergence_errors(int N, double ei[WMR_JET_N], double eb[WMR_JET_N]) {
  wmr_terrain ref;
  reference_terrain(&ref);
  const int nx = N + 1, ny = 3 * N / 4 + 1;
  const double hx = 4.0 / N, hy = 3.0 / (3 * N / 4);
  double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      double jet[WMR_JET_N];
      jet_ok(&ref, i * hx, j * hy, jet);
      z[j * nx + i] = jet[WMR_JET_F];
    }
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, 0.0, 0.0, hx, hy, z), WMR_OK);
  for (int k = 0; k < WMR_JET_N; k++) ei[k] = eb[k] = 0.0;
  static const double off[3] = {0.13, 0.5, 0.81};
  for (int j = 0; j < ny - 1; j++)
    for (int i = 0; i < nx - 1; i++)
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
          const double x = (i + off[a]) * hx, y = (j + off[b]) * hy;
          double A[WMR_JET_N], B[WMR_JET_N];
          jet_ok(&s.t, x, y, A);
          jet_ok(&ref, x, y, B);
          double *e = (x < 0.5 || x > 3.5 || y < 0.5 || y > 2.5) ? eb : ei;
          for (int k = 0; k < WMR_JET_N; k++)
            if (fabs(A[k] - B[k]) > e[k]) e[k] = fabs(A[k] - B[k]);
        }
  spline_free(&s);
  free(z);
}

START_TEST(test_convergence_order) {
  /* Derived: for the tensor product P = Px Py, f - P f = (I - Px) f + Px (I - Py) f, and Px
     commutes with d/dy, so the error of d^(p+q) f / dx^p dy^q is O(hx^(5-p) + hy^(5-q)): order
     5 - max(p, q) (5 for f; 4 for fx, fy, fxy; 3 for fxx, fyy, fxxy, fxyy; 2 for fxxx, fyyy),
     i.e. the error ratio for h -> h/2 is 2^(5 - max(p, q)). */
  enum { L = 3 };
  const int Ns[L] = {64, 128, 256};
  double ei[L][WMR_JET_N], eb[L][WMR_JET_N];
  for (int m = 0; m < L; m++) convergence_errors(Ns[m], ei[m], eb[m]);
  for (int k = 0; k < WMR_JET_N; k++) {
    const int r = comp_px[k] > comp_py[k] ? comp_px[k] : comp_py[k];
    const double expect = ldexp(1.0, 5 - r);
    const double i1 = ei[0][k] / ei[1][k], i2 = ei[1][k] / ei[2][k];
    const double b1 = eb[0][k] / eb[1][k], b2 = eb[1][k] / eb[2][k];
    if (verbose())
      printf("terrain: %-4s interior err h=1/16 %.2e h=1/32 %.2e h=1/64 %.2e ratios %5.2f %5.2f"
             " | boundary %.2e %.2e %.2e ratios %5.2f %5.2f | expected 2^%d = %g\n",
             comp_name[k], ei[0][k], ei[1][k], ei[2][k], i1, i2, eb[0][k], eb[1][k], eb[2][k], b1,
             b2, 5 - r, expect);
    ck_assert_msg(i1 > 0.85 * expect && i1 < 1.15 * expect, "%s: interior ratio %g, expected %g",
                  comp_name[k], i1, expect);
    ck_assert_msg(i2 > 0.85 * expect && i2 < 1.15 * expect, "%s: interior ratio %g, expected %g",
                  comp_name[k], i2, expect);
    ck_assert_msg(b2 > 0.75 * expect && b2 < 1.25 * expect, "%s: boundary ratio %g, expected %g",
                  comp_name[k], b2, expect);
  }
  /* absolute accuracy on the finest grid (h = 1/64) */
  ck_assert_double_lt(fmax(ei[2][WMR_JET_F], eb[2][WMR_JET_F]), 1e-9);
  ck_assert_double_lt(fmax(ei[2][WMR_JET_FXXX], eb[2][WMR_JET_FXXX]), 1e-2);
}
END_TEST

/* ---------------------------------------------------------------- continuity */

/* Across every interior knot line (x = x0 + (i + 1/2) hx, resp. y), each jet component jumps by
   J(d) = |g(knot + d) - g(knot - d)|. Up to the third derivatives the spline is C^3, so J(d) is
   O(d) (for the third derivatives J(d) = d |g'_+ + g'_-| exactly, the 4th derivative being
   constant on each side along the crossing direction). The 4th derivative itself jumps. */
START_TEST(test_c3_across_knots) {
  const int nx = 13, ny = 11;
  const double x0 = 0.5, y0 = -2.0, hx = 0.25, hy = 0.4;
  double *z = random_grid(nx, ny, 99, -1.0, 1.0);
  spline_t s;
  ck_assert_int_eq(spline_make(&s, nx, ny, x0, y0, hx, hy, z), WMR_OK);
  double scale[WMR_JET_N] = {0};
  lcg_t g = {8};
  for (int n = 0; n < 2000; n++) {
    double jet[WMR_JET_N];
    jet_ok(&s.t, lcg_range(&g, s.t.xmin, s.t.xmax), lcg_range(&g, s.t.ymin, s.t.ymax), jet);
    for (int k = 0; k < WMR_JET_N; k++)
      if (fabs(jet[k]) > scale[k]) scale[k] = fabs(jet[k]);
  }
  double worst_rel[WMR_JET_N] = {0}, max_d4_jump = 0.0;
  for (int dir = 0; dir < 2; dir++) {
    const int nk = (dir == 0 ? nx : ny) - 1;
    const double h = dir == 0 ? hx : hy;
    for (int i = 0; i < nk; i++) {
      const double knot = (dir == 0 ? x0 : y0) + (i + 0.5) * h;
      for (int q = 0; q < 5; q++) {
        const double other = dir == 0 ? y0 + (q + 0.37) * 2.1 * hy : x0 + (q + 0.29) * 2.3 * hx;
        double jl[2][WMR_JET_N], jr[2][WMR_JET_N], jl2[WMR_JET_N], jr2[WMR_JET_N];
        const double ds[2] = {1e-3 * h, 1e-4 * h};
        for (int m = 0; m < 2; m++) {
          double d = ds[m];
          jet_ok(&s.t, dir == 0 ? knot - d : other, dir == 0 ? other : knot - d, jl[m]);
          jet_ok(&s.t, dir == 0 ? knot + d : other, dir == 0 ? other : knot + d, jr[m]);
        }
        const double d2 = 2e-3 * h;
        jet_ok(&s.t, dir == 0 ? knot - d2 : other, dir == 0 ? other : knot - d2, jl2);
        jet_ok(&s.t, dir == 0 ? knot + d2 : other, dir == 0 ? other : knot + d2, jr2);
        for (int k = 0; k < WMR_JET_N; k++) {
          const double J1 = fabs(jr[0][k] - jl[0][k]), J2 = fabs(jr[1][k] - jl[1][k]);
          /* |g(k+d) - g(k-d)| <= 2 d max|g'| with |g'| <~ scale[k] * 4 / h (one more derivative
             of a spline of these data): the jump must vanish like d */
          ck_assert_msg(J1 <= 2 * ds[0] * 8.0 * scale[k] / h + 1e-12 * scale[k],
                        "%s jumps by %g across knot %g (dir %d)", comp_name[k], J1, knot, dir);
          ck_assert_msg(J2 <= 0.1 * J1 * 1.05 + 1e-11 * scale[k],
                        "%s: jump %g at d, %g at d/10: not O(d)", comp_name[k], J1, J2);
          if (J1 / scale[k] > worst_rel[k]) worst_rel[k] = J1 / scale[k];
        }
        /* 4th derivative in the crossing direction, one-sided from the third derivatives */
        const int k3 = dir == 0 ? WMR_JET_FXXX : WMR_JET_FYYY;
        const double left = (jl[0][k3] - jl2[k3]) / (d2 - ds[0]);
        const double right = (jr2[k3] - jr[0][k3]) / (d2 - ds[0]);
        const double jump4 = fabs(right - left) / (scale[k3] / h);
        if (jump4 > max_d4_jump) max_d4_jump = jump4;
      }
    }
  }
  if (verbose()) {
    printf("terrain: knot jumps at d = 1e-3 h, relative to component scale:");
    for (int k = 0; k < WMR_JET_N; k++) printf(" %s %.2g", comp_name[k], worst_rel[k]);
    printf("\nterrain: 4th-derivative jump across knots (relative to scale/h) up to %.3g\n",
           max_d4_jump);
  }
  ck_assert_msg(max_d4_jump > 0.1, "4th derivative never jumps (%g): not a degree-4 spline?",
                max_d4_jump);
  spline_free(&s);
  free(z);
}
END_TEST

/* ---------------------------------------------------------------- determinism */

START_TEST(test_deterministic) {
  const int nx = 19, ny = 14;
  double *z = random_grid(nx, ny, 5, 1.0, 3.0);
  spline_t a, b;
  ck_assert_int_eq(spline_make(&a, nx, ny, 0.1, 0.2, 0.1, 0.15, z), WMR_OK);
  ck_assert_int_eq(spline_make(&b, nx, ny, 0.1, 0.2, 0.1, 0.15, z), WMR_OK);
  ck_assert(memcmp(a.mem, b.mem, sizeof(double) * ((nx + 4) * (ny + 4) + 2)) == 0);
  lcg_t g = {1};
  for (int n = 0; n < 100; n++) {
    double x = lcg_range(&g, a.t.xmin, a.t.xmax), y = lcg_range(&g, a.t.ymin, a.t.ymax);
    double ja[WMR_JET_N], jb[WMR_JET_N], jc[WMR_JET_N];
    jet_ok(&a.t, x, y, ja);
    jet_ok(&b.t, x, y, jb);
    jet_ok(&a.t, x, y, jc);
    ck_assert(memcmp(ja, jb, sizeof ja) == 0 && memcmp(ja, jc, sizeof ja) == 0);
  }
  spline_free(&a);
  spline_free(&b);
  free(z);
}
END_TEST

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

Suite *terrain_suite(void) {
  Suite *s = suite_create("terrain");
  TCase *tc = tcase_create("terrain");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_interpolates_nodes);
  tcase_add_test(tc, test_reproduces_quartics);
  tcase_add_test(tc, test_spline_jet_vs_fd);
  tcase_add_test(tc, test_analytic_jet_vs_fd);
  tcase_add_test(tc, test_convergence_order);
  tcase_add_test(tc, test_c3_across_knots);
  tcase_add_test(tc, test_deterministic);
  tcase_add_test(tc, test_off_terrain);
  tcase_add_test(tc, test_assign_errors);
  tcase_add_test(tc, test_analytic_errors);
  tcase_add_test(tc, test_smooth_lambda0_is_interpolation);
  tcase_add_test(tc, test_smooth_reproduces_quartics);
  tcase_add_test(tc, test_smooth_monotone_in_lambda);
  tcase_add_test(tc, test_smooth_gcv);
  tcase_add_test(tc, test_smooth_errors);
  suite_add_tcase(s, tc);
  return s;
}
