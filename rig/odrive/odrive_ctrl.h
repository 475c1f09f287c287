/* The emulated ODrive's controller on one axis (rig/odrive/odrive_ctrl.c). Internal to the rig library:
 * the codec (rig/odrive/odrive_can.c) runs it; host code and tests use rig/odrive/odrive_can.h. It sees only
 * the axis' data (rig/odrive/odrive_defs.h), not the codec. Pure: no I/O, no allocation, no global
 * state. */
#ifndef WMR_RIG_ODRIVE_CTRL_H
#define WMR_RIG_ODRIVE_CTRL_H

#include "odrive_defs.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The controller at power-on: everything zero, trajectory_done 1. */
void wmr_odrv_ctrl_init(wmr_odrv_ctrl *c);

/* The axis' torque limit [N m]: min(torque_constant * current_lim, torque_limit). */
double wmr_odrv_ctrl_torque_limit(const wmr_odrv_axis_config *conf, const wmr_odrv_config *cfg);

/* A disarm (the firmware's Controller::reset): the velocity and torque setpoints, the integrator
   and the outputs zero. The inputs (input_pos, input_vel, input_torque) stay. */
void wmr_odrv_ctrl_reset(wmr_odrv_ctrl *c);

/* Entry into CLOSED_LOOP_CONTROL at position pos [rev] (start_closed_loop_control): in position
   control input_pos and pos_setpoint = pos (control_mode_updated), a pending input_pos for the
   trajectory planner, the integrator zero. */
void wmr_odrv_ctrl_arm(wmr_odrv_ctrl *c, const wmr_odrv_axis_config *conf, double pos);

/* Set_Controller_Mode (or a control-mode write): the firmware's control_mode_updated. */
void wmr_odrv_ctrl_mode_updated(wmr_odrv_ctrl *c, const wmr_odrv_axis_config *conf, double pos);

/* What MIRROR follows: the mirrored axis' estimates and torque output (NULL: no such axis). */
typedef struct {
  double pos, vel, torque;
} wmr_odrv_mirror_src;

/* One controller period of dt [s] > 0 with the estimates pos [rev], vel [rev/s] (finite) and the
   torque limit tlim [N m] >= 0: ODrive's Controller::update (input mode, setpoint limits,
   position P, velocity limit, overspeed check, velocity PI, torque-mode velocity limit, torque
   limit, integrator). conf is the axis' live configuration (TRAP_TRAJ switches it to position
   control when the move ends, as the firmware does). Stores the applied motor torque
   (|.| <= tlim) and returns 0, or the WMR_ODRV_FAULT_* that failed the controller (then the torque
   is 0: the axis disarms). */
uint32_t wmr_odrv_ctrl_update(wmr_odrv_ctrl *c, wmr_odrv_axis_config *conf, double pos, double vel,
                              double dt, double tlim, const wmr_odrv_mirror_src *mirror);

/* The planner (trapTraj.cpp): plan from (Xi, Vi) to Xf within Vmax, Amax, Dmax (> 0), and the
   setpoint at time t into it. */
void wmr_odrv_traj_plan(wmr_odrv_traj *tr, double Xf, double Xi, double Vi, double Vmax, double Amax, double Dmax);
void wmr_odrv_traj_eval(const wmr_odrv_traj *tr, double t, double *Y, double *Yd, double *Ydd);

#ifdef __cplusplus
}
#endif

#endif
