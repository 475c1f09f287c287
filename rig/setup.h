/* Build a plant (terrain, model, initial state) from a scenario. Shared by every executable that
 * runs the plant, so a scenario means the same thing to the offline runner and the rig.
 *
 * Keys read here (all documented in docs/scenario.md):
 *   model                     "wheel" or "robot"
 *   terrain.*                 kind = "dem" | "plane" | "sines" and the kind's keys
 *   wheel.* | robot.*         physical parameters by name (wmr_param_name), optional
 *   initial.<coord>           every coordinate, by name (docs/design.md §3.2, §4.1); or, for the
 *                             robot, a placement: x_c, y_c, gamma and optionally the joint angles
 *   initial.<coord>_dot       all rates, exactly nq - nc of them (the rest are solved), or none
 *                             (at rest: the model's free rates are zero)
 *   inputs.tau_1 .. tau_3     the robot's torques as functions of time (rig/inputs.h)
 *   solver.dt, solver.duration, solver.position_iterations, solver.velocity_projection
 */
#ifndef WMR_RIG_SETUP_H
#define WMR_RIG_SETUP_H

#include <stddef.h>

#include "inputs.h"
#include "scenario.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* At most this many steps per run (solver.duration / solver.dt): far beyond any run that can end
   (years of wall time), and exact in a double and a long long. */
#define WMR_SETUP_MAX_STEPS 1e12

typedef struct {
  wmr_terrain terrain;
  void *terrain_mem;     /* malloc'd spline block, or NULL */
  wmr_model model;
  wmr_data data0;        /* the consistent initial state */
  int ninputs;           /* model.nu */
  wmr_input inputs[WMR_MAX_NU]; /* actuator inputs as functions of time */
  double duration;       /* [s] */
  long long steps;       /* round(duration / dt), at most WMR_SETUP_MAX_STEPS */
  char model_name[16];
} wmr_setup;

/* Sets d->u from the inputs at time t. */
void wmr_setup_inputs(const wmr_setup *su, double t, wmr_data *d);

/* 0 on success; otherwise -1 and a one-line message naming the file, line and key. */
int wmr_setup_from_scenario(wmr_scn *s, wmr_setup *out, char *err, size_t errlen);
void wmr_setup_free(wmr_setup *su);

#ifdef __cplusplus
}
#endif
#endif
