/* Check suite for wmr-rig's lockstep loop (rig/loop/rig_loop.c, rig/lcm/rig_lcm.c), in process: a rig on
   rig/scenarios/rig_hills.toml with an lcm_t on memq://, commands published on the same lcm
   instance, the loop driven one message at a time (wmr_rig_lockstep_once) or bounded
   (wmr_rig_run_lockstep with --duration). Asserts the rules of rig/loop/gate.h as the loop applies
   them: one period per accepted command, its seq echoed and its torques applied bit for bit on
   a trajectory equal to a direct wmr_step loop; rejected and late commands answered at once
   without a step; the watchdog on the plant's clock. Run from the repository root. */
#include <check.h>
#include <lcm/lcm.h>
#include <math.h>
#include <poll.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rig_can.h"
#include "rig_lcm.h"
#include "rig_loop.h"
#include "scenario.h"
#include "setup.h"
#include "wmr.h"
#include "wmr_command_t.h"
#include "wmr_rig_status_t.h"
#include "wmr_state_t.h"

#define SCENARIO "rig/scenarios/rig_hills.toml"

static wmr_rig *R;
static wmr_rig_lcm *LP; /* the rig's LCM transport: its input and output port */
static lcm_t *L;
static wmr_rig_flag run_flag = 1;
static wmr_state_t last;   /* the last state received on WMR_STATE (strings cleared, arrays in last_buf) */
static wmr_state_msg_buf last_buf;
static long long nstates;  /* states received */
static wmr_state_t_subscription_t *state_sub;

static void on_state(const lcm_recv_buf_t *rb, const char *ch, const wmr_state_t *s, void *user) {
  ck_assert(s->nq <= WMR_MAX_NQ && s->nu <= WMR_MAX_NU && s->ncontact <= WMR_MAX_CONTACTS);
  last = *s;
  last.status_name = NULL;
  memcpy(last_buf.q, s->q, sizeof(double) * (size_t)s->nq);
  memcpy(last_buf.qd, s->qd, sizeof(double) * (size_t)s->nq);
  memcpy(last_buf.tau, s->tau, sizeof(double) * (size_t)s->nu);
  memcpy(last_buf.contact, s->contact, sizeof(wmr_contact_t) * (size_t)s->ncontact);
  last.q = last_buf.q, last.qd = last_buf.qd, last.tau = last_buf.tau, last.contact = last_buf.contact;
  nstates++;
}

/* a lockstep rig with the given --watchdog [ms] and --duration [s] (< 0: the scenario's) */
static void open_rig(double watchdog_ms, double duration) {
  R = calloc(1, sizeof *R);
  ck_assert_ptr_nonnull(R);
  wmr_rig_defaults(R);
  R->scenario = SCENARIO;
  R->lockstep = 1;
  R->no_rt = R->quiet = 1;
  R->watchdog_ms = watchdog_ms;
  R->duration = duration;
  char err[1024] = "";
  ck_assert_msg(wmr_rig_setup(R, NULL, 0, err, sizeof err) == 0, "setup: %s", err);
  LP = calloc(1, sizeof *LP);
  ck_assert_ptr_nonnull(LP);
  wmr_rig_lcm_defaults(LP);
  ck_assert_msg(wmr_rig_lcm_setup(LP, R->su.model.nu, R->torque_limit, watchdog_ms, err, sizeof err) == 0, "%s", err);
  L = lcm_create("memq://");
  ck_assert_ptr_nonnull(L);
  wmr_rig_lcm_attach(LP, L);
  R->in = R->out = wmr_rig_lcm_port(LP);
  state_sub = wmr_state_t_subscribe(L, LP->ch_state, on_state, NULL);
  nstates = 0;
  R->t_start = wmr_rig_mono_s();
}

static void setup_default(void) { open_rig(100, -1); }

static void teardown(void) {
  wmr_state_t_unsubscribe(L, state_sub);
  wmr_rig_lcm_detach(LP);
  lcm_destroy(L);
  wmr_rig_free(R);
  free(R);
  free(LP);
}

/* the status message the rig would publish now */
static void rig_status(int final, wmr_rig_status_buf *buf, wmr_rig_status_t *st) {
  wmr_rig_cmd_health h;
  const wmr_rig_view v = wmr_rig_view_of(R, &h);
  wmr_rig_lcm_status(&v, final, buf, st);
}

