/* The LCM-log reader of wmr-fit (fit_read_lcm in tools/fit/fit_read.c: lcm-logger files of the rig's
 * wmr.state_t on WMR_STATE). The whole input is the log file; the model is the robot.
 * Invariants: an accepted log has >= 2 rows at consecutive steps, t advancing by dt, channels
 * equal to their coordinates; writing the rows back as a log (one wmr.state_t per row, the torques
 * shifted as the rig publishes them) reads back bit for bit; a refused log gives a message
 * (non-empty; one line with WMR_FUZZ_EXPECT_CLEAN_MESSAGES, since channel names are echoed).
 * With WMR_FUZZ_EXPECT_FINITE_LCM (issue 9 item 5): accepted q, qd and tau are finite. */
#include "fit_readers.h"

#include "state_msg.h"

static const double DT = 1e-3;
enum { NQ = WMR_GEN_ROBOT_NQ, NU = WMR_GEN_ROBOT_NU };

static void write_back(const problem *P, const int *chidx) {
  const char *path = fuzz_write("again.lcmlog", "", 0);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
  FUZZ_CHECK(log != NULL);
  for (int k = 0; k < P->nrows; k++) {
    /* through the rig's own mapping (rig/lcm/state_msg.h) */
    static wmr_data d;
    memset(&d, 0, sizeof d);
    d.t = P->t[k];
    d.step = 100 + k;
    memcpy(d.q, P->q + (size_t)k * NQ, sizeof(double) * NQ);
    memcpy(d.qd, P->qd + (size_t)k * NQ, sizeof(double) * NQ);
    /* state k carries the torques held over the step that ended at it: row k - 1's */
    memcpy(d.u, P->u + (size_t)(k ? k - 1 : 0) * NU, sizeof(double) * NU);
    wmr_state_t s;
    wmr_state_msg_buf sb;
    wmr_state_to_msg(&P->m0, &d, -1, WMR_OK, &sb, &s);
    unsigned char buf[2048];
    int n = wmr_state_t_encode(buf, 0, (int)sizeof buf, &s);
    FUZZ_CHECK(n > 0);
    lcm_eventlog_event_t ev = {.eventnum = k, .timestamp = k, .channellen = 9, .datalen = n,
                               .channel = (char *)"WMR_STATE", .data = buf};
    FUZZ_CHECK(lcm_eventlog_write_event(log, &ev) == 0);
    if (k == 0) { /* a state published twice, and another channel: both must be skipped */
      FUZZ_CHECK(lcm_eventlog_write_event(log, &ev) == 0);
      ev.channel = (char *)"WMR_STATUS";
      ev.channellen = 10;
      FUZZ_CHECK(lcm_eventlog_write_event(log, &ev) == 0);
    }
  }
  lcm_eventlog_destroy(log);
  static problem Q;
  fuzz_problem(&Q, 1, P->nch, chidx);
  char err[1024];
  FUZZ_CHECK(fit_read_lcm(&Q, path, "WMR_", DT, err, sizeof err) == 0);
  FUZZ_CHECK(Q.nrows == P->nrows && Q.lcm_dups == 1 && Q.lcm_other == 1 && Q.lcm_step0 == 100);
  const size_t n = (size_t)P->nrows;
  FUZZ_CHECK(fuzz_same_bits(Q.t, P->t, n) && fuzz_same_bits(Q.q, P->q, n * NQ) && fuzz_same_bits(Q.qd, P->qd, n * NQ) &&
             fuzz_same_bits(Q.u, P->u, n * NU) && fuzz_same_bits(Q.obs, P->obs, n * P->nch));
  fuzz_problem_free(&Q);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static problem P;
  const int chidx[2] = {WMR_ROBOT_THETA1, NQ + WMR_ROBOT_XC};
  fuzz_problem(&P, 1, 2, chidx);
  const char *path = fuzz_write("in.lcmlog", data, size);
  char err[1024];
  memset(err, 0, sizeof err);
  if (fit_read_lcm(&P, path, "WMR_", DT, err, sizeof err) != 0) {
    fuzz_note("refused: %s", err);
    fuzz_check_message_echo(err, sizeof err);
    fuzz_problem_free(&P);
    return 0;
  }
  fuzz_note("accepted: %d rows", P.nrows);
  fuzz_check_rows(&P, DT);
  FUZZ_CHECK(P.lcm_events >= P.nrows);
  for (int k = 0; k < P.nrows; k++) FUZZ_CHECK(P.nsteps[k] == 1);
#if WMR_FUZZ_EXPECT_FINITE_LCM
  const size_t n = (size_t)P.nrows;
  for (size_t k = 0; k < n * NQ; k++) FUZZ_CHECK(isfinite(P.q[k]) && isfinite(P.qd[k]));
  for (size_t k = 0; k < n * NU; k++) FUZZ_CHECK(isfinite(P.u[k]));
#endif
  write_back(&P, chidx);
  fuzz_problem_free(&P);
  return 0;
}
