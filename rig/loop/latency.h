/* Per-cycle lateness of the real-time loop: every sample kept in a buffer allocated once at start
 * (exact percentiles at exit), plus a 1-us histogram for cheap running percentiles on the status
 * channel (a sort at 10 Hz would itself make the loop late). */
#ifndef WMR_RIG_LATENCY_H
#define WMR_RIG_LATENCY_H

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_LAT_BINS 20000 /* 1 us bins up to 20 ms; later samples land in the last bin */

typedef struct {
  double *sample;        /* (cap x 1) lateness [us]; a ring once more than cap cycles ran */
  long long cap, n;      /* capacity, samples recorded */
  long long overruns;    /* samples >= the period (woke after the next deadline) */
  double period_us;
  double min, max;
  long long hist[WMR_LAT_BINS];
} wmr_latency;

/* Allocates cap samples (the only allocation). 0 ok, -1 out of memory or bad argument. */
int wmr_latency_init(wmr_latency *l, long long cap, double period_us);
void wmr_latency_free(wmr_latency *l);
void wmr_latency_add(wmr_latency *l, double late_us);
/* p in [0, 1]: from the histogram (1 us resolution, min/max exact). */
double wmr_latency_hist_percentile(const wmr_latency *l, double p);
/* Exact percentiles of the kept samples; sorts the buffer in place (call at exit). */
void wmr_latency_exact(wmr_latency *l, const double *p, int np, double *out);

#ifdef __cplusplus
}
#endif
#endif
