/* Check suite for the plant state <-> LCM message mapping (rig/lcm/state_msg.c) and the bounded
 * checks in front of lcm-gen's decoders. */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "gate.h"
#include "rig_lcm.h"
#include "state_msg.h"
#include "trajlog.h"
#include "wmr.h"
#include "wmr_state_v1_t.h"

/* the robot on a sine terrain after a few steps under torque: every field of the state non-trivial */
static void robot_state(wmr_terrain *t, wmr_model *m, wmr_data *d) {
  static const wmr_sine_term s[2] = {{0.05, 0.8, 0.3, 0.1}, {0.03, -0.5, 1.2, 0.7}};
  ck_assert_int_eq(wmr_terrain_sines(t, 0.0, 2, s, 0, NULL), WMR_OK);
  ck_assert_int_eq(wmr_model_robot(m, t, NULL), WMR_OK);
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ] = {0};
  ck_assert_int_eq(wmr_robot_place(m, 0.2, -0.1, 0.3, NULL, q), WMR_OK);
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  d->qd[WMR_ROBOT_THETA1] = d->qd[WMR_ROBOT_THETA2] = -1.0;
  const int given[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
  for (int k = 0; k < 20; k++) {
    for (int i = 0; i < m->nu; i++) d->u[i] = 0.5 * (i + 1) * cos(0.1 * k);
    ck_assert_int_eq(wmr_step(m, d), WMR_OK);
  }
}

static int same(const double *a, const double *b, int n) { return memcmp(a, b, sizeof(double) * (size_t)n) == 0; }

START_TEST(state_round_trip_bit_for_bit) {
  static wmr_terrain t;
  static wmr_model m;
  static wmr_data d, back;
  robot_state(&t, &m, &d);
  wmr_state_msg_buf buf;
  wmr_state_t s, dec;
  wmr_state_to_msg(&m, &d, 41, WMR_OK, &buf, &s);
  ck_assert_int_eq(s.nq, WMR_GEN_ROBOT_NQ);
  ck_assert_int_eq(s.nu, WMR_GEN_ROBOT_NU);
  ck_assert_int_eq(s.ncontact, WMR_GEN_ROBOT_NCONTACT);
  for (int i = 0; i < 3; i++) {
    ck_assert(s.platform_xyz[i] == d.q[WMR_ROBOT_XC + i] && s.platform_abg[i] == d.q[WMR_ROBOT_ALPHA + i]);
    ck_assert(s.contact[i].slip_speed == sqrt(d.slip[i][0] * d.slip[i][0] + d.slip[i][1] * d.slip[i][1] + d.slip[i][2] * d.slip[i][2]));
  }
  uint8_t enc[4096];
  const int n = wmr_state_t_encode(enc, 0, (int)sizeof enc, &s);
  ck_assert_int_gt(n, 0);
  char why[160];
  ck_assert_msg(wmr_state_msg_check(enc, (size_t)n, m.nq, m.nu, m.ncontact, why, sizeof why) == 2, "%s", why);
  ck_assert_int_eq(wmr_state_t_decode(enc, 0, n, &dec), n);
  ck_assert_msg(wmr_state_from_msg(&m, &dec, &back, why, sizeof why) == 0, "%s", why);
  ck_assert_int_eq(dec.cmd_seq, 41);
  ck_assert_str_eq(dec.status_name, "ok");
  wmr_state_t_decode_cleanup(&dec);
  ck_assert(back.t == d.t && back.step == d.step && back.work == d.work && back.ke == d.ke && back.pe == d.pe);
  ck_assert(back.energy == d.energy);
  ck_assert(same(back.q, d.q, m.nq) && same(back.qd, d.qd, m.nq) && same(back.u, d.u, m.nu));
  ck_assert(back.residual_holonomic == d.residual_holonomic && back.residual_velocity == d.residual_velocity);
  double smax = 0;
  for (int i = 0; i < m.ncontact; i++) {
    ck_assert(same(back.center[i], d.center[i], 3) && same(back.contact[i], d.contact[i], 3));
    smax = fmax(smax, s.contact[i].slip_speed);
  }
  ck_assert(back.slip_speed == smax);
}
END_TEST

