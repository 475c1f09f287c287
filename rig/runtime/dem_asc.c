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

/* One read in progress: the header so far, the grid, where we are. */
typedef struct {
  const char *path;
  long lineno;
  char *err;
  size_t errlen;
  int have[K_N];
  int nx, ny;
  double val[K_N];
  char nodata_txt[40];
  double *z;
  size_t zcap; /* doubles allocated in z */
  int data, row;
  char qb[40];
} dem_reader;

/* A header line "KEY VALUE" (k its key). 0, or -1 with the message in R->err. */
static int header_line(dem_reader *R, int k, char *p) {
  const char *path = R->path;
  const long lineno = R->lineno;
  char *err = R->err, *qb = R->qb;
  const size_t errlen = R->errlen;
  char *v = next_token(&p), *extra = v ? next_token(&p) : NULL;
  if (!v) return set_err(err, errlen, "%s:%ld: %s: missing value", path, lineno, key_names[k]), -1;
  if (extra)
    return set_err(err, errlen, "%s:%ld: %s: unexpected text '%s' after the value", path, lineno, key_names[k],
                   quote(extra, qb)), -1;
  const int twin = k == K_XLLCORNER ? K_XLLCENTER : k == K_XLLCENTER ? K_XLLCORNER
                   : k == K_YLLCORNER ? K_YLLCENTER : k == K_YLLCENTER ? K_YLLCORNER : -1;
  if (R->have[k] || (twin >= 0 && R->have[twin]))
    return set_err(err, errlen, "%s:%ld: %s: duplicate header key (%s already given)", path, lineno, key_names[k],
                   key_names[R->have[k] ? k : twin]), -1;
  if (k == K_NCOLS || k == K_NROWS) {
    if (!parse_pos_int(v, k == K_NCOLS ? &R->nx : &R->ny))
      return set_err(err, errlen, "%s:%ld: %s: not a positive integer '%s'", path, lineno, key_names[k], quote(v, qb)), -1;
  } else {
    double *x = &R->val[k];
    if (!parse_double(v, x))
      return set_err(err, errlen, "%s:%ld: %s: not a number '%s'", path, lineno, key_names[k], quote(v, qb)), -1;
    if (!isfinite(*x))
      return set_err(err, errlen, "%s:%ld: %s: non-finite value '%s'", path, lineno, key_names[k], quote(v, qb)), -1;
    if (k == K_CELLSIZE && !(*x > 0.0))
      return set_err(err, errlen, "%s:%ld: cellsize: must be > 0 (got %s)", path, lineno, quote(v, qb)), -1;
    if (k == K_NODATA) snprintf(R->nodata_txt, sizeof R->nodata_txt, "%s", quote(v, qb));
  }
  R->have[k] = 1;
  return 0;
}

/* The first data row's first token tok: the header must be complete and the grid possible. */
static int begin_data(dem_reader *R, const char *tok) {
  const char *path = R->path;
  const long lineno = R->lineno;
  const int *have = R->have;
  double dummy;
  if (isalpha((unsigned char)tok[0]) && !parse_double(tok, &dummy))
    return set_err(R->err, R->errlen, "%s:%ld: unknown header key '%s'", path, lineno, quote(tok, R->qb)), -1;
  const char *missing = !have[K_NCOLS]                        ? "ncols"
                        : !have[K_NROWS]                      ? "nrows"
                        : !have[K_XLLCORNER] && !have[K_XLLCENTER] ? "xllcorner or xllcenter"
                        : !have[K_YLLCORNER] && !have[K_YLLCENTER] ? "yllcorner or yllcenter"
                        : !have[K_CELLSIZE]                   ? "cellsize"
                                                              : NULL;
  if (missing) return set_err(R->err, R->errlen, "%s:%ld: missing header key %s before the data", path, lineno, missing), -1;
  /* the grid is allocated as the values come (data_value): a header alone must not be able to
     ask for gigabytes */
  if ((size_t)R->nx > SIZE_MAX / sizeof(double) / (size_t)R->ny)
    return set_err(R->err, R->errlen, "%s:%ld: cannot allocate a %d x %d grid", path, lineno, R->nx, R->ny), -1;
  /* and a grid whose heights and spline together exceed this machine's memory is refused
     here, before its first value is stored, not after minutes of parsing and swapping */
  if (R->nx >= 5 && R->ny >= 5 && too_large(path, lineno, R->nx, R->ny, R->err, R->errlen)) return -1;
  R->data = 1;
  return 0;
}

