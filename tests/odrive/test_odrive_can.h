/* Fixtures and helpers of odrive_can_suite, the ODrive emulation's Check suite, whose TCases are in
   test_odrive_can*.c: a test bus (g_bus, nodes 3, 17, 63, limit 2 N m) and its clock, frame builders
   and feeders that check each frame's result. The state is each file's own (each file's tests are
   a TCase of their own, with this fixture). */
#ifndef WMR_TEST_ODRIVE_CAN_H
#define WMR_TEST_ODRIVE_CAN_H

#include <check.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "can_log.h"
#include "odrive_can.h"

#define LIMIT 2.0 /* N m, the torque limit of the test bus */
#define TWO_PI 6.283185307179586476925286766559
#define DT 0.001

static __attribute__((unused)) wmr_odrv_bus g_bus;
static __attribute__((unused)) const int k_nodes[WMR_ODRV_NAXES] = {3, 17, 63}; /* non-default, includes the maximum */

/* rig/odrive/plant_tuned.json, the configuration the rig's tests run with (the firmware's defaults
   have tests of their own: stock_*) */
#define TUNED_VEL_GAIN 80.0f
#define TUNED_VEL_INTEGRATOR_GAIN 800.0f
#define TUNED_POS_GAIN 10.0f
#define TUNED_VEL_LIMIT 10.0f
#define TUNED_VEL_RAMP_RATE 0.5f
#define TUNED_TORQUE_RAMP_RATE 10.0f

static __attribute__((unused)) void set_watchdog(wmr_odrv_config *c, double s) {
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    c->axis[k].enable_watchdog = s > 0;
    c->axis[k].watchdog_timeout = (float)s;
  }
}

static __attribute__((unused)) void tune(wmr_odrv_config *c) {
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis_config *a = &c->axis[k];
    a->control_mode = WMR_ODRV_CONTROL_TORQUE;
    a->pos_gain = TUNED_POS_GAIN;
    a->vel_gain = TUNED_VEL_GAIN;
    a->vel_integrator_gain = TUNED_VEL_INTEGRATOR_GAIN;
    a->vel_limit = TUNED_VEL_LIMIT;
    a->enable_overspeed_error = 0;
    a->vel_ramp_rate = TUNED_VEL_RAMP_RATE;
    a->torque_ramp_rate = TUNED_TORQUE_RAMP_RATE;
    a->current_lim = 10.0f;
  }
  set_watchdog(c, 0.1);
}

static __attribute__((unused)) wmr_odrv_config cfg_for(int protocol) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, protocol);
  tune(&c);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) c.axis[k].node_id = k_nodes[k];
  c.torque_limit = LIMIT;
  return c;
}

