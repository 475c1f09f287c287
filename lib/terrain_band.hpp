// The banded 1-D spline systems shared by the interpolating spline (terrain.cpp) and the
// smoothing spline (terrain_smooth.cpp): band storage, its LU with partial pivoting, the
// block layout. Internal to lib/ (not installed, not part of the C API).
#ifndef WMR_TERRAIN_BAND_HPP
#define WMR_TERRAIN_BAND_HPP

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "wmr_terrain.h"

namespace wmr {
namespace band1d {

constexpr int kKl = 5;               /* sub-diagonals of the 1-D system */
constexpr int kKu = 5;               /* super-diagonals */
constexpr int kW = 2 * kKl + kKu + 1; /* stored band width incl. pivoting fill-in = 16 */
constexpr int kMaxN = 1 << 24;       /* grid nodes per side accepted */

inline bool is_fin(double v) { return std::isfinite(v); }

/* Band storage: row r keeps columns r-kKl .. r+kKl+kKu at index c - r + kKl. */
inline double &band(double *lu, int r, int c) { return lu[(size_t)r * kW + (size_t)(c - r + kKl)]; }
inline double band(const double *lu, int r, int c) {
  return lu[(size_t)r * kW + (size_t)(c - r + kKl)];
}

/* Builds the 1-D spline system for n nodes (m = n + 4 unknowns) and factors it in place.
   Returns false if a pivot vanished (cannot happen for n >= 5; kept as a guard). */
inline bool factor_1d(int n, double *lu, int *piv) {
  const int m = n + 4;
  std::memset(lu, 0, sizeof(double) * (size_t)m * kW);
  static const double d5[6] = {-1.0, 5.0, -10.0, 10.0, -5.0, 1.0};
  static const double in[5] = {1.0 / 384.0, 76.0 / 384.0, 230.0 / 384.0, 76.0 / 384.0,
                               1.0 / 384.0};
  for (int q = 0; q < 6; q++) {
    band(lu, 0, 0 + q) = d5[q];         /* Delta^5 c_{-2}: unknowns 0..5 */
    band(lu, 1, 1 + q) = d5[q];         /* Delta^5 c_{-1}: unknowns 1..6 */
    band(lu, m - 2, m - 7 + q) = d5[q]; /* Delta^5 c_{n-5}: unknowns m-7..m-2 */
    band(lu, m - 1, m - 6 + q) = d5[q]; /* Delta^5 c_{n-4}: unknowns m-6..m-1 */
  }
  for (int i = 0; i < n; i++)
    for (int q = 0; q < 5; q++) band(lu, i + 2, i + q) = in[q];

  for (int k = 0; k < m; k++) {
    const int last = k + kKl < m - 1 ? k + kKl : m - 1;
    int p = k;
    double best = std::fabs(band(lu, k, k));
    for (int i = k + 1; i <= last; i++) {
      const double v = std::fabs(band(lu, i, k));
      if (v > best) { best = v; p = i; }
    }
    piv[k] = p;
    if (!(best > 0.0)) return false;
    const int cend = k + kKl + kKu < m - 1 ? k + kKl + kKu : m - 1;
    if (p != k)
      for (int c = k; c <= cend; c++) {
        const double tmp = band(lu, k, c);
        band(lu, k, c) = band(lu, p, c);
        band(lu, p, c) = tmp;
      }
    const double d = band(lu, k, k);
    for (int i = k + 1; i <= last; i++) {
      const double l = band(lu, i, k) / d;
      band(lu, i, k) = l; /* multiplier kept in the eliminated slot */
      if (l != 0.0)
        for (int c = k + 1; c <= cend; c++) band(lu, i, c) -= l * band(lu, k, c);
    }
  }
  return true;
}

/* Solves A X = B in place for nrhs right-hand sides. Element e of RHS r is at
   b[e * inc + r * rinc]. */
inline void solve_1d(int n, const double *lu, const int *piv, double *b, size_t inc, int nrhs,
              size_t rinc) {
  const int m = n + 4;
  for (int k = 0; k < m; k++) {
    double *bk = b + (size_t)k * inc;
    const int p = piv[k];
    if (p != k) {
      double *bp = b + (size_t)p * inc;
      for (int r = 0; r < nrhs; r++) {
        const double tmp = bk[r * rinc];
        bk[r * rinc] = bp[r * rinc];
        bp[r * rinc] = tmp;
      }
    }
    const int last = k + kKl < m - 1 ? k + kKl : m - 1;
    for (int i = k + 1; i <= last; i++) {
      const double l = band(lu, i, k);
      if (l == 0.0) continue;
      double *bi = b + (size_t)i * inc;
      for (int r = 0; r < nrhs; r++) bi[r * rinc] -= l * bk[r * rinc];
    }
  }
  for (int k = m - 1; k >= 0; k--) {
    double *bk = b + (size_t)k * inc;
    const int cend = k + kKl + kKu < m - 1 ? k + kKl + kKu : m - 1;
    for (int c = k + 1; c <= cend; c++) {
      const double u = band(lu, k, c);
      if (u == 0.0) continue;
      const double *bc = b + (size_t)c * inc;
      for (int r = 0; r < nrhs; r++) bk[r * rinc] -= u * bc[r * rinc];
    }
    const double d = band(lu, k, k);
    for (int r = 0; r < nrhs; r++) bk[r * rinc] /= d;
  }
}

/* checked a*b and a+b on size_t */
inline bool mul_ok(size_t a, size_t b, size_t *out) {
  if (a != 0 && b > SIZE_MAX / a) return false;
  *out = a * b;
  return true;
}
inline bool add_ok(size_t a, size_t b, size_t *out) {
  if (b > SIZE_MAX - a) return false;
  *out = a + b;
  return true;
}

/* Layout offsets in doubles; returns the byte size, 0 on invalid sizes / overflow. */
inline size_t spline_layout(int nx, int ny, size_t *ncoef) {
  if (nx < 5 || ny < 5 || nx > kMaxN || ny > kMaxN) return 0;
  const size_t mx = (size_t)nx + 4, my = (size_t)ny + 4;
  size_t nc, nlu, nd, bytes, ipiv;
  if (!mul_ok(mx, my, &nc)) return 0;
  if (!mul_ok(mx + my, (size_t)kW, &nlu)) return 0;
  if (!add_ok(nc, 2, &nd) || !add_ok(nd, nlu, &nd)) return 0;
  if (!mul_ok(nd, sizeof(double), &bytes)) return 0;
  if (!mul_ok(mx + my, sizeof(int), &ipiv) || !add_ok(bytes, ipiv, &bytes)) return 0;
  if (!add_ok(bytes, sizeof(double) - 1, &bytes)) return 0;
  bytes -= bytes % sizeof(double);
  if (ncoef) *ncoef = nc;
  return bytes;
}

/* The terrain of a spline whose coefficients (and 1/hx, 1/hy after them) are in coef: both the
   interpolating and the smoothing spline end here. */
inline void spline_terrain(wmr_terrain *t, int nx, int ny, double x0, double y0, double hx, double hy,
                           double *coef) {
  std::memset(t, 0, sizeof *t);
  t->kind = WMR_TERRAIN_SPLINE;
  t->nx = nx;
  t->ny = ny;
  t->x0g = x0;
  t->y0g = y0;
  t->hx = hx;
  t->hy = hy;
  t->xmin = x0;
  t->xmax = x0 + (double)(nx - 1) * hx;
  t->ymin = y0;
  t->ymax = y0 + (double)(ny - 1) * hy;
  t->coef = coef;
}

}  // namespace band1d
}  // namespace wmr
#endif
