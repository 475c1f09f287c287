/* ESRI ASCII grid reader (see dem_asc.h). Rows and columns in messages count from 1, row 1
   being the first (northernmost) data row of the file. */
#include "dem_asc.h"
#include "scenario.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/types.h>
#include <unistd.h>

enum { K_NCOLS, K_NROWS, K_XLLCORNER, K_XLLCENTER, K_YLLCORNER, K_YLLCENTER, K_CELLSIZE,
       K_NODATA, K_N };
static const char *const key_names[K_N] = {"ncols",     "nrows",     "xllcorner", "xllcenter",
                                           "yllcorner", "yllcenter", "cellsize",  "NODATA_value"};

static void set_err(char *err, size_t errlen, const char *fmt, ...) {
  if (!err || errlen == 0) return;
  char raw[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(raw, sizeof raw, fmt, ap);
  va_end(ap);
  wmr_scn_escape(raw, err, errlen); /* the path comes from terrain.file: one line, no ESC */
}

/* Next whitespace-delimited token of *p, NUL-terminated in place; NULL when none is left. */
static char *next_token(char **p) {
  char *s = *p;
  while (*s && isspace((unsigned char)*s)) s++;
  if (!*s) {
    *p = s;
    return NULL;
  }
  char *tok = s;
  while (*s && !isspace((unsigned char)*s)) s++;
  if (*s) *s++ = '\0';
  *p = s;
  return tok;
}

static int key_index(const char *tok) {
  for (int k = 0; k < K_N; k++)
    if (strcasecmp(tok, key_names[k]) == 0) return k;
  return -1;
}

/* The whole token is a number (finite or not). Overflow gives +-inf, caught by the caller. */
static int parse_double(const char *tok, double *v) {
  char *end;
  errno = 0;
  *v = strtod(tok, &end);
  return end != tok && *end == '\0';
}

static int parse_pos_int(const char *tok, int *v) {
  char *end;
  errno = 0;
  long l = strtol(tok, &end, 10);
  if (end == tok || *end != '\0' || errno == ERANGE || l <= 0 || l > INT_MAX) return 0;
  *v = (int)l;
  return 1;
}

/* The heights (nx ny doubles) plus the terrain spline (wmr_terrain_spline_size) against the
   physical memory: 1 with the message set when they do not fit (or their size overflows). */
static int too_large(const char *path, long lineno, int nx, int ny, char *err, size_t errlen) {
  const double gb = 1024.0 * 1024.0 * 1024.0;
  const size_t grid = sizeof(double) * (size_t)nx * (size_t)ny, spline = wmr_terrain_spline_size(nx, ny);
  const long pages = sysconf(_SC_PHYS_PAGES), psize = sysconf(_SC_PAGE_SIZE);
  const double phys = pages > 0 && psize > 0 ? (double)pages * (double)psize : INFINITY;
  if (spline != 0 && (double)grid + (double)spline <= phys) return 0;
  if (spline == 0)
    set_err(err, errlen, "%s:%ld: a %d x %d grid: its spline's size overflows", path, lineno, nx, ny);
  else
    set_err(err, errlen,
            "%s:%ld: a %d x %d grid needs %.2f GB (heights %.2f GB + spline %.2f GB), more than this "
            "machine's %.2f GB of memory",
            path, lineno, nx, ny, ((double)grid + (double)spline) / gb, (double)grid / gb,
            (double)spline / gb, phys / gb);
  return 1;
}

/* Shortens a token for quoting in a message. */
static const char *quote(const char *tok, char buf[40]) {
  size_t n = strlen(tok);
  if (n < 40) return tok;
  memcpy(buf, tok, 32);
  memcpy(buf + 32, "...", 4);
  return buf;
}

int wmr_dem_read(const char *path, wmr_dem *out, char *err, size_t errlen) {
  if (err && errlen) err[0] = '\0';
  if (!out) {
    set_err(err, errlen, "wmr_dem_read: NULL output");
    return -1;
  }
  memset(out, 0, sizeof *out);
  if (!path) {
    set_err(err, errlen, "wmr_dem_read: NULL path");
    return -1;
  }
  FILE *f = fopen(path, "r");
  if (!f) {
    set_err(err, errlen, "%s: cannot open: %s", path, strerror(errno));
    return -1;
  }
  int have[K_N] = {0};
  int nx = 0, ny = 0;
  double val[K_N] = {0};
  char nodata_txt[40] = "";
  double *z = NULL;
  size_t zcap = 0; /* doubles allocated in z */
  int data = 0, row = 0, ok = 0;
  long lineno = 0;
  char *line = NULL, qb[40];
  size_t cap = 0;
  ssize_t got;
  while ((got = getline(&line, &cap, f)) != -1) {
    lineno++;
    if (memchr(line, '\0', (size_t)got)) {
      set_err(err, errlen, "%s:%ld: NUL byte in line", path, lineno);
      goto done;
    }
    char *p = line, *tok = next_token(&p);
    if (!tok) continue; /* blank line */
    const int k = key_index(tok);
    if (k >= 0 && data) {
      set_err(err, errlen, "%s:%ld: header key %s after the data rows", path, lineno, tok);
      goto done;
    }
    if (!data) {
      if (k >= 0) {
        char *v = next_token(&p), *extra = v ? next_token(&p) : NULL;
        if (!v) {
          set_err(err, errlen, "%s:%ld: %s: missing value", path, lineno, key_names[k]);
          goto done;
        }
        if (extra) {
          set_err(err, errlen, "%s:%ld: %s: unexpected text '%s' after the value", path, lineno,
                  key_names[k], quote(extra, qb));
          goto done;
        }
        const int twin = k == K_XLLCORNER ? K_XLLCENTER : k == K_XLLCENTER ? K_XLLCORNER
                         : k == K_YLLCORNER ? K_YLLCENTER : k == K_YLLCENTER ? K_YLLCORNER : -1;
        if (have[k] || (twin >= 0 && have[twin])) {
          set_err(err, errlen, "%s:%ld: %s: duplicate header key (%s already given)", path,
                  lineno, key_names[k], key_names[have[k] ? k : twin]);
          goto done;
        }
        if (k == K_NCOLS || k == K_NROWS) {
          if (!parse_pos_int(v, k == K_NCOLS ? &nx : &ny)) {
            set_err(err, errlen, "%s:%ld: %s: not a positive integer '%s'", path, lineno,
                    key_names[k], quote(v, qb));
            goto done;
          }
        } else {
          if (!parse_double(v, &val[k])) {
            set_err(err, errlen, "%s:%ld: %s: not a number '%s'", path, lineno, key_names[k],
                    quote(v, qb));
            goto done;
          }
          if (!isfinite(val[k])) {
            set_err(err, errlen, "%s:%ld: %s: non-finite value '%s'", path, lineno,
                    key_names[k], quote(v, qb));
            goto done;
          }
          if (k == K_CELLSIZE && !(val[k] > 0.0)) {
            set_err(err, errlen, "%s:%ld: cellsize: must be > 0 (got %s)", path, lineno,
                    quote(v, qb));
            goto done;
          }
          if (k == K_NODATA) snprintf(nodata_txt, sizeof nodata_txt, "%s", quote(v, qb));
        }
        have[k] = 1;
        continue;
      }
      double dummy;
      if (isalpha((unsigned char)tok[0]) && !parse_double(tok, &dummy)) {
        set_err(err, errlen, "%s:%ld: unknown header key '%s'", path, lineno, quote(tok, qb));
        goto done;
      }
      /* first data row: the header must be complete */
      const char *missing = !have[K_NCOLS]                        ? "ncols"
                            : !have[K_NROWS]                      ? "nrows"
                            : !have[K_XLLCORNER] && !have[K_XLLCENTER] ? "xllcorner or xllcenter"
                            : !have[K_YLLCORNER] && !have[K_YLLCENTER] ? "yllcorner or yllcenter"
                            : !have[K_CELLSIZE]                   ? "cellsize"
                                                                  : NULL;
      if (missing) {
        set_err(err, errlen, "%s:%ld: missing header key %s before the data", path, lineno,
                missing);
        goto done;
      }
      /* the grid is allocated as the values come (below): a header alone must not be able to
         ask for gigabytes */
      if ((size_t)nx > SIZE_MAX / sizeof(double) / (size_t)ny) {
        set_err(err, errlen, "%s:%ld: cannot allocate a %d x %d grid", path, lineno, nx, ny);
        goto done;
      }
      /* and a grid whose heights and spline together exceed this machine's memory is refused
         here, before its first value is stored, not after minutes of parsing and swapping */
      if (nx >= 5 && ny >= 5 && too_large(path, lineno, nx, ny, err, errlen)) goto done;
      data = 1;
    }
    if (row >= ny) {
      set_err(err, errlen, "%s:%ld: too many rows: row %d, nrows is %d", path, lineno, row + 1,
              ny);
      goto done;
    }
    int col = 0;
    for (; tok; tok = next_token(&p), col++) {
      if (col >= nx) {
        int n = col;
        while (tok) {
          n++;
          tok = next_token(&p);
        }
        set_err(err, errlen, "%s:%ld: row %d: too many values (%d, ncols is %d)", path, lineno,
                row + 1, n, nx);
        goto done;
      }
      double v;
      if (!parse_double(tok, &v)) {
        set_err(err, errlen, "%s:%ld: row %d, column %d: not a number '%s'", path, lineno,
                row + 1, col + 1, quote(tok, qb));
        goto done;
      }
      if (!isfinite(v)) {
        set_err(err, errlen, "%s:%ld: row %d, column %d: non-finite value '%s'", path, lineno,
                row + 1, col + 1, quote(tok, qb));
        goto done;
      }
      if (have[K_NODATA] && v == val[K_NODATA]) {
        set_err(err, errlen, "%s:%ld: row %d, column %d: NODATA value (%s) not allowed", path,
                lineno, row + 1, col + 1, nodata_txt);
        goto done;
      }
      const size_t at = (size_t)row * (size_t)nx + (size_t)col; /* file order, north first */
      if (at == zcap) {
        const size_t all = (size_t)nx * (size_t)ny;
        size_t ncap = zcap ? 2 * zcap : 1024;
        if (ncap > all || ncap < zcap) ncap = all;
        double *nz = realloc(z, sizeof(double) * ncap);
        if (!nz) {
          set_err(err, errlen, "%s:%ld: cannot allocate a %d x %d grid", path, lineno, nx, ny);
          goto done;
        }
        z = nz;
        zcap = ncap;
      }
      z[at] = v;
    }
    if (col < nx) {
      set_err(err, errlen, "%s:%ld: row %d too short: %d values, ncols is %d", path, lineno,
              row + 1, col, nx);
      goto done;
    }
    row++;
  }
  if (ferror(f)) {
    set_err(err, errlen, "%s:%ld: read error: %s", path, lineno + 1, strerror(errno));
    goto done;
  }
  if (!data) {
    set_err(err, errlen, "%s:%ld: no data rows (incomplete header or empty file)", path,
            lineno > 0 ? lineno : 1);
    goto done;
  }
  if (row < ny) {
    set_err(err, errlen, "%s:%ld: too few rows: %d at end of file, nrows is %d", path, lineno,
            row, ny);
    goto done;
  }
  for (int j = 0; j < ny / 2; j++) /* rows south to north, in place */
    for (int i = 0; i < nx; i++) {
      double *a = z + (size_t)j * (size_t)nx + (size_t)i, *b = z + (size_t)(ny - 1 - j) * (size_t)nx + (size_t)i;
      const double t = *a;
      *a = *b;
      *b = t;
    }
  {
    const double h = val[K_CELLSIZE];
    const double x0 = have[K_XLLCENTER] ? val[K_XLLCENTER] : val[K_XLLCORNER] + 0.5 * h;
    const double y0 = have[K_YLLCENTER] ? val[K_YLLCENTER] : val[K_YLLCORNER] + 0.5 * h;
    out->nx = nx;
    out->ny = ny;
    out->x0 = x0;
    out->y0 = y0;
    out->h = h;
    out->z = z;
    out->has_nodata = have[K_NODATA];
    out->nodata = val[K_NODATA];
    z = NULL;
    ok = 1;
  }
done:
  free(line);
  free(z);
  fclose(f);
  if (!ok) memset(out, 0, sizeof *out);
  return ok ? 0 : -1;
}

void wmr_dem_free(wmr_dem *dem) {
  if (!dem) return;
  free(dem->z);
  memset(dem, 0, sizeof *dem);
}

/* The checks and the block both conversions start with: 0 and *mem (size bytes) on success, else
   a status and the message. */
static int terrain_block(const char *fn, const wmr_dem *dem, const wmr_terrain *t, void **mem_out, int smoothing,
                         void **mem, size_t *size, char *err, size_t errlen) {
  if (err && errlen) err[0] = '\0';
  if (mem_out) *mem_out = NULL;
  if (!dem || !t || !mem_out || !dem->z) {
    set_err(err, errlen, "%s: NULL argument or empty DEM", fn);
    return WMR_ERR_ARG;
  }
  *size = smoothing ? wmr_terrain_smooth_size(dem->nx, dem->ny) : wmr_terrain_spline_size(dem->nx, dem->ny);
  if (*size == 0) {
    set_err(err, errlen, "DEM %d x %d: the terrain spline needs ncols, nrows >= 5", dem->nx,
            dem->ny);
    return WMR_ERR_ARG;
  }
  *mem = malloc(*size);
  if (!*mem) {
    set_err(err, errlen, "DEM %d x %d: cannot allocate %zu bytes for the %s", dem->nx, dem->ny, *size,
            smoothing ? "smoothing spline" : "spline");
    return WMR_ERR_MEMORY;
  }
  return 0;
}

int wmr_dem_to_terrain(const wmr_dem *dem, wmr_terrain *t, void **mem_out, char *err,
                       size_t errlen) {
  void *mem;
  size_t size;
  const int rc = terrain_block("wmr_dem_to_terrain", dem, t, mem_out, 0, &mem, &size, err, errlen);
  if (rc != 0) return rc;
  const wmr_status st = wmr_terrain_spline_assign(t, mem, size, dem->nx, dem->ny, dem->x0,
                                                  dem->y0, dem->h, dem->h, dem->z);
  if (st != WMR_OK) {
    free(mem);
    set_err(err, errlen, "DEM %d x %d: spline assign failed: %s", dem->nx, dem->ny,
            wmr_status_name(st));
    return (int)st;
  }
  *mem_out = mem;
  return 0;
}

int wmr_dem_to_terrain_smoothed(const wmr_dem *dem, double lambda, wmr_terrain *t,
                                void **mem_out, wmr_terrain_smooth_info *info,
                                wmr_terrain_nodes nodes[2], char *err, size_t errlen) {
  if (lambda == 0.0) {
    if (info) {
      memset(info, 0, sizeof *info);
      if (dem) info->dof = (double)dem->nx * (double)dem->ny;
    }
    return wmr_dem_to_terrain(dem, t, mem_out, err, errlen);
  }
  void *mem;
  size_t size;
  const int rc = terrain_block("wmr_dem_to_terrain_smoothed", dem, t, mem_out, 1, &mem, &size, err, errlen);
  if (rc != 0) return rc;
  wmr_status st = WMR_OK;
  if (nodes) {
    st = wmr_terrain_spline_assign(t, mem, size, dem->nx, dem->ny, dem->x0, dem->y0, dem->h,
                                   dem->h, dem->z);
    if (st == WMR_OK) st = wmr_terrain_node_stats(t, dem->z, &nodes[0]);
  }
  if (st == WMR_OK)
    st = wmr_terrain_smooth_assign(t, mem, size, dem->nx, dem->ny, dem->x0, dem->y0, dem->h,
                                   dem->h, dem->z, lambda, info);
  if (st == WMR_OK && nodes) st = wmr_terrain_node_stats(t, dem->z, &nodes[1]);
  if (st != WMR_OK) {
    free(mem);
    set_err(err, errlen, "DEM %d x %d: smoothing spline failed: %s", dem->nx, dem->ny,
            wmr_status_name(st));
    return (int)st;
  }
  *mem_out = mem;
  return 0;
}
