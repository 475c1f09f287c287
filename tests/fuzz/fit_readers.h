/* The log readers of wmr-fit (tools/fit/fit_read.c, linked into the harnesses that include this). */
#ifndef WMR_FUZZ_FIT_READERS_H
#define WMR_FUZZ_FIT_READERS_H

#include <lcm/eventlog.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_read.h"
#include "wmr_state_t.h" /* lcm-gen: the LCM harness writes logs back */

#include "fuzz.h"

/* A problem as wmr-fit's main sets it up before reading a log: the model (robot or wheel on a
   plane, default parameters) and channels by coordinate index (chidx: 0..nq-1 q, nq.. qd). */
static void fuzz_problem(problem *P, int robot, int nch, const int *chidx) {
  static wmr_terrain plane;
  memset(P, 0, sizeof *P);
  FUZZ_CHECK(wmr_terrain_plane(&plane, 0, 0, 0) == WMR_OK);
  FUZZ_CHECK((robot ? wmr_model_robot(&P->m0, &plane, NULL) : wmr_model_wheel(&P->m0, &plane, NULL)) == WMR_OK);
  P->nq = P->m0.nq;
  P->nu = P->m0.nu;
  P->nch = nch;
  for (int c = 0; c < nch; c++) {
    int ix = chidx[c];
    P->chidx[c] = ix;
    snprintf(P->chname[c], sizeof P->chname[c], "%s%s", wmr_coord_name(&P->m0, ix % P->nq), ix < P->nq ? "" : "_dot");
  }
}

static void fuzz_problem_free(problem *P) {
  free(P->t), free(P->q), free(P->qd), free(P->u), free(P->obs), free(P->nsteps);
  P->t = P->q = P->qd = P->u = P->obs = NULL;
  P->nsteps = NULL;
}

/* What both readers promise of an accepted log: at least 2 rows, t strictly increasing by whole
   steps of dt, channels equal to their coordinate or rate. */
static void fuzz_check_rows(const problem *P, double dt) {
  FUZZ_CHECK(P->nrows >= 2 && P->t && P->q && P->qd && P->u && P->obs && P->nsteps);
  for (int k = 0; k < P->nrows; k++) {
    FUZZ_CHECK(isfinite(P->t[k]));
    if (k + 1 < P->nrows) {
      FUZZ_CHECK(P->t[k + 1] > P->t[k]);
      FUZZ_CHECK(P->nsteps[k] >= 1);
      double h = P->t[k + 1] - P->t[k];
      FUZZ_CHECK(fabs(h - P->nsteps[k] * dt) <= 1e-6 * dt + 1e-12 * fabs(P->t[k + 1]) + 1e-9 * h);
    }
    for (int c = 0; c < P->nch; c++) {
      int ix = P->chidx[c];
      double want = ix < P->nq ? P->q[(size_t)k * P->nq + ix] : P->qd[(size_t)k * P->nq + ix - P->nq];
      FUZZ_CHECK(fuzz_same_bits(&P->obs[(size_t)k * P->nch + c], &want, 1));
    }
  }
}

#endif
