/* The ODrive emulation (rig/odrive_can.c, rig/odrive_ctrl.c) and the candump -L log format.
 * The same input is used three ways:
 *   - as a candump line (NUL-terminated copy): a parsed line formats again (unless the frame is
 *     one the formatter refuses, see WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC) and parses back to the
 *     same time, iface and frame;
 *   - as a stream of 16-byte struct can_frame records offered to a bus, once per protocol version
 *     (0.5, 0.6). After each frame the record's __pad byte (low 4 bits) gives the number of 1 ms
 *     plant periods to run (wmr_odrv_update with the estimates of a simple inertia per axis that
 *     the harness integrates: finite), and __res0 == 0xA5 calls wmr_odrv_plant_fault. Checked:
 *     the counters (rx == accepted + rejected + ignored, rejected == sum of reasons), the event
 *     (result vs reason, sync, reply), a rejected or ignored frame changes nothing but the
 *     counters and an accepted one only its axis; every axis' state, faults and controller stay
 *     valid and finite, the applied torques are finite, within the axis' limit (min(Kt *
 *     current_limit, torque_limit)) and zero unless the axis is in closed loop; the heartbeat, encoder frame and every answer parse back to the
 *     bus' state (finite floats); every frame that formats parses back to itself;
 *   - its last 48 bytes as raw doubles (q[3], qd[3]) for one wmr_odrv_update: finite ones within
 *     float32 are taken, anything else latches the plant fault. */
#include <math.h>
#include <stdlib.h>

#include "fuzz.h"
#include "can_log.h"
#include "odrive_can.h"

static const double LIMIT = 4.0, DT = 0.001, TWO_PI = 6.283185307179586476925286766559;

static int same_frame(const struct can_frame *a, const struct can_frame *b) {
  if (a->can_id != b->can_id || a->len != b->len) return 0;
  if (a->can_id & CAN_RTR_FLAG) return 1; /* an RTR frame has no data on the log line */
  return memcmp(a->data, b->data, a->len) == 0;
}

static void line_round_trip(long long sec, long usec, const char *iface, const struct can_frame *f) {
  char line[128], ifc[32];
  int n = wmr_can_log_format(line, sizeof line, sec, usec, iface, f);
  if (n < 0) {
    FUZZ_CHECK(line[0] == '\0');
    return;
  }
  FUZZ_CHECK((size_t)n == strlen(line));
  long long s2;
  long u2;
  struct can_frame g;
  FUZZ_CHECK(wmr_can_log_parse(line, &s2, &u2, ifc, sizeof ifc, &g) == 0);
  FUZZ_CHECK(s2 == sec && u2 == usec && strcmp(ifc, iface) == 0 && same_frame(&g, f));
}

static void parse_line(const uint8_t *data, size_t size) {
  char *line = malloc(size + 1);
  FUZZ_CHECK(line != NULL);
  memcpy(line, data, size);
  line[size] = '\0';
  long long sec;
  long usec;
  char ifc[16];
  struct can_frame f;
  if (wmr_can_log_parse(line, &sec, &usec, ifc, sizeof ifc, &f) == 0) {
    FUZZ_CHECK(sec >= 0 && usec >= 0 && usec <= 999999 && f.len <= CAN_MAX_DLEN);
    FUZZ_CHECK(strlen(ifc) >= 1 && strlen(ifc) <= 15);
    char out[128];
    int n = wmr_can_log_format(out, sizeof out, sec, usec, ifc, &f);
#if WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC
    FUZZ_CHECK(n > 0);
#endif
    if (n > 0) line_round_trip(sec, usec, ifc, &f);
  }
  free(line);
}

static int is_request(int protocol, int cmd) {
  if (cmd == 0x03 || cmd == 0x09 || cmd == 0x14 || cmd == 0x17) return 1;
  if (protocol == WMR_ODRV_PROTO_06) return cmd == 0x00 || cmd == 0x1C;
  return cmd == 0x04 || cmd == 0x1D;
}

