/* Doubles as text for the CSV logs: the shortest decimal that reads back (strtod) to the same
 * double, as std::to_chars gives it (C++17, libstdc++'s Ryu). Every double round-trips, as with
 * %.17g, in fewer characters and many times fewer instructions (docs/benchmarks.md). */
#ifndef WMR_RIG_FMT_H
#define WMR_RIG_FMT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* the longest text of one double: "-2.2250738585072014e-308" (24 characters) */
#define WMR_FMT_DOUBLE_MAX 24

/* Writes v at out (at least WMR_FMT_DOUBLE_MAX bytes; no terminating NUL) and returns its length.
   Non-finite values as printf writes them: "nan", "-nan", "inf", "-inf". */
size_t wmr_fmt_double(char *out, double v);

#ifdef __cplusplus
}
#endif
#endif
