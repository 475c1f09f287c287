/* Terrain height fields z = f(x, y) and their third-order "jet".
 *
 * The no-slip model needs f to be C^3: Psidot contains third partials (paper footnote 1), so DEMs
 * are interpolated by a tensor-product B-spline of degree 4. Analytic terrains implement the same
 * jet and serve as exact references in tests.
 *
 * No I/O, no heap: the spline's coefficient storage is a block the caller provides after asking
 * for its size (wmr_terrain_spline_size). Reading .asc files lives in rig/, not here.
 */
#ifndef WMR_TERRAIN_H
#define WMR_TERRAIN_H

#include <stddef.h>
#include "wmr_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Jet layout: the 10 values a kernel reads per ground contact point. */
enum {
  WMR_JET_F = 0,
  WMR_JET_FX, WMR_JET_FY,
  WMR_JET_FXX, WMR_JET_FXY, WMR_JET_FYY,
  WMR_JET_FXXX, WMR_JET_FXXY, WMR_JET_FXYY, WMR_JET_FYYY,
  WMR_JET_N /* = 10 */
};

typedef enum {
  WMR_TERRAIN_PLANE = 1,   /* z = z0 + sx x + sy y */
  WMR_TERRAIN_SINES = 2,   /* z = z0 + sum_k a_k sin(kx_k x + ky_k y + phase_k) + gaussian bumps */
  WMR_TERRAIN_SPLINE = 3   /* degree-4 tensor-product B-spline interpolating a regular grid */
} wmr_terrain_kind;

#define WMR_TERRAIN_MAX_TERMS 16

typedef struct {
  double a, kx, ky, phase;           /* a sin(kx x + ky y + phase) */
} wmr_sine_term;

typedef struct {
  double a, x0, y0, sigma;           /* a exp(-((x-x0)^2 + (y-y0)^2) / (2 sigma^2)) */
} wmr_bump_term;

typedef struct {
  int kind;                          /* wmr_terrain_kind */
  /* Domain [xmin, xmax] x [ymin, ymax]; a query outside it returns WMR_ERR_OFF_TERRAIN.
     Analytic terrains default to an unbounded domain (+-HUGE_VAL). */
  double xmin, xmax, ymin, ymax;
  /* plane */
  double z0, sx, sy;
  /* sines and bumps (z0 above is their offset) */
  int nsines;                        /* 0 .. WMR_TERRAIN_MAX_TERMS */
  wmr_sine_term sines[WMR_TERRAIN_MAX_TERMS];
  int nbumps;                        /* 0 .. WMR_TERRAIN_MAX_TERMS */
  wmr_bump_term bumps[WMR_TERRAIN_MAX_TERMS];
  /* spline: grid nodes x_i = x0g + i hx (i < nx), y_j = y0g + j hy (j < ny) */
  int nx, ny;
  double x0g, y0g, hx, hy;
  double *coef;                      /* ((ny + 4) x (nx + 4)), row-major, caller-owned */
} wmr_terrain;

/* Analytic terrains: fill *t (no memory needed). */
wmr_status wmr_terrain_plane(wmr_terrain *t, double z0, double sx, double sy);
/* nsines / nbumps terms copied from the arrays (either may be NULL when its count is 0). */
wmr_status wmr_terrain_sines(wmr_terrain *t, double z0,
                             int nsines, const wmr_sine_term *sines,
                             int nbumps, const wmr_bump_term *bumps);

/* Spline: bytes the caller must provide for an nx x ny grid (0 if the sizes are invalid:
   nx, ny >= 5 are required, and at most 2^24). With mx = nx + 4, my = ny + 4 it is
   8 (mx my + 2 + 16 (mx + my)) + 4 (mx + my), rounded up to a multiple of 8: the coefficients,
   1/hx and 1/hy (read by the evaluator), then scratch for the banded LU factors (terrain.cpp). */
size_t wmr_terrain_spline_size(int nx, int ny);
/* z: the grid heights, row-major, ny rows of nx values, row j at y = y0 + j*hy (south to north,
   i.e. already flipped from the .asc order). mem: a block of at least wmr_terrain_spline_size
   bytes, aligned for double, that must outlive *t. Solves the interpolation system (the
   coefficient storage doubles as scratch). Domain = the grid's extent [x0, x0+(nx-1)hx] x
   [y0, y0+(ny-1)hy]. Non-finite heights => WMR_ERR_NONFINITE. Errors: NULL pointer, bad sizes,
   hx or hy <= 0 => WMR_ERR_ARG; non-finite x0, y0, hx, hy => WMR_ERR_NONFINITE; block too small
   or misaligned => WMR_ERR_MEMORY. On error *t is untouched (mem may have been written). */
