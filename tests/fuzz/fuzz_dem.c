/* The ESRI ASCII grid reader (rig/runtime/dem_asc.c) and the spline built from what it accepts.
 * Invariants: an accepted grid has nx, ny >= 1, a finite cellsize > 0, a finite origin and only
 * finite heights; writing it back as .asc (xllcenter, %.17g) reads back bit for bit; a refused
 * file leaves *out zeroed with a one-line message; the spline, when it accepts the grid,
 * reproduces every node height to the solver's tolerance and never gives a non-finite jet. */
#include <math.h>
#include <stdlib.h>

#include "dem_asc.h"
#include "fuzz.h"

static void check_spline(const wmr_dem *d) {
  wmr_terrain t;
  void *mem = NULL;
  char err[512];
  int rc = wmr_dem_to_terrain(d, &t, &mem, err, sizeof err);
  if (rc != 0) {
    FUZZ_CHECK(mem == NULL);
    fuzz_check_message(err, sizeof err);
    return;
  }
  FUZZ_CHECK(mem != NULL);
  /* a few nodes (corners and the centre): interpolation is exact up to the linear solve */
  const int is[3] = {0, d->nx / 2, d->nx - 1}, js[3] = {0, d->ny / 2, d->ny - 1};
  double zmax = 0;
  for (size_t k = 0; k < (size_t)d->nx * (size_t)d->ny; k++) zmax = fmax(zmax, fabs(d->z[k]));
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double jet[WMR_JET_N];
      double x = d->x0 + is[a] * d->h, y = d->y0 + js[b] * d->h;
      wmr_status st = wmr_terrain_jet(&t, x, y, jet);
      if (st != WMR_OK) {
        /* documented: an error zeroes the jet; huge coordinates may overflow (NONFINITE) */
        for (int i = 0; i < WMR_JET_N; i++) FUZZ_CHECK(jet[i] == 0.0);
        continue;
      }
      for (int i = 0; i < WMR_JET_N; i++) FUZZ_CHECK(isfinite(jet[i]));
      double z = d->z[(size_t)js[b] * (size_t)d->nx + (size_t)is[a]];
      /* generous: the banded solve loses digits with the grid's dynamic range */
      FUZZ_CHECK(fabs(jet[WMR_JET_F] - z) <= 1e-6 * (1 + zmax));
    }
  free(mem);
}

static void round_trip(const wmr_dem *d) {
  size_t cap = 256 + (size_t)d->nx * (size_t)d->ny * 26, n = 0;
  char *txt = malloc(cap);
  FUZZ_CHECK(txt != NULL);
  n += (size_t)snprintf(txt + n, cap - n, "ncols %d\nnrows %d\nxllcenter %.17g\nyllcenter %.17g\ncellsize %.17g\n", d->nx,
                        d->ny, d->x0, d->y0, d->h);
  for (int j = d->ny - 1; j >= 0; j--) /* north row first */
    for (int i = 0; i < d->nx; i++)
      n += (size_t)snprintf(txt + n, cap - n, "%.17g%c", d->z[(size_t)j * (size_t)d->nx + (size_t)i],
                            i + 1 < d->nx ? ' ' : '\n');
  FUZZ_CHECK(n < cap);
  const char *path = fuzz_write("again.asc", txt, n);
  free(txt);
  wmr_dem e;
  char err[512];
  FUZZ_CHECK(wmr_dem_read(path, &e, err, sizeof err) == 0);
  FUZZ_CHECK(e.nx == d->nx && e.ny == d->ny && e.has_nodata == 0);
  FUZZ_CHECK(fuzz_same_bits(&e.x0, &d->x0, 1) && fuzz_same_bits(&e.y0, &d->y0, 1) && fuzz_same_bits(&e.h, &d->h, 1));
  FUZZ_CHECK(fuzz_same_bits(e.z, d->z, (size_t)d->nx * (size_t)d->ny));
  wmr_dem_free(&e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_write("in.asc", data, size);
  wmr_dem d;
  memset(&d, 0x5a, sizeof d); /* the reader must overwrite everything */
  char err[512];
  memset(err, 0, sizeof err);
  if (wmr_dem_read(path, &d, err, sizeof err) != 0) {
    fuzz_note("refused: %s", err);
    static const wmr_dem zero;
    FUZZ_CHECK(memcmp(&d, &zero, sizeof d) == 0);
    fuzz_check_message(err, sizeof err);
    wmr_dem_free(&d);
    return 0;
  }
  FUZZ_CHECK(d.nx >= 1 && d.ny >= 1 && d.z != NULL);
  FUZZ_CHECK(isfinite(d.h) && d.h > 0 && isfinite(d.x0) && isfinite(d.y0));
  for (size_t k = 0; k < (size_t)d.nx * (size_t)d.ny; k++) {
    FUZZ_CHECK(isfinite(d.z[k]));
    FUZZ_CHECK(!d.has_nodata || d.z[k] != d.nodata);
  }
  fuzz_note("accepted: %d x %d", d.nx, d.ny);
  round_trip(&d);
  check_spline(&d);
  wmr_dem_free(&d);
  FUZZ_CHECK(d.z == NULL);
  return 0;
}