static int valid_state(uint32_t s) { return s == 1 || s == 3 || s == 4 || s == 6 || s == 7 || s == 8; }

static int fin_f(float x) { return isfinite(x); }

static void check_axis(const wmr_odrv_bus *b, int k) {
  const wmr_odrv_axis *a = &b->axis[k];
  const wmr_odrv_ctrl *c = &a->ctrl;
  FUZZ_CHECK(a->node_id == b->cfg.node_ids[k] && a->dir == b->cfg.dir[k]);
  FUZZ_CHECK(valid_state(a->axis_state) && (a->faults & ~7u) == 0 && a->procedure_result <= 3);
  if (a->faults) FUZZ_CHECK(a->axis_state == WMR_ODRV_STATE_IDLE);
  FUZZ_CHECK(b->plant_failed == ((a->faults & WMR_ODRV_FAULT_PLANT) != 0));
  FUZZ_CHECK((a->disarm_reason & ~7u) == 0);
  FUZZ_CHECK(isfinite(a->pos_rev) && isfinite(a->vel_rev_s));
  if (b->plant_failed) FUZZ_CHECK(a->vel_rev_s == 0.0);
  /* the controller: emulated modes, non-negative finite gains and limits, finite state */
  FUZZ_CHECK(c->control_mode >= 1 && c->control_mode <= 3);
  FUZZ_CHECK(c->input_mode == 1 || c->input_mode == 2 || c->input_mode == 6);
  FUZZ_CHECK(fin_f(c->pos_gain) && c->pos_gain >= 0 && fin_f(c->vel_gain) && c->vel_gain >= 0);
  FUZZ_CHECK(fin_f(c->vel_integrator_gain) && c->vel_integrator_gain >= 0);
  FUZZ_CHECK(fin_f(c->vel_limit) && c->vel_limit > 0 && fin_f(c->current_limit) && c->current_limit >= 0);
  FUZZ_CHECK(fin_f(c->input_pos) && fin_f(c->input_vel) && fin_f(c->input_torque));
  FUZZ_CHECK(fabs((double)c->input_torque) <= LIMIT);
  FUZZ_CHECK(isfinite(c->pos_setpoint) && isfinite(c->vel_setpoint) && isfinite(c->torque_setpoint));
  FUZZ_CHECK(isfinite(c->vel_integrator_torque) && isfinite(c->torque_target) && isfinite(c->torque));
  /* within the bus' cap; the axis' own limit holds when the torque is computed (period()): a
     Set_Limits between two periods may lower it below the torque of the last period */
  FUZZ_CHECK(fabs(c->torque) <= LIMIT);
  if (a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) FUZZ_CHECK(c->torque == 0.0);

  /* the frames the plant sends parse back to its state */
  struct can_frame f;
  int node;
  uint32_t err;
  uint8_t st;
  FUZZ_CHECK(wmr_odrv_heartbeat(b, k, &f) == 0 && wmr_odrv_parse_heartbeat(&f, &node, &err, &st) == 0);
  FUZZ_CHECK(node == a->node_id && err == wmr_odrv_axis_error(b, k) && st == a->axis_state);
  FUZZ_CHECK((err == 0) == (a->faults == 0));
  if (b->cfg.protocol == WMR_ODRV_PROTO_06)
    FUZZ_CHECK(f.data[5] == a->procedure_result && f.data[6] == 1 && f.data[7] == 0);
  else
    FUZZ_CHECK(f.data[5] == 0 && f.data[6] == (b->plant_failed ? 1 : 0) && f.data[7] == 0x80);
  float p, v;
  FUZZ_CHECK(wmr_odrv_encoder(b, k, &f) == 0 && wmr_odrv_parse_encoder(&f, &node, &p, &v) == 0);
  FUZZ_CHECK(node == a->node_id && p == (float)a->pos_rev && v == (float)a->vel_rev_s);
  for (int cmd = -1; cmd <= 32; cmd++) {
    int want = cmd >= 0 && cmd <= 31 && is_request(b->cfg.protocol, cmd);
    int rc = wmr_odrv_reply(b, k, cmd, &f);
    FUZZ_CHECK(rc == (want ? 0 : -1));
    if (rc) continue;
    FUZZ_CHECK(f.len == 8 && f.can_id == (canid_t)(a->node_id << 5 | cmd));
    if (cmd == 0x09 || cmd == 0x14 || cmd == 0x17 || cmd == 0x1C) {
      FUZZ_CHECK(wmr_odrv_parse_f32x2(&f, cmd, &node, &p, &v) == 0 && fin_f(p) && fin_f(v));
    }
  }
}

