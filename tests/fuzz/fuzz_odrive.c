/* The ODrive CAN Simple codec (rig/odrive_can.c) and the candump -L log format.
 * The same input is used twice:
 *   - as a candump line (NUL-terminated copy): a parsed line formats again (unless the frame is
 *     one the formatter refuses, see WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC) and parses back to the
 *     same time, iface and frame;
 *   - as a stream of 16-byte struct can_frame records offered to a bus: the counters stay
 *     consistent (rx == accepted + rejected + ignored, rejected == sum of reasons), the event is
 *     consistent with its result, setpoints stay finite and within the limit, the effective
 *     torque is zero unless the axis is in closed loop without error; every frame that formats
 *     parses back to itself; the plant's own frames (heartbeat, encoder) parse back to what was
 *     built, and the encoder builder refuses non-finite or float-overflowing values. */
#include <math.h>
#include <stdlib.h>

#include "fuzz.h"
#include "odrive_can.h"

static const double LIMIT = 4.0;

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

static void check_bus(const wmr_odrv_bus *b) {
  FUZZ_CHECK(b->rx == b->accepted + b->rejected + b->ignored);
  long long sum = 0;
  for (int r = 1; r < WMR_ODRV_R_COUNT; r++) sum += b->rej[r];
  FUZZ_CHECK(b->rej[0] == 0 && sum == b->rejected);
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    const wmr_odrv_axis *a = &b->axis[k];
    FUZZ_CHECK(isfinite(a->torque_setpoint) && fabsf(a->torque_setpoint) <= LIMIT);
    FUZZ_CHECK(a->axis_state == WMR_ODRV_STATE_IDLE || a->axis_state == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL);
    if (a->axis_error) FUZZ_CHECK(a->axis_state == WMR_ODRV_STATE_IDLE);
    double e = wmr_odrv_effective_torque(b, k);
    FUZZ_CHECK(isfinite(e) && fabs(e) <= LIMIT);
    if (a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL || a->axis_error) FUZZ_CHECK(e == 0.0);
    else FUZZ_CHECK(e == a->torque_setpoint);
    struct can_frame hb;
    FUZZ_CHECK(wmr_odrv_heartbeat(b, k, &hb) == 0);
    int node;
    uint32_t err;
    uint8_t st;
    FUZZ_CHECK(wmr_odrv_parse_heartbeat(&hb, &node, &err, &st) == 0);
    FUZZ_CHECK(node == a->node_id && err == a->axis_error && st == a->axis_state);
  }
  FUZZ_CHECK(wmr_odrv_effective_torque(b, -1) == 0.0 && wmr_odrv_effective_torque(b, 3) == 0.0);
}

static void encoder(int node, double pos, double vel) {
  struct can_frame f;
  memset(&f, 0x77, sizeof f);
  const struct can_frame untouched = f;
  int rc = wmr_odrv_encoder(node, pos, vel, &f);
  int ok = node >= 0 && node <= WMR_ODRV_MAX_NODE && isfinite(pos) && isfinite(vel) && isfinite((float)pos) &&
           isfinite((float)vel);
  FUZZ_CHECK(rc == (ok ? 0 : -1));
  if (rc != 0) {
    FUZZ_CHECK(memcmp(&f, &untouched, sizeof f) == 0);
    return;
  }
  int n2;
  float p2, v2;
  FUZZ_CHECK(wmr_odrv_parse_encoder(&f, &n2, &p2, &v2) == 0);
  FUZZ_CHECK(n2 == node && p2 == (float)pos && v2 == (float)vel);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  parse_line(data, size);

  static const int nodes[3] = {0, 1, 2};
  wmr_odrv_bus b;
  FUZZ_CHECK(wmr_odrv_bus_init(&b, nodes, LIMIT) == 0);
  for (size_t p = 0; p + sizeof(struct can_frame) <= size; p += sizeof(struct can_frame)) {
    struct can_frame f;
    memcpy(&f, data + p, sizeof f);
    const wmr_odrv_bus before = b;
    wmr_odrv_event ev;
    wmr_odrv_handle(&b, &f, &ev);
    FUZZ_CHECK(b.rx == before.rx + 1);
    FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED || ev.result == WMR_ODRV_IGNORED || ev.result == WMR_ODRV_REJECTED);
    FUZZ_CHECK((ev.result == WMR_ODRV_REJECTED) == (ev.reason != WMR_ODRV_R_NONE));
    FUZZ_CHECK(ev.reason >= 0 && ev.reason < WMR_ODRV_R_COUNT);
    FUZZ_CHECK(ev.axis >= -1 && ev.axis < WMR_ODRV_NAXES);
    if (ev.sync) FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && (f.can_id & CAN_SFF_MASK) == WMR_ODRV_SYNC_ID);
    if (ev.encoder_request) FUZZ_CHECK(ev.result == WMR_ODRV_ACCEPTED && ev.axis >= 0 && (f.can_id & CAN_RTR_FLAG));
    if (ev.result != WMR_ODRV_ACCEPTED) /* only counters change */
      for (int k = 0; k < WMR_ODRV_NAXES; k++) FUZZ_CHECK(memcmp(&b.axis[k], &before.axis[k], sizeof b.axis[k]) == 0);
    if (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) FUZZ_CHECK(ev.result == WMR_ODRV_IGNORED);
    check_bus(&b);
    line_round_trip((long long)(p * 1000003u), (long)(p % 1000000), "vcan0", &f);
    if (ev.encoder_request) {
      double pos = 0, vel = 0;
      memcpy(&pos, f.data, sizeof pos);
      memcpy(&vel, &f.can_id, sizeof f.can_id);
      encoder(b.axis[ev.axis].node_id, pos, vel);
    }
  }
  /* the encoder builder on raw doubles from the input's tail */
  if (size >= 17) {
    double pos, vel;
    memcpy(&pos, data + size - 16, 8);
    memcpy(&vel, data + size - 8, 8);
    encoder((int8_t)data[size - 17], pos, vel);
  }
  return 0;
}
