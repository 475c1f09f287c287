/* wmr-demo-controller over CAN: ODrive CAN Simple frames to and from the rig's emulated axes. */
#ifndef WMR_RIG_CONTROLLER_CAN_H
#define WMR_RIG_CONTROLLER_CAN_H

#include <linux/can.h>

#include "controller.h"

/* One frame, blocking: 0, or -1 with a message on stderr. */
int ctl_can_tx(ctl *c, const struct can_frame *f);
/* Reads frames until timeout_ms passes with nothing or all three encoders are fresh: 0, or -1. */
int ctl_can_wait_encoders(ctl *c, int timeout_ms);
/* The encoders and heartbeats the plant sent since the last tick; re-arms a tripped axis. 0 or -1. */
int ctl_can_drain(ctl *c, double t, int in_fault);
/* The torques tau, or what the fault sends instead: 0, or -1 (lost). */
int ctl_can_send_torques(ctl *c, const double *tau, int fault);
/* Clears errors, torque control, closed loop on every axis, asks for the encoders: 0, or -1. */
int ctl_can_bring_up(ctl *c, double t);

#endif
