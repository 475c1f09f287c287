/* Terrain height fields and their third-order jet (see wmr_terrain.h).
 *
 * Analytic terrains (plane; sines + Gaussian bumps): closed-form jet.
 *
 * Spline: tensor product of uniform quartic B-splines (degree 4, C^3 across knot lines).
 *   Per dimension, with n nodes t_i = i (i = 0..n-1, t = (x - x0)/h), the knots sit at the
 *   half-integers and the basis is B4(t - k), k = -2..n+1 (n + 4 coefficients), where B4 is the
 *   centred cardinal quartic B-spline, support [-2.5, 2.5], B4(0) = 115/192, B4(+-1) = 19/96,
 *   B4(+-2) = 1/384. The n + 4 equations are
 *     - interpolation at the n nodes:  (c_{i-2} + 76 c_{i-1} + 230 c_i + 76 c_{i+1} + c_{i+2})/384 = z_i
 *     - "not-a-knot": the 4th derivative does not jump across the first two and the last two
 *       interior knots (t = 0.5, 1.5, n-2.5, n-1.5), i.e. the 5th difference of the coefficients
 *       vanishes there: Delta^5 c_{-2} = Delta^5 c_{-1} = Delta^5 c_{n-5} = Delta^5 c_{n-4} = 0.
 *   The coefficients of a polynomial of degree <= 4 in B-spline form are a polynomial of degree
 *   <= 4 in k (Marsden), so their 5th differences vanish: such polynomials are reproduced exactly.
 *   Convergence for smooth f (measured in tests/lib/test_terrain.c): the error of
 *   d^(p+q) f / dx^p dy^q is O(h^(5 - max(p, q))) (f - Px Py f = (I - Px) f + Px (I - Py) f and
 *   Px commutes with d/dy), i.e. order 5 for f, 4 for fx, fy, fxy, 3 for fxx, fyy, fxxy, fxyy,
 *   2 for fxxx, fyyy, in the interior and along the boundary alike.
 *   The (n+4) x (n+4) system is banded (5 sub-, 5 super-diagonals); it is factored once per
 *   dimension by Gaussian elimination with partial pivoting (LAPACK dgbtf2 convention) and applied
 *   to every row (x), then to all columns at once (y, as row operations on whole grid rows).
 *
 * Memory block (caller-owned, aligned for double), mx = nx + 4, my = ny + 4, W = 16:
 *   double coef[my][mx]        B-spline coefficients, row-major (t->coef points here)
 *   double inv_h[2]            1/hx, 1/hy (read by the evaluator: no division per call)
 *   double lu_x[mx][W]         scratch: banded LU factors of the x system
 *   double lu_y[my][W]         scratch: banded LU factors of the y system
 *   int    piv[mx + my]        scratch: pivot rows
 *   => wmr_terrain_spline_size = 8 (mx my + 2 + W (mx + my)) + 4 (mx + my), rounded up to 8.
 *   The scratch part is not read after wmr_terrain_spline_assign returns.
 *
 * The domain check allows a slack of 1e-12 (|xmin| + |xmax|) (exact comparison on an unbounded side);
 * a point inside the slack is evaluated on the boundary piece (a 1e-12 extension of a polynomial).
 * On any error wmr_terrain_jet zeroes jet[] (when jet is not NULL), so no stale or NaN values leak;
 * a jet that would overflow is reported as WMR_ERR_NONFINITE.
 * Cost of one spline jet: ~150 multiply-adds, no division, no loop over the grid (about 60 ns at
 * -O2 on the development machine).
 */
#include "wmr_terrain.h"

#include "terrain_band.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace {

using namespace wmr::band1d;

constexpr double kDomainTol = 1e-12; /* relative slack on the domain boundary */


/* The 5 non-zero quartic B-spline basis functions on a knot interval and their first three
   derivatives with respect to the local parameter s in [0, 1] (times 24), scaled by sc^d. */
