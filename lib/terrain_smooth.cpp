// The smoothing spline of a DEM (wmr_terrain_smooth_assign, wmr_terrain_node_stats; see
// wmr_terrain.h and docs/design.md §2.2): a penalized least-squares quartic B-spline on the
// interpolant's knots, lambda fixed or chosen by generalized cross-validation.
#include "wmr_terrain.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "terrain_band.hpp"

namespace {

using namespace wmr::band1d;

/* ---- Smoothing spline (wmr_terrain_smooth_assign) ----
 * Per axis, the unknowns are u_k = c_k (k = 0..n-1, coefficient indices shifted by 2): the four
 * end coefficients follow from the not-a-knot conditions (degree-4 extrapolation of 5
 * neighbours), so the smoothing spline lives in the same n-dimensional space as the interpolant
 * and tends to it as lambda -> 0. A = B Z (n x n, 5 entries per row) maps u to the spline's values
 * at the nodes; E (n - 5 rows) holds the 5th differences of the coefficients at the interior knots,
 * i.e. h^4 times the jumps of the 4th derivative there (the not-a-knot jumps are already 0).
 * u = argmin |A u - z|^2 + lam |E u|^2 solves H u = A^T z with H = A^T A + lam E^T E, symmetric
 * positive definite with half-bandwidth 5, factored as L D L^T. */
constexpr int kP = 5;          /* half-bandwidth of H */
constexpr int kHB = kP + 1;    /* stored band width: H[k][k + d] at k * kHB + d */
constexpr int kNB = 8;         /* columns smoothed together in the y pass */
/* GCV search range of log10(lambda / h^10): from 1e-3 (a half-power wavelength of 2.5 nodes,
   about no smoothing) to 1e10 (63 nodes); beyond it the factors lose digits. */
constexpr double kGcvLo = -3.0, kGcvHi = 10.0, kGcvStep = 0.5, kGcvTol = 0.01;
const double kW5[5] = {1.0 / 384.0, 76.0 / 384.0, 230.0 / 384.0, 76.0 / 384.0, 1.0 / 384.0};
const double kD5[6] = {-1.0, 5.0, -10.0, 10.0, -5.0, 1.0};
/* c_{-2}, c_{-1} from u_0..u_4 and c_{n}, c_{n+1} from u_{n-5}..u_{n-1}: Delta^5 = 0 solved for
   the end coefficient, i.e. the quartic through five neighbours extrapolated one or two steps. */
const double kZS[2][5] = {{15.0, -40.0, 45.0, -24.0, 5.0}, {5.0, -10.0, 10.0, -5.0, 1.0}};
const double kZE[2][5] = {{1.0, -5.0, 10.0, -10.0, 5.0}, {5.0, -24.0, 45.0, -40.0, 15.0}};

inline int a_start(int n, int i) {
  int s = i - 2;
  if (s < 0) s = 0;
  if (s > n - 5) s = n - 5;
  return s;
}

/* Row i of A: its 5 entries, on u_{a_start(n, i)} .. u_{a_start(n, i) + 4}. */
void a_row(int n, int i, double a[5]) {
  const int m = n + 4, s = a_start(n, i);
  for (int q = 0; q < 5; q++) a[q] = 0.0;
  for (int q = 0; q < 5; q++) {
    const int k = i + q; /* coefficient index */
    if (k < 2)
      for (int r = 0; r < 5; r++) a[r] += kW5[q] * kZS[k][r];
    else if (k > m - 3)
      for (int r = 0; r < 5; r++) a[r + (n - 5) - s] += kW5[q] * kZE[k - (m - 2)][r];
    else
      a[k - 2 - s] += kW5[q];
  }
}

struct Axis {
  int n;
  double lam;   /* the per-node weight lambda / h^10 of the factored H */
  double *lu;   /* [n + 4][kW] banded LU of the interpolation system (factor_1d) */
  int *piv;     /* [n + 4] */
  double *arow; /* [n][5] rows of A */
  double *g;    /* [n][kHB] A^T A, upper band */
  double *l;    /* [n][kHB] L D L^T of H: d_k at k * kHB, L_{k+d,k} at k * kHB + d */
};

void axis_init(Axis &ax) {
  const int n = ax.n;
  std::memset(ax.g, 0, sizeof(double) * (size_t)n * kHB);
  for (int i = 0; i < n; i++) {
    double *a = ax.arow + (size_t)i * 5;
    a_row(n, i, a);
    const int s = a_start(n, i);
    for (int q = 0; q < 5; q++)
      for (int r = q; r < 5; r++) ax.g[(size_t)(s + q) * kHB + (size_t)(r - q)] += a[q] * a[r];
  }
}

/* H = A^T A + lam E^T E, factored in ax.l; false if a pivot is not positive (ill-conditioned). */
bool axis_factor(Axis &ax, double lam) {
  const int n = ax.n;
  double *l = ax.l;
  ax.lam = lam;
  std::memcpy(l, ax.g, sizeof(double) * (size_t)n * kHB);
  for (int r = 0; r + 5 < n; r++)
    for (int q = 0; q < 6; q++)
      for (int p = q; p < 6; p++) l[(size_t)(r + q) * kHB + (size_t)(p - q)] += lam * kD5[q] * kD5[p];
  for (int j = 0; j < n; j++) {
    const int k0 = j - kP > 0 ? j - kP : 0;
    double d = l[(size_t)j * kHB];
    for (int k = k0; k < j; k++) {
      const double ljk = l[(size_t)k * kHB + (size_t)(j - k)];
      d -= ljk * ljk * l[(size_t)k * kHB];
    }
    if (!(d > 0.0) || !is_fin(d)) return false;
    l[(size_t)j * kHB] = d;
    const int iend = j + kP < n - 1 ? j + kP : n - 1;
    for (int i = j + 1; i <= iend; i++) {
      double v = l[(size_t)j * kHB + (size_t)(i - j)];
      const int kk = i - kP > 0 ? i - kP : 0;
      for (int k = kk; k < j; k++)
        v -= l[(size_t)k * kHB + (size_t)(i - k)] * l[(size_t)k * kHB + (size_t)(j - k)] *
             l[(size_t)k * kHB];
      l[(size_t)j * kHB + (size_t)(i - j)] = v / d;
    }
  }
  return true;
}

/* Solves H x = b in place for nb interleaved vectors (element e of vector r at e * nb + r). */
void axis_solve(const Axis &ax, double *b, int nb) {
  const int n = ax.n;
  const double *l = ax.l;
  for (int i = 0; i < n; i++) {
    double *bi = b + (size_t)i * nb;
    const int k0 = i - kP > 0 ? i - kP : 0;
    for (int k = k0; k < i; k++) {
      const double lik = l[(size_t)k * kHB + (size_t)(i - k)];
      const double *bk = b + (size_t)k * nb;
      for (int r = 0; r < nb; r++) bi[r] -= lik * bk[r];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double *bi = b + (size_t)i * nb;
    const double d = l[(size_t)i * kHB];
    for (int r = 0; r < nb; r++) bi[r] /= d;
    const int kend = i + kP < n - 1 ? i + kP : n - 1;
    for (int k = i + 1; k <= kend; k++) {
      const double lki = l[(size_t)i * kHB + (size_t)(k - i)];
      const double *bk = b + (size_t)k * nb;
      for (int r = 0; r < nb; r++) bi[r] -= lki * bk[r];
    }
  }
}

/* rhs = -lam E^T E u (layout as axis_solve). */
void axis_penalty(const Axis &ax, const double *u, double *rhs, int nb) {
  const int n = ax.n;
  std::memset(rhs, 0, sizeof(double) * (size_t)n * (size_t)nb);
  for (int r = 0; r + 5 < n; r++)
    for (int v = 0; v < nb; v++) {
      double d = 0.0;
      for (int q = 0; q < 6; q++) d += kD5[q] * u[(size_t)(r + q) * nb + v];
      d *= -ax.lam;
      for (int q = 0; q < 6; q++) rhs[(size_t)(r + q) * nb + v] += kD5[q] * d;
    }
}

/* The n + 4 coefficients from u: c[e * inc + r] for vector r. */
void axis_expand(int n, const double *u, int nb, double *c, size_t inc) {
  const int m = n + 4;
  for (int k = 0; k < n; k++)
    for (int r = 0; r < nb; r++) c[(size_t)(k + 2) * inc + (size_t)r] = u[(size_t)k * nb + r];
  for (int e = 0; e < 2; e++)
    for (int r = 0; r < nb; r++) {
      double vs = 0.0, ve = 0.0;
      for (int q = 0; q < 5; q++) {
        vs += kZS[e][q] * u[(size_t)q * nb + r];
        ve += kZE[e][q] * u[(size_t)(n - 5 + q) * nb + r];
      }
      c[(size_t)e * inc + (size_t)r] = vs;
      c[(size_t)(m - 2 + e) * inc + (size_t)r] = ve;
    }
}

/* tr(H^-1 A^T A) = tr of the hat matrix A H^-1 A^T, from the band of H^-1 (Takahashi's
   recursion on L D L^T: the entries of H^-1 within the band need only the band). sig: [n][kHB]. */
double axis_trace(const Axis &ax, double *sig) {
  const int n = ax.n;
  const double *l = ax.l;
  auto S = [&](int a, int b) -> double & {
    return a <= b ? sig[(size_t)a * kHB + (size_t)(b - a)] : sig[(size_t)b * kHB + (size_t)(a - b)];
  };
  for (int i = n - 1; i >= 0; i--) {
    const int kend = i + kP < n - 1 ? i + kP : n - 1;
    for (int j = kend; j > i; j--) {
      double v = 0.0;
      for (int k = i + 1; k <= kend; k++) v += l[(size_t)i * kHB + (size_t)(k - i)] * S(k, j);
      S(i, j) = -v;
    }
    double v = 0.0;
    for (int k = i + 1; k <= kend; k++) v += l[(size_t)i * kHB + (size_t)(k - i)] * S(i, k);
    S(i, i) = 1.0 / l[(size_t)i * kHB] - v;
  }
  double tr = 0.0;
  for (int i = 0; i < n; i++) {
    tr += ax.g[(size_t)i * kHB] * sig[(size_t)i * kHB];
    for (int d = 1; d < kHB && i + d < n; d++)
      tr += 2.0 * ax.g[(size_t)i * kHB + (size_t)d] * sig[(size_t)i * kHB + (size_t)d];
  }
  return tr;
}

struct Smoother {
  int nx, ny;
  Axis x, y;
  double *sig;     /* [max(nx, ny)][kHB] */
  double *bin;     /* [max(nx, ny)][kNB] */
  double *brhs;    /* [max(nx, ny)][kNB] */
  double *tmp;     /* [max(mx, my)] */
};

/* The smoothing block: the spline's layout with the smoother's doubles inserted before the
   pivots, i.e. coef[nc], inv_h[2], lu_x, lu_y, smoother scratch (smooth_extra doubles), piv. */
size_t smooth_extra(int nx, int ny) {
  const size_t n = (size_t)(nx > ny ? nx : ny);
  return (5 + 2 * kHB) * ((size_t)nx + (size_t)ny) + n * (kHB + kNB) + (n + 4) * kNB + n + 4;
}

size_t smooth_layout(int nx, int ny) {
  const size_t base = spline_layout(nx, ny, nullptr);
  if (base == 0) return 0;
  size_t bytes;
  if (!mul_ok(smooth_extra(nx, ny), sizeof(double), &bytes) || !add_ok(bytes, base, &bytes))
    return 0;
  return bytes;
}

/* false if an interpolation system is singular (never for n >= 5). */
bool smoother_init(Smoother &sm, int nx, int ny, double *mem) {
  const size_t n = (size_t)(nx > ny ? nx : ny);
  const size_t mx = (size_t)nx + 4, my = (size_t)ny + 4;
  sm.x.lu = mem + mx * my + 2;
  sm.y.lu = sm.x.lu + mx * kW;
  double *scratch = sm.y.lu + my * kW;
  sm.x.piv = reinterpret_cast<int *>(scratch + smooth_extra(nx, ny));
  sm.y.piv = sm.x.piv + mx;
  sm.nx = nx;
  sm.ny = ny;
  sm.x.n = nx;
  sm.y.n = ny;
  double *p = scratch;
  Axis *axes[2] = {&sm.x, &sm.y};
  for (Axis *a : axes) {
    a->arow = p; p += (size_t)a->n * 5;
    a->g = p; p += (size_t)a->n * kHB;
    a->l = p; p += (size_t)a->n * kHB;
  }
  sm.sig = p; p += n * kHB;
  sm.bin = p; p += (n + 4) * kNB;
  sm.brhs = p; p += n * kNB;
  sm.tmp = p;
  axis_init(sm.x);
  axis_init(sm.y);
  return factor_1d(nx, sm.x.lu, sm.x.piv) && factor_1d(ny, sm.y.lu, sm.y.piv);
}

/* Smoothed coefficients of z into coef[(ny+4) x (nx+4)]; both axes factored. Per axis the
   solution is the interpolant's u0 plus w, H w = -lam E^T E u0 (as A u0 = z, H (u0 + w) = A^T z):
   the rounding of the penalized solve then scales with the small part it removes, not with
   the relief (solving H u = A^T z directly lost ~eps lam |u| on smooth components). */
void smooth_apply(Smoother &sm, const double *z, double *coef) {
  const int nx = sm.nx, ny = sm.ny;
  const size_t mx = (size_t)nx + 4;
  for (int j = 0; j < ny; j++) {
    double *row = coef + ((size_t)j + 2) * mx;
    row[0] = row[1] = row[mx - 2] = row[mx - 1] = 0.0;
    std::memcpy(row + 2, z + (size_t)j * (size_t)nx, sizeof(double) * (size_t)nx);
    solve_1d(nx, sm.x.lu, sm.x.piv, row, 1, 1, 0);
    axis_penalty(sm.x, row + 2, sm.brhs, 1);
    axis_solve(sm.x, sm.brhs, 1);
    for (int i = 0; i < nx; i++) row[2 + i] += sm.brhs[i];
    axis_expand(nx, row + 2, 1, row, 1);
  }
  const size_t my = (size_t)ny + 4;
  for (size_t c0 = 0; c0 < mx; c0 += kNB) {
    const int nb = (int)(mx - c0 < (size_t)kNB ? mx - c0 : (size_t)kNB);
    for (size_t e = 0; e < my; e++)
      for (int r = 0; r < nb; r++)
        sm.bin[e * (size_t)nb + (size_t)r] =
            e < 2 || e >= my - 2 ? 0.0 : coef[e * mx + c0 + (size_t)r];
    solve_1d(ny, sm.y.lu, sm.y.piv, sm.bin, (size_t)nb, nb, 1);
    double *u = sm.bin + 2 * (size_t)nb;
    axis_penalty(sm.y, u, sm.brhs, nb);
    axis_solve(sm.y, sm.brhs, nb);
    for (size_t k = 0; k < (size_t)ny * (size_t)nb; k++) u[k] += sm.brhs[k];
    axis_expand(ny, u, nb, coef + c0, mx);
  }
}

/* Residual sum of squares of the spline at the nodes. */
double node_rss(const Smoother &sm, const double *z, const double *coef) {
  const int nx = sm.nx, ny = sm.ny;
  const size_t mx = (size_t)nx + 4;
  double rss = 0.0;
  for (int j = 0; j < ny; j++) {
    for (size_t a = 0; a < mx; a++) {
      double v = 0.0;
      for (int b = 0; b < 5; b++) v += kW5[b] * coef[((size_t)j + (size_t)b) * mx + a];
      sm.tmp[a] = v;
    }
    const double *zr = z + (size_t)j * (size_t)nx;
    for (int i = 0; i < nx; i++) {
      double f = 0.0;
      for (int q = 0; q < 5; q++) f += kW5[q] * sm.tmp[i + q];
      const double r = f - zr[i];
      rss += r * r;
    }
  }
  return rss;
}

/* lam in m^10: per-axis weights lam / h^10 (see wmr_terrain.h). Fills *gcv, *dof; false if a
   factorization failed. */
bool smooth_eval(Smoother &sm, const double *z, double *coef, double lam, double hx,
                 double hy, double *gcv, double *dof) {
  const double lx = lam / std::pow(hx, 10.0), ly = lam / std::pow(hy, 10.0);
  if (!is_fin(lx) || !is_fin(ly)) return false;
  if (!axis_factor(sm.x, lx) || !axis_factor(sm.y, ly)) return false;
  const double tx = axis_trace(sm.x, sm.sig), ty = axis_trace(sm.y, sm.sig);
  smooth_apply(sm, z, coef);
  const double nn = (double)sm.nx * (double)sm.ny;
  const double rss = node_rss(sm, z, coef);
  const double den = nn - tx * ty;
  *dof = tx * ty;
  *gcv = den > 0.0 ? nn * rss / (den * den) : HUGE_VAL;
  return true;
}

/* lambda by GCV: a coarse grid of log10(lambda / h^10) then golden section around its best point,
   deterministic, and GCV's shallow secondary minima are skipped by the coarse pass. href10: the
   geometric-mean h^10. Fills *lambda [m^10] and *evals_out; false if no grid point factorized. */
bool gcv_search(Smoother &sm, const double *z, double *coef, double hx, double hy, double href10,
                double *lambda, int *evals_out) {
  double best_l = 0.0, best_g = HUGE_VAL;
  int evals = 0;
  auto f = [&](double l) -> double {
    double g = HUGE_VAL, dd = 0.0;
    evals++;
    if (!smooth_eval(sm, z, coef, std::pow(10.0, l) * href10, hx, hy, &g, &dd))
      return HUGE_VAL;
    if (g < best_g) { best_g = g; best_l = l; }
    return g;
  };
  const int ngrid = (int)std::lround((kGcvHi - kGcvLo) / kGcvStep);
  for (int k = 0; k <= ngrid; k++) f(kGcvLo + kGcvStep * k);
  if (!(best_g < HUGE_VAL)) return false;
  double a = best_l - kGcvStep, b = best_l + kGcvStep;
  if (a < kGcvLo) a = kGcvLo;
  if (b > kGcvHi) b = kGcvHi;
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - gr * (b - a), d = a + gr * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > kGcvTol) {
    if (fc < fd) {
      b = d; d = c; fd = fc; c = b - gr * (b - a); fc = f(c);
    } else {
      a = c; c = d; fc = fd; d = a + gr * (b - a); fd = f(d);
    }
  }
  *evals_out = evals;
  *lambda = std::pow(10.0, best_l) * href10;
  return true;
}

}  // namespace