static void check_bus(const wmr_odrv_bus *b) {
  FUZZ_CHECK(b->rx == b->accepted + b->rejected + b->ignored);
  long long sum = 0;
  for (int r = 1; r < WMR_ODRV_R_COUNT; r++) sum += b->rej[r];
  FUZZ_CHECK(b->rej[0] == 0 && sum == b->rejected);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) check_axis(b, k);
  struct can_frame f;
  FUZZ_CHECK(wmr_odrv_heartbeat(b, -1, &f) == -1 && wmr_odrv_heartbeat(b, 3, &f) == -1);
  FUZZ_CHECK(wmr_odrv_axis_error(b, -1) == 0 && wmr_odrv_axis_error(b, 3) == 0);
}

/* a rejected or ignored frame, a SYNC: only the counters; an accepted one: only its axis */
static void check_unchanged(const wmr_odrv_bus *before, const wmr_odrv_bus *b, int except) {
  FUZZ_CHECK(memcmp(&before->cfg, &b->cfg, sizeof b->cfg) == 0 && before->plant_failed == b->plant_failed);
  for (int k = 0; k < WMR_ODRV_NAXES; k++)
    if (k != except) FUZZ_CHECK(memcmp(&before->axis[k], &b->axis[k], sizeof b->axis[k]) == 0);
}

typedef struct {
  double q[3], qd[3];
} plant;

/* one 1 ms period: the bus' torques on J qdd = tau (the harness' plant keeps its rates bounded) */
static void period(wmr_odrv_bus *b, plant *pl, double *now) {
  static const double J[3] = {0.87, 0.87, 0.24};
  double tau[3];
  *now += DT;
  int trips = wmr_odrv_update(b, *now, DT, pl->q, pl->qd, tau);
  FUZZ_CHECK(trips >= 0 && trips <= 3);
  for (int k = 0; k < 3; k++) {
    const wmr_odrv_axis *a = &b->axis[k];
    FUZZ_CHECK(isfinite(tau[k]) && fabs(tau[k]) <= LIMIT);
    if (a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) FUZZ_CHECK(tau[k] == 0.0);
    else FUZZ_CHECK(tau[k] == a->dir * a->ctrl.torque);
    FUZZ_CHECK(fabs(a->ctrl.torque) <= fmin(b->cfg.torque_constant * (double)a->ctrl.current_limit, LIMIT));
    if (!b->plant_failed) FUZZ_CHECK(a->pos_rev == a->dir * pl->q[k] / TWO_PI);
    pl->qd[k] += DT * tau[k] / J[k];
    pl->qd[k] *= 0.999; /* some friction */
    pl->q[k] += DT * pl->qd[k];
  }
}

