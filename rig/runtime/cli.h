/* The executables' command lines, read by getopt_long the one way all of them always took it:
 * every option spelled out as its own argument ("--rate 5"; -h for --help), its value the next
 * argument whatever it looks like, the arguments in the order given. The other forms getopt_long
 * would accept (abbreviations "--dur", "--rate=5", clustered "-hq", "--" ending the options) are
 * refused like an unknown option, so that a typo is an error rather than a guess. */
#ifndef WMR_RIG_CLI_H
#define WMR_RIG_CLI_H

#include <getopt.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  WMR_CLI_END = -1,    /* no arguments left */
  WMR_CLI_ARG = 1,     /* a positional argument: *val */
  WMR_CLI_BAD = '?',   /* not an option of opts spelled exactly, or "--": argv[*at] */
  WMR_CLI_NOVAL = ':', /* an option of opts, spelled exactly, as the last argument without its value */
};

/* The next argument of argv (opts: getopt_long's table, ending in a zero entry; 'h' is -h). Returns
   the option's val with its value in *val (NULL for an option without one), or one of the codes
   above; *at is the index of the argument read. Call with optind = 1 (getopt's start) first. */
int wmr_cli_next(int argc, char **argv, const struct option *opts, int *at, const char **val);

/* s as exactly n comma-separated integers (each may follow blanks, as scanf's %d; nothing after
   the last) into out[0..n-1]: 0, or -1 with out unspecified. For the per-axis options, so that
   their count is the vehicle's, not a literal. */
int wmr_cli_ints(const char *s, int n, int *out);
/* n in words for a message ("three"), the digits above twelve (buf: at least 16 bytes). */
const char *wmr_cli_count_word(int n, char *buf);

#ifdef __cplusplus
}
#endif
#endif