START_TEST(state_check_is_strict) {
  static wmr_terrain t;
  static wmr_model m;
  static wmr_data d;
  robot_state(&t, &m, &d);
  wmr_state_msg_buf buf;
  wmr_state_t s;
  wmr_state_to_msg(&m, &d, 1, WMR_OK, &buf, &s);
  uint8_t enc[4096];
  const int n = wmr_state_t_encode(enc, 0, (int)sizeof enc - 1, &s);
  char why[160];
  /* a log cut anywhere: refused before the decoder */
  for (int k = 0; k < n; k++) ck_assert(wmr_state_msg_check(enc, (size_t)k, m.nq, m.nu, m.ncontact, why, sizeof why) != 0);
  enc[n] = 0;
  ck_assert(wmr_state_msg_check(enc, (size_t)n + 1, m.nq, m.nu, m.ncontact, why, sizeof why) != 0);
  ck_assert_ptr_nonnull(strstr(why, "trailing"));
  /* another model's sizes */
  ck_assert(wmr_state_msg_check(enc, (size_t)n, m.nq - 1, m.nu, m.ncontact, why, sizeof why) != 0);
  ck_assert_ptr_nonnull(strstr(why, "nq 27, the model has 26"));
  ck_assert(wmr_state_msg_check(enc, (size_t)n, m.nq, 2, m.ncontact, why, sizeof why) != 0);
  ck_assert_ptr_nonnull(strstr(why, "nu 3"));
  /* a length field claiming 2^31 - 1 elements, and a status name without its NUL */
  const size_t nu_at = 8 + 8 + 8 + 8 + 8 + 1 + 4 + strlen("ok") + 1;
  uint8_t bad[4096];
  memcpy(bad, enc, (size_t)n);
  bad[nu_at] = 0x7f, bad[nu_at + 1] = bad[nu_at + 2] = bad[nu_at + 3] = 0xff;
  ck_assert(wmr_state_msg_check(bad, (size_t)n, m.nq, m.nu, m.ncontact, why, sizeof why) != 0);
  memcpy(bad, enc, (size_t)n);
  bad[nu_at - 1] = 'x';
  ck_assert(wmr_state_msg_check(bad, (size_t)n, m.nq, m.nu, m.ncontact, why, sizeof why) != 0);
  ck_assert_ptr_nonnull(strstr(why, "status_name"));
  memcpy(bad, enc, (size_t)n);
  bad[0] ^= 1;
  ck_assert(wmr_state_msg_check(bad, (size_t)n, m.nq, m.nu, m.ncontact, why, sizeof why) != 0);
  /* a mismatched model is refused by the mapping too */
  wmr_model wheel;
  ck_assert_int_eq(wmr_model_wheel(&wheel, &t, NULL), WMR_OK);
  static wmr_data w;
  ck_assert(wmr_state_from_msg(&wheel, &s, &w, why, sizeof why) != 0);
}
END_TEST

/* The observables have one meaning (lib/wmr.h, WMR_OBSERVABLES): pe is gravity only, energy adds
   the springs. The library, the trajectory CSV and the LCM state are held to it; the FMU and
   Python to the same in tests/fmu_test.py and python/tests/test_rollout.py. */
