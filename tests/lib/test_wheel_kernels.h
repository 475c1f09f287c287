/* Fixtures of wheel_kernel_suite (test_wheel_kernels.cpp: the reference against itself;
   test_wheel_kernels_model.cpp: the kernels against the reference): the drawn states, error
   measures, the worst-error record. The functions are inline (each file uses a part of them). */
#ifndef WMR_TEST_WHEEL_KERNELS_H
#define WMR_TEST_WHEEL_KERNELS_H

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ref_wheel.h"

extern "C" {
#include "wmr_wheel_kernels.h"
}

/* last: check.h defines a macro `fail` that breaks <iostream>-based headers such as Eigen's */
#include <check.h>

#include "worst.h"

using wref::Q5;
using wref::real;
using wref::V3;

namespace {

const int N_SINES = wref::TEST_N_SINES, N_STATES = wref::TEST_N_STATES;
const double TOL = 1e-9;

using wmr_test::verbose;
using wmr_test::Worst;
using wmr_test::sym_eig_range;

inline wref::Terrain terrain_for(int index) { return wref::test_terrain(index); }
inline wref::State state_at(int index) { return wref::test_state(index); }

using wref::KArgs;
using wref::kargs;

inline double rel_err(const double *k, const real *r, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    real e = (real)k[i] - r[i];
    d += e * e;
    s += r[i] * r[i];
  }
  return (double)(std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L));
}

/* Entrywise: max_i |k_i - r_i| / (|r_i| + 1e-3 |r|): every entry at least 1e-3 of the norm is
   held to the relative tolerance itself, smaller ones (e.g. the rotational entries of M, m r1^2,
   next to the translational m) to the tolerance times 1e-3 of the norm. The norm-relative error
   alone would not see a wrong small entry. */
inline double ent_err(const double *k, const real *r, int n) {
  real s = 0, e = 0;
  for (int i = 0; i < n; i++) s += r[i] * r[i];
  const real floor_ = 1e-3L * std::sqrt(s) + 1e-300L;
  for (int i = 0; i < n; i++) e = std::fmax(e, std::fabs((real)k[i] - r[i]) / (std::fabs(r[i]) + floor_));
  return (double)e;
}

inline real rel_diff(const real *a, const real *b, int n) {
  real d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    s += b[i] * b[i];
  }
  return std::sqrt(d) / std::fmax(std::sqrt(s), 1e-300L);
}




} // namespace

/* wheel_kernel_suite's TCase in test_wheel_kernels_model.cpp */
extern "C" TCase *wheel_kernel_model_tcase(void);

#endif