static void publish(long long seq, const double tau[3], int mode) {
  wmr_command_t c;
  double store[3];
  wmr_command_to_msg(3, 0, 1, seq, tau, mode, store, &c);
  ck_assert_int_eq(wmr_command_t_publish(L, "WMR_COMMAND", &c), 0);
}

static int lcm_readable(void) {
  struct pollfd p = {.fd = lcm_get_fileno(L), .events = POLLIN};
  return poll(&p, 1, 0) > 0;
}

/* Runs the loop until the memq queue is empty: every command published so far is handled and its
   answer (a state) delivered to on_state. */
static void pump(void) {
  for (int guard = 0; guard < 100000 && lcm_readable(); guard++) ck_assert_int_eq(wmr_rig_lockstep_once(R, 0, &run_flag), 0);
  ck_assert(!lcm_readable());
}

/* one command, handled, answered */
static void command(long long seq, const double tau[3], int mode) {
  const long long before = nstates;
  publish(seq, tau, mode);
  pump();
  ck_assert_int_eq(nstates, before + 1); /* every command gets exactly one answer */
}

static void torques(int k, double tau[3]) {
  for (int i = 0; i < 3; i++) tau[i] = (i == 2 ? 0.3 : 2.0) * sin(0.05 * k + i) + (i < 2 ? 1.0 : 0.0);
}

static int same_doubles(const double *a, const double *b, int n) { return memcmp(a, b, (size_t)n * sizeof *a) == 0; }

/* an independent plant from the same scenario at the rig's dt = 1 / 1000 Hz */
static void direct_plant(wmr_scn *scn, wmr_setup *su) {
  char err[1024] = "";
  ck_assert_msg(wmr_scn_load(scn, SCENARIO, err, sizeof err) == 0, "%s", err);
  ck_assert_msg(wmr_scn_set(scn, "solver.dt=0.001", err, sizeof err) == 0, "%s", err);
  ck_assert_msg(wmr_setup_from_scenario(scn, su, err, sizeof err) == 0, "%s", err);
}

START_TEST(rig_initial_state_then_one_step_per_command) {
  static wmr_scn scn;
  static wmr_setup su;
  direct_plant(&scn, &su);
  const wmr_model *m = &su.model;
  wmr_data d = su.data0;
  wmr_metrics mt;
  wmr_metrics_init(&mt, &d);
  wmr_rig_lockstep_begin(R);
  pump();
  ck_assert_int_ge(nstates, 1); /* the initial state, before any command (repeated at 10 Hz) */
  ck_assert_int_eq(last.step, 0);
  ck_assert_int_eq(last.cmd_seq, -1);
  ck_assert(same_doubles(last.q, d.q, m->nq) && same_doubles(last.qd, d.qd, m->nq));
  const int N = 200;
  for (int k = 0; k < N; k++) {
    double tau[3];
    torques(k, tau);
    command(1000 + 3 * k, tau, WMR_GATE_MODE_TORQUE); /* seq advancing, not by one */
    /* the same torques on the direct loop */
    for (int i = 0; i < 3; i++) d.u[i] = tau[i];
    ck_assert_int_eq(wmr_plant_step(m, &d, &mt), WMR_OK);
    ck_assert_int_eq(R->d.step, k + 1);
    ck_assert_int_eq(R->cycles, k + 1);
    ck_assert_int_eq(LP->cmd_seq, 1000 + 3 * k);
    ck_assert(same_doubles(R->d.u, tau, 3)); /* the command's torques, bit for bit */
    ck_assert(R->d.t == d.t && R->d.step == d.step);
    ck_assert_msg(same_doubles(R->d.q, d.q, m->nq) && same_doubles(R->d.qd, d.qd, m->nq),
                  "step %d: the rig's trajectory left the direct wmr_step loop's", k + 1);
    /* the answer: the state after the step, with the seq echoed and the torques applied */
    ck_assert_int_eq(last.step, k + 1);
    ck_assert_int_eq(last.cmd_seq, 1000 + 3 * k);
    ck_assert(last.t == d.t && same_doubles(last.tau, tau, 3));
    ck_assert(same_doubles(last.q, d.q, m->nq) && same_doubles(last.qd, d.qd, m->nq));
    for (int i = 0; i < 3; i++) {
      ck_assert(last.platform_xyz[i] == d.q[WMR_ROBOT_XC + i]);
      ck_assert(last.platform_abg[i] == d.q[WMR_ROBOT_ALPHA + i]);
    }
    ck_assert(last.kinetic_energy == d.ke && last.work == d.work);
  }
  ck_assert_int_eq(last.status, WMR_OK);
  /* the rig keeps the run's figures as wmr-sim does: the same maxima, and the physics' */
  ck_assert(memcmp(&R->metrics, &mt, sizeof mt) == 0);
  ck_assert_msg(mt.max_slip < 1e-12 && mt.max_hres < 1e-10 && mt.max_vres < 1e-10, "slip %g, residuals %g %g", mt.max_slip,
                mt.max_hres, mt.max_vres);
  ck_assert_int_eq(LP->gate.accepted, N);
  ck_assert_int_eq(LP->gate.rejected + LP->gate.late, 0);
  ck_assert_int_eq(LP->gate.trips, 0);
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_OK);
  wmr_rig_status_t st;
  wmr_rig_status_buf stbuf;
  rig_status(0, &stbuf, &st);
  ck_assert_int_eq(st.clock_mode, WMR_RIG_STATUS_T_CLOCK_LOCKSTEP);
  ck_assert_int_eq(st.step, N);
  ck_assert_int_eq(st.cycles, N);
  ck_assert_int_eq(st.cmd_accepted, N);
  ck_assert_int_eq(st.running, 1);
  wmr_setup_free(&su);
  wmr_scn_free(&scn);
}
END_TEST

