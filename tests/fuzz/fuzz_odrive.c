/* The ODrive emulation (rig/odrive/odrive_can.c, rig/odrive/odrive_ctrl.c) and the candump -L log format.
 * The same input is used three ways:
 *   - as a candump line (NUL-terminated copy): a parsed line formats again (unless the frame is
 *     one the formatter refuses, see WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC) and parses back to the
 *     same time, iface and frame;
 *   - as a stream of 16-byte struct can_frame records offered to a bus, once per protocol version
 *     (0.5, 0.6). After each frame the record's __pad byte (low 4 bits) gives the number of 1 ms
 *     plant periods to run (wmr_odrv_update with the estimates of a simple inertia per axis that
 *     the harness integrates: finite), and __res0 == 0xA5 calls wmr_odrv_plant_fault. Checked:
 *     the counters (rx == accepted + rejected + ignored, rejected == sum of reasons), the event
 *     (result vs reason, sync, reply), a rejected frame changes nothing but the counters and the
 *     addressed axis' watchdog feed (every frame to a node feeds it), an ignored one nothing but
 *     the counters, an accepted one only its axis (its board for the board-wide 0.5 Clear_Errors
 *     and Reboot, every axis for a 0.6 Address broadcast; the saved configuration only by a
 *     Reboot save / erase); every axis' state, faults and controller stay valid and finite, the
 *     applied torques are finite, within the axis' limit (min(Kt * current_lim, torque_limit))
 *     and zero unless the axis is in closed loop, whatever torque the frames asked for (any
 *     finite torque is accepted and clamped); the heartbeat, encoder frame and every answer parse
 *     back to the bus' state (finite floats); every frame that formats parses back to itself;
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

/* the Get_* requests (answered to an RTR or an empty data frame; a data frame is impersonation) */
static int is_request(int protocol, int cmd) {
  if (cmd == 0x03 || cmd == 0x09 || cmd == 0x14 || cmd == 0x15 || cmd == 0x17) return 1;
  if (protocol == WMR_ODRV_PROTO_06) return cmd == 0x00 || cmd == 0x1C || cmd == 0x1D;
  return cmd == 0x04 || cmd == 0x05 || cmd == 0x0A;
}

/* everything wmr_odrv_reply answers: the requests, 0.6 TxSdo and Address, 0.5 Get_ADC_Voltage and
   Get_Controller_Error */
static int is_answer(int protocol, int cmd) {
  if (is_request(protocol, cmd)) return 1;
  if (protocol == WMR_ODRV_PROTO_06) return cmd == WMR_ODRV_CMD_TXSDO || cmd == WMR_ODRV_CMD_ADDRESS;
  return cmd == WMR_ODRV_CMD_GET_ADC_VOLTAGE || cmd == WMR_ODRV_CMD_GET_CONTROLLER_ERROR;
}

/* the states an axis can be seen in: FULL_CALIBRATION_SEQUENCE shows its tasks, STARTUP_SEQUENCE
   goes IDLE */
static int valid_state(uint32_t s) { return s == 1 || s == 4 || s == 6 || s == 7 || s == 8 || s == 10; }

#define ALL_FAULTS 0x7Fu

static int is_broadcast(int protocol, const struct can_frame *f) {
  return protocol == WMR_ODRV_PROTO_06 && !(f->can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) &&
         (f->can_id & CAN_SFF_MASK) == (WMR_ODRV_BROADCAST_NODE << 5 | WMR_ODRV_CMD_ADDRESS);
}

static int fin_f(float x) { return isfinite(x); }

/* the axis' torque limit: min(Kt * current_lim, the bus' cap) */
static double axis_limit(const wmr_odrv_bus *b, int k) {
  return fmin(b->cfg.torque_constant * (double)b->axis[k].conf.current_lim, LIMIT);
}

/* an axis configuration the bus could have taken: emulated modes, finite non-negative gains and
   limits, vel_limit > 0, a node id on the bus */