inline void basis(double s, double sc, double b[4][5]) {
  const double s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
  const double r = 1.0 - s, r2 = r * r;
  const double k0 = 1.0 / 24.0;
  b[0][0] = k0 * (r2 * r2);
  b[0][1] = k0 * (11.0 - 12.0 * s - 6.0 * s2 + 12.0 * s3 - 4.0 * s4);
  b[0][2] = k0 * (11.0 + 12.0 * s - 6.0 * s2 - 12.0 * s3 + 6.0 * s4);
  b[0][3] = k0 * (1.0 + 4.0 * s + 6.0 * s2 + 4.0 * s3 - 4.0 * s4);
  b[0][4] = k0 * s4;
  const double k1 = sc / 24.0;
  b[1][0] = k1 * (-4.0 * r2 * r);
  b[1][1] = k1 * (-12.0 - 12.0 * s + 36.0 * s2 - 16.0 * s3);
  b[1][2] = k1 * (12.0 - 12.0 * s - 36.0 * s2 + 24.0 * s3);
  b[1][3] = k1 * (4.0 + 12.0 * s + 12.0 * s2 - 16.0 * s3);
  b[1][4] = k1 * (4.0 * s3);
  const double k2 = k1 * sc;
  b[2][0] = k2 * (12.0 * r2);
  b[2][1] = k2 * (-12.0 + 72.0 * s - 48.0 * s2);
  b[2][2] = k2 * (-12.0 - 72.0 * s + 72.0 * s2);
  b[2][3] = k2 * (12.0 + 24.0 * s - 48.0 * s2);
  b[2][4] = k2 * (12.0 * s2);
  const double k3 = k2 * sc;
  b[3][0] = k3 * (-24.0 * r);
  b[3][1] = k3 * (72.0 - 96.0 * s);
  b[3][2] = k3 * (-72.0 + 144.0 * s);
  b[3][3] = k3 * (24.0 - 96.0 * s);
  b[3][4] = k3 * (24.0 * s);
}

inline bool in_range(double v, double lo, double hi) {
  double tol = kDomainTol * (std::fabs(lo) + std::fabs(hi));
  if (!(tol < HUGE_VAL)) tol = 0.0; /* unbounded side(s): compare exactly */
  return v >= lo - tol && v <= hi + tol;
}

/* Knot interval index j (clamped to 0..n-1; interval j is [j - 1/2, j + 1/2] in node units) and
   the local parameter s = t - j + 1/2 (in [0, 1] inside the domain). */
inline int locate(double t, int n, double *s) {
  double tp = t + 0.5;
  if (!(tp > 0.0)) tp = 0.0;
  if (tp > (double)(n - 1)) tp = (double)(n - 1);
  const int j = (int)tp; /* tp >= 0: truncation is floor */
  *s = t - (double)j + 0.5;
  return j;
}

wmr_status jet_spline(const wmr_terrain *t, double x, double y, double *jet) {
  const int nx = t->nx, ny = t->ny;
  if (nx < 5 || ny < 5 || nx > kMaxN || ny > kMaxN || !t->coef) return WMR_ERR_ARG;
  const size_t mx = (size_t)nx + 4, my = (size_t)ny + 4;
  const double *c = t->coef;
  const double ihx = c[mx * my], ihy = c[mx * my + 1];
  double sx, sy;
  const int jx = locate((x - t->x0g) * ihx, nx, &sx);
  const int jy = locate((y - t->y0g) * ihy, ny, &sy);
  double bx[4][5], by[4][5];
  basis(sx, ihx, bx);
  basis(sy, ihy, by);
  double f = 0, fx = 0, fy = 0, fxx = 0, fxy = 0, fyy = 0, fxxx = 0, fxxy = 0, fxyy = 0, fyyy = 0;
  for (int b = 0; b < 5; b++) {
    const double *row = c + ((size_t)jy + (size_t)b) * mx + (size_t)jx;
    double r0 = 0, r1 = 0, r2 = 0, r3 = 0;
    for (int a = 0; a < 5; a++) {
      const double v = row[a];
      r0 += v * bx[0][a];
      r1 += v * bx[1][a];
      r2 += v * bx[2][a];
      r3 += v * bx[3][a];
    }
    const double w0 = by[0][b], w1 = by[1][b], w2 = by[2][b], w3 = by[3][b];
    f += r0 * w0;
    fx += r1 * w0;
    fy += r0 * w1;
    fxx += r2 * w0;
    fxy += r1 * w1;
    fyy += r0 * w2;
    fxxx += r3 * w0;
    fxxy += r2 * w1;
    fxyy += r1 * w2;
    fyyy += r0 * w3;
  }
  jet[WMR_JET_F] = f;
  jet[WMR_JET_FX] = fx;
  jet[WMR_JET_FY] = fy;
  jet[WMR_JET_FXX] = fxx;
  jet[WMR_JET_FXY] = fxy;
  jet[WMR_JET_FYY] = fyy;
  jet[WMR_JET_FXXX] = fxxx;
  jet[WMR_JET_FXXY] = fxxy;
  jet[WMR_JET_FXYY] = fxyy;
  jet[WMR_JET_FYYY] = fyyy;
  return WMR_OK;
}

