/* wmr.command_t as wmr-rig receives it over LCM: decoded (lcm-gen's C bindings) and offered to
 * the command gate (rig/loop/gate.c) by wmr_rig_lcm_offer (rig/lcm/rig_lcm.c), as wmr-rig's command
 * handler does, interleaved with the plant's clock and its wmr_gate_output calls.
 * Input: a sequence of records; the first byte of each: bits 0-1 the kind (0, 2, 3: output, 1: a
 * message of length given by the next byte and the bytes after it), bits 2-7 the clock advance
 * in ms before it. (Kind 2 was a CAN axis torque; over CAN the ODrive axes are their own safety
 * now, tests/fuzz/fuzz_odrive.c.)
 * Invariants: a decoded message re-encodes to the same bytes; the gate's verdict follows the
 * documented rules (mode, |tau| <= limit incl. NaN, seq advancing within a session, a new session
 * a restart, the replaced one's commands late); every offered command is
 * counted once; the output is finite, within the limit, and zero while waiting, tripped,
 * estopped or idle; the watchdog state matches the clock (and is never TRIPPED after an
 * accepted IDLE or ESTOP: it guards torque only). */
#include <math.h>

#include "fuzz.h"
#include "gate.h"
#include "rig_lcm.h"
#include "state_msg.h"
#include "wmr_command_t.h"

static const double LIMIT = 5.0, WATCHDOG = 0.05;

static void check_output(wmr_gate *g, double now, long long *trips) {
  double tau[3] = {NAN, NAN, NAN};
  wmr_gate_output(g, now, tau);
  /* disarmed after an accepted IDLE / ESTOP: no torque to guard */
  int want_wd = !g->have_cmd                        ? WMR_WATCHDOG_WAITING
                : g->mode != WMR_GATE_MODE_TORQUE   ? WMR_WATCHDOG_OK
                : now - g->last_time > WATCHDOG     ? WMR_WATCHDOG_TRIPPED
                                                    : WMR_WATCHDOG_OK;
  FUZZ_CHECK(g->watchdog == want_wd);
  FUZZ_CHECK(g->trips == *trips || (g->trips == *trips + 1 && want_wd == WMR_WATCHDOG_TRIPPED));
  *trips = g->trips;
  int live = want_wd == WMR_WATCHDOG_OK && !g->estop && g->mode == WMR_GATE_MODE_TORQUE;
  for (int i = 0; i < 3; i++) {
    FUZZ_CHECK(isfinite(tau[i]) && fabs(tau[i]) <= LIMIT);
    if (!live) FUZZ_CHECK(tau[i] == 0.0);
    else FUZZ_CHECK(tau[i] == g->tau[i]);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  wmr_gate g;
  FUZZ_CHECK(wmr_gate_init(&g, 3, LIMIT, WATCHDOG) == 0);
  double now = 0;
  long long offered = 0, trips = 0;
  size_t p = 0;
  while (p < size) {
    const uint8_t op = data[p++];
    now += 1e-3 * (op >> 2);
    const int kind = op & 3;
    if (kind == 1) {
      size_t len = p < size ? data[p++] : 0;
      if (len > size - p) len = size - p;
      const uint8_t *msgb = data + p;
      p += len;
      const wmr_gate before = g;
      long long seq;
      int res = wmr_rig_lcm_offer(&g, now, msgb, len, &seq); /* what the rig does with it */
      offered++;
      wmr_command_t msg;
      int nu_wrong;
      /* the bounded walk first: lcm-gen's decoder would malloc tau at the nu the bytes claim */
      const int whole = wmr_command_msg_check(msgb, len, 3, &nu_wrong, NULL, 0) == 0;
      int used = whole ? wmr_command_t_decode(msgb, 0, (int)len, &msg) : -1;
      if (used < 0) { /* counted as rejected (no wmr.command_t, or not 3 torques), nothing else changes */
        const int why = nu_wrong ? WMR_GATE_R_NU : WMR_GATE_R_DECODE;
        FUZZ_CHECK(res == WMR_GATE_REJECTED && seq == -1 && g.rejected == before.rejected + 1 &&
                   g.rej[why] == before.rej[why] + 1);
        wmr_gate cmp = g;
        cmp.rejected = before.rejected;
        memcpy(cmp.rej, before.rej, sizeof cmp.rej);
        FUZZ_CHECK(memcmp(&cmp, &before, sizeof cmp) == 0);
        continue;
      }
      FUZZ_CHECK(used == (int)len && msg.nu == 3);
      FUZZ_CHECK(seq == msg.seq);
      FUZZ_CHECK(used == wmr_command_t_encoded_size(&msg) && (size_t)used <= len);
      uint8_t again[256];
      FUZZ_CHECK(wmr_command_t_encode(again, 0, (int)sizeof again, &msg) == used);
      FUZZ_CHECK(memcmp(again, msgb, (size_t)used) == 0);
      int mode_ok = msg.mode == WMR_GATE_MODE_IDLE || msg.mode == WMR_GATE_MODE_TORQUE || msg.mode == WMR_GATE_MODE_ESTOP;
      int tau_ok = 1;
      for (int i = 0; i < 3; i++) tau_ok &= fabs(msg.tau[i]) <= LIMIT;
      if (!mode_ok || !tau_ok) {
        FUZZ_CHECK(res == WMR_GATE_REJECTED && g.rejected == before.rejected + 1);
      } else if (before.have_cmd && (msg.session == before.session ? msg.seq <= before.last_seq
                                                                  : before.restarts > 0 && msg.session == before.prev_session &&
                                                                        msg.seq <= before.prev_last_seq)) {
        FUZZ_CHECK(res == WMR_GATE_LATE && g.late == before.late + 1);
      } else {
        FUZZ_CHECK(res == WMR_GATE_ACCEPTED && g.accepted == before.accepted + 1);
        FUZZ_CHECK(g.session == msg.session);
        /* a new session is a restart (and only that), the one it replaced remembered */
        const int fresh = before.have_cmd && msg.session != before.session;
        FUZZ_CHECK(g.restarts == before.restarts + fresh);
        if (fresh) FUZZ_CHECK(g.prev_session == before.session && g.prev_last_seq == before.last_seq);
        FUZZ_CHECK(g.last_seq == msg.seq && g.last_time == now && g.mode == msg.mode && g.have_cmd);
        for (int i = 0; i < 3; i++) FUZZ_CHECK(g.tau[i] == (msg.mode == WMR_GATE_MODE_TORQUE ? msg.tau[i] : 0.0));
        if (msg.mode == WMR_GATE_MODE_ESTOP) FUZZ_CHECK(g.estop);
        if (msg.mode == WMR_GATE_MODE_IDLE) FUZZ_CHECK(!g.estop);
        if (msg.mode == WMR_GATE_MODE_TORQUE) FUZZ_CHECK(g.estop == before.estop);
      }
      wmr_command_t_decode_cleanup(&msg);
      if (res != WMR_GATE_ACCEPTED) { /* a refused command changes nothing but its counter */
        wmr_gate cmp = g;
        cmp.rejected = before.rejected, cmp.late = before.late;
        memcpy(cmp.rej, before.rej, sizeof cmp.rej);
        FUZZ_CHECK(memcmp(&cmp, &before, sizeof cmp) == 0);
      }
    } else {
      check_output(&g, now, &trips);
    }
    FUZZ_CHECK(g.accepted + g.rejected + g.late == offered);
    for (int i = 0; i < 3; i++) FUZZ_CHECK(isfinite(g.tau[i]) && fabs(g.tau[i]) <= LIMIT);
  }
  check_output(&g, now, &trips);
  return 0;
}