static __attribute__((unused)) void init_bus(int protocol) {
  wmr_odrv_config c = cfg_for(protocol);
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

static __attribute__((unused)) void setup(void) { init_bus(WMR_ODRV_PROTO_06); }

/* the bus defaults (nodes 0, 1, 2, limit 5 N m) with the tuned configuration */
static __attribute__((unused)) int init_tuned_default(void) {
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  tune(&c);
  return wmr_odrv_bus_init(&g_bus, &c, 0.0);
}

/* the same with the watchdog on axis k only: the other axes get no frames and would latch
   WATCHDOG (it runs in every state), which is not the subject of the controller tests */
static __attribute__((unused)) void init_tuned_watchdog_only(int k) {
  wmr_odrv_config c;
  wmr_odrv_config_default(&c);
  tune(&c);
  for (int j = 0; j < WMR_ODRV_NAXES; j++)
    if (j != k) c.axis[j].enable_watchdog = 0;
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

static __attribute__((unused)) uint32_t f2u(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

static __attribute__((unused)) float u2f(uint32_t u) {
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

/* an arbitrary frame for tests that must craft ids/lengths by hand */
static __attribute__((unused)) struct can_frame mk(canid_t id, int len, const uint8_t *data) {
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = id;
  f.len = (uint8_t)len;
  if (data) memcpy(f.data, data, len > 8 ? 8 : (size_t)len);
  return f;
}

static __attribute__((unused)) double g_now; /* the clock frames are handled at */

/* feeds f to g_bus and checks result/reason/axis; returns the event */
static __attribute__((unused)) wmr_odrv_event feed_at(const struct can_frame *f, int result, int reason, int axis,
                              int line) {
  wmr_odrv_event ev;
  memset(&ev, 0x5A, sizeof ev);
  wmr_odrv_handle(&g_bus, g_now, f, &ev);
  ck_assert_msg(ev.result == result && ev.reason == reason && ev.axis == axis,
                "line %d: id 0x%X len %d: got result %d reason %d (%s) axis %d, want %d %d %d",
                line, (unsigned)f->can_id, f->len, ev.result, ev.reason,
                wmr_odrv_reason_str(ev.reason), ev.axis, result, reason, axis);
  ck_assert_msg(g_bus.rx == g_bus.accepted + g_bus.rejected + g_bus.ignored,
                "line %d: counters do not add up", line);
  if (ev.result != WMR_ODRV_ACCEPTED) ck_assert_int_eq(ev.reply, -1);
  return ev;
}
#define feed(f, res, why, ax) feed_at(f, res, why, ax, __LINE__)
#define ACC WMR_ODRV_ACCEPTED
#define IGN WMR_ODRV_IGNORED
#define REJ WMR_ODRV_REJECTED
#define OK WMR_ODRV_R_NONE

/* A frame the plant must reject for `reason`: only the counters may change. */
static __attribute__((unused)) void rejected_at(const struct can_frame *f, int reason, int axis, int line) {
  static wmr_odrv_bus before;
  memcpy(&before, &g_bus, sizeof before);
  feed_at(f, REJ, reason, axis, line);
  ck_assert_msg(memcmp(&before.cfg, &g_bus.cfg, sizeof before.cfg) == 0, "line %d: cfg changed", line);
  ck_assert_msg(memcmp(before.axis, g_bus.axis, sizeof before.axis) == 0, "line %d: an axis changed", line);
  ck_assert_int_eq(before.plant_failed, g_bus.plant_failed);
  ck_assert_int_eq(g_bus.rx, before.rx + 1);
  ck_assert_int_eq(g_bus.rejected, before.rejected + 1);
  ck_assert_int_eq(g_bus.accepted, before.accepted);
  ck_assert_int_eq(g_bus.rej[reason], before.rej[reason] + 1);
}
#define rejected(f, why, ax) rejected_at(f, why, ax, __LINE__)

static __attribute__((unused)) void torque(int axis, float tau, int dlc, int result, int reason) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_torque(g_bus.axis[axis].node_id, tau, dlc, &f), 0);
  feed(&f, result, reason, axis);
}

static __attribute__((unused)) void axis_state(int axis, uint32_t state, int result, int reason) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_axis_state(g_bus.axis[axis].node_id, state, &f), 0);
  feed(&f, result, reason, axis);
}

static __attribute__((unused)) void ctrl_mode(int axis, uint32_t cm, uint32_t im) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_controller_mode(g_bus.axis[axis].node_id, cm, im, &f), 0);
  feed(&f, ACC, OK, axis);
}

static __attribute__((unused)) void clear_errors(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_clear_errors(g_bus.axis[axis].node_id, &f), 0);
  feed(&f, ACC, OK, axis);
}

static __attribute__((unused)) void estop(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_cmd_estop(g_bus.axis[axis].node_id, &f), 0);
  feed(&f, ACC, OK, axis);
}

/* an accepted frame that changes nothing but the watchdog's feed (a Get_Iq request) */
static __attribute__((unused)) void keepalive(int axis) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_request(g_bus.axis[axis].node_id, WMR_ODRV_CMD_GET_IQ, &f), 0);
  feed(&f, ACC, OK, axis);
}

