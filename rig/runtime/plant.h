/* The plant runner: how every executable that runs the plant (wmr-sim, wmr-rig, wmr-fit) turns a
 * scenario and its --set overrides into a plant, and the figures wmr-sim reports of a run, so
 * that a scenario means the same thing, and fails with the same message, everywhere.
 *
 * Open: the scenario is loaded, the --set list applied in order, then an override the executable
 * forces (the rig's solver.dt = 1 / --rate), the plant is set up (rig/runtime/setup.h), output.every is
 * read (and checked where it is used) and every key must have been read. The scenario and the
 * setup are the caller's storage (~50 kB and ~15 kB: static, or inside the rig's state, where
 * rig_lcm.c and rig_can.c read them as r->su); they stay valid until wmr_plant_close, since the
 * fit reads the scenario again (terrain.file) after the open.
 *
 * Metrics: a run's maxima of the slip speed and the two constraint residuals, and of the energy
 * balance |E - E0 - W|, from the first state on, updated after every step. */
#ifndef WMR_RIG_PLANT_H
#define WMR_RIG_PLANT_H

#include <stddef.h>

#include "scenario.h"
#include "setup.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const char *scenario;         /* the scenario file */
  const char *const *sets;      /* "KEY=VALUE" overrides, applied in order */
  int nsets;
  /* a key the executable sets itself after the overrides (NULL: none); a --set of it is refused
     with "--set: key 'KEY': WHY" */
  const char *force_key, *force_value, *force_why;
  /* a scenario whose model is not the robot is refused with "FILE: key 'model': WHY (model =
     \"robot\")" (NULL: any model) */
  const char *robot_only;
  int check_every;              /* output.every must be >= 1 (the executables that write rows by it) */
} wmr_plant_opts;

/* Builds *su from o (see above) and sets *every (1 when the scenario has no output.every). 0, or
   -1 with the one-line message the executables print after "PROG: " (exit 2); on -1 the scenario
   and the setup are freed already. */
int wmr_plant_open(wmr_scn *scn, wmr_setup *su, const wmr_plant_opts *o, long *every, char *err, size_t errlen);
/* Frees what wmr_plant_open allocated; safe after a failed open, and twice. */
void wmr_plant_close(wmr_scn *scn, wmr_setup *su);

typedef struct {
  double e0;                    /* the first state's energy [J] */
  double max_slip;              /* [m/s] */
  double max_hres, max_vres;    /* holonomic, velocity (nonholonomic) residual */
  double max_bal;               /* |energy - e0 - work| [J] */
  double max_ke;                /* largest kinetic energy [J]: the scale of the energy that moves
                                   (the total is mostly potential energy from the height datum) */
} wmr_metrics;

/* From the first state: its slip and residuals, a balance of 0. */
void wmr_metrics_init(wmr_metrics *mt, const wmr_data *d0);
/* Takes in the state after a step. */
void wmr_metrics_update(wmr_metrics *mt, const wmr_data *d);
/* wmr_step with d->u held over the step; on WMR_OK the new state goes into the metrics (on an
   error d keeps the last valid state, which they have already). */
wmr_status wmr_plant_step(const wmr_model *m, wmr_data *d, wmr_metrics *mt);

#ifdef __cplusplus
}
#endif
#endif
