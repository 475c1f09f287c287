/* fit_read_suite: wmr-fit's log readers (tools/fit/fit_read.c). A small trajectory CSV of the wheel
   (columns in another order than wmr-sim writes them, CRLF, rows two steps apart), malformed
   CSVs with the one-line message naming FILE:LINE and the column, and a small lcm-logger log of
   the robot (a state repeated, another channel, the torques shifted by a step) whole and cut. */
#include <check.h>
#include <lcm/eventlog.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fit_read.h"
#include "wmr.h"
#include "wmr_state_t.h"

static wmr_terrain plane;

/* Writes n bytes to a fresh temp file; returns its path in buf. */
static void write_temp(char buf[64], const char *text, size_t n) {
  strcpy(buf, "/tmp/wmr_fit_XXXXXX");
  int fd = mkstemp(buf);
  ck_assert_int_ge(fd, 0);
  FILE *f = fdopen(fd, "wb");
  ck_assert_ptr_nonnull(f);
  ck_assert_uint_eq(fwrite(text, 1, n, f), n);
  ck_assert_int_eq(fclose(f), 0);
}

/* A problem as wmr-fit's main sets it up before reading: the model on a plane, the channels by
   name (NAME or NAME_dot). */
static void setup(problem *P, int robot, int nch, const char *const *names) {
  memset(P, 0, sizeof *P);
  ck_assert_int_eq(wmr_terrain_plane(&plane, 0, 0, 0), WMR_OK);
  ck_assert_int_eq(robot ? wmr_model_robot(&P->m0, &plane, NULL) : wmr_model_wheel(&P->m0, &plane, NULL), WMR_OK);
  P->nq = P->m0.nq;
  P->nu = P->m0.nu;
  P->nch = nch;
  for (int c = 0; c < nch; c++) {
    P->chidx[c] = -1;
    for (int i = 0; i < 2 * P->nq; i++) {
      char nm[80];
      snprintf(nm, sizeof nm, "%s%s", wmr_coord_name(&P->m0, i % P->nq), i < P->nq ? "" : "_dot");
      if (strcmp(nm, names[c]) == 0) P->chidx[c] = i;
    }
    ck_assert_int_ge(P->chidx[c], 0);
    snprintf(P->chname[c], sizeof P->chname[c], "%s", names[c]);
  }
}

static void release(problem *P) {
  free(P->t), free(P->q), free(P->qd), free(P->u), free(P->obs), free(P->nsteps);
  memset(P, 0, sizeof *P);
}

/* the wheel's coordinates u_w v_w u_g v_g psi and their rates, rates first, t last; the wheel
   has no inputs */
#define WHEEL_HEADER "psi_dot,v_g_dot,u_g_dot,v_w_dot,u_w_dot,psi,v_g,u_g,v_w,u_w,extra,t\r\n"

START_TEST(test_csv_small) {
  static const char *const ch[2] = {"u_g", "v_w_dot"};
  const char *text = WHEEL_HEADER
      "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\r\n"
      "1.5,1.4,1.3,1.2,1.1,15,14,13,12,11,y,0.01\r\n"
      "2.5,2.4,2.3,2.2,2.1,25,24,23,22,21,,0.03\r\n";
  char path[64], err[512] = "";
  write_temp(path, text, strlen(text));
  problem P;
  setup(&P, 0, 2, ch);
  ck_assert_int_eq(P.nq, 5);
  ck_assert_int_eq(P.nu, 0);
  ck_assert_msg(fit_read_csv(&P, path, 0.01, err, sizeof err) == 0, "%s", err);
  ck_assert_int_eq(P.nrows, 3);
  ck_assert_int_eq(P.nsteps[0], 1);
  ck_assert_int_eq(P.nsteps[1], 2);
  for (int k = 0; k < 3; k++) {
    ck_assert(P.t[k] == (k == 0 ? 0 : k == 1 ? 0.01 : 0.03));
    for (int i = 0; i < 5; i++) { /* u_w = 10 k + 1, ..., psi = 10 k + 5; rates 0.1 (i + 1) + k */
      ck_assert(P.q[k * 5 + i] == 10.0 * k + i + 1);
      ck_assert(fabs(P.qd[k * 5 + i] - (k + 0.1 * (i + 1))) < 1e-15);
    }
    ck_assert(P.obs[k * 2 + 0] == P.q[k * 5 + 2]);  /* u_g */
    ck_assert(P.obs[k * 2 + 1] == P.qd[k * 5 + 1]); /* v_w_dot */
  }
  release(&P);
  unlink(path);
}
END_TEST

