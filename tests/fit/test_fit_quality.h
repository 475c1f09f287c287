/* Helpers of fit_quality_suite (test_fit_quality.c, test_fit_quality_gain.c): a fixed-seed
   xorshift64* with Box-Muller (every run draws the same samples), a relative difference. */
#ifndef WMR_TEST_FIT_QUALITY_H
#define WMR_TEST_FIT_QUALITY_H

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_quality.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct {
  unsigned long long s;
} rng;

static __attribute__((unused)) void rng_seed(rng *g, unsigned long long seed) {
  g->s = seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
  if (!g->s) g->s = 1;
}

/* uniform on (0, 1): the top 53 bits of xorshift64*, offset by half a step so that log() is finite */
static __attribute__((unused)) double rng_uniform(rng *g) {
  g->s ^= g->s >> 12, g->s ^= g->s << 25, g->s ^= g->s >> 27;
  unsigned long long x = g->s * 0x2545F4914F6CDD1Dull;
  return ((double)(x >> 11) + 0.5) / 9007199254740992.0;
}

/* one standard normal per call (Box-Muller's cosine branch; the sine one is dropped to keep the
   generator stateless beyond its seed word) */
static __attribute__((unused)) double rng_normal(rng *g) {
  double u1 = rng_uniform(g), u2 = rng_uniform(g);
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

static __attribute__((unused)) double rel(double a, double b) { return fabs(a - b) / fabs(b); }

/* fit_quality_suite's TCase of test_fit_quality_gain.c (a candidate parameter's gain and step) */
TCase *fit_quality_gain_tcase(void);

#endif
