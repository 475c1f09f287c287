#include "fmt.h"

#include <charconv>
#include <cmath>
#include <cstring>

size_t wmr_fmt_double(char *out, double v) {
  if (!std::isfinite(v)) { /* printf's spelling, which every reader of the logs already takes */
    const char *s = std::isnan(v) ? (std::signbit(v) ? "-nan" : "nan") : (v < 0 ? "-inf" : "inf");
    const size_t n = std::strlen(s);
    std::memcpy(out, s, n);
    return n;
  }
  const std::to_chars_result r = std::to_chars(out, out + WMR_FMT_DOUBLE_MAX, v);
  return (size_t)(r.ptr - out); /* cannot fail: the buffer holds the longest shortest form */
}