START_TEST(rig_rejects_bad_commands_without_a_step) {
  wmr_rig_lockstep_begin(R);
  pump();
  const double good[3] = {1.0, -0.5, 0.25};
  command(1, good, WMR_GATE_MODE_TORQUE);
  command(2, good, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 2);
  const wmr_data before = R->d;
  const double bad[][3] = {{NAN, 0, 0}, {0, INFINITY, 0}, {0, 0, -INFINITY}, {5.0000001, 0, 0}, {0, -6, 0}, {0, 0, 1e300}};
  const int nbad = (int)(sizeof bad / sizeof bad[0]);
  for (int k = 0; k < nbad; k++) {
    command(3 + k, bad[k], WMR_GATE_MODE_TORQUE);
    ck_assert_int_eq(LP->gate.rejected, k + 1);
  }
  command(20, good, 7); /* unknown mode */
  /* messages that do not decode as wmr.command_t (truncated, another type): counted as
     rejected, answered */
  double tau21[3] = {0.1, 0.1, 0.1};
  wmr_command_t c = {.seq = 21, .nu = 3, .tau = tau21, .mode = 1};
  uint8_t buf[256];
  const int n = wmr_command_t_encode(buf, 0, (int)sizeof buf, &c);
  ck_assert_int_gt(n, 8);
  const int lens[] = {1, 8, n - 1, n};
  for (int k = 0; k < 4; k++) {
    if (k == 3) memset(buf, 0, 8); /* the whole message, but not this type's fingerprint */
    const long long ns = nstates;
    ck_assert_int_eq(lcm_publish(L, "WMR_COMMAND", buf, (unsigned)lens[k]), 0);
    pump();
    ck_assert_int_eq(nstates, ns + 1);
  }
  command(0, good, WMR_GATE_MODE_IDLE); /* valid, but late: seq 0 after 2 */
  ck_assert_int_eq(LP->gate.late, 1);
  ck_assert_int_eq(LP->gate.rejected, nbad + 1 + 3 + 1);
  ck_assert_int_eq(LP->gate.accepted, 2);
  /* nothing of it reached the plant: no step, no cycle, the state bit for bit as it was */
  ck_assert_int_eq(R->cycles, 2);
  ck_assert(memcmp(&R->d, &before, sizeof before) == 0);
  ck_assert_int_eq(last.step, 2);
  ck_assert_int_eq(last.cmd_seq, 2);
  ck_assert(same_doubles(last.tau, good, 3));
  /* the limit itself is allowed, and the next valid command steps */
  const double edge[3] = {5.0, -5.0, 0.0};
  command(22, edge, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 3);
  ck_assert_int_eq(last.cmd_seq, 22);
  ck_assert(same_doubles(R->d.u, edge, 3));
  wmr_rig_status_t st;
  wmr_rig_status_buf stbuf;
  rig_status(1, &stbuf, &st);
  ck_assert_int_eq(st.cmd_accepted, 3);
  ck_assert_int_eq(st.cmd_rejected, nbad + 1 + 3 + 1);
  /* by reason: the torques, the mode, and the four that are no wmr.command_t */
  ck_assert_int_eq(st.cmd_rejected_by_reason[WMR_RIG_STATUS_T_REJECT_TORQUE], nbad);
  ck_assert_int_eq(st.cmd_rejected_by_reason[WMR_RIG_STATUS_T_REJECT_MODE], 1);
  ck_assert_int_eq(st.cmd_rejected_by_reason[WMR_RIG_STATUS_T_REJECT_DECODE], 4);
  ck_assert_int_eq(st.cmd_rejected_by_reason[WMR_RIG_STATUS_T_REJECT_NU], 0);
  ck_assert_int_eq(st.naxes, 0);
  ck_assert_int_eq(st.cmd_late, 1);
  ck_assert_int_eq(st.running, 0);
  ck_assert_int_eq(wmr_rig_cmd_accepted(R), 3);
  ck_assert_int_eq(wmr_rig_cmd_rejected(R), nbad + 5);
}
END_TEST

