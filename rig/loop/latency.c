#include "latency.h"

#include <math.h>
#include <stdlib.h>

int wmr_latency_init(wmr_latency *l, long long cap, double period_us) {
  if (cap < 1 || !(period_us > 0)) return -1;
  for (int i = 0; i < WMR_LAT_BINS; i++) l->hist[i] = 0;
  l->sample = malloc((size_t)cap * sizeof *l->sample);
  if (!l->sample) return -1;
  l->cap = cap;
  l->n = 0;
  l->overruns = 0;
  l->period_us = period_us;
  l->min = INFINITY;
  l->max = -INFINITY;
  return 0;
}

void wmr_latency_free(wmr_latency *l) {
  free(l->sample);
  l->sample = NULL;
}

void wmr_latency_add(wmr_latency *l, double late_us) {
  l->sample[l->n % l->cap] = late_us;
  l->n++;
  if (late_us < l->min) l->min = late_us;
  if (late_us > l->max) l->max = late_us;
  if (late_us >= l->period_us) l->overruns++;
  long b = late_us <= 0 ? 0 : (long)late_us;
  if (b >= WMR_LAT_BINS) b = WMR_LAT_BINS - 1;
  l->hist[b]++;
}

double wmr_latency_hist_percentile(const wmr_latency *l, double p) {
  if (l->n == 0) return 0.0;
  long long want = (long long)ceil(p * (double)l->n), acc = 0;
  if (want < 1) want = 1;
  for (int i = 0; i < WMR_LAT_BINS; i++) {
    acc += l->hist[i];
    if (acc >= want) {
      double v = i + 1.0; /* upper edge of the bin: never optimistic */
      if (v > l->max) v = l->max;
      if (v < l->min) v = l->min;
      return v;
    }
  }
  return l->max;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

void wmr_latency_exact(wmr_latency *l, const double *p, int np, double *out) {
  long long n = l->n < l->cap ? l->n : l->cap;
  if (n == 0) {
    for (int i = 0; i < np; i++) out[i] = 0.0;
    return;
  }
  qsort(l->sample, (size_t)n, sizeof *l->sample, cmp_double);
  for (int i = 0; i < np; i++) {
    /* nearest-rank percentile */
    long long k = (long long)ceil(p[i] * (double)n);
    if (k < 1) k = 1;
    if (k > n) k = n;
    out[i] = l->sample[k - 1];
  }
}