wmr_status jet_sines(const wmr_terrain *t, double x, double y, double *jet) {
  if (t->nsines < 0 || t->nsines > WMR_TERRAIN_MAX_TERMS || t->nbumps < 0 ||
      t->nbumps > WMR_TERRAIN_MAX_TERMS)
    return WMR_ERR_ARG;
  double j[WMR_JET_N] = {t->z0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < t->nsines; k++) {
    const wmr_sine_term &q = t->sines[k];
    const double th = q.kx * x + q.ky * y + q.phase;
    const double sn = q.a * std::sin(th), cs = q.a * std::cos(th);
    const double kx = q.kx, ky = q.ky;
    j[WMR_JET_F] += sn;
    j[WMR_JET_FX] += kx * cs;
    j[WMR_JET_FY] += ky * cs;
    j[WMR_JET_FXX] -= kx * kx * sn;
    j[WMR_JET_FXY] -= kx * ky * sn;
    j[WMR_JET_FYY] -= ky * ky * sn;
    j[WMR_JET_FXXX] -= kx * kx * kx * cs;
    j[WMR_JET_FXXY] -= kx * kx * ky * cs;
    j[WMR_JET_FXYY] -= kx * ky * ky * cs;
    j[WMR_JET_FYYY] -= ky * ky * ky * cs;
  }
  for (int k = 0; k < t->nbumps; k++) {
    const wmr_bump_term &q = t->bumps[k];
    if (!(q.sigma > 0.0)) return WMR_ERR_ARG;
    const double s = 1.0 / (q.sigma * q.sigma);
    const double dx = x - q.x0, dy = y - q.y0;
    const double g = q.a * std::exp(-0.5 * s * (dx * dx + dy * dy));
    /* g = a P(x) Q(y): P'/P = -s dx, P''/P = s^2 dx^2 - s, P'''/P = -s^3 dx^3 + 3 s^2 dx */
    const double p1 = -s * dx, p2 = s * s * dx * dx - s, p3 = s * s * dx * (3.0 - s * dx * dx);
    const double q1 = -s * dy, q2 = s * s * dy * dy - s, q3 = s * s * dy * (3.0 - s * dy * dy);
    j[WMR_JET_F] += g;
    j[WMR_JET_FX] += g * p1;
    j[WMR_JET_FY] += g * q1;
    j[WMR_JET_FXX] += g * p2;
    j[WMR_JET_FXY] += g * p1 * q1;
    j[WMR_JET_FYY] += g * q2;
    j[WMR_JET_FXXX] += g * p3;
    j[WMR_JET_FXXY] += g * p2 * q1;
    j[WMR_JET_FXYY] += g * p1 * q2;
    j[WMR_JET_FYYY] += g * q3;
  }
  for (int k = 0; k < WMR_JET_N; k++) jet[k] = j[k];
  return WMR_OK;
}

void init_analytic(wmr_terrain *t, int kind, double z0) {
  std::memset(t, 0, sizeof *t);
  t->kind = kind;
  t->xmin = -HUGE_VAL;
  t->xmax = HUGE_VAL;
  t->ymin = -HUGE_VAL;
  t->ymax = HUGE_VAL;
  t->z0 = z0;
  t->coef = nullptr;
}

} // namespace

