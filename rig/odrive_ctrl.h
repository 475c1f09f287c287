/* The emulated ODrive's controller on one axis (rig/odrive_ctrl.c), split out of rig/odrive_can.c
 * for length. Internal to the rig library: host code and tests use rig/odrive_can.h, where
 * wmr_odrv_ctrl and the defaults are documented. Pure: no I/O, no allocation, no global state. */
#ifndef WMR_RIG_ODRIVE_CTRL_H
#define WMR_RIG_ODRIVE_CTRL_H

#include "odrive_can.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The controller every axis starts with: torque control, passthrough, the WMR_ODRV_DEFAULT_*
   gains and limits, current_limit the smallest float with torque_constant * current_limit >=
   torque_limit, everything else zero. cfg must be valid (wmr_odrv_bus_init checked it). */
void wmr_odrv_ctrl_default(wmr_odrv_ctrl *c, const wmr_odrv_config *cfg);

/* The axis' torque limit [N m]: min(torque_constant * current_limit, torque_limit). */
double wmr_odrv_ctrl_torque_limit(const wmr_odrv_ctrl *c, const wmr_odrv_config *cfg);

/* Exit from CLOSED_LOOP_CONTROL: zero the torque and velocity inputs, every setpoint, the
   integrator and the outputs. The modes, gains, limits and input_pos stay. */
void wmr_odrv_ctrl_disarm(wmr_odrv_ctrl *c);

/* Entry into CLOSED_LOOP_CONTROL at position pos [rev]: input_pos and pos_setpoint = pos (so
   that position control does not jump), velocity and torque setpoints and integrator zero. */
void wmr_odrv_ctrl_arm(wmr_odrv_ctrl *c, double pos);

/* One controller period of dt [s] > 0 with the estimates pos [rev], vel [rev/s] (finite) and the
   torque limit tlim [N m] >= 0: ODrive's Controller::update (input mode, position P, velocity
   limit, velocity PI, torque-mode velocity limit, torque limit, integrator). Stores and returns
   the applied motor torque (|.| <= tlim). */
double wmr_odrv_ctrl_update(wmr_odrv_ctrl *c, double pos, double vel, double dt, double tlim);

#ifdef __cplusplus
}
#endif

#endif
