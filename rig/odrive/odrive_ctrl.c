/* ODrive's controller on one emulated axis: see odrive_ctrl.h and odrive_can.h.
 *
 * The structure follows ODrive firmware 0.5.6, Controller::update() (MotorControl/controller.cpp):
 *   1. input mode: INACTIVE leaves the setpoints; PASSTHROUGH copies the inputs; VEL_RAMP moves
 *      vel_setpoint toward input_vel by at most vel_ramp_rate * dt (torque_setpoint = step / dt *
 *      inertia); TORQUE_RAMP moves torque_setpoint toward input_torque by torque_ramp_rate * dt;
 *      POS_FILTER is the second-order tracking filter (ki = 2 bandwidth, kp = ki^2 / 4: critically
 *      damped; bandwidth capped at 0.25 / dt as the firmware caps it at 0.25 current_meas_hz);
 *      TRAP_TRAJ plans a move at each new input_pos (trapTraj.cpp) and follows it, dropping into
 *      position control at its end with trajectory_done set; MIRROR follows another axis'
 *      estimates times mirror_ratio and its torque times torque_mirror_ratio; any other mode
 *      fails the controller (INVALID_INPUT_MODE);
 *   2. the setpoints are clamped to +-vel_limit (enable_vel_limit) and +-Tlim;
 *   3. position control: vel_des = vel_setpoint + pos_gain * (pos_setpoint - pos);
 *   4. vel_des clamped to +-vel_limit (enable_vel_limit);
 *   5. overspeed: |vel| > vel_limit_tolerance * vel_limit fails the controller
 *      (enable_overspeed_error);
 *   6. velocity control: torque = torque_setpoint + vel_gain * (vel_des - vel) + integrator;
 *   7. torque control: torque clamped to [(-vel_limit - vel), (vel_limit - vel)] * vel_gain
 *      (enable_torque_mode_vel_limit);
 *   8. torque limit +-Tlim (Tlim = min(Kt * current_lim, the bus' torque_limit));
 *   9. integrator: zero outside velocity and position control; * 0.99 when the torque was
 *      limited, else += vel_integrator_gain * dt * v_err; clamped to +-vel_integrator_limit.
 * Not emulated: gain scheduling, anticogging, circular setpoints, step/dir, the spinout check (the
 * emulated motor is lossless: electrical and mechanical power agree). Units are the motor's
 * (rev, rev/s, N m); computed in double where the firmware uses float. */
#include "odrive_ctrl.h"

#include <math.h>
#include <string.h>

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void wmr_odrv_ctrl_init(wmr_odrv_ctrl *c) {
  memset(c, 0, sizeof *c);
  c->trajectory_done = 1;
}

double wmr_odrv_ctrl_torque_limit(const wmr_odrv_axis_config *conf, const wmr_odrv_config *cfg) {
  double t = cfg->torque_constant * (double)conf->current_lim;
  return t < cfg->torque_limit ? t : cfg->torque_limit;
}

void wmr_odrv_ctrl_reset(wmr_odrv_ctrl *c) {
  c->vel_setpoint = c->torque_setpoint = 0.0;
  c->vel_integrator_torque = 0.0;
  c->torque_target = c->torque = c->mech_power = 0.0;
}

void wmr_odrv_ctrl_mode_updated(wmr_odrv_ctrl *c, const wmr_odrv_axis_config *conf, double pos) {
  if (conf->control_mode >= WMR_ODRV_CONTROL_POSITION) {
    c->pos_setpoint = pos;
    c->input_pos = (float)pos;
  }
}

void wmr_odrv_ctrl_arm(wmr_odrv_ctrl *c, const wmr_odrv_axis_config *conf, double pos) {
  wmr_odrv_ctrl_mode_updated(c, conf, pos);
  c->input_pos_updated = 1;
  c->vel_integrator_torque = 0.0;
}

/* ------------------------------------------------------------------ the trapezoidal planner */