START_TEST(rig_drops_late_commands) {
  wmr_rig_lockstep_begin(R);
  pump();
  const double a[3] = {0.5, 0.5, 0.0}, b[3] = {-1.0, 2.0, 0.1};
  command(10, a, WMR_GATE_MODE_TORQUE);
  const wmr_data before = R->d;
  command(10, b, WMR_GATE_MODE_TORQUE); /* duplicate */
  command(9, b, WMR_GATE_MODE_TORQUE);  /* out of order */
  command(-5, b, WMR_GATE_MODE_IDLE);
  ck_assert_int_eq(LP->gate.late, 3);
  ck_assert_int_eq(R->cycles, 1);
  ck_assert(memcmp(&R->d, &before, sizeof before) == 0);
  ck_assert_int_eq(last.step, 1);
  ck_assert_int_eq(last.cmd_seq, 10);
  command(11, b, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 2);
  ck_assert_int_eq(last.cmd_seq, 11);
  ck_assert(same_doubles(R->d.u, b, 3));
}
END_TEST

START_TEST(rig_estop_latches_zero_torque_until_idle) {
  wmr_rig_lockstep_begin(R);
  pump();
  const double tau[3] = {2.0, 2.0, 0.2}, zero[3] = {0, 0, 0};
  command(1, tau, WMR_GATE_MODE_TORQUE);
  ck_assert(same_doubles(R->d.u, tau, 3));
  command(2, tau, WMR_GATE_MODE_ESTOP); /* accepted: one period at zero torque */
  ck_assert_int_eq(R->d.step, 2);
  ck_assert(same_doubles(R->d.u, zero, 3));
  command(3, tau, WMR_GATE_MODE_TORQUE); /* latched: accepted and stepped, still zero */
  ck_assert_int_eq(R->d.step, 3);
  ck_assert_int_eq(last.cmd_seq, 3);
  ck_assert(same_doubles(R->d.u, zero, 3) && same_doubles(last.tau, zero, 3));
  wmr_rig_status_t st;
  wmr_rig_status_buf stbuf;
  rig_status(0, &stbuf, &st);
  ck_assert_int_eq(st.estop, 1);
  command(4, tau, WMR_GATE_MODE_IDLE);
  ck_assert(same_doubles(R->d.u, zero, 3));
  command(5, tau, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 5);
  ck_assert(same_doubles(R->d.u, tau, 3));
  rig_status(0, &stbuf, &st);
  ck_assert_int_eq(st.estop, 0);
  ck_assert_int_eq(LP->gate.accepted, 5);
}
END_TEST

/* In lockstep over LCM the plant advances only on an accepted command, which is applied at the
   plant time it was accepted at: silence stops the plant instead of tripping the watchdog, and a
   watchdog shorter than the period never trips. */
