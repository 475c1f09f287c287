/* ESRI ASCII grid (.asc) reader for the rig (stdio + malloc; not part of lib/).
 *
 * Header (keys case-insensitive, one "key value" pair per line, any order, each at most once):
 *   ncols N, nrows M, xllcorner X | xllcenter X, yllcorner Y | yllcenter Y, cellsize H,
 *   optional NODATA_value V;
 * then M data rows, north to south, one row of N whitespace-separated numbers per line (blank
 * lines are ignored, CRLF is accepted).
 *
 * Strict: a NODATA value in the data, a short or long row, too few or too many rows, a
 * non-number, a non-finite value (inf, nan, overflow), a missing / duplicate / unknown header key,
 * a non-positive-integer ncols/nrows or cellsize <= 0 are errors. The message, one line without a
 * trailing newline, names the file and line, e.g.
 *   hills.asc:7: row 3, column 12: NODATA value (-9999) not allowed
 * and is written into the caller's buffer (truncated to errlen); nothing is printed.
 */
#ifndef WMR_DEM_ASC_H
#define WMR_DEM_ASC_H

#include <stddef.h>

#include "wmr_terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int nx, ny;      /* ncols, nrows */
  double x0, y0;   /* centre of the south-west node: xllcorner + cellsize/2 (or xllcenter) */
  double h;        /* cellsize: node spacing in x and y */
  double *z;       /* ny rows of nx heights, row j at y0 + j h (south to north), malloc'd */
  int has_nodata;  /* the header had NODATA_value */
  double nodata;   /* its value (informative: no data value is ever accepted) */
} wmr_dem;

/* Reads path into *out. Returns 0 on success; on error returns -1, writes the message into err
   (when err != NULL and errlen > 0) and leaves *out zeroed (safe to wmr_dem_free). */
int wmr_dem_read(const char *path, wmr_dem *out, char *err, size_t errlen);

/* Frees out->z and zeroes *dem. Accepts NULL. */
void wmr_dem_free(wmr_dem *dem);

/* Builds the degree-4 interpolating spline terrain of the DEM: mallocs the spline block
   (wmr_terrain_spline_size bytes), assigns it, stores it in *mem_out (the caller frees it with
   free() once *t is no longer used). Returns 0 (WMR_OK) on success, else a wmr_status code
   (nothing allocated, *mem_out = NULL) with a message in err. */
int wmr_dem_to_terrain(const wmr_dem *dem, wmr_terrain *t, void **mem_out, char *err,
                       size_t errlen);

/* As wmr_dem_to_terrain, smoothed (wmr_terrain_smooth_assign; lambda >= 0 [m^10] or
   WMR_TERRAIN_SMOOTH_GCV; 0 is wmr_dem_to_terrain exactly). *info gets what the smoother did;
   nodes[0] and nodes[1] (when nodes != NULL and lambda != 0) the interpolant and the smoothed
   surface against the grid (wmr_terrain_node_stats): the interpolant is built first in the same
   block, so smoothing costs one interpolation more. */
int wmr_dem_to_terrain_smoothed(const wmr_dem *dem, double lambda, wmr_terrain *t,
                                void **mem_out, wmr_terrain_smooth_info *info,
                                wmr_terrain_nodes nodes[2], char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