/* malformed CSVs: the text after the header, the message after "PATH" */
static const struct {
  const char *text, *want;
} bad_csv[] = {
    {"", ": empty file (no header row)"},
    {"t,u_w", ":1: truncated header row (no end of line)"},
    {"t,u_w,t\n", ":1: duplicate column 't' (columns 1 and 3)"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n1,2\n", ":3: 2 fields, the header has 12 (truncated row?)"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5,4,nan,2,1,x,0.01\n",
     ":3: column 'u_g': not a finite number: 'nan'"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5,4,1e999,2,1,x,0.01\n",
     ":3: column 'u_g': not a finite number: '1e999'"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n",
     ":3: column 't': 0 does not increase"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0.015\n",
     ":3: column 't': 0.014999999999999999 s after the previous row is not a whole number of steps of dt = 0.01 s"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0.01", ":3: truncated row (no end of line)"},
    {WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n", ": only one data row (need at least 2)"},
    {WHEEL_HEADER, ": no data rows"},
    {"psi_dot,v_g_dot,u_g_dot,v_w_dot,u_w_dot,psi,v_g,v_w,u_w,t\n", ":1: no column 'u_g' (channel)"},
    {"u_g,v_w_dot,psi_dot\n", ":1: no column 't'"},
};

START_TEST(test_csv_malformed) {
  static const char *const ch[2] = {"u_g", "v_w_dot"};
  char path[64], err[512] = "", want[600];
  write_temp(path, bad_csv[_i].text, strlen(bad_csv[_i].text));
  problem P;
  setup(&P, 0, 2, ch);
  ck_assert_int_eq(fit_read_csv(&P, path, 0.01, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s%s", path, bad_csv[_i].want);
  ck_assert_str_eq(err, want);
  ck_assert_ptr_null(strchr(err, '\n'));
  release(&P);
  unlink(path);
}
END_TEST

/* a partial log (some coordinates and rates not logged): read, the missing ones NAN and flagged,
   for fit.c to take from the scenario */
START_TEST(test_csv_partial) {
  static const char *const ch[1] = {"u_g"};
  const char *text = "u_g,t,psi_dot,u_w\n3,0,0.5,1\n13,0.01,1.5,11\n";
  char path[64], err[512] = "";
  write_temp(path, text, strlen(text));
  problem P;
  setup(&P, 0, 1, ch);
  ck_assert_msg(fit_read_csv(&P, path, 0.01, err, sizeof err) == 0, "%s", err);
  ck_assert_int_eq(P.nrows, 2);
  ck_assert_int_eq(P.nmissing, 7); /* of 10: u_g, u_w, psi_dot logged */
  for (int i = 0; i < 10; i++) ck_assert_int_eq(P.logged[i], i == 0 || i == 2 || i == 9);
  for (int k = 0; k < 2; k++) {
    ck_assert(P.q[k * 5 + 0] == 10.0 * k + 1 && P.q[k * 5 + 2] == 10.0 * k + 3 && P.qd[k * 5 + 4] == k + 0.5);
    ck_assert(isnan(P.q[k * 5 + 1]) && isnan(P.q[k * 5 + 3]) && isnan(P.q[k * 5 + 4]));
    for (int i = 0; i < 4; i++) ck_assert(isnan(P.qd[k * 5 + i]));
  }
  release(&P);
  unlink(path);
}
END_TEST

START_TEST(test_csv_nul_and_missing) {
  static const char *const ch[1] = {"u_g"};
  char path[64], err[512] = "", want[600];
  const char text[] = WHEEL_HEADER "0.5,0.4,0.3,0.2,0.1,5,4,3,2,1,x,0\n0.5,0.4,0.3,0.2,0.1,5\0,4,3,2,1,x,0.01\n";
  write_temp(path, text, sizeof text - 1);
  problem P;
  setup(&P, 0, 1, ch);
  ck_assert_int_eq(fit_read_csv(&P, path, 0.01, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s:3: NUL byte in line (not a text file?)", path);
  ck_assert_str_eq(err, want);
  release(&P);
  unlink(path);
  setup(&P, 0, 1, ch);
  ck_assert_int_eq(fit_read_csv(&P, "/nonexistent/t.csv", 0.01, err, sizeof err), -1);
  ck_assert_str_eq(err, "cannot open '/nonexistent/t.csv': No such file or directory");
  release(&P);
}
END_TEST

START_TEST(test_split_and_parse) {
  char line[] = "a,,b,c";
  char *f[3];
  ck_assert_int_eq(fit_split_csv(line, f, 3), 4); /* all fields counted, 3 kept */
  ck_assert_str_eq(f[0], "a");
  ck_assert_str_eq(f[1], "");
  ck_assert_str_eq(f[2], "b");
  double v = 7;
  ck_assert_int_eq(fit_parse_num("-1.5e-3", &v), 0);
  ck_assert(v == -1.5e-3);
  ck_assert_int_eq(fit_parse_num("", &v), -1);
  ck_assert_int_eq(fit_parse_num("1 ", &v), -1);
  ck_assert_int_eq(fit_parse_num("inf", &v), -1);
  ck_assert_int_eq(fit_parse_num("1e400", &v), -1);
  ck_assert(v == -1.5e-3); /* untouched on refusal */
}
END_TEST

/* an lcm-logger log of n states on WMR_STATE (step 10 + k, t = 0.001 (10 + k), q[i] = k + i / 100,
   tau = (k, 2 k, 3 k)); the first state published twice, and an event on WMR_STATUS */
static long write_lcm(char path[64], int n) {
  strcpy(path, "/tmp/wmr_fit_XXXXXX");
  int fd = mkstemp(path);
  ck_assert_int_ge(fd, 0);
  close(fd);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
  ck_assert_ptr_nonnull(log);
  long first_size = 0;
  for (int k = 0; k < n; k++) {
    wmr_state_t s;
    double q[WMR_GEN_ROBOT_NQ], qd[WMR_GEN_ROBOT_NQ], tau[WMR_GEN_ROBOT_NU];
    wmr_contact_t con[WMR_GEN_ROBOT_NCONTACT];
    memset(&s, 0, sizeof s);
    memset(con, 0, sizeof con);
    s.t = 0.001 * (10 + k);
    s.step = 10 + k;
    s.cmd_seq = -1;
    s.status_name = (char *)"ok";
    s.nq = WMR_GEN_ROBOT_NQ, s.q = q, s.qd = qd;
    s.nu = WMR_GEN_ROBOT_NU, s.tau = tau;
    s.ncontact = WMR_GEN_ROBOT_NCONTACT, s.contact = con;
    for (int i = 0; i < 27; i++) q[i] = k + i / 100.0, qd[i] = -k - i / 100.0;
    for (int i = 0; i < 3; i++) tau[i] = (i + 1) * k;
    unsigned char buf[2048];
    int len = wmr_state_t_encode(buf, 0, (int)sizeof buf, &s);
    ck_assert_int_gt(len, 0);
    lcm_eventlog_event_t ev = {.eventnum = k, .timestamp = k, .channellen = 9, .datalen = len,
                               .channel = (char *)"WMR_STATE", .data = buf};
    ck_assert_int_eq(lcm_eventlog_write_event(log, &ev), 0);
    if (k == 0) {
      first_size = 28 + 9 + len;
      ck_assert_int_eq(lcm_eventlog_write_event(log, &ev), 0);
      ev.channel = (char *)"WMR_STATUS";
      ev.channellen = 10;
      ck_assert_int_eq(lcm_eventlog_write_event(log, &ev), 0);
    }
  }
  lcm_eventlog_destroy(log);
  return first_size;
}

START_TEST(test_lcm_small) {
  static const char *const ch[2] = {"delta_1", "x_c_dot"};
  char path[64], err[512] = "";
  write_lcm(path, 4);
  problem P;
  setup(&P, 1, 2, ch);
  ck_assert_msg(fit_read_lcm(&P, path, "WMR_", 0.001, err, sizeof err) == 0, "%s", err);
  ck_assert_int_eq(P.nrows, 4);
  ck_assert_int_eq(P.lcm_events, 6);
  ck_assert_int_eq(P.lcm_dups, 1);
  ck_assert_int_eq(P.lcm_other, 1);
  ck_assert_int_eq(P.lcm_step0, 10);
  ck_assert_int_eq(P.lcm_event0, 0);
  for (int k = 0; k < 4; k++) {
    ck_assert(P.t[k] == 0.001 * (10 + k));
    ck_assert_int_eq(P.nsteps[k], 1);
    ck_assert(P.q[k * 27 + 5] == k + 0.05);
    /* row k holds the torques of step k -> k + 1: those the state of step k + 1 carries */
    const int kt = k + 1 < 4 ? k + 1 : k;
    ck_assert(P.u[k * 3 + 0] == kt && P.u[k * 3 + 2] == 3 * kt);
    ck_assert(P.obs[k * 2 + 0] == P.q[k * 27 + WMR_ROBOT_DELTA1]);
    ck_assert(P.obs[k * 2 + 1] == P.qd[k * 27 + WMR_ROBOT_XC]);
  }
  release(&P);

  /* the wrong prefix: no state channel, the channels seen listed */
  setup(&P, 1, 2, ch);
  ck_assert_int_eq(fit_read_lcm(&P, path, "FOO_", 0.001, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, ": no state messages on channel 'FOO_STATE' in 6 events (channels: WMR_STATE (5), WMR_STATUS (1)); another --prefix?"));
  release(&P);
  unlink(path);
}
END_TEST

START_TEST(test_lcm_cut) {
  static const char *const ch[1] = {"delta_1"};
  char path[64], err[512] = "", want[700];
  const long first = write_lcm(path, 3);
  /* cut in the middle of the second event (the repeated first state) */
  ck_assert_int_eq(truncate(path, first + first / 2), 0);
  problem P;
  setup(&P, 1, 1, ch);
  ck_assert_int_eq(fit_read_lcm(&P, path, "WMR_", 0.001, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s: truncated LCM log: event 1 at byte %ld is cut short (%ld of %ld bytes)", path, first,
           first / 2, first);
  ck_assert_str_eq(err, want);
  release(&P);
  /* the wheel cannot read the robot's states */
  static const char *const wch[1] = {"u_g"};
  setup(&P, 0, 1, wch);
  ck_assert_int_eq(fit_read_lcm(&P, path, "WMR_", 0.001, err, sizeof err), -1);
  snprintf(want, sizeof want, "%s: wmr.state_t carries the robot's state; the scenario is not the robot", path);
  ck_assert_str_eq(err, want);
  release(&P);
  unlink(path);
}
END_TEST

Suite *fit_read_suite(void) {
  Suite *s = suite_create("fit_read");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_csv_small);
  tcase_add_loop_test(tc, test_csv_malformed, 0, (int)(sizeof bad_csv / sizeof bad_csv[0]));
  tcase_add_test(tc, test_csv_nul_and_missing);
  tcase_add_test(tc, test_csv_partial);
  tcase_add_test(tc, test_split_and_parse);
  tcase_add_test(tc, test_lcm_small);
  tcase_add_test(tc, test_lcm_cut);
  suite_add_tcase(s, tc);
  return s;
}