START_TEST(observables_one_meaning) {
  static wmr_terrain t;
  static wmr_model m;
  static wmr_data d;
  static const wmr_sine_term sn[1] = {{0.05, 0.8, 0.3, 0.1}};
  ck_assert_int_eq(wmr_terrain_sines(&t, 0.0, 1, sn, 0, NULL), WMR_OK);
  ck_assert_int_eq(wmr_model_robot(&m, &t, NULL), WMR_OK);
  const double joints[6] = {0.0, 0.0, 0.0, 0.04, -0.03, 0.0};  /* both tilt springs loaded */
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ] = {0};
  ck_assert_int_eq(wmr_robot_place(&m, 0.2, -0.1, 0.3, joints, q), WMR_OK);
  ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_OK);
  d.qd[WMR_ROBOT_THETA1] = d.qd[WMR_ROBOT_THETA2] = -1.0;
  const int given[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  ck_assert_int_eq(wmr_consistent_rates(&m, &d, given, 3), WMR_OK);
  for (int k = 0; k < 10; k++) ck_assert_int_eq(wmr_step(&m, &d), WMR_OK);
  const double d1 = d.q[WMR_ROBOT_DELTA1], d2 = d.q[WMR_ROBOT_DELTA2];
  const double springs = 0.5 * (m.param[WMR_ROBOT_P_K1] * d1 * d1 + m.param[WMR_ROBOT_P_K2] * d2 * d2);
  ck_assert_double_gt(springs, 1e-3);
  ck_assert_double_gt(d.ke, 1e-3);
  ck_assert_double_le(fabs(d.energy - (d.ke + d.pe + springs)), 1e-12 * fabs(d.energy));

  /* trajectory.csv: each observable the table puts there, under its name, holds d's field */
  char path[] = "/tmp/wmr-obs-XXXXXX";
  const int fd = mkstemp(path);
  ck_assert_int_ge(fd, 0);
  close(fd);
  wmr_out o;
  ck_assert_int_eq(wmr_out_open(&o, path, 1), 0);
  ck_assert_int_eq(wmr_traj_header(&o, &m), 0);
  ck_assert_int_eq(wmr_out_close(&o), 0);
  FILE *f = fopen(path, "r");
  ck_assert_ptr_nonnull(f);
  static char head[8192];
  ck_assert_ptr_nonnull(fgets(head, sizeof head, f));
  fclose(f);
  unlink(path);
  head[strcspn(head, "\n")] = '\0';
  double v[WMR_TRAJ_MAX_WIDTH];
  wmr_traj_pack(&m, &d, v);
  const char *names[WMR_TRAJ_MAX_WIDTH];
  int ncol = 0;
  for (char *tok = strtok(head, ","); tok && ncol < WMR_TRAJ_MAX_WIDTH; tok = strtok(NULL, ",")) names[ncol++] = tok;
  ck_assert_int_eq(ncol, wmr_traj_width(&m));
#define IN_CSV_(field, unit, in_csv, meaning)                                      \
  {                                                                                \
    int col = -1;                                                                  \
    for (int c = 0; c < ncol; c++)                                                 \
      if (strcmp(names[c], #field) == 0) col = c;                                  \
    ck_assert_msg((col >= 0) == (in_csv), "%s: in the CSV %d, table says %d", #field, col >= 0, in_csv); \
    if (col >= 0) ck_assert(v[col] == d.field);                                    \
  }
  WMR_OBSERVABLES(IN_CSV_)
#undef IN_CSV_

  /* the LCM state: pe and energy as they are (version 2 carries energy, not ke + pe) */
  wmr_state_msg_buf buf;
  wmr_state_t s;
  wmr_state_to_msg(&m, &d, 1, WMR_OK, &buf, &s);
  ck_assert(s.potential_energy == d.pe && s.kinetic_energy == d.ke && s.energy == d.energy);
  static wmr_data back;
  char why[160];
  ck_assert_msg(wmr_state_from_msg(&m, &s, &back, why, sizeof why) == 0, "%s", why);
  ck_assert(back.pe == d.pe && back.energy == d.energy);
  ck_assert(fabs(back.energy - (back.ke + back.pe)) >= 0.5 * springs);

  /* the wheel has no springs: its energy is ke + pe */
  static wmr_model w;
  static wmr_data wd;
  ck_assert_int_eq(wmr_model_wheel(&w, &t, NULL), WMR_OK);
  double wq[WMR_MAX_NQ] = {0}, wqd[WMR_MAX_NQ] = {0};
  wq[1] = 1.5;
  wqd[2] = 2.0;
  ck_assert_int_eq(wmr_data_reset(&w, &wd, wq, wqd), WMR_OK);
  ck_assert(wd.energy == wd.ke + wd.pe);
}
END_TEST

/* s as version 1 of wmr.state_t would have carried it (lcmtypes/old/wmr_state_v1_t.lcm) */
static int encode_v1(const wmr_state_t *s, uint8_t *enc, int cap) {
  wmr_state_v1_t o = {.utime = s->utime, .t = s->t, .step = s->step, .cmd_seq = s->cmd_seq, .status = s->status,
                      .status_name = s->status_name, .nu = s->nu, .tau = s->tau, .nq = s->nq, .q = s->q, .qd = s->qd,
                      .ncontact = s->ncontact, .contact = s->contact, .residual_holonomic = s->residual_holonomic,
                      .residual_velocity = s->residual_velocity, .kinetic_energy = s->kinetic_energy,
                      .potential_energy = s->potential_energy, .work = s->work};
  memcpy(o.platform_xyz, s->platform_xyz, sizeof o.platform_xyz);
  memcpy(o.platform_abg, s->platform_abg, sizeof o.platform_abg);
  return wmr_state_v1_t_encode(enc, 0, cap, &o);
}

/* Every version in the table reads into the same plant state (energy NaN where the version did
   not carry it), with its walk's length lcm-gen's own: a byte less or more is refused. */
START_TEST(state_versions_all_read) {
  static wmr_terrain t;
  static wmr_model m;
  static wmr_data d, back;
  robot_state(&t, &m, &d);
  wmr_state_msg_buf buf;
  wmr_state_t s;
  wmr_state_to_msg(&m, &d, 17, WMR_OK, &buf, &s);
  uint8_t enc[2][4096];
  int n[2];
  n[0] = encode_v1(&s, enc[0], (int)sizeof enc[0] - 1);
  n[1] = wmr_state_t_encode(enc[1], 0, (int)sizeof enc[1] - 1, &s);
  ck_assert_int_eq(n[1] - n[0], 8); /* version 2 adds one double */
  char why[160];
  for (int v = 0; v < 2; v++) {
    wmr_state_msg_meta meta;
    memset(&back, 0, sizeof back);
    ck_assert_msg(wmr_state_msg_read(&m, enc[v], (size_t)n[v], &back, &meta, why, sizeof why) == 0, "v%d: %s", v + 1, why);
    ck_assert_int_eq(meta.version, v + 1);
    ck_assert_int_eq(meta.cmd_seq, 17);
    ck_assert_str_eq(meta.status_name, "ok");
    ck_assert(back.t == d.t && back.step == d.step && back.ke == d.ke && back.pe == d.pe && back.work == d.work);
    ck_assert(same(back.q, d.q, m.nq) && same(back.qd, d.qd, m.nq) && same(back.u, d.u, m.nu));
    ck_assert(v == 0 ? isnan(back.energy) : back.energy == d.energy);
    ck_assert_int_eq(wmr_observe(&m, &back), WMR_OK); /* what version 1 lacks, recomputed */
    ck_assert(back.energy == d.energy);
    enc[v][n[v]] = 0;
    ck_assert(wmr_state_msg_read(&m, enc[v], (size_t)n[v] + 1, &back, &meta, why, sizeof why) != 0);
    ck_assert(wmr_state_msg_read(&m, enc[v], (size_t)n[v] - 1, &back, &meta, why, sizeof why) != 0);
  }
  enc[1][3] ^= 0x40; /* a fingerprint of no version */
  ck_assert(wmr_state_msg_check(enc[1], (size_t)n[1], m.nq, m.nu, m.ncontact, why, sizeof why) < 0);
  ck_assert_str_eq(why, "another type's fingerprint");
}
END_TEST

/* A log the rig recorded before version 2 (tests/fixtures/rig_state_v1.lcmlog: wmr-rig in
   lockstep on rig/scenarios/rig_hills.toml with the demo controller, its WMR_STATE events only)
   still reads: every state whole, as version 1, each step from 0 on (the rig publishes step 0
   again while it waits for the controller's first command), on the terrain's manifold. */
START_TEST(state_log_before_version_2_reads) {
  static wmr_terrain t;
  static wmr_model m;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0.0, 0.0, 0.0), WMR_OK);
  ck_assert_int_eq(wmr_model_robot(&m, &t, NULL), WMR_OK);
  lcm_eventlog_t *log = lcm_eventlog_create("tests/fixtures/rig_state_v1.lcmlog", "r");
  ck_assert_ptr_nonnull(log);
  static wmr_data d;
  wmr_state_msg_meta meta;
  char why[160];
  long long n = 0, last = -1;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != NULL; n++) {
    ck_assert_str_eq(ev->channel, "WMR_STATE");
    const int rc = wmr_state_msg_read(&m, ev->data, (size_t)ev->datalen, &d, &meta, why, sizeof why);
    lcm_eventlog_free_event(ev);
    ck_assert_msg(rc == 0, "event %lld: %s", n, why);
    ck_assert_int_eq(meta.version, 1);
    ck_assert(d.step == last || d.step == last + 1);
    last = d.step;
    ck_assert(fabs(d.t - 0.001 * (double)d.step) < 1e-12);
    ck_assert_int_eq(d.status, WMR_OK);
    ck_assert(isnan(d.energy));
    ck_assert_double_lt(d.residual_holonomic, 1e-9);
    ck_assert_double_lt(d.residual_velocity, 1e-9);
    ck_assert(isfinite(d.ke) && d.ke >= 0.0);
  }
  lcm_eventlog_destroy(log);
  ck_assert_int_eq(last, 119);
}
END_TEST