static void check_conf(const wmr_odrv_axis_config *cf) {
  FUZZ_CHECK(cf->node_id >= 0 && cf->node_id <= WMR_ODRV_MAX_NODE);
  FUZZ_CHECK(cf->control_mode >= 1 && cf->control_mode <= 3);
  FUZZ_CHECK(cf->input_mode != WMR_ODRV_INPUT_MIX_CHANNELS && cf->input_mode != WMR_ODRV_INPUT_TUNING);
  FUZZ_CHECK(fin_f(cf->pos_gain) && cf->pos_gain >= 0 && fin_f(cf->vel_gain) && cf->vel_gain >= 0);
  FUZZ_CHECK(fin_f(cf->vel_integrator_gain) && cf->vel_integrator_gain >= 0 && cf->vel_integrator_limit >= 0);
  FUZZ_CHECK(fin_f(cf->vel_limit) && cf->vel_limit > 0 && fin_f(cf->current_lim) && cf->current_lim >= 0);
  FUZZ_CHECK(fin_f(cf->traj_vel_limit) && cf->traj_vel_limit >= 0 && fin_f(cf->traj_accel_limit) &&
             cf->traj_accel_limit >= 0 && fin_f(cf->traj_decel_limit) && cf->traj_decel_limit >= 0);
  FUZZ_CHECK(fin_f(cf->inertia) && cf->inertia >= 0 && fin_f(cf->watchdog_timeout) && cf->watchdog_timeout >= 0);
  FUZZ_CHECK((cf->enable_watchdog == 0 || cf->enable_watchdog == 1) && cf->axis_to_mirror >= -1 &&
             cf->axis_to_mirror < WMR_ODRV_NAXES);
}

