/* wmr-rig over LCM (rig_lcm.h). */
#include "rig_lcm.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "state_msg.h"
#include "wmr_command_t.h"

/* the status message's reasons are the gate's */
_Static_assert(WMR_GATE_R_COUNT == sizeof ((wmr_rig_status_t *)0)->cmd_rejected_by_reason / sizeof(int64_t),
               "cmd_rejected_by_reason");
_Static_assert(WMR_GATE_R_DECODE == WMR_RIG_STATUS_T_REJECT_DECODE && WMR_GATE_R_MODE == WMR_RIG_STATUS_T_REJECT_MODE &&
                   WMR_GATE_R_TORQUE == WMR_RIG_STATUS_T_REJECT_TORQUE && WMR_GATE_R_NU == WMR_RIG_STATUS_T_REJECT_NU,
               "REJECT_*");

int wmr_rig_lcm_offer(wmr_gate *g, double now, const void *data, size_t size, long long *seq) {
  wmr_command_t msg;
  int nu_wrong = 0; /* set by the check; read only when it failed */
  *seq = -1;
  /* checked before lcm-gen's decoder, which would malloc tau at whatever nu the bytes claim */
  if (size > INT32_MAX || wmr_command_msg_check(data, size, g->n, &nu_wrong, NULL, 0) != 0 ||
      wmr_command_t_decode(data, 0, (int)size, &msg) < 0) {
    wmr_gate_reject(g, nu_wrong ? WMR_GATE_R_NU : WMR_GATE_R_DECODE);
    return WMR_GATE_REJECTED;
  }
  *seq = msg.seq;
  const int res = wmr_gate_command(g, now, msg.session, msg.seq, msg.tau, msg.mode);
  wmr_command_t_decode_cleanup(&msg);
  return res;
}

void wmr_rig_lcm_defaults(wmr_rig_lcm *l) {
  memset(l, 0, sizeof *l);
  snprintf(l->prefix, sizeof l->prefix, "WMR_");
  l->commands = 1;
  l->cmd_seq = -1;
}

int wmr_rig_lcm_setup(wmr_rig_lcm *l, int nu, double torque_limit, double watchdog_ms, char *err, size_t errlen) {
  if (wmr_gate_init(&l->gate, nu, torque_limit, watchdog_ms > 0 ? watchdog_ms * 1e-3 : 1e9) == 0) return 0;
  snprintf(err, errlen, "the command gate: %d torques, limit %g N m, watchdog %g ms: not a valid gate", nu, torque_limit, watchdog_ms);
  return -1;
}

static void log_msg(wmr_rig_lcm *l, int ch, const void *data, size_t len) {
  if (!l->lcmlog.ev) return;
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts); /* the event log's clock: us since the epoch (a vDSO read) */
  wmr_lcmlog_put(&l->lcmlog, ch, data, len, (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000);
}

/* Raw subscription, so that a message that does not decode as wmr.command_t (wrong type,
   truncated, corrupt) is counted as rejected instead of silently dropped by the typed wrapper. */
static void on_command(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
  wmr_rig_lcm *l = user;
  log_msg(l, l->log_ch_cmd, rbuf->data, rbuf->data_size); /* every message, as a logger sees it */
  if (!l->commands || !l->view) return; /* with --can the torques come from CAN only */
  const wmr_rig_view *v = l->view;
  long long seq, restarts = l->gate.restarts;
  const int res = wmr_rig_lcm_offer(&l->gate, v->now, rbuf->data, rbuf->data_size, &seq);
  if (res == WMR_GATE_ACCEPTED) l->cmd_seq = seq;
  if (l->gate.restarts != restarts) /* once per restart: a new session is rare (a process start) */
    fprintf(stderr, "wmr-rig: t = %.6f s: controller restart %lld: a new session (%lld), its seq from %lld\n", v->d->t,
            l->gate.restarts, l->gate.session, seq);
  /* every command gets an answer: an accepted one after one period, a rejected or late one at
     once with the state unchanged (step and cmd_seq tell the controller it was not applied) */
  if (v->lockstep) l->ask = res == WMR_GATE_ACCEPTED ? WMR_RIG_ASK_CYCLE : WMR_RIG_ASK_ANSWER;
}

int wmr_rig_lcm_log_open(wmr_rig_lcm *l, char *err, size_t errlen) {
  if (!l->lcm_log_path) return 0;
  /* 16 MB: some 6000 states, several seconds of lockstep flat out, should the disk stall */
  if (wmr_lcmlog_open(&l->lcmlog, l->lcm_log_path, (size_t)16 << 20, err, errlen) != 0) return -1;
  l->log_ch_cmd = wmr_lcmlog_channel(&l->lcmlog, l->ch_cmd);
  l->log_ch_state = wmr_lcmlog_channel(&l->lcmlog, l->ch_state);
  l->log_ch_status = wmr_lcmlog_channel(&l->lcmlog, l->ch_status);
  return 0;
}

void wmr_rig_lcm_attach(wmr_rig_lcm *l, lcm_t *lcm) {
  l->lcm = lcm;
  snprintf(l->ch_cmd, sizeof l->ch_cmd, "%sCOMMAND", l->prefix);
  snprintf(l->ch_state, sizeof l->ch_state, "%sSTATE", l->prefix);
  snprintf(l->ch_status, sizeof l->ch_status, "%sSTATUS", l->prefix);
  l->sub = lcm_subscribe(l->lcm, l->ch_cmd, on_command, l);
}

void wmr_rig_lcm_detach(wmr_rig_lcm *l) {
  if (l->lcm && l->sub) lcm_unsubscribe(l->lcm, l->sub);
  l->sub = NULL;
}

/* ---------- the port ---------- */

