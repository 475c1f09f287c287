/* wmr-demo-controller's control law: the path, PI on the drive wheel rates, PD on the steering. */
#ifndef WMR_RIG_CONTROLLER_LAW_H
#define WMR_RIG_CONTROLLER_LAW_H

#include "controller.h"

/* One control tick: torques from the joint readings. Forward motion is negative theta (the
   wheels turn about +x_p, the robot drives along +y_p). Wheel 1 is on the +x_p (right) side, so a
   left turn (phi > 0) needs it faster. applied: the torques reach the plant this tick; while a fault
   keeps them from it, the integrators hold (they would wind up against a plant that coasts, and
   the recovery would start at full torque). */
void ctl_control(ctl *c, double t, double dt, double *tau, int applied);

#endif
