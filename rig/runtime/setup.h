/* Build a plant (terrain, model, initial state) from a scenario. Shared by every executable that
 * runs the plant, so a scenario means the same thing to the offline runner and the rig.
 *
 * Keys read here (all documented in docs/scenario.md):
 *   model                     "wheel" or "robot"
 *   terrain.*                 kind = "dem" | "plane" | "sines" and the kind's keys; for "dem",
 *                             smoothing = LAMBDA | "auto" (wmr_terrain_smooth_assign)
 *   wheel.* | robot.*         physical parameters by name (wmr_param_name), optional
 *   initial.<coord>           every coordinate, by name (docs/design.md §3.2, §4.1); or, for the
 *                             robot, a placement: x_c, y_c, gamma and optionally the joint angles
 *   initial.<coord>_dot       all rates, exactly nq - nc of them (the rest are solved), or none
 *                             (at rest: the model's free rates are zero)
 *   inputs.tau_1 .. tau_3     the robot's torques as functions of time (rig/runtime/inputs.h)
 *   inputs.hold               "linear" (default) | "zero": how wmr-sim applies them over a step
 *   solver.dt, solver.duration, solver.position_iterations, solver.velocity_projection
 */
#ifndef WMR_RIG_SETUP_H
#define WMR_RIG_SETUP_H

#include <stddef.h>
#include <stdio.h>

#include "inputs.h"
#include "json.h"
#include "scenario.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* At most this many steps per run (solver.duration / solver.dt): far beyond any run that can end
   (years of wall time), and exact in a double and a long long. */
#define WMR_SETUP_MAX_STEPS 1e12

/* What terrain.smoothing did (all zero when it is absent or 0). */
typedef struct {
  int on;                   /* the DEM was smoothed */
  int by_gcv;               /* lambda chosen by GCV ("auto") */
  double lambda;            /* [m^10] */
  double dof;               /* tr S: effective parameters, of nx ny nodes */
  double rms_dev, max_dev;  /* smoothed surface - grid at the nodes [m] */
  double rms_laplacian[2];  /* RMS of fxx + fyy at the nodes [1/m]: interpolant, smoothed */
  double rms_third[2];      /* RMS of |(fxxx, fxxy, fxyy, fyyy)| at the nodes [1/m^2]: idem */
  double seconds;           /* wall time of building the smoothed terrain */
} wmr_setup_smoothing;

typedef struct {
  wmr_terrain terrain;
  wmr_setup_smoothing smoothing;
  void *terrain_mem;     /* malloc'd spline block, or NULL */
  wmr_model model;
  wmr_data data0;        /* the consistent initial state */
  int ninputs;           /* model.nu */
  wmr_input inputs[WMR_MAX_NU]; /* actuator inputs as functions of time */
  int input_hold;        /* wmr_input_hold the scenario asks for its inputs (inputs.hold); model
                            keeps WMR_HOLD_ZERO: the runner that applies these inputs sets it */
  double duration;       /* [s] */
  long long steps;       /* round(duration / dt), at most WMR_SETUP_MAX_STEPS */
  char model_name[16];
} wmr_setup;

/* Sets the inputs of d's next step from the scenario's: d->u at its start d->t and, when
   m->input_hold is WMR_HOLD_LINEAR, d->u_end at its end (d->step + 1) dt, the time the step will
   carry (wmr_step computes t as step * dt, so the samples fall exactly on the steps). */
void wmr_setup_inputs(const wmr_setup *su, const wmr_model *m, wmr_data *d);

/* The rates [initial] gives when it names none, the ones the rest are solved from (the robot's
   driven theta_1, theta_2, phi_3; the wheel's u_w, v_w, psi): nq - nc of them into given[]. */
int wmr_setup_default_given(const wmr_model *m, int *given);

/* 0 on success; otherwise -1 and a one-line message naming the file, line and key. */
int wmr_setup_from_scenario(wmr_scn *s, wmr_setup *out, char *err, size_t errlen);
void wmr_setup_free(wmr_setup *su);

/* The smoothing report, only when su->smoothing.on (otherwise nothing is written, so outputs
   without smoothing are unchanged): as an inline JSON member "terrain" of the summary and as an
   indented line of the text summary. */
void wmr_setup_smoothing_json(const wmr_setup *su, wmr_json *j);
void wmr_setup_smoothing_text(const wmr_setup *su, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