/* Value tok at column col of the current row, stored in file order (north first). */
static int data_value(dem_reader *R, const char *tok, int col) {
  const char *path = R->path;
  const long lineno = R->lineno;
  const int row = R->row;
  double v;
  if (!parse_double(tok, &v))
    return set_err(R->err, R->errlen, "%s:%ld: row %d, column %d: not a number '%s'", path, lineno, row + 1, col + 1,
                   quote(tok, R->qb)), -1;
  if (!isfinite(v))
    return set_err(R->err, R->errlen, "%s:%ld: row %d, column %d: non-finite value '%s'", path, lineno, row + 1, col + 1,
                   quote(tok, R->qb)), -1;
  if (R->have[K_NODATA] && v == R->val[K_NODATA])
    return set_err(R->err, R->errlen, "%s:%ld: row %d, column %d: NODATA value (%s) not allowed", path, lineno, row + 1,
                   col + 1, R->nodata_txt), -1;
  const size_t at = (size_t)row * (size_t)R->nx + (size_t)col;
  if (at == R->zcap) {
    const size_t all = (size_t)R->nx * (size_t)R->ny;
    size_t ncap = R->zcap ? 2 * R->zcap : 1024;
    if (ncap > all || ncap < R->zcap) ncap = all;
    double *nz = realloc(R->z, sizeof(double) * ncap);
    if (!nz) return set_err(R->err, R->errlen, "%s:%ld: cannot allocate a %d x %d grid", path, lineno, R->nx, R->ny), -1;
    R->z = nz;
    R->zcap = ncap;
  }
  R->z[at] = v;
  return 0;
}

/* A data row from its first token tok, the rest in p. */
static int data_row(dem_reader *R, char *tok, char *p) {
  if (R->row >= R->ny)
    return set_err(R->err, R->errlen, "%s:%ld: too many rows: row %d, nrows is %d", R->path, R->lineno, R->row + 1, R->ny), -1;
  int col = 0;
  for (; tok; tok = next_token(&p), col++) {
    if (col >= R->nx) {
      int n = col;
      while (tok) {
        n++;
        tok = next_token(&p);
      }
      return set_err(R->err, R->errlen, "%s:%ld: row %d: too many values (%d, ncols is %d)", R->path, R->lineno, R->row + 1,
                     n, R->nx), -1;
    }
    if (data_value(R, tok, col) != 0) return -1;
  }
  if (col < R->nx)
    return set_err(R->err, R->errlen, "%s:%ld: row %d too short: %d values, ncols is %d", R->path, R->lineno, R->row + 1,
                   col, R->nx), -1;
  R->row++;
  return 0;
}

/* After the last line: the grid complete, rows south to north, into out (which takes z). */
static int finish(dem_reader *R, FILE *f, wmr_dem *out) {
  if (ferror(f)) return set_err(R->err, R->errlen, "%s:%ld: read error: %s", R->path, R->lineno + 1, strerror(errno)), -1;
  if (!R->data)
    return set_err(R->err, R->errlen, "%s:%ld: no data rows (incomplete header or empty file)", R->path,
                   R->lineno > 0 ? R->lineno : 1), -1;
  if (R->row < R->ny)
    return set_err(R->err, R->errlen, "%s:%ld: too few rows: %d at end of file, nrows is %d", R->path, R->lineno, R->row,
                   R->ny), -1;
  const int nx = R->nx, ny = R->ny;
  double *z = R->z;
  for (int j = 0; j < ny / 2; j++) /* rows south to north, in place */
    for (int i = 0; i < nx; i++) {
      double *a = z + (size_t)j * (size_t)nx + (size_t)i, *b = z + (size_t)(ny - 1 - j) * (size_t)nx + (size_t)i;
      const double t = *a;
      *a = *b;
      *b = t;
    }
  const double h = R->val[K_CELLSIZE];
  out->nx = nx;
  out->ny = ny;
  out->x0 = R->have[K_XLLCENTER] ? R->val[K_XLLCENTER] : R->val[K_XLLCORNER] + 0.5 * h;
  out->y0 = R->have[K_YLLCENTER] ? R->val[K_YLLCENTER] : R->val[K_YLLCORNER] + 0.5 * h;
  out->h = h;
  out->z = z;
  out->has_nodata = R->have[K_NODATA];
  out->nodata = R->val[K_NODATA];
  R->z = NULL;
  return 0;
}

/* One line: the header's keys, then the data rows. 0, or -1 with the message. */
static int read_line(dem_reader *R, char *line, ssize_t got) {
  if (memchr(line, '\0', (size_t)got)) return set_err(R->err, R->errlen, "%s:%ld: NUL byte in line", R->path, R->lineno), -1;
  char *p = line, *tok = next_token(&p);
  if (!tok) return 0; /* blank line */
  const int k = key_index(tok);
  if (k >= 0 && R->data)
    return set_err(R->err, R->errlen, "%s:%ld: header key %s after the data rows", R->path, R->lineno, tok), -1;
  if (!R->data) {
    if (k >= 0) return header_line(R, k, p);
    if (begin_data(R, tok) != 0) return -1;
  }
  return data_row(R, tok, p);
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
  static const dem_reader kFresh;
  dem_reader R = kFresh;
  R.path = path, R.err = err, R.errlen = errlen;
  char *line = NULL;
  size_t cap = 0;
  ssize_t got;
  int bad = 0;
  while (!bad && (got = getline(&line, &cap, f)) != -1) {
    R.lineno++;
    bad = read_line(&R, line, got) != 0;
  }
  const int ok = !bad && finish(&R, f, out) == 0;
  free(line);
  free(R.z);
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