extern "C" {

wmr_status wmr_terrain_plane(wmr_terrain *t, double z0, double sx, double sy) {
  if (!t) return WMR_ERR_ARG;
  if (!is_fin(z0) || !is_fin(sx) || !is_fin(sy)) return WMR_ERR_NONFINITE;
  init_analytic(t, WMR_TERRAIN_PLANE, z0);
  t->sx = sx;
  t->sy = sy;
  return WMR_OK;
}

wmr_status wmr_terrain_sines(wmr_terrain *t, double z0, int nsines, const wmr_sine_term *sines,
                             int nbumps, const wmr_bump_term *bumps) {
  if (!t) return WMR_ERR_ARG;
  if (nsines < 0 || nsines > WMR_TERRAIN_MAX_TERMS || nbumps < 0 ||
      nbumps > WMR_TERRAIN_MAX_TERMS)
    return WMR_ERR_ARG;
  if ((nsines > 0 && !sines) || (nbumps > 0 && !bumps)) return WMR_ERR_ARG;
  if (!is_fin(z0)) return WMR_ERR_NONFINITE;
  for (int k = 0; k < nsines; k++) {
    const wmr_sine_term &q = sines[k];
    if (!is_fin(q.a) || !is_fin(q.kx) || !is_fin(q.ky) || !is_fin(q.phase))
      return WMR_ERR_NONFINITE;
  }
  for (int k = 0; k < nbumps; k++) {
    const wmr_bump_term &q = bumps[k];
    if (!is_fin(q.a) || !is_fin(q.x0) || !is_fin(q.y0) || !is_fin(q.sigma))
      return WMR_ERR_NONFINITE;
    if (!(q.sigma > 0.0)) return WMR_ERR_ARG;
  }
  init_analytic(t, WMR_TERRAIN_SINES, z0);
  t->nsines = nsines;
  t->nbumps = nbumps;
  for (int k = 0; k < nsines; k++) t->sines[k] = sines[k];
  for (int k = 0; k < nbumps; k++) t->bumps[k] = bumps[k];
  return WMR_OK;
}

size_t wmr_terrain_spline_size(int nx, int ny) { return spline_layout(nx, ny, nullptr); }

wmr_status wmr_terrain_spline_assign(wmr_terrain *t, void *mem, size_t mem_size, int nx, int ny,
                                     double x0, double y0, double hx, double hy,
                                     const double *z) {
  if (!t || !mem || !z) return WMR_ERR_ARG;
  size_t nc = 0;
  const size_t need = spline_layout(nx, ny, &nc);
  if (need == 0) return WMR_ERR_ARG;
  if (!is_fin(x0) || !is_fin(y0) || !is_fin(hx) || !is_fin(hy)) return WMR_ERR_NONFINITE;
  if (!(hx > 0.0) || !(hy > 0.0)) return WMR_ERR_ARG;
  const double xmax = x0 + (double)(nx - 1) * hx, ymax = y0 + (double)(ny - 1) * hy;
  const double ihx = 1.0 / hx, ihy = 1.0 / hy;
  if (!is_fin(xmax) || !is_fin(ymax) || !is_fin(ihx) || !is_fin(ihy)) return WMR_ERR_NONFINITE;
  if (mem_size < need) return WMR_ERR_MEMORY;
  if ((uintptr_t)mem % alignof(double) != 0) return WMR_ERR_MEMORY;
  const size_t nz = (size_t)nx * (size_t)ny;
  for (size_t k = 0; k < nz; k++)
    if (!is_fin(z[k])) return WMR_ERR_NONFINITE;

  const size_t mx = (size_t)nx + 4, my = (size_t)ny + 4;
  double *coef = static_cast<double *>(mem);
  double *lux = coef + nc + 2;
  double *luy = lux + mx * kW;
  int *piv = reinterpret_cast<int *>(luy + my * kW);
  int *pivx = piv, *pivy = piv + mx;
  if (!factor_1d(nx, lux, pivx) || !factor_1d(ny, luy, pivy)) return WMR_ERR_SINGULAR;

  /* x direction, row by row: RHS (0, 0, z_j0 .. z_j(nx-1), 0, 0) in coefficient row j + 2. */
  std::memset(coef, 0, sizeof(double) * nc);
  for (int j = 0; j < ny; j++) {
    double *row = coef + ((size_t)j + 2) * mx;
    std::memcpy(row + 2, z + (size_t)j * (size_t)nx, sizeof(double) * (size_t)nx);
    solve_1d(nx, lux, pivx, row, 1, 1, 0);
  }
  /* y direction, all columns at once: rows 0, 1, my-2, my-1 are the zero RHS rows. */
  solve_1d(ny, luy, pivy, coef, mx, (int)mx, 1);
  for (size_t k = 0; k < nc; k++)
    if (!is_fin(coef[k])) return WMR_ERR_NONFINITE;
  coef[nc] = ihx;
  coef[nc + 1] = ihy;

  spline_terrain(t, nx, ny, x0, y0, hx, hy, coef);
  return WMR_OK;
}

wmr_status wmr_terrain_jet(const wmr_terrain *t, double x, double y, double jet[WMR_JET_N]) {
  if (!jet) return WMR_ERR_ARG;
  wmr_status st = WMR_OK;
  if (!t) {
    st = WMR_ERR_ARG;
  } else if (!is_fin(x) || !is_fin(y)) {
    st = WMR_ERR_NONFINITE;
  } else if (!in_range(x, t->xmin, t->xmax) || !in_range(y, t->ymin, t->ymax)) {
    st = WMR_ERR_OFF_TERRAIN;
  } else {
    switch (t->kind) {
      case WMR_TERRAIN_PLANE:
        jet[WMR_JET_F] = t->z0 + t->sx * x + t->sy * y;
        jet[WMR_JET_FX] = t->sx;
        jet[WMR_JET_FY] = t->sy;
        for (int k = WMR_JET_FXX; k < WMR_JET_N; k++) jet[k] = 0.0;
        break;
      case WMR_TERRAIN_SINES: st = jet_sines(t, x, y, jet); break;
      case WMR_TERRAIN_SPLINE: st = jet_spline(t, x, y, jet); break;
      default: st = WMR_ERR_ARG; break;
    }
    if (st == WMR_OK)
      for (int k = 0; k < WMR_JET_N; k++)
        if (!is_fin(jet[k])) st = WMR_ERR_NONFINITE;
  }
  if (st != WMR_OK)
    for (int k = 0; k < WMR_JET_N; k++) jet[k] = 0.0;
  return st;
}

} // extern "C"