wmr_status wmr_terrain_spline_assign(wmr_terrain *t, void *mem, size_t mem_size,
                                     int nx, int ny, double x0, double y0, double hx, double hy,
                                     const double *z);

/* Smoothing spline: the same degree-4 spline on the same knots (and the same not-a-knot end
   conditions), fitted by penalized least squares instead of interpolation. Per axis it minimizes
     sum_i (f(x_i) - z_i)^2 + (lambda / h^10) sum_k (Delta^5 c_k)^2
   over the interior knots k, where Delta^5 c_k = h^4 [f^(4)]_k is h^4 times the jump of the 4th
   derivative across knot k; the grid is smoothed rows then columns (the tensor-product smoother
   S = S_y (x) S_x: exact separable least squares with that penalty on each axis).
   lambda [m^10]: dividing by h^10 makes it a property of the surface, not of the grid. Far from
   the edges the smoother passes a sinusoid of wavenumber k [rad/m] with the gain
   1 / (1 + lambda k^10) (to O((k h)^2)), so lambda^(1/10) is a length: components of wavelength
   2 pi lambda^(1/10) are halved, longer ones kept (sharply: the gain is a 10th power), shorter
   ones removed. Polynomials of degree <= 4 (in x and y separately) are reproduced for any lambda.
   lambda = 0: interpolation (wmr_terrain_spline_assign itself, bit for bit).
   lambda = WMR_TERRAIN_SMOOTH_GCV: lambda chosen by generalized cross-validation,
   GCV = N RSS / (N - tr S)^2 (N = nx ny nodes, RSS over the nodes, tr S = tr S_x tr S_y), over
   lambda / h^10 in [1e-3, 1e10] (h = sqrt(hx hy)): a grid of half decades, then golden section to
   0.01 decade; about 37 smoothings of the grid. */
#define WMR_TERRAIN_SMOOTH_GCV (-1.0)

typedef struct {
  double lambda;     /* used [m^10] */
  int by_gcv;        /* 1 if chosen by GCV */
  int evaluations;   /* GCV evaluations (0 unless by_gcv) */
  double gcv;        /* GCV score at lambda [m^2] (0 for lambda = 0, where it is undefined) */
  double dof;        /* tr S, the effective number of parameters (nx ny for lambda = 0) */
} wmr_terrain_smooth_info;

/* Bytes for wmr_terrain_smooth_assign (0 on invalid sizes): wmr_terrain_spline_size plus
   8 (17 (nx + ny) + 23 max(nx, ny) + 36) bytes of scratch. */
size_t wmr_terrain_smooth_size(int nx, int ny);
/* As wmr_terrain_spline_assign, with lambda >= 0 or WMR_TERRAIN_SMOOTH_GCV (anything else, or
   +inf => WMR_ERR_ARG), mem of at least wmr_terrain_smooth_size bytes; *info (may be NULL) gets
   what was done. The scratch is not read after the call. A factorization that fails (lambda so
   large that the normal equations lose their digits) => WMR_ERR_SINGULAR. */
wmr_status wmr_terrain_smooth_assign(wmr_terrain *t, void *mem, size_t mem_size,
                                     int nx, int ny, double x0, double y0, double hx, double hy,
                                     const double *z, double lambda,
                                     wmr_terrain_smooth_info *info);

/* A spline against the grid it was made from, over the nodes. */
typedef struct {
  double rms_dev, max_dev;   /* |f(node) - z| [m] */
  double rms_laplacian;      /* RMS of fxx + fyy [1/m] */
  double rms_third;          /* RMS of sqrt(fxxx^2 + fxxy^2 + fxyy^2 + fyyy^2) [1/m^2] */
} wmr_terrain_nodes;

/* z: the nx x ny grid (layout of wmr_terrain_spline_assign). Errors: NULL, or t not a spline =>
   WMR_ERR_ARG; a jet's error as it is. Cost: one jet per node. */
wmr_status wmr_terrain_node_stats(const wmr_terrain *t, const double *z, wmr_terrain_nodes *out);

/* The jet (f, fx, fy, fxx, fxy, fyy, fxxx, fxxy, fxyy, fyyy) at (x, y); layout WMR_JET_*.
   Errors: (x, y) outside the domain (beyond a 1e-12 relative slack) => WMR_ERR_OFF_TERRAIN;
   non-finite x or y, or a jet that would overflow => WMR_ERR_NONFINITE; NULL or corrupted *t =>
   WMR_ERR_ARG. On every error jet[] is zeroed (never left stale, never NaN). */
wmr_status wmr_terrain_jet(const wmr_terrain *t, double x, double y, double jet[WMR_JET_N]);

#ifdef __cplusplus
}
#endif
#endif