static void check_axis(const wmr_odrv_bus *b, int k) {
  const wmr_odrv_axis *a = &b->axis[k];
  const wmr_odrv_ctrl *c = &a->ctrl;
  const int v6 = b->cfg.protocol == WMR_ODRV_PROTO_06;
  FUZZ_CHECK(a->node_id >= 0 && a->node_id <= WMR_ODRV_MAX_NODE && a->dir == b->cfg.dir[k]);
  FUZZ_CHECK(valid_state(a->axis_state) && (a->faults & ~ALL_FAULTS) == 0);
  FUZZ_CHECK(a->procedure_result <= WMR_ODRV_PROC_DISARMED || a->procedure_result == WMR_ODRV_PROC_INVALID_STATE);
  if (a->procedure_result == WMR_ODRV_PROC_INVALID_STATE) FUZZ_CHECK(v6); /* 0.5 says it in AxisError */
  if (v6) FUZZ_CHECK((a->faults & WMR_ODRV_FAULT_INVALID_STATE) == 0);
  if (a->faults) FUZZ_CHECK(a->axis_state == WMR_ODRV_STATE_IDLE);
  if (a->axis_state != WMR_ODRV_STATE_IDLE && a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL)
    FUZZ_CHECK(a->procedure_result == WMR_ODRV_PROC_BUSY); /* a calibration task runs */
  FUZZ_CHECK(b->plant_failed == ((a->faults & WMR_ODRV_FAULT_PLANT) != 0));
  FUZZ_CHECK((a->disarm_reason & ~ALL_FAULTS) == 0);
  FUZZ_CHECK(isfinite(a->pos_rev) && isfinite(a->vel_rev_s) && isfinite(a->pos_offset));
  if (b->plant_failed) FUZZ_CHECK(a->vel_rev_s == 0.0);
  /* the live and the saved configuration stay ones the bus takes */
  check_conf(&a->conf);
  check_conf(&b->cfg.axis[k]);
  /* the controller: finite inputs (any finite torque is taken) and state */
  FUZZ_CHECK(fin_f(c->input_pos) && fin_f(c->input_vel) && fin_f(c->input_torque));
  FUZZ_CHECK(isfinite(c->pos_setpoint) && isfinite(c->vel_setpoint) && isfinite(c->torque_setpoint));
  FUZZ_CHECK(isfinite(c->vel_integrator_torque) && isfinite(c->torque_target) && isfinite(c->torque));
  FUZZ_CHECK(isfinite(c->mech_power) && (c->trajectory_done == 0 || c->trajectory_done == 1));
  /* within the bus' cap; the axis' own limit holds when the torque is computed (period()): a
     Set_Limits between two periods may lower it below the torque of the last period */
  FUZZ_CHECK(fabs(c->torque) <= LIMIT && fabs(c->torque_setpoint) <= LIMIT);
  if (a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) FUZZ_CHECK(c->torque == 0.0);

  /* the frames the plant sends parse back to its state */
  struct can_frame f;
  int node;
  uint32_t err;
  uint8_t st;
  const uint32_t axis_err = wmr_odrv_axis_error(b, k);
  FUZZ_CHECK(wmr_odrv_heartbeat(b, k, &f) == 0 && wmr_odrv_parse_heartbeat(&f, &node, &err, &st) == 0);
  FUZZ_CHECK(node == a->node_id && st == a->axis_state);
  FUZZ_CHECK((axis_err == 0) == (a->faults == 0)); /* every fault has its code */
  const uint32_t ctrl_faults = WMR_ODRV_FAULT_OVERSPEED | WMR_ODRV_FAULT_INPUT_MODE | WMR_ODRV_FAULT_MIRROR_AXIS;
  if (v6) {
    /* 0.6.10: Axis_Error = active errors | disarm_reason */
    FUZZ_CHECK((err & axis_err) == axis_err && (err == 0) == (a->faults == 0 && a->disarm_reason == 0));
    FUZZ_CHECK(f.data[5] == a->procedure_result && f.data[6] == (c->trajectory_done ? 1 : 0) && f.data[7] == 0);
  } else {
    FUZZ_CHECK(err == axis_err);
    FUZZ_CHECK(f.data[5] == 0 && f.data[6] == (b->plant_failed ? 1 : 0));
    FUZZ_CHECK(f.data[7] == (((a->faults & ctrl_faults) ? 1 : 0) | (c->trajectory_done ? 0x80 : 0)));
  }
  float p, v;
  FUZZ_CHECK(wmr_odrv_encoder(b, k, &f) == 0 && wmr_odrv_parse_encoder(&f, &node, &p, &v) == 0);
  FUZZ_CHECK(node == a->node_id && p == (float)a->pos_rev && v == (float)a->vel_rev_s);
  for (int cmd = -1; cmd <= 32; cmd++) {
    int want = cmd >= 0 && cmd <= 31 && is_answer(b->cfg.protocol, cmd);
    int rc = wmr_odrv_reply(b, k, cmd, &f);
    FUZZ_CHECK(rc == (want ? 0 : -1));
    if (rc) continue;
    FUZZ_CHECK(f.len == 8 && f.can_id == (canid_t)(a->node_id << 5 | cmd));
    /* the two-float answers: Get_Encoder_Estimates, Get_Iq, Get_Bus_Voltage_Current; 0.6
       Get_Temperature, Get_Torques, Get_Powers */
    if (cmd == 0x09 || cmd == 0x14 || cmd == 0x17 || (v6 && (cmd == 0x15 || cmd == 0x1C || cmd == 0x1D))) {
      FUZZ_CHECK(wmr_odrv_parse_f32x2(&f, cmd, &node, &p, &v) == 0 && fin_f(p) && fin_f(v));
    }
    if (v6 && cmd == WMR_ODRV_CMD_ADDRESS) {
      uint64_t serial = 0;
      for (int i = 0; i < 6; i++) serial |= (uint64_t)f.data[1 + i] << (8 * i);
      FUZZ_CHECK(f.data[0] == a->node_id && serial == a->serial);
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

/* nothing changed but the axes in mask `except` (bit k: axis k may change) and, when save is
   set, their saved configuration (b->cfg.axis[k]) */
static void check_unchanged(const wmr_odrv_bus *before, const wmr_odrv_bus *b, unsigned except, int save) {
  static wmr_odrv_config cb;
  cb = before->cfg;
  for (int k = 0; k < WMR_ODRV_NAXES; k++)
    if (save && (except >> k & 1)) cb.axis[k] = b->cfg.axis[k];
  FUZZ_CHECK(memcmp(&cb, &b->cfg, sizeof b->cfg) == 0 && before->plant_failed == b->plant_failed);
  for (int k = 0; k < WMR_ODRV_NAXES; k++)
    if (!(except >> k & 1)) FUZZ_CHECK(memcmp(&before->axis[k], &b->axis[k], sizeof b->axis[k]) == 0);
}

/* a rejected frame: nothing but the watchdog feed of the axes in mask `fed` */
static void check_only_fed(const wmr_odrv_bus *before, const wmr_odrv_bus *b, unsigned fed, double now) {
  static wmr_odrv_bus t;
  memcpy(&t, before, sizeof t);
  for (int k = 0; k < WMR_ODRV_NAXES; k++)
    if (fed >> k & 1) {
      FUZZ_CHECK(b->axis[k].last_feed == now);
      t.axis[k].last_feed = now;
    }
  check_unchanged(&t, b, 0, 0);
}

/* the axes on the board of axis k (0.5 v3.6: axes 0 and 1 share one) */
static unsigned board_mask(int protocol, int k) {
  unsigned m = 0;
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (wmr_odrv_board_of(protocol, j) == wmr_odrv_board_of(protocol, k)) m |= 1u << j;
  return m;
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
    /* whatever the inputs (any finite torque is accepted): clamped to the axis' limit */
    FUZZ_CHECK(fabs(a->ctrl.torque) <= axis_limit(b, k));
    if (!b->plant_failed) FUZZ_CHECK(a->pos_rev == a->dir * pl->q[k] / TWO_PI + a->pos_offset);
    /* the watchdog: an enabled one never lets an axis go unfed past its timeout unlatched */
    if (a->conf.enable_watchdog && !(*now - a->last_feed <= (double)a->conf.watchdog_timeout))
      FUZZ_CHECK(a->faults & WMR_ODRV_FAULT_WATCHDOG);
    pl->qd[k] += DT * tau[k] / J[k];
    pl->qd[k] *= 0.999; /* some friction */
    pl->q[k] += DT * pl->qd[k];
  }
}

static void run_bus(int protocol, const uint8_t *data, size_t size) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, protocol);
  c.torque_limit = LIMIT;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) { /* on and short, so a few periods reach every transition */
    c.axis[k].enable_watchdog = 1;
    c.axis[k].watchdog_timeout = 0.005f;
  }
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
    const int bcast = is_broadcast(protocol, &f);
    const int rtr = (f.can_id & CAN_RTR_FLAG) != 0;
    if (ev.result == WMR_ODRV_REJECTED)
      FUZZ_CHECK(b.rej[ev.reason] == before.rej[ev.reason] + 1 && (ev.axis >= 0 || bcast));
    if (ev.sync)
      FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && (f.can_id & CAN_SFF_MASK) == WMR_ODRV_SYNC_ID && ev.axis == -1);
    if (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) FUZZ_CHECK(ev.result == WMR_ODRV_IGNORED);
    if (ev.reply >= 0) {
      FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && ev.axis >= 0 && is_answer(protocol, ev.reply));
      FUZZ_CHECK(ev.replies != 0 && (ev.replies & ~7) == 0 && (ev.replies & (1 << ev.axis)));
      if (ev.replies != (1 << ev.axis)) FUZZ_CHECK(bcast); /* several: only an Address broadcast */
      if (is_request(protocol, ev.reply)) FUZZ_CHECK(ev.reply == ev.cmd && (rtr || f.len == 0));
      else if (ev.reply == WMR_ODRV_CMD_TXSDO) FUZZ_CHECK(protocol == WMR_ODRV_PROTO_06 && ev.cmd == WMR_ODRV_CMD_RXSDO && !rtr);
      else FUZZ_CHECK(ev.reply == ev.cmd);
      for (int k = 0; k < WMR_ODRV_NAXES; k++)
        if (ev.replies >> k & 1) {
          struct can_frame ans;
          FUZZ_CHECK(wmr_odrv_reply(&b, k, ev.reply, &ans) == 0);
        }
    } else {
      FUZZ_CHECK(ev.reply == -1 && ev.replies == 0);
    }
    if (ev.result == WMR_ODRV_ACCEPTED && (ev.axis >= 0 || bcast)) {
      const int cmd = ev.cmd;
      unsigned may = bcast ? 7u : 1u << ev.axis;
      /* board-wide: 0.5 Clear_Errors; Reboot (and a 0.6 SDO write, which can reboot) */
      if ((cmd == WMR_ODRV_CMD_CLEAR_ERRORS && protocol == WMR_ODRV_PROTO_05) || cmd == WMR_ODRV_CMD_REBOOT)
        may = board_mask(protocol, ev.axis);
      const int save = cmd == WMR_ODRV_CMD_REBOOT || (protocol == WMR_ODRV_PROTO_06 && cmd == WMR_ODRV_CMD_RXSDO);
      check_unchanged(&before, &b, may, save);
      for (int k = 0; k < WMR_ODRV_NAXES; k++) {
        if (!(may >> k & 1)) continue;
        long long du = b.axis[k].torque_updates - before.axis[k].torque_updates;
        if (!bcast && k == ev.axis && cmd >= 0x0C && cmd <= 0x0E) FUZZ_CHECK(du == 1);
        else if (!bcast && k == ev.axis && protocol == WMR_ODRV_PROTO_06 && cmd == WMR_ODRV_CMD_RXSDO)
          FUZZ_CHECK(du == 0 || du == 1); /* a write of input_pos / _vel / _torque */
        else FUZZ_CHECK(du == 0);
      }
      if (bcast) for (int k = 0; k < WMR_ODRV_NAXES; k++) FUZZ_CHECK(b.axis[k].last_feed == now);
      else FUZZ_CHECK(b.axis[ev.axis].last_feed == now);
    } else if (ev.result == WMR_ODRV_REJECTED) {
      check_only_fed(&before, &b, bcast ? 7u : 1u << ev.axis, now);
    } else {
      check_unchanged(&before, &b, 0, 0);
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
