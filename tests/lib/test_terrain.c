/* terrain_suite: the mathematics of lib/terrain.cpp (analytic jets, the degree-4 interpolating
 * B-spline, its boundary conditions, convergence order, continuity, and the error paths), in
 * test_terrain*.c sharing test_terrain.h; this file: the accuracy of the jets (interpolation,
 * finite differences, convergence, continuity, determinism), and the suite.
 *
 * Set WMR_TERRAIN_VERBOSE=1 to print the measured figures (errors, convergence ratios).
 */
#include "test_terrain.h"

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
  suite_add_tcase(s, tc);
  suite_add_tcase(s, terrain_errors_tcase());
  suite_add_tcase(s, terrain_smooth_tcase());
  return s;
}