START_TEST(command_nu_checked_and_counted) {
  const double tau[3] = {0.5, -0.25, 0.125};
  double store[3];
  wmr_command_t c;
  wmr_command_to_msg(3, 7, 42, 1, tau, WMR_COMMAND_T_MODE_TORQUE, store, &c);
  uint8_t enc[256];
  const int n = wmr_command_t_encode(enc, 0, (int)sizeof enc, &c);
  ck_assert_int_gt(n, 0);
  int wrong;
  char why[160];
  ck_assert_msg(wmr_command_msg_check(enc, (size_t)n, 3, &wrong, why, sizeof why) == 0, "%s", why);
  for (int k = 0; k < n; k++) {
    ck_assert(wmr_command_msg_check(enc, (size_t)k, 3, &wrong, why, sizeof why) != 0);
    ck_assert_int_eq(wrong, 0);
  }
  ck_assert(wmr_command_msg_check(enc, (size_t)n, 2, &wrong, why, sizeof why) != 0);
  ck_assert_int_eq(wrong, 1);
  /* through the rig's entry point: a command of two torques to the three-input robot is
     rejected as such, garbage as undecodable; neither reaches the gate's torques */
  wmr_gate g;
  ck_assert_int_eq(wmr_gate_init(&g, 3, 5.0, 0.1), 0);
  long long seq;
  ck_assert_int_eq(wmr_rig_lcm_offer(&g, 0.0, enc, (size_t)n, &seq), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(seq, 1);
  double store2[2];
  wmr_command_to_msg(2, 8, 42, 2, tau, WMR_COMMAND_T_MODE_TORQUE, store2, &c);
  const int n2 = wmr_command_t_encode(enc, 0, (int)sizeof enc, &c);
  ck_assert_int_eq(wmr_rig_lcm_offer(&g, 0.0, enc, (size_t)n2, &seq), WMR_GATE_REJECTED);
  ck_assert_int_eq(seq, -1);
  ck_assert_int_eq(wmr_rig_lcm_offer(&g, 0.0, "\1\2\3", 3, &seq), WMR_GATE_REJECTED);
  const double big[3] = {9, 0, 0};
  wmr_command_to_msg(3, 9, 42, 3, big, WMR_COMMAND_T_MODE_TORQUE, store, &c);
  const int n3 = wmr_command_t_encode(enc, 0, (int)sizeof enc, &c);
  ck_assert_int_eq(wmr_rig_lcm_offer(&g, 0.0, enc, (size_t)n3, &seq), WMR_GATE_REJECTED);
  ck_assert_int_eq(g.rejected, 3);
  ck_assert_int_eq(g.rej[WMR_GATE_R_NU], 1);
  ck_assert_int_eq(g.rej[WMR_GATE_R_DECODE], 1);
  ck_assert_int_eq(g.rej[WMR_GATE_R_TORQUE], 1);
  ck_assert_int_eq(g.accepted, 1);
  ck_assert(same(g.tau, tau, 3));
}
END_TEST

Suite *state_msg_suite(void) {
  Suite *s = suite_create("state_msg");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, state_round_trip_bit_for_bit);
  tcase_add_test(tc, state_check_is_strict);
  tcase_add_test(tc, command_nu_checked_and_counted);
  tcase_add_test(tc, observables_one_meaning);
  tcase_add_test(tc, state_versions_all_read);
  tcase_add_test(tc, state_log_before_version_2_reads);
  suite_add_tcase(s, tc);
  return s;
}