static void run_bus(int protocol, const uint8_t *data, size_t size) {
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  c.protocol = protocol;
  c.torque_limit = LIMIT;
  c.watchdog_s = 0.005; /* short, so a few periods reach every transition */
  c.calib_s = 0.003;
  static wmr_odrv_bus b, before;
  FUZZ_CHECK(wmr_odrv_bus_init(&b, &c, 0.0) == 0);
  check_bus(&b);
  plant pl;
  memset(&pl, 0, sizeof pl);
  double now = 0.0;
  for (size_t p = 0; p + sizeof(struct can_frame) <= size; p += sizeof(struct can_frame)) {
    struct can_frame f;
    memcpy(&f, data + p, sizeof f);
    memcpy(&before, &b, sizeof b);
    wmr_odrv_event ev;
    wmr_odrv_handle(&b, now, &f, &ev);
    FUZZ_CHECK(b.rx == before.rx + 1);
    FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED || ev.result == WMR_ODRV_IGNORED || ev.result == WMR_ODRV_REJECTED);
    FUZZ_CHECK((ev.result == WMR_ODRV_REJECTED) == (ev.reason != WMR_ODRV_R_NONE));
    FUZZ_CHECK(ev.reason >= 0 && ev.reason < WMR_ODRV_R_COUNT);
    FUZZ_CHECK(ev.axis >= -1 && ev.axis < WMR_ODRV_NAXES);
    if (ev.result == WMR_ODRV_REJECTED) FUZZ_CHECK(b.rej[ev.reason] == before.rej[ev.reason] + 1 && ev.axis >= 0);
    if (ev.sync)
      FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && (f.can_id & CAN_SFF_MASK) == WMR_ODRV_SYNC_ID && ev.axis == -1);
    if (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) FUZZ_CHECK(ev.result == WMR_ODRV_IGNORED);
    if (ev.reply >= 0) {
      FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && ev.axis >= 0 && ev.reply == ev.cmd);
      FUZZ_CHECK(is_request(protocol, ev.reply) && ((f.can_id & CAN_RTR_FLAG) || f.len == 0));
      struct can_frame ans;
      FUZZ_CHECK(wmr_odrv_reply(&b, ev.axis, ev.reply, &ans) == 0);
    } else {
      FUZZ_CHECK(ev.reply == -1);
    }
    if (ev.result == WMR_ODRV_ACCEPTED && ev.axis >= 0) {
      check_unchanged(&before, &b, ev.axis);
      long long du = b.axis[ev.axis].torque_updates - before.axis[ev.axis].torque_updates;
      FUZZ_CHECK(du == ((ev.cmd >= 0x0C && ev.cmd <= 0x0E) ? 1 : 0));
      FUZZ_CHECK(b.axis[ev.axis].last_feed == now);
    } else {
      check_unchanged(&before, &b, -1);
    }
    check_bus(&b);
    line_round_trip((long long)(p * 1000003u), (long)(p % 1000000), "vcan0", &f);
    for (int s = 0; s < (f.__pad & 0x0F); s++) period(&b, &pl, &now);
    if (f.__res0 == 0xA5) wmr_odrv_plant_fault(&b);
    check_bus(&b);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  parse_line(data, size);
  run_bus(WMR_ODRV_PROTO_06, data, size);
  run_bus(WMR_ODRV_PROTO_05, data, size);

  /* raw estimates from the input's tail: taken when finite and within float32, else the fault */
  if (size >= 48) {
    double q[3], qd[3], tau[3];
    memcpy(q, data + size - 48, sizeof q);
    memcpy(qd, data + size - 24, sizeof qd);
    static wmr_odrv_bus b;
    FUZZ_CHECK(wmr_odrv_bus_init(&b, NULL, 0.0) == 0);
    FUZZ_CHECK(wmr_odrv_update(&b, DT, DT, q, qd, tau) == 0);
    int ok = 1;
    for (int k = 0; k < 3; k++) {
      double p = b.cfg.dir[k] * q[k] / TWO_PI, v = b.cfg.dir[k] * qd[k] / TWO_PI;
      ok &= isfinite(p) && isfinite(v) && isfinite((float)p) && isfinite((float)v);
    }
    FUZZ_CHECK(b.plant_failed == !ok);
    for (int k = 0; k < 3; k++) FUZZ_CHECK(tau[k] == 0.0);
    check_bus(&b);
  }
  return 0;
}
