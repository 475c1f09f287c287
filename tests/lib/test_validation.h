/* Helpers of validation_suite (test_validation.c, test_validation_steady.c): the single torus
   wheel's constants, its model for each parameter set, start and step with checks, a circle fit.
   Set WMR_VALIDATION_VERBOSE=1 to print the measured errors next to their tolerances. */
#ifndef WMR_TEST_VALIDATION_H
#define WMR_TEST_VALIDATION_H

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wmr.h"

static __attribute__((unused)) const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------- helpers */

static __attribute__((unused)) int verbose(void) {
  const char *v = getenv("WMR_VALIDATION_VERBOSE");
  return v && *v && *v != '0';
}

typedef struct {
  double g, m, r1, r2, R; /* R = r1 + r2, the upright rolling radius */
  double A, B;            /* axle and diametral moments of inertia about the centre */
} wheel_c;

static __attribute__((unused)) wheel_c wheel_consts(const wmr_model *m) {
  wheel_c w;
  w.g = m->param[WMR_WHEEL_P_G];
  w.m = m->param[WMR_WHEEL_P_MASS];
  w.r1 = m->param[WMR_WHEEL_P_TUBE_RADIUS];
  w.r2 = m->param[WMR_WHEEL_P_RIM_RADIUS];
  w.R = w.r1 + w.r2;
  w.A = w.m * (3 * w.r1 * w.r1 + 4 * w.r2 * w.r2) / 4;
  w.B = w.m * (5 * w.r1 * w.r1 + 4 * w.r2 * w.r2) / 8;
  return w;
}

/* Parameter sets: 0 = the library defaults (g 9.81, mass 1, r1 0.05, r2 0.25); 1 = a heavier wheel
   with a fatter tube, so that a term with a wrong power of the mass or a swapped radius cannot hide
   behind m = 1 (the motion itself is mass-independent, the energies are not). */
#define NPSETS 2
static __attribute__((unused)) const double psets[NPSETS][4] = {{0, 0, 0, 0}, {9.81, 2.5, 0.07, 0.20}};

static __attribute__((unused)) void make_model(wmr_model *m, const wmr_terrain *t, int pset) {
  ck_assert_int_eq(wmr_model_wheel(m, t, pset == 0 ? NULL : psets[pset]), WMR_OK);
  if (pset == 0) { /* the defaults this file's comments quote */
    ck_assert(m->param[WMR_WHEEL_P_G] == 9.81 && m->param[WMR_WHEEL_P_MASS] == 1.0);
    ck_assert(m->param[WMR_WHEEL_P_TUBE_RADIUS] == 0.05 && m->param[WMR_WHEEL_P_RIM_RADIUS] == 0.25);
  }
}

/* Reset to (q, qd), solve u_g_dot, v_g_dot from the given (u_w_dot, v_w_dot, psi_dot). */
static __attribute__((unused)) void start(const wmr_model *m, wmr_data *d, const double q[5], const double qd[5]) {
  static const int given[3] = {0, 1, 4};
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
  for (int i = 0; i < 3; i++) ck_assert(d->qd[given[i]] == qd[given[i]]); /* untouched */
}

static __attribute__((unused)) void step_ok(const wmr_model *m, wmr_data *d) {
  wmr_status s = wmr_step(m, d);
  ck_assert_msg(s == WMR_OK, "wmr_step failed (%s) at t = %g", wmr_status_name(s), d->t);
}

static __attribute__((unused)) double maxd(double a, double b) { return a > b ? a : b; }

/* Algebraic (Kasa / Bullock) least-squares circle through n points: centre (*cx, *cy), radius. */
static __attribute__((unused)) double fit_circle(const double *x, const double *y, int n, double *cx, double *cy) {
  double mx = 0, my = 0;
  for (int i = 0; i < n; i++) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double suu = 0, svv = 0, suv = 0, suuu = 0, svvv = 0, suvv = 0, svuu = 0;
  for (int i = 0; i < n; i++) {
    double u = x[i] - mx, v = y[i] - my;
    suu += u * u, svv += v * v, suv += u * v;
    suuu += u * u * u, svvv += v * v * v, suvv += u * v * v, svuu += v * u * u;
  }
  double b1 = 0.5 * (suuu + suvv), b2 = 0.5 * (svvv + svuu);
  double det = suu * svv - suv * suv;
  ck_assert(det > 0);
  double uc = (b1 * svv - b2 * suv) / det, vc = (suu * b2 - suv * b1) / det;
  *cx = mx + uc;
  *cy = my + vc;
  return sqrt(uc * uc + vc * vc + (suu + svv) / n);
}

/* validation_suite's TCase of test_validation_steady.c (3. steady circular rolling) */
TCase *validation_steady_tcase(void);

#endif
