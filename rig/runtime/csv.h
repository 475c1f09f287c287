/* The CSV files the executables read (a rig's commands.csv for wmr-sim --commands, a trajectory.csv
 * for wmr-fit): one reader of lines, fields and numbers, so that both refuse a damaged file the
 * same way, with a message naming FILE:LINE and the column. The messages are the callers' (each
 * format says what it expected); this module tells them what it found.
 *
 * A line: read whole (any length), its end of line ("\n" or "\r\n") removed; a NUL byte in it and
 * a last line without an end of line are flagged, since a NUL ends every string function's view
 * of the line early and a cut line is a file that was still being written. Fields: split at
 * commas, no quoting (the files hold names and numbers only); at most WMR_CSV_MAX_COLS columns.
 * Numbers: finite, filling their whole field; "decimal" is the stricter form the logs are written
 * in (fmt.h; also what %.17g writes). */
#ifndef WMR_RIG_CSV_H
#define WMR_RIG_CSV_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_CSV_MAX_COLS 512

enum { WMR_CSV_NUL = 1, WMR_CSV_CUT = 2 }; /* wmr_csv.flags */

typedef struct {
  FILE *f;
  char *line;        /* the current line without its end of line (malloc'd, reused) */
  size_t cap;
  size_t len;        /* its length (a NUL byte may come before it) */
  long long lineno;  /* 1-based number of the current line */
  int flags;         /* WMR_CSV_NUL, WMR_CSV_CUT of the current line */
} wmr_csv;

/* 0, or -1 with errno. */
int wmr_csv_open(wmr_csv *c, const char *path);
/* The next line into c->line, skipping comment lines (starting with '#'): 1, or 0 at the end of the
   file or on a read error (wmr_csv_error). */
int wmr_csv_next(wmr_csv *c);
/* A read error happened (errno as it left it). */
int wmr_csv_error(const wmr_csv *c);
/* Closes the file, frees the line; safe on an unopened or closed wmr_csv. */
void wmr_csv_close(wmr_csv *c);

/* Splits line (modified in place) at commas into f[0..max-1]; returns the field count (all of
   them, also beyond max). */
int wmr_csv_split(char *line, char **f, int max);
/* The index of name among names[0..n-1] (the first), or -1. */
int wmr_csv_col(char *const *names, int n, const char *name);
/* The first pair of equal names: 0 with *a < *b, or -1 when they are all different. */
int wmr_csv_dup(char *const *names, int n, int *a, int *b);

/* A finite number filling the whole of s (strtod's forms): 0 and *v, or -1. */
int wmr_csv_num(const char *s, double *v);
/* A finite number as %.17g writes it, filling the whole of s: [-]digits[.digits][e[+-]digits] or
   [-][digits].digits...; no spaces, '+', hex, inf or nan, so that a hand-edited or damaged file
   fails loudly instead of being read as something strtod happens to accept. 0 and *v, or -1. */
int wmr_csv_decimal(const char *s, double *v);

#ifdef __cplusplus
}
#endif
#endif