START_TEST(rig_lockstep_silence_stops_the_plant) {
  teardown();
  open_rig(0.5, -1); /* 0.5 ms: below the 1 ms period */
  wmr_rig_lockstep_begin(R);
  pump();
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_WAITING);
  const double tau[3] = {1.5, 1.5, 0.0};
  for (int k = 0; k < 50; k++) command(k, tau, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 50);
  ck_assert_int_eq(LP->gate.trips, 0);
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_OK);
  /* 30 ms of wall time without a command (60 watchdog periods): nothing moves */
  const wmr_data before = R->d;
  const double t0 = wmr_rig_mono_s();
  while (wmr_rig_mono_s() - t0 < 0.03) ck_assert_int_eq(wmr_rig_lockstep_once(R, 5, &run_flag), 0);
  ck_assert_int_eq(R->cycles, 50);
  ck_assert(memcmp(&R->d, &before, sizeof before) == 0);
  ck_assert_int_eq(LP->gate.trips, 0);
  /* the next command is applied in full */
  command(50, tau, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(R->d.step, 51);
  ck_assert(same_doubles(R->d.u, tau, 3));
  ck_assert_int_eq(LP->gate.trips, 0);
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_OK);
}
END_TEST

/* Periods that run without a command (a CAN SYNC in lockstep, or the real-time clock) see the
   watchdog on the clock of the mode, in lockstep the plant's: the torques hold for --watchdog of
   plant time after the last accepted command, then drop to zero, one trip counted. */
START_TEST(rig_lockstep_watchdog_runs_on_plant_time) {
  teardown();
  open_rig(10, -1);
  wmr_rig_lockstep_begin(R);
  pump();
  const double tau[3] = {1.0, 1.0, 0.1}, zero[3] = {0, 0, 0};
  const double t0 = R->d.t;
  command(1, tau, WMR_GATE_MODE_TORQUE);
  const double t_cmd = LP->gate.last_time;
  ck_assert(t_cmd == t0); /* accepted at the plant time of the state it answers */
  ck_assert(LP->gate.watchdog_s == R->watchdog_ms * 1e-3);
  int tripped_at = -1;
  for (int k = 1; k < 40; k++) {
    const double now = R->d.t;
    wmr_rig_cycle(R); /* a period with no command */
    const int live = !(now - t_cmd > LP->gate.watchdog_s);
    ck_assert_msg(same_doubles(R->d.u, live ? tau : zero, 3), "cycle %d at t = %.17g", k, now);
    if (!live && tripped_at < 0) tripped_at = k;
  }
  ck_assert_int_ge(tripped_at, 10);
  ck_assert_int_le(tripped_at, 11); /* 10 ms at 1 kHz, give or take the rounding of t */
  ck_assert_int_eq(LP->gate.trips, 1);
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_TRIPPED);
  ck_assert_int_eq(R->d.step, 40);
  wmr_rig_status_t st;
  wmr_rig_status_buf stbuf;
  rig_status(0, &stbuf, &st);
  ck_assert_int_eq(st.watchdog, WMR_WATCHDOG_TRIPPED);
  ck_assert_int_eq(st.watchdog_trips, 1);
  /* the next valid command recovers */
  command(2, tau, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(LP->gate.watchdog, WMR_WATCHDOG_OK);
  ck_assert(same_doubles(R->d.u, tau, 3));
  ck_assert_int_eq(LP->gate.trips, 1);
}
END_TEST

/* the whole loop, bounded by --duration: 20 periods from the first 20 of 25 queued commands */
START_TEST(rig_run_lockstep_bounded) {
  teardown();
  open_rig(100, 0.02);
  ck_assert_int_eq(R->max_cycles, 20);
  for (int k = 0; k < 25; k++) {
    double tau[3];
    torques(k, tau);
    publish(k, tau, WMR_GATE_MODE_TORQUE);
  }
  wmr_rig_run_lockstep(R, &run_flag);
  ck_assert(wmr_rig_done(R));
  ck_assert_int_eq(R->cycles, 20);
  ck_assert_int_eq(R->d.step, 20);
  ck_assert_int_eq(LP->cmd_seq, 19);
  ck_assert_int_eq(LP->gate.accepted, 20);
  double tau[3];
  torques(19, tau);
  ck_assert(same_doubles(R->d.u, tau, 3));
  /* the answers are queued behind the 5 commands left over: read them with the rig detached */
  wmr_rig_lcm_detach(LP);
  while (lcm_readable()) lcm_handle(L);
  ck_assert_int_eq(last.step, 20);
  ck_assert_int_eq(last.cmd_seq, 19);
  ck_assert_int_eq(LP->gate.accepted, 20);
}
END_TEST