static int port_fd(void *self) { return lcm_get_fileno(((wmr_rig_lcm *)self)->lcm); }

static int port_read(void *self, const wmr_rig_view *v, int *ask) {
  wmr_rig_lcm *l = self;
  l->view = v;
  l->ask = WMR_RIG_ASK_NONE;
  lcm_handle(l->lcm);
  l->view = NULL;
  *ask = l->ask;
  return 1;
}

static void port_torques(void *self, const wmr_rig_view *v, double *tau) {
  wmr_gate_output(&((wmr_rig_lcm *)self)->gate, v->now, tau);
}

static void port_state(void *self, const wmr_rig_view *v) {
  wmr_rig_lcm *l = self;
  wmr_state_t s;
  wmr_state_msg_buf buf;
  wmr_state_to_msg(v->model, v->d, l->cmd_seq, v->plant_status, &buf, &s);
  int n = wmr_state_t_encode(l->enc, 0, (int)sizeof l->enc, &s);
  if (n > 0) {
    lcm_publish(l->lcm, l->ch_state, l->enc, (unsigned)n);
    log_msg(l, l->log_ch_state, l->enc, (size_t)n);
  }
}

/* The counters are the input port's (the gate's over LCM, the axes' over CAN, in the gate's
   terms), so that one channel reads the same whichever transport runs. */
void wmr_rig_lcm_status(const wmr_rig_view *v, int final, wmr_rig_status_buf *buf, wmr_rig_status_t *s) {
  const wmr_rig_cmd_health *h = v->cmd;
  memset(s, 0, sizeof *s);
  memset(buf, 0, sizeof *buf);
  s->axis_state = buf->axis_state;
  s->axis_error = buf->axis_error;
  s->utime = llround(v->host_s * 1e6);
  s->t = v->d->t;
  s->step = v->d->step;
  s->clock_mode = v->lockstep ? WMR_RIG_STATUS_T_CLOCK_LOCKSTEP : WMR_RIG_STATUS_T_CLOCK_REALTIME;
  s->plant_status = (int8_t)v->plant_status;
  s->plant_status_name = (char *)wmr_status_name(v->plant_status);
  s->running = (int8_t)!final;
  s->watchdog_trips = h->trips;
  s->cmd_accepted = h->accepted;
  s->cmd_rejected = h->rejected;
  s->cmd_late = h->late;
  s->cmd_restarts = h->restarts;
  s->cmd_session = h->session;
  s->watchdog = (int8_t)h->watchdog;
  s->estop = (int8_t)h->estop;
  if (h->by_reason)
    for (int k = 0; k < WMR_GATE_R_COUNT; k++) s->cmd_rejected_by_reason[k] = h->rejected_by_reason[k];
  s->can_rx = h->can_rx;
  s->can_rejected = h->can_rejected;
  s->naxes = h->naxes;
  for (int i = 0; i < h->naxes; i++) {
    buf->axis_state[i] = h->axis_state[i];
    buf->axis_error[i] = h->axis_error[i];
  }
  s->iterations_missed = v->missed;
  s->can_tx = h->can_tx;
  s->can_tx_errors = h->can_tx_err;
  s->cycles = v->cycles;
  if (!v->lockstep && v->lat->n > 0) {
    s->late_min_us = v->lat->min;
    s->late_p50_us = wmr_latency_hist_percentile(v->lat, 0.5);
    s->late_p99_us = wmr_latency_hist_percentile(v->lat, 0.99);
    s->late_p999_us = wmr_latency_hist_percentile(v->lat, 0.999);
    s->late_max_us = v->lat->max;
    s->overruns = v->lat->overruns;
  }
  s->step_max_us = v->step_max_us;
}

static void port_status(void *self, const wmr_rig_view *v, int final) {
  wmr_rig_lcm *l = self;
  wmr_rig_status_t s;
  wmr_rig_status_buf buf;
  wmr_rig_lcm_status(v, final, &buf, &s);
  int n = wmr_rig_status_t_encode(l->enc, 0, (int)sizeof l->enc, &s);
  if (n > 0) {
    lcm_publish(l->lcm, l->ch_status, l->enc, (unsigned)n);
    log_msg(l, l->log_ch_status, l->enc, (size_t)n);
  }
}

static void port_health(const void *self, wmr_rig_cmd_health *h) {
  const wmr_gate *g = &((const wmr_rig_lcm *)self)->gate;
  memset(h, 0, sizeof *h);
  h->trips = g->trips, h->accepted = g->accepted, h->rejected = g->rejected, h->late = g->late;
  h->restarts = g->restarts, h->session = g->session, h->estops = g->estops;
  h->watchdog = g->watchdog, h->estop = g->estop;
  h->by_reason = 1;
  for (int k = 0; k < WMR_GATE_R_COUNT; k++) h->rejected_by_reason[k] = g->rej[k];
}

static void port_summary(const void *self, wmr_json *j, int part) {
  const wmr_rig_lcm *l = self;
  if (part != WMR_RIG_SUM_LOGS || !l->lcm_log_path) return;
  wmr_json_object(j, "lcm_log", 1);
  wmr_json_int(j, "written", (long long)l->lcmlog.written);
  wmr_json_int(j, "dropped", (long long)l->lcmlog.dropped);
  wmr_json_int(j, "write_errors", (long long)l->lcmlog.write_errors);
  wmr_json_end(j);
}

static const wmr_rig_port_vt kLcmPort = {
    .fd = port_fd, .burst = 1, .read = port_read, .torques = port_torques, .state = port_state,
    .status = port_status, .health = port_health, .summary = port_summary,
};

wmr_rig_port wmr_rig_lcm_port(wmr_rig_lcm *l) { return (wmr_rig_port){&kLcmPort, l}; }