extern "C" {

size_t wmr_terrain_smooth_size(int nx, int ny) { return smooth_layout(nx, ny); }

wmr_status wmr_terrain_smooth_assign(wmr_terrain *t, void *mem, size_t mem_size, int nx, int ny,
                                     double x0, double y0, double hx, double hy,
                                     const double *z, double lambda,
                                     wmr_terrain_smooth_info *info) {
  if (!t || !mem || !z) return WMR_ERR_ARG;
  if (!(lambda >= 0.0) && lambda != WMR_TERRAIN_SMOOTH_GCV) return WMR_ERR_ARG;
  if (!(lambda < HUGE_VAL)) return WMR_ERR_ARG;
  const size_t need = smooth_layout(nx, ny);
  if (need == 0) return WMR_ERR_ARG;
  wmr_terrain_smooth_info inf;
  std::memset(&inf, 0, sizeof inf);
  if (lambda == 0.0) {
    /* the interpolant itself, by its own code path: lambda = 0 is bit-identical to it */
    if (mem_size < need) return WMR_ERR_MEMORY;
    const wmr_status st = wmr_terrain_spline_assign(t, mem, mem_size, nx, ny, x0, y0, hx, hy, z);
    if (st == WMR_OK && info) {
      inf.dof = (double)nx * (double)ny;
      *info = inf;
    }
    return st;
  }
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

  const size_t mx = (size_t)nx + 4, my = (size_t)ny + 4, nc = mx * my;
  double *coef = static_cast<double *>(mem);
  Smoother sm;
  if (!smoother_init(sm, nx, ny, coef)) return WMR_ERR_SINGULAR;
  double gcv = 0.0, dof = 0.0;
  /* lambda / h^10 is the per-node weight: the search runs over it on the geometric-mean grid */
  const double href10 = std::pow(std::sqrt(hx * hy), 10.0);
  if (lambda == WMR_TERRAIN_SMOOTH_GCV) {
    if (!gcv_search(sm, z, coef, hx, hy, href10, &lambda, &inf.evaluations)) return WMR_ERR_SINGULAR;
    inf.by_gcv = 1;
  }
  if (!smooth_eval(sm, z, coef, lambda, hx, hy, &gcv, &dof)) return WMR_ERR_SINGULAR;
  for (size_t k = 0; k < nc; k++)
    if (!is_fin(coef[k])) return WMR_ERR_NONFINITE;
  coef[nc] = ihx;
  coef[nc + 1] = ihy;
  inf.lambda = lambda;
  inf.gcv = gcv;
  inf.dof = dof;
  if (info) *info = inf;

  spline_terrain(t, nx, ny, x0, y0, hx, hy, coef);
  return WMR_OK;
}

wmr_status wmr_terrain_node_stats(const wmr_terrain *t, const double *z,
                                  wmr_terrain_nodes *out) {
  if (!t || !z || !out || t->kind != WMR_TERRAIN_SPLINE || !t->coef) return WMR_ERR_ARG;
  const int nx = t->nx, ny = t->ny;
  double s_dev = 0.0, max_dev = 0.0, s_lap = 0.0, s_d3 = 0.0;
  double jet[WMR_JET_N];
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      /* the last node from the domain's own bound: x0 + (n-1) h is exactly xmax */
      const double x = i == nx - 1 ? t->xmax : t->x0g + (double)i * t->hx;
      const double y = j == ny - 1 ? t->ymax : t->y0g + (double)j * t->hy;
      const wmr_status st = wmr_terrain_jet(t, x, y, jet);
      if (st != WMR_OK) return st;
      const double dv = jet[WMR_JET_F] - z[(size_t)j * (size_t)nx + (size_t)i];
      s_dev += dv * dv;
      if (std::fabs(dv) > max_dev) max_dev = std::fabs(dv);
      const double lap = jet[WMR_JET_FXX] + jet[WMR_JET_FYY];
      s_lap += lap * lap;
      for (int k = WMR_JET_FXXX; k <= WMR_JET_FYYY; k++) s_d3 += jet[k] * jet[k];
    }
  const double nn = (double)nx * (double)ny;
  out->rms_dev = std::sqrt(s_dev / nn);
  out->max_dev = max_dev;
  out->rms_laplacian = std::sqrt(s_lap / nn);
  out->rms_third = std::sqrt(s_d3 / nn);
  return WMR_OK;
}

}  // extern "C"