/* a stopped flag ends the loop before it reads anything */
START_TEST(rig_run_lockstep_stops_on_the_flag) {
  const double tau[3] = {1, 1, 0};
  publish(1, tau, WMR_GATE_MODE_TORQUE);
  wmr_rig_flag stop = 0;
  wmr_rig_run_lockstep(R, &stop);
  ck_assert_int_eq(R->cycles, 0);
  ck_assert_int_eq(LP->gate.accepted, 0);
}
END_TEST

/* with --can the torques come from CAN only: LCM commands are neither counted nor answered */
START_TEST(rig_ignores_lcm_commands_with_can) {
  int fds[2];
  ck_assert_int_eq(pipe(fds), 0);
  static wmr_rig_can can;
  char err[1024];
  wmr_rig_can_defaults(&can);
  ck_assert_msg(wmr_rig_can_setup(&can, R->watchdog_ms, R->torque_limit, err, sizeof err) == 0, "%s", err);
  can.fd = fds[0]; /* never readable: no frame arrives */
  LP->commands = 0;
  R->in = wmr_rig_can_port(&can);
  wmr_rig_lockstep_begin(R);
  pump();
  const double tau[3] = {1, 1, 0};
  publish(1, tau, WMR_GATE_MODE_TORQUE);
  pump();
  ck_assert_int_eq(R->cycles, 0);
  ck_assert_int_eq(last.step, 0); /* no answer: the last state is the initial one */
  ck_assert_int_eq(last.cmd_seq, -1);
  ck_assert_int_eq(LP->gate.accepted + LP->gate.rejected + LP->gate.late, 0);
  R->in = R->out;
  LP->commands = 1;
  close(fds[0]);
  close(fds[1]);
}
END_TEST

START_TEST(rig_setup_rejects_bad_input) {
  static wmr_rig r;
  char err[1024];
  wmr_rig_defaults(&r);
  r.scenario = "rig/scenarios/paper_wheel.toml";
  ck_assert_int_eq(wmr_rig_setup(&r, NULL, 0, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "the rig runs the robot"));
  wmr_rig_free(&r); /* after a failed setup: harmless */
  wmr_rig_defaults(&r);
  r.scenario = SCENARIO;
  const char *sets[] = {"solver.dt=0.01"};
  ck_assert_int_eq(wmr_rig_setup(&r, sets, 1, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "give --rate instead"));
  static wmr_rig_can c; /* the CAN options are checked with or without --can */
  wmr_rig_can_defaults(&c);
  c.nodes_set = 1, c.nodes[0] = c.nodes[1] = 4, c.nodes[2] = 5;
  ck_assert_int_eq(wmr_rig_can_setup(&c, 100, 5, err, sizeof err), -1);
  ck_assert_str_eq(err, "the CAN axes' node ids (--nodes, --odrive-config) must be distinct, in 0..63");
}
END_TEST

Suite *rig_loop_suite(void) {
  Suite *s = suite_create("rig_loop");
  TCase *tc = tcase_create("lockstep");
  tcase_add_checked_fixture(tc, setup_default, teardown);
  tcase_set_timeout(tc, 30);
  tcase_add_test(tc, rig_initial_state_then_one_step_per_command);
  tcase_add_test(tc, rig_rejects_bad_commands_without_a_step);
  tcase_add_test(tc, rig_drops_late_commands);
  tcase_add_test(tc, rig_estop_latches_zero_torque_until_idle);
  tcase_add_test(tc, rig_lockstep_silence_stops_the_plant);
  tcase_add_test(tc, rig_lockstep_watchdog_runs_on_plant_time);
  tcase_add_test(tc, rig_run_lockstep_bounded);
  tcase_add_test(tc, rig_run_lockstep_stops_on_the_flag);
  tcase_add_test(tc, rig_ignores_lcm_commands_with_can);
  suite_add_tcase(s, tc);
  TCase *ts = tcase_create("setup");
  tcase_add_test(ts, rig_setup_rejects_bad_input);
  suite_add_tcase(s, ts);
  return s;
}
