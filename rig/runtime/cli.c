/* The command lines (cli.h). */
#define _GNU_SOURCE /* getopt_long */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* tok is "--NAME" of an entry of opts */
static const struct option *exact(const char *tok, const struct option *opts) {
  if (strncmp(tok, "--", 2) != 0) return NULL;
  for (const struct option *o = opts; o->name; o++)
    if (strcmp(tok + 2, o->name) == 0) return o;
  return NULL;
}

int wmr_cli_next(int argc, char **argv, const struct option *opts, int *at, const char **val) {
  opterr = 0; /* the executables' messages, not getopt's */
  *at = optind;
  *val = NULL;
  int li = -1;
  /* "-": positional arguments come back in place (code 1), so nothing is reordered; ":": a
     missing value is told apart from an unknown option */
  const int c = getopt_long(argc, argv, "-:h", opts, &li);
  if (c == -1) return *at < argc ? WMR_CLI_BAD : WMR_CLI_END; /* "--" stopped the scan */
  if (c == 1) {
    *val = optarg;
    return WMR_CLI_ARG;
  }
  const char *tok = argv[*at];
  if (c == ':') return exact(tok, opts) ? WMR_CLI_NOVAL : WMR_CLI_BAD; /* "--rat" at the end: unknown */
  if (c == '?') return WMR_CLI_BAD;
  if (c == 'h' && li < 0) return strcmp(tok, "-h") == 0 ? 'h' : WMR_CLI_BAD; /* -h, not -hq */
  if (li < 0 || exact(tok, opts) != &opts[li]) return WMR_CLI_BAD;
  *val = optarg;
  return c;
}

int wmr_cli_ints(const char *s, int n, int *out) {
  for (int i = 0; i < n; i++) {
    while (isspace((unsigned char)*s)) s++;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || errno == ERANGE || v < INT_MIN || v > INT_MAX || isspace((unsigned char)*s)) return -1;
    out[i] = (int)v;
    s = end;
    if (*s != (i + 1 < n ? ',' : '\0')) return -1;
    if (i + 1 < n) s++;
  }
  return 0;
}

const char *wmr_cli_count_word(int n, char *buf) {
  static const char *const kWords[] = {"zero", "one", "two", "three", "four", "five", "six",
                                       "seven", "eight", "nine", "ten", "eleven", "twelve"};
  if (n >= 0 && n <= 12) return kWords[n];
  snprintf(buf, 16, "%d", n);
  return buf;
}
