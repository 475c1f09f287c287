/* ODrive's cascaded controller on one emulated axis: see odrive_ctrl.h and odrive_can.h.
 *
 * The structure follows ODrive firmware 0.5.x, Controller::update() (MotorControl/controller.cpp):
 *   1. input mode: PASSTHROUGH copies the inputs to the setpoints; VEL_RAMP moves vel_setpoint
 *      toward input_vel by at most vel_ramp_rate * dt (torque_setpoint = 0: the emulated
 *      config.inertia is 0); TORQUE_RAMP moves torque_setpoint toward input_torque by at most
 *      torque_ramp_rate * dt;
 *   2. the setpoints are clamped to +-vel_limit and +-Tlim (0.5.x: "never command a setpoint
 *      beyond its limit");
 *   3. position control: vel_des = vel_setpoint + pos_gain * (pos_setpoint - pos);
 *   4. vel_des is clamped to +-vel_limit;
 *   5. velocity control: torque = torque_setpoint + vel_gain * (vel_des - vel) + integrator;
 *   6. torque control: torque clamped to [(-vel_limit - vel), (vel_limit - vel)] * vel_gain
 *      (enable_torque_mode_vel_limit, on by default in the firmware);
 *   7. torque limit +-Tlim (Tlim = min(Kt * current_limit, torque_limit));
 *   8. integrator: zero outside velocity and position control; * 0.99 when the torque was
 *      limited; else += vel_integrator_gain * dt * v_err.
 * Not emulated: gain scheduling, anticogging, overspeed error, the integrator limit (infinite by
 * default in the firmware), POS_FILTER / TRAP_TRAJ / MIRROR inputs (rejected by the bus). Units are
 * the motor's (rev, rev/s, N m); computed in double. */
#include "odrive_ctrl.h"

#include <float.h>
#include <math.h>
#include <string.h>

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void wmr_odrv_ctrl_default(wmr_odrv_ctrl *c, const wmr_odrv_config *cfg) {
  memset(c, 0, sizeof *c);
  c->control_mode = WMR_ODRV_CONTROL_TORQUE;
  c->input_mode = WMR_ODRV_INPUT_PASSTHROUGH;
  c->pos_gain = WMR_ODRV_DEFAULT_POS_GAIN;
  c->vel_gain = WMR_ODRV_DEFAULT_VEL_GAIN;
  c->vel_integrator_gain = WMR_ODRV_DEFAULT_VEL_INTEGRATOR_GAIN;
  c->vel_limit = WMR_ODRV_DEFAULT_VEL_LIMIT;
  c->vel_ramp_rate = WMR_ODRV_DEFAULT_VEL_RAMP_RATE;
  c->torque_ramp_rate = WMR_ODRV_DEFAULT_TORQUE_RAMP_RATE;
  /* the smallest float current limit whose torque reaches the bus' cap: with the defaults the
     bus' torque_limit is the only limit (bus_init checked that the quotient fits a float) */
  float cl = (float)(cfg->torque_limit / cfg->torque_constant);
  while ((double)cl * cfg->torque_constant < cfg->torque_limit) cl = nextafterf(cl, FLT_MAX);
  c->current_limit = cl;
}

double wmr_odrv_ctrl_torque_limit(const wmr_odrv_ctrl *c, const wmr_odrv_config *cfg) {
  double t = cfg->torque_constant * (double)c->current_limit;
  return t < cfg->torque_limit ? t : cfg->torque_limit;
}

void wmr_odrv_ctrl_disarm(wmr_odrv_ctrl *c) {
  c->input_vel = 0.0f;
  c->input_torque = 0.0f;
  c->pos_setpoint = c->vel_setpoint = c->torque_setpoint = 0.0;
  c->vel_integrator_torque = 0.0;
  c->torque_target = c->torque = 0.0;
}

void wmr_odrv_ctrl_arm(wmr_odrv_ctrl *c, double pos) {
  c->input_pos = (float)pos;
  c->pos_setpoint = pos;
  c->vel_setpoint = c->torque_setpoint = 0.0;
  c->vel_integrator_torque = 0.0;
  c->torque_target = c->torque = 0.0;
}

double wmr_odrv_ctrl_update(wmr_odrv_ctrl *c, double pos, double vel, double dt, double tlim) {
  const double vel_limit = c->vel_limit, vel_gain = c->vel_gain;
  /* 1. input mode */
  switch (c->input_mode) {
  case WMR_ODRV_INPUT_VEL_RAMP: {
    double max_step = fabs(dt * (double)c->vel_ramp_rate);
    c->vel_setpoint += clampd((double)c->input_vel - c->vel_setpoint, -max_step, max_step);
    c->torque_setpoint = 0.0; /* step / dt * inertia, inertia = 0 */
    break;
  }
  case WMR_ODRV_INPUT_TORQUE_RAMP: {
    double max_step = fabs(dt * (double)c->torque_ramp_rate);
    c->torque_setpoint += clampd((double)c->input_torque - c->torque_setpoint, -max_step, max_step);
    break;
  }
  default: /* PASSTHROUGH (the bus accepts no other input mode) */
    c->pos_setpoint = c->input_pos;
    c->vel_setpoint = c->input_vel;
    c->torque_setpoint = c->input_torque;
    break;
  }
  /* 2. setpoints within their limits */
  c->vel_setpoint = clampd(c->vel_setpoint, -vel_limit, vel_limit);
  c->torque_setpoint = clampd(c->torque_setpoint, -tlim, tlim);
  /* 3. position P, 4. velocity limit */
  double vel_des = c->vel_setpoint;
  if (c->control_mode >= WMR_ODRV_CONTROL_POSITION) vel_des += (double)c->pos_gain * (c->pos_setpoint - pos);
  vel_des = clampd(vel_des, -vel_limit, vel_limit);
  /* 5. velocity PI */
  double torque = c->torque_setpoint, v_err = 0.0;
  if (c->control_mode >= WMR_ODRV_CONTROL_VELOCITY) {
    v_err = vel_des - vel;
    torque += vel_gain * v_err + c->vel_integrator_torque;
  } else {
    /* 6. the torque-mode velocity limit */
    torque = clampd(torque, (-vel_limit - vel) * vel_gain, (vel_limit - vel) * vel_gain);
  }
  c->torque_target = torque;
  /* 7. torque limit */
  int limited = 0;
  if (torque > tlim) {
    torque = tlim;
    limited = 1;
  } else if (torque < -tlim) {
    torque = -tlim;
    limited = 1;
  }
  /* 8. integrator */
  if (c->control_mode < WMR_ODRV_CONTROL_VELOCITY)
    c->vel_integrator_torque = 0.0;
  else if (limited)
    c->vel_integrator_torque *= 0.99;
  else
    c->vel_integrator_torque += (double)c->vel_integrator_gain * dt * v_err;
  c->torque = torque;
  return torque;
}