void wmr_odrv_traj_plan(wmr_odrv_traj *tr, double Xf, double Xi, double Vi, double Vmax, double Amax, double Dmax) {
  double dX = Xf - Xi;
  double stop_dist = Vi * Vi / (2.0 * Dmax);
  double dXstop = copysign(stop_dist, Vi);
  double s = signbit(dX - dXstop) ? -1.0 : 1.0; /* the firmware's sign_hard: 0 counts as + */
  tr->Ar = s * Amax;
  tr->Dr = -s * Dmax;
  tr->Vr = s * Vmax;
  if (s * Vi > s * tr->Vr) tr->Ar = -s * Amax; /* faster than cruise: decelerate first */
  tr->Ta = (tr->Vr - Vi) / tr->Ar;
  tr->Td = -tr->Vr / tr->Dr;
  double dXmin = 0.5 * tr->Ta * (tr->Vr + Vi) + 0.5 * tr->Td * tr->Vr;
  if (s * dX < s * dXmin) { /* short move: triangle */
    tr->Vr = s * sqrt(fmax((tr->Dr * Vi * Vi + 2 * tr->Ar * tr->Dr * dX) / (tr->Dr - tr->Ar), 0.0));
    tr->Ta = fmax(0.0, (tr->Vr - Vi) / tr->Ar);
    tr->Td = fmax(0.0, -tr->Vr / tr->Dr);
    tr->Tv = 0.0;
  } else {
    tr->Tv = (dX - dXmin) / tr->Vr;
  }
  tr->Tf = tr->Ta + tr->Tv + tr->Td;
  tr->Xi = Xi;
  tr->Xf = Xf;
  tr->Vi = Vi;
  tr->yAccel = Xi + Vi * tr->Ta + 0.5 * tr->Ar * tr->Ta * tr->Ta;
  tr->t = 0.0;
}

void wmr_odrv_traj_eval(const wmr_odrv_traj *tr, double t, double *Y, double *Yd, double *Ydd) {
  if (t < 0.0) {
    *Y = tr->Xi, *Yd = tr->Vi, *Ydd = 0.0;
  } else if (t < tr->Ta) {
    *Y = tr->Xi + tr->Vi * t + 0.5 * tr->Ar * t * t, *Yd = tr->Vi + tr->Ar * t, *Ydd = tr->Ar;
  } else if (t < tr->Ta + tr->Tv) {
    *Y = tr->yAccel + tr->Vr * (t - tr->Ta), *Yd = tr->Vr, *Ydd = 0.0;
  } else if (t < tr->Tf) {
    double td = t - tr->Tf;
    *Y = tr->Xf + 0.5 * tr->Dr * td * td, *Yd = tr->Dr * td, *Ydd = tr->Dr;
  } else {
    *Y = tr->Xf, *Yd = 0.0, *Ydd = 0.0;
  }
}

/* ------------------------------------------------------------------ Controller::update */

/* step 1; 0 or the fault */
static uint32_t input_mode(wmr_odrv_ctrl *c, wmr_odrv_axis_config *conf, double dt, const wmr_odrv_mirror_src *m) {
  switch (conf->input_mode) {
  case WMR_ODRV_INPUT_INACTIVE:
    break;
  case WMR_ODRV_INPUT_PASSTHROUGH:
    c->pos_setpoint = c->input_pos;
    c->vel_setpoint = c->input_vel;
    c->torque_setpoint = c->input_torque;
    break;
  case WMR_ODRV_INPUT_VEL_RAMP: {
    double max_step = fabs(dt * (double)conf->vel_ramp_rate);
    double step = clampd((double)c->input_vel - c->vel_setpoint, -max_step, max_step);
    c->vel_setpoint += step;
    c->torque_setpoint = step / dt * (double)conf->inertia;
    break;
  }
  case WMR_ODRV_INPUT_TORQUE_RAMP: {
    double max_step = fabs(dt * (double)conf->torque_ramp_rate);
    c->torque_setpoint += clampd((double)c->input_torque - c->torque_setpoint, -max_step, max_step);
    break;
  }
  case WMR_ODRV_INPUT_POS_FILTER: {
    double bw = fmin((double)conf->input_filter_bandwidth, 0.25 / dt);
    double ki = 2.0 * bw, kp = 0.25 * ki * ki;
    double accel = kp * ((double)c->input_pos - c->pos_setpoint) + ki * ((double)c->input_vel - c->vel_setpoint);
    c->torque_setpoint = accel * (double)conf->inertia;
    c->vel_setpoint += dt * accel;
    c->pos_setpoint += dt * c->vel_setpoint;
    break;
  }
  case WMR_ODRV_INPUT_MIRROR:
    if (!m) return WMR_ODRV_FAULT_MIRROR_AXIS;
    c->pos_setpoint = m->pos * (double)conf->mirror_ratio;
    c->vel_setpoint = m->vel * (double)conf->mirror_ratio;
    c->torque_setpoint = m->torque * (double)conf->torque_mirror_ratio;
    break;
  case WMR_ODRV_INPUT_TRAP_TRAJ:
    if (c->input_pos_updated) {
      wmr_odrv_traj_plan(&c->traj, c->input_pos, c->pos_setpoint, c->vel_setpoint, conf->traj_vel_limit,
                         conf->traj_accel_limit, conf->traj_decel_limit);
      c->trajectory_done = 0;
      c->input_pos_updated = 0;
    }
    if (c->trajectory_done) break;
    if (c->traj.t > c->traj.Tf) {
      conf->control_mode = WMR_ODRV_CONTROL_POSITION; /* the firmware's "drop into position control" */
      c->pos_setpoint = c->traj.Xf;
      c->vel_setpoint = c->torque_setpoint = 0.0;
      c->trajectory_done = 1;
    } else {
      double Y, Yd, Ydd;
      wmr_odrv_traj_eval(&c->traj, c->traj.t, &Y, &Yd, &Ydd);
      c->pos_setpoint = Y;
      c->vel_setpoint = Yd;
      c->torque_setpoint = Ydd * (double)conf->inertia;
      c->traj.t += dt;
    }
    break;
  default:
    return WMR_ODRV_FAULT_INPUT_MODE;
  }
  return 0;
}

