/* wmr-demo-controller's control law (see controller_law.h): torques from the joint readings. */
#define _DEFAULT_SOURCE /* M_PI */
#include <math.h>
#include <string.h>

#include "controller_law.h"

/* geometry the firmware is configured with (the plant's defaults, docs/design.md §4.8) */
static const double kWheelRadius = 0.30; /* rim + tube radius [m] */
static const double kTrack = 1.0;        /* rear wheel separation [m] */
static const double kBase = 1.0;         /* rear axle to the front wheel [m] */
static const double kTauMax = 4.5;       /* [N m], inside the rig's default limit of 5 */

static double clampd(double x, double l) { return x > l ? l : (x < -l ? -l : x); }

/* the path as a speed and a steering angle over time */
static void reference(const ctl *c, double t, double *v, double *phi) {
  *v = c->speed * (t < 1.0 ? t : 1.0);
  *phi = 0.0;
  if (strcmp(c->path, "lane") == 0) {
    if (t > 2.0 && t < 6.0) *phi = 0.25 * sin(2 * M_PI * (t - 2.0) / 4.0); /* left, then right: one lane over */
  } else if (strcmp(c->path, "weave") == 0) {
    if (t > 1.0) *phi = 0.3 * sin(2 * M_PI * (t - 1.0) / 6.0);
  }
}

/* One control tick: torques from the joint readings. Forward motion is negative theta (the
   wheels turn about +x_p, the robot drives along +y_p). Wheel 1 is on the +x_p (right) side, so a
   left turn (phi > 0) needs it faster. applied: the torques reach the plant this tick; while a fault
   keeps them from it, the integrators hold (they would wind up against a plant that coasts, and
   the recovery would start at full torque). */
void ctl_control(ctl *c, double t, double dt, double *tau, int applied) {
  double v, phi;
  reference(c, t, &v, &phi);
  double kappa = tan(phi) / kBase;
  double w_ref[2] = {-v * (1 + 0.5 * kTrack * kappa) / kWheelRadius, -v * (1 - 0.5 * kTrack * kappa) / kWheelRadius};
  const double kp = 4.0, ki = 8.0, kps = 8.0, kds = 1.5;
  double e[NU];
  _Static_assert(DRIVE_1 == 0 && DRIVE_2 == 1, "the drive loops are inputs 0 and 1");
  for (int i = DRIVE_1; i <= DRIVE_2; i++) {
    e[i] = w_ref[i] - c->vel[i];
    double u = kp * e[i] + ki * c->integ[i];
    if (applied && (fabs(u) < kTauMax || u * e[i] < 0)) c->integ[i] += e[i] * dt; /* anti-windup */
    tau[i] = clampd(kp * e[i] + ki * c->integ[i], kTauMax);
  }
  /* the steering joint turns freely: the error is taken modulo a turn, so a steering spun round
     (a torque fault over CAN is clamped, not refused) comes back the short way */
  e[STEER] = remainder(phi - c->pos[STEER], 2 * M_PI);
  tau[STEER] = clampd(kps * e[STEER] - kds * c->vel[STEER], kTauMax);
  if (t > 1.5) { /* tracking error after the start-up transient */
    for (int i = 0; i < NU; i++) {
      c->sum_e2[i] += e[i] * e[i];
      if (fabs(e[i]) > c->max_e[i]) c->max_e[i] = fabs(e[i]);
    }
    c->n_e++;
    if (c->fault != FAULT_NONE && t >= c->fault_t + c->fault_d + kSettle) {
      for (int i = 0; i < NU; i++) c->after_e2[i] += e[i] * e[i];
      c->n_after++;
    }
  }
}
