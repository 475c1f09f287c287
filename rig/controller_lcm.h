/* wmr-demo-controller over LCM: the state subscription, the commands, the lockstep wait. */
#ifndef WMR_RIG_CONTROLLER_LCM_H
#define WMR_RIG_CONTROLLER_LCM_H

#include "controller.h"

/* Subscribes to c->ch_state: each wmr.state_t of the robot updates the plant view. */
lcm_subscription_t *ctl_lcm_subscribe(ctl *c);
/* One wmr.command_t with the torques tau and the mode, the next seq. */
void ctl_send_lcm(ctl *c, const double *tau, int mode);
/* waits for a state with cmd_seq >= want (lockstep); 0 ok, -1 timeout */
int ctl_wait_state_seq(ctl *c, long long want, int timeout_ms);

#endif
