#include "gate.h"

#include <math.h>

int wmr_gate_init(wmr_gate *g, int n, double torque_limit, double watchdog_s) {
  if (n < 1 || n > WMR_MAX_NU || !isfinite(torque_limit) || torque_limit <= 0 || !isfinite(watchdog_s) || watchdog_s <= 0)
    return -1;
  *g = (wmr_gate){0};
  g->n = n;
  g->torque_limit = torque_limit;
  g->watchdog_s = watchdog_s;
  g->last_seq = -1;
  g->watchdog = WMR_WATCHDOG_WAITING;
  return 0;
}

int wmr_gate_command(wmr_gate *g, double now, long long session, long long seq, const double *tau, int mode) {
  if (mode != WMR_GATE_MODE_IDLE && mode != WMR_GATE_MODE_TORQUE && mode != WMR_GATE_MODE_ESTOP) {
    wmr_gate_reject(g, WMR_GATE_R_MODE);
    return WMR_GATE_REJECTED;
  }
  for (int i = 0; i < g->n; i++) {
    /* !(|x| <= L) also catches NaN */
    if (!(fabs(tau[i]) <= g->torque_limit)) {
      wmr_gate_reject(g, WMR_GATE_R_TORQUE);
      return WMR_GATE_REJECTED;
    }
  }
  const int fresh = g->have_cmd && session != g->session;
  const int old = fresh && g->restarts > 0 && session == g->prev_session && seq <= g->prev_last_seq;
  if (g->have_cmd && (old || (!fresh && seq <= g->last_seq))) {
    g->late++;
    return WMR_GATE_LATE;
  }
  if (fresh) {
    g->prev_session = g->session;
    g->prev_last_seq = g->last_seq;
    g->restarts++;
  }
  g->session = session;
  g->accepted++;
  g->have_cmd = 1;
  g->last_seq = seq;
  g->last_time = now;
  g->mode = mode;
  if (mode == WMR_GATE_MODE_ESTOP && !g->estop) g->estops++;
  if (mode == WMR_GATE_MODE_ESTOP) g->estop = 1;
  if (mode == WMR_GATE_MODE_IDLE) g->estop = 0;
  for (int i = 0; i < g->n; i++) g->tau[i] = mode == WMR_GATE_MODE_TORQUE ? tau[i] : 0.0;
  return WMR_GATE_ACCEPTED;
}

const char *wmr_gate_reason_str(int reason) {
  static const char *const kNames[WMR_GATE_R_COUNT] = {
#define WMR_GATE_REASON_NAME(id, name, meaning) name,
      WMR_GATE_REASONS(WMR_GATE_REASON_NAME)
#undef WMR_GATE_REASON_NAME
  };
  return reason >= 0 && reason < WMR_GATE_R_COUNT ? kNames[reason] : "unknown";
}

void wmr_gate_reject(wmr_gate *g, int reason) {
  g->rejected++;
  if (reason >= 0 && reason < WMR_GATE_R_COUNT) g->rej[reason]++;
}

void wmr_gate_output(wmr_gate *g, double now, double *tau) {
  int wd;
  if (!g->have_cmd) wd = WMR_WATCHDOG_WAITING;
  /* disarmed after IDLE / ESTOP: there is no torque to guard, silence is no trip */
  else if (g->mode != WMR_GATE_MODE_TORQUE) wd = WMR_WATCHDOG_OK;
  else if (now - g->last_time > g->watchdog_s) wd = WMR_WATCHDOG_TRIPPED;
  else wd = WMR_WATCHDOG_OK;
  if (wd == WMR_WATCHDOG_TRIPPED && g->watchdog != WMR_WATCHDOG_TRIPPED) g->trips++;
  g->watchdog = wd;
  int live = wd == WMR_WATCHDOG_OK && !g->estop && g->mode == WMR_GATE_MODE_TORQUE;
  for (int i = 0; i < g->n; i++) tau[i] = live ? g->tau[i] : 0.0;
}
