/* The command gate between the controller under test and the solver: every torque the plant
 * applies passes here. It validates commands (finite, within the documented limit, sequence
 * advancing), holds the last valid one, and applies the watchdog and the estop latch, so that a
 * malformed or missing command can never reach wmr_step. Pure: the caller supplies the clock.
 *
 * Rules (docs/rig.md, "Safety"):
 *   - a command is rejected if any torque is non-finite or |tau| > torque_limit, or its mode is
 *     unknown; it is late (dropped) if its seq does not exceed the last accepted one of its session;
 *   - sessions: every command names the controller process that sent it (command_t.session, a
 *     boot id). A valid command of a session other than the current one starts that session,
 *     whatever its seq (a restarted controller, a firmware reboot, counting from 0 again), and is
 *     counted in restarts; within a session the seq rule above holds. A command of the session
 *     just replaced whose seq does not pass that session's last (a packet of the old process that
 *     arrives after the new one's first) is late, never a restart back; one that does pass it is
 *     that session coming back (another restart), so a stray command of a third sender cannot
 *     lock the controller out;
 *   - MODE_TORQUE applies tau; MODE_IDLE applies zero and clears an estop latch; MODE_ESTOP
 *     latches zero torque until a MODE_IDLE command;
 *   - watchdog: it guards torque. While the last accepted command is MODE_TORQUE, no valid
 *     command for more than watchdog_s => zero torque, state TRIPPED (one trip counted per episode); the next valid command recovers. After an accepted MODE_IDLE or
 *     MODE_ESTOP the torques are already zero, so silence after it is no trip (state OK, a clean
 *     end of the controller); the next MODE_TORQUE command re-arms it. A rejected or late command
 *     changes nothing, so it neither recovers nor disarms. Before the first command: WAITING. */
#ifndef WMR_RIG_GATE_H
#define WMR_RIG_GATE_H

#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { WMR_GATE_MODE_IDLE = 0, WMR_GATE_MODE_TORQUE = 1, WMR_GATE_MODE_ESTOP = 2 };
enum { WMR_WATCHDOG_OK = 0, WMR_WATCHDOG_WAITING = 1, WMR_WATCHDOG_TRIPPED = 2 };
enum { WMR_GATE_ACCEPTED = 0, WMR_GATE_REJECTED = 1, WMR_GATE_LATE = 2 };
/* Why a command was rejected, one row each: X(id, name in summary.json's cmd_rejected_by_reason,
   meaning). The order is wmr.rig_status_t's REJECT_* (rig_lcm.c checks it); DECODE and NU are the
   transport's, counted through wmr_gate_reject. */
#define WMR_GATE_REASONS(X)                                                 \
  X(DECODE, "decode", "not a command of the transport's type")             \
  X(MODE, "mode", "an unknown mode")                                        \
  X(TORQUE, "torque", "a torque non-finite or above the limit")             \
  X(NU, "nu", "not the model's number of torques")
enum {
#define WMR_GATE_REASON_ENUM(id, name, meaning) WMR_GATE_R_##id,
  WMR_GATE_REASONS(WMR_GATE_REASON_ENUM)
#undef WMR_GATE_REASON_ENUM
  WMR_GATE_R_COUNT
};
const char *wmr_gate_reason_str(int reason);

typedef struct {
  double torque_limit;   /* [N m] > 0 */
  double watchdog_s;     /* [s] > 0 */
  int n;                 /* torques per command (the model's nu) */
  double tau[WMR_MAX_NU]; /* last accepted torques */
  int mode;              /* last accepted mode */
  int estop;             /* latched */
  long long estops;      /* estop latches set (an ESTOP command while unlatched) */
  int have_cmd;          /* any command accepted yet */
  long long last_seq;    /* seq of the last accepted command */
  long long session;     /* session of the last accepted command */
  long long prev_session; /* the session before it, and its last accepted seq (its late commands */
  long long prev_last_seq; /* stay late) */
  long long restarts;    /* commands that started a new session (the first session is no restart) */
  double last_time;      /* clock of the last accepted command [s] */
  int watchdog;          /* WMR_WATCHDOG_* after the last wmr_gate_output */
  long long trips;       /* watchdog trips */
  long long accepted, rejected, late;
  long long rej[WMR_GATE_R_COUNT]; /* rejected by reason (they sum to rejected) */
} wmr_gate;

/* 0 ok; -1 if torque_limit or watchdog_s is not finite and > 0, or n is not 1..WMR_MAX_NU. */
int wmr_gate_init(wmr_gate *g, int n, double torque_limit, double watchdog_s);
/* Offer one command of session `session` received at time now. Returns WMR_GATE_ACCEPTED /
   REJECTED / LATE; a command that starts a new session is ACCEPTED and counted in restarts. */
int wmr_gate_command(wmr_gate *g, double now, long long session, long long seq, const double *tau, int mode);
/* Counts a command refused before it reached wmr_gate_command (reason WMR_GATE_R_DECODE or _NU). */
void wmr_gate_reject(wmr_gate *g, int reason);
/* The torques to hold over the next step at time now (watchdog and estop applied). */
void wmr_gate_output(wmr_gate *g, double now, double *tau);

#ifdef __cplusplus
}
#endif
#endif