/* one plant period at g_now (advanced by DT first) with the given joint estimates */
static __attribute__((unused)) int update_q(const double q[3], const double qd[3], double tau[3]) {
  g_now += DT;
  return wmr_odrv_update(&g_bus, g_now, DT, q, qd, tau);
}

static __attribute__((unused)) int update0(double tau[3]) {
  static const double z[3] = {0, 0, 0};
  return update_q(z, z, tau);
}

static __attribute__((unused)) void hb_bytes(int axis, const uint8_t want[8], int line) {
  struct can_frame f;
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, axis, &f), 0);
  ck_assert_uint_eq(f.can_id, (canid_t)g_bus.axis[axis].node_id << 5 | 0x01);
  ck_assert_uint_eq(f.len, 8);
  ck_assert_msg(memcmp(f.data, want, 8) == 0,
                "line %d: heartbeat %02X %02X %02X %02X %02X %02X %02X %02X, want %02X %02X %02X %02X %02X %02X %02X %02X",
                line, f.data[0], f.data[1], f.data[2], f.data[3], f.data[4], f.data[5], f.data[6], f.data[7],
                want[0], want[1], want[2], want[3], want[4], want[5], want[6], want[7]);
}
#define HB(axis, ...) hb_bytes(axis, (const uint8_t[8]){__VA_ARGS__}, __LINE__)

/* the test bus (cfg_for) with the watchdog set to wd s (0: off) */
static __attribute__((unused)) void init_bus_wd(int protocol, double wd) {
  wmr_odrv_config c = cfg_for(protocol);
  set_watchdog(&c, wd);
  ck_assert_int_eq(wmr_odrv_bus_init(&g_bus, &c, 0.0), 0);
}

/* runs update0 while axis k is in state s (at most 5000 periods); returns the periods run */
static __attribute__((unused)) int run_while(int k, uint32_t s) {
  double tau[3];
  int steps = 0;
  while (g_bus.axis[k].axis_state == s) {
    update0(tau);
    ck_assert(tau[k] == 0.0); /* no torque while calibrating */
    ck_assert_int_lt(++steps, 5000);
  }
  return steps;
}

/* Integrates J qdd = tau + load on axis k (plant units, semi-implicit Euler at DT) for n steps,
   the bus in the loop; the other axes hold still. Returns the last plant torque. */
static __attribute__((unused)) double sim_axis(int k, double J, double load, int n, double *q, double *qd) {
  double tau[3] = {0, 0, 0};
  for (int i = 0; i < n; i++) {
    double qq[3] = {0, 0, 0}, vv[3] = {0, 0, 0};
    qq[k] = *q;
    vv[k] = *qd;
    ck_assert_int_eq(update_q(qq, vv, tau), 0);
    *qd += DT * (tau[k] + load) / J;
    *q += DT * *qd;
  }
  return tau[k];
}

/* a data frame to node with n float32 payload fields (frames without a client builder) */
static __attribute__((unused)) struct can_frame mk_f32(int node, int cmd, int n, const float *x) {
  uint8_t d[8] = {0};
  for (int i = 0; i < n; i++) {
    uint32_t u = f2u(x[i]);
    for (int b = 0; b < 4; b++) d[4 * i + b] = (uint8_t)(u >> (8 * b));
  }
  return mk((canid_t)(node << 5 | cmd), 4 * n, d);
}

static __attribute__((unused)) void reset_clock(void) {
  g_now = 0.0;
  setup();
}

/* odrive_can_suite's TCases in the other files, each with this fixture */
TCase *odrive_can_accept_tcase(void);
TCase *odrive_can_requests_tcase(void);
TCase *odrive_can_axis_tcase(void);
TCase *odrive_can_controller_tcase(void);
TCase *odrive_can_setup_tcase(void);
TCase *odrive_can_firmware_tcase(void);
TCase *odrive_can_firmware_more_tcase(void);
TCase *odrive_can_log_tcase(void);

#endif