uint32_t wmr_odrv_ctrl_update(wmr_odrv_ctrl *c, wmr_odrv_axis_config *conf, double pos, double vel,
                              double dt, double tlim, const wmr_odrv_mirror_src *mirror) {
  uint32_t fault = input_mode(c, conf, dt, mirror);
  const double vel_limit = conf->vel_limit, vel_gain = conf->vel_gain;
  if (!fault) {
    /* 2. setpoints within their limits */
    if (conf->enable_vel_limit) c->vel_setpoint = clampd(c->vel_setpoint, -vel_limit, vel_limit);
    c->torque_setpoint = clampd(c->torque_setpoint, -tlim, tlim);
    /* 5. overspeed (after 3. and 4., which do not change vel) */
    if (conf->enable_overspeed_error && fabs(vel) > (double)conf->vel_limit_tolerance * vel_limit)
      fault = WMR_ODRV_FAULT_OVERSPEED;
  }
  if (fault) {
    c->torque_target = c->torque = c->mech_power = 0.0;
    return fault;
  }
  /* 3. position P, 4. velocity limit */
  double vel_des = c->vel_setpoint;
  if (conf->control_mode >= WMR_ODRV_CONTROL_POSITION) vel_des += (double)conf->pos_gain * (c->pos_setpoint - pos);
  if (conf->enable_vel_limit) vel_des = clampd(vel_des, -vel_limit, vel_limit);
  /* 6. velocity PI */
  double torque = c->torque_setpoint, v_err = 0.0;
  if (conf->control_mode >= WMR_ODRV_CONTROL_VELOCITY) {
    v_err = vel_des - vel;
    torque += vel_gain * v_err + c->vel_integrator_torque;
  } else if (conf->enable_torque_mode_vel_limit) {
    /* 7. the torque-mode velocity limit */
    torque = clampd(torque, (-vel_limit - vel) * vel_gain, (vel_limit - vel) * vel_gain);
  }
  c->torque_target = torque;
  /* 8. torque limit */
  int limited = 0;
  if (torque > tlim) {
    torque = tlim;
    limited = 1;
  } else if (torque < -tlim) {
    torque = -tlim;
    limited = 1;
  }
  /* 9. integrator */
  if (conf->control_mode < WMR_ODRV_CONTROL_VELOCITY) {
    c->vel_integrator_torque = 0.0;
  } else {
    if (limited)
      c->vel_integrator_torque *= 0.99;
    else
      c->vel_integrator_torque += (double)conf->vel_integrator_gain * dt * v_err;
    const double lim = conf->vel_integrator_limit;
    c->vel_integrator_torque = clampd(c->vel_integrator_torque, -lim, lim);
  }
  c->torque = torque;
  c->mech_power = torque * vel * 6.283185307179586476925286766559;
  return 0;
}
