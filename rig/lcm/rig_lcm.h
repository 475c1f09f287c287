/* wmr-rig over LCM, a port of the loop (rig_port.h): the command subscription (PREFIX COMMAND,
 * wmr.command_t, through the gate), the state (PREFIX STATE, wmr.state_t, mapped from wmr_data by
 * rig/lcm/state_msg.h) and the rig's health (PREFIX STATUS, wmr.rig_status_t). It is the output port
 * always, and the input port too unless the torques come over CAN. */
#ifndef WMR_RIG_RIG_LCM_H
#define WMR_RIG_RIG_LCM_H

#include <lcm/lcm.h>
#include <stddef.h>

#include "gate.h"
#include "lcm_log.h"
#include "rig_port.h"
#include "state_msg.h"
#include "wmr_rig_status_t.h"
#include "wmr_state_t.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  char prefix[64];            /* options: the channels' prefix (default WMR_) */
  const char *lcm_log_path;   /* --lcm-log FILE, or NULL */
  int commands;               /* 1: the input port (the torques come from PREFIX COMMAND) */
  lcm_t *lcm;                 /* not owned: wmr_rig_lcm_attach */
  lcm_subscription_t *sub;
  char ch_cmd[96], ch_state[96], ch_status[96];
  wmr_lcmlog lcmlog;          /* open (lcmlog.ev) with --lcm-log: what the rig publishes and receives */
  int log_ch_cmd, log_ch_state, log_ch_status; /* its channel indices */
  uint8_t enc[65536];         /* one encoded message (a state is ~2 kB), so it can be published and logged */
  wmr_gate gate;
  long long cmd_seq;          /* last applied command seq */
  const wmr_rig_view *view;   /* during a read: the rig the command callback sees */
  int ask;                    /* what the last command asks of the lockstep loop (WMR_RIG_ASK_*) */
} wmr_rig_lcm;

/* Decodes one message of the command channel as wmr.command_t and offers it to the gate at time
   now. A message that does not decode (wrong type, truncated, corrupt) is counted as rejected
   (WMR_GATE_R_DECODE), as is one whose nu is not the gate's n (WMR_GATE_R_NU).
   Returns WMR_GATE_ACCEPTED / REJECTED / LATE; *seq is the message's seq, or -1 when it did not
   decode. */
int wmr_rig_lcm_offer(wmr_gate *g, double now, const void *data, size_t size, long long *seq);

/* Zeroes *l and sets its defaults (prefix WMR_, the input port). */
void wmr_rig_lcm_defaults(wmr_rig_lcm *l);
/* The gate for nu torques (the LCM gate's watchdog cannot be off: watchdog_ms 0 is 1e9 s).
   0, or -1 with a one-line message. */
int wmr_rig_lcm_setup(wmr_rig_lcm *l, int nu, double torque_limit, double watchdog_ms, char *err, size_t errlen);
/* Uses lcm (not owned: the caller destroys it after wmr_rig_lcm_detach): the channel names from
   l->prefix and the raw subscription to the command channel. Commands are handled by the port's
   reads; when l->commands is 0 they are logged and ignored. */
void wmr_rig_lcm_attach(wmr_rig_lcm *l, lcm_t *lcm);
/* --lcm-log: opens l->lcm_log_path (after attach: it names the channels); 0 without the option.
   -1 with a one-line message. wmr_lcmlog_close(&l->lcmlog) drains and closes it. */
int wmr_rig_lcm_log_open(wmr_rig_lcm *l, char *err, size_t errlen);
void wmr_rig_lcm_detach(wmr_rig_lcm *l);
/* The port (self = l). */
wmr_rig_port wmr_rig_lcm_port(wmr_rig_lcm *l);

/* Storage of the status message's axis arrays. */
typedef struct {
  int8_t axis_state[WMR_RIG_MAX_AXES];
  int64_t axis_error[WMR_RIG_MAX_AXES];
} wmr_rig_status_buf;
/* The status message of the rig v shows (its arrays point into buf); final: the run is over. */
void wmr_rig_lcm_status(const wmr_rig_view *v, int final, wmr_rig_status_buf *buf, wmr_rig_status_t *s);

#ifdef __cplusplus
}
#endif
#endif
