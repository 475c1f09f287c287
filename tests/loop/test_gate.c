/* Check suite for the rig's command gate (rig/loop/gate.c), its real-time statistics (rig/loop/latency.c)
   and the commands file the offline runner replays (rig/runtime/trajlog.c). */
#include <check.h>
#include <errno.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gate.h"
#include "latency.h"
#include "trajlog.h"

static const double kT[3] = {0.5, -1.0, 0.25};
#define S1 7 /* the controller session of the tests that have one */

static void out(wmr_gate *g, double now, double *tau) { wmr_gate_output(g, now, tau); }

START_TEST(gate_init_rejects_bad_settings) {
  wmr_gate g;
  ck_assert_int_eq(wmr_gate_init(&g, 3, 5.0, 0.1), 0);
  ck_assert_int_eq(wmr_gate_init(&g, 0, 5.0, 0.1), -1);
  ck_assert_int_eq(wmr_gate_init(&g, 4, 5.0, 0.1), -1);
  ck_assert_int_eq(wmr_gate_init(&g, 3, 0.0, 0.1), -1);
  ck_assert_int_eq(wmr_gate_init(&g, 3, NAN, 0.1), -1);
  ck_assert_int_eq(wmr_gate_init(&g, 3, 5.0, INFINITY), -1);
  ck_assert_int_eq(wmr_gate_init(&g, 3, 5.0, -1.0), -1);
}
END_TEST

START_TEST(gate_waits_then_applies) {
  wmr_gate g;
  double tau[3];
  wmr_gate_init(&g, 3, 5.0, 0.1);
  out(&g, 0.0, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_WAITING);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  ck_assert_int_eq(wmr_gate_command(&g, 0.01, S1, 0, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  out(&g, 0.02, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == kT[i]); /* bit for bit */
  ck_assert_int_eq(g.trips, 0);
}
END_TEST

START_TEST(gate_rejects_nonfinite_and_out_of_range) {
  wmr_gate g;
  double tau[3];
  wmr_gate_init(&g, 3, 5.0, 0.1);
  wmr_gate_command(&g, 0.0, S1, 0, kT, WMR_GATE_MODE_TORQUE);
  const double bad[][3] = {{NAN, 0, 0}, {0, INFINITY, 0}, {0, 0, -INFINITY}, {5.0000001, 0, 0}, {0, -6, 0}};
  for (int k = 0; k < 5; k++)
    ck_assert_int_eq(wmr_gate_command(&g, 0.01, S1, 1 + k, bad[k], WMR_GATE_MODE_TORQUE), WMR_GATE_REJECTED);
  ck_assert_int_eq(wmr_gate_command(&g, 0.01, S1, 9, kT, 7), WMR_GATE_REJECTED); /* unknown mode */
  ck_assert_int_eq(g.rejected, 6);
  ck_assert_int_eq(g.accepted, 1);
  /* the limit itself is allowed; the last valid torques are still what is applied */
  out(&g, 0.02, tau);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == kT[i] && isfinite(tau[i]));
  const double edge[3] = {5.0, -5.0, 0.0};
  ck_assert_int_eq(wmr_gate_command(&g, 0.03, S1, 10, edge, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
}
END_TEST

START_TEST(gate_drops_late_commands) {
  wmr_gate g;
  double tau[3];
  wmr_gate_init(&g, 3, 5.0, 0.1);
  ck_assert_int_eq(wmr_gate_command(&g, 0.0, S1, 5, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  const double other[3] = {1, 1, 1};
  ck_assert_int_eq(wmr_gate_command(&g, 0.01, S1, 5, other, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE); /* duplicate */
  ck_assert_int_eq(wmr_gate_command(&g, 0.01, S1, 3, other, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE); /* out of order */
  ck_assert_int_eq(g.late, 2);
  out(&g, 0.02, tau);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == kT[i]);
  ck_assert_int_eq(wmr_gate_command(&g, 0.03, S1, 6, other, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
}
END_TEST

START_TEST(gate_watchdog_trips_once_and_recovers) {
  wmr_gate g;
  double tau[3];
  wmr_gate_init(&g, 3, 5.0, 0.1);
  wmr_gate_command(&g, 1.0, S1, 0, kT, WMR_GATE_MODE_TORQUE);
  out(&g, 1.09, tau); /* within the watchdog time: still ok */
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  for (double t = 1.11; t < 2.0; t += 0.01) {
    out(&g, t, tau);
    ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
    for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  }
  ck_assert_int_eq(g.trips, 1); /* one episode, one trip */
  /* an invalid command does not recover */
  const double nan3[3] = {NAN, NAN, NAN};
  wmr_gate_command(&g, 2.0, S1, 1, nan3, WMR_GATE_MODE_TORQUE);
  out(&g, 2.0, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
  wmr_gate_command(&g, 2.0, S1, 2, kT, WMR_GATE_MODE_TORQUE);
  out(&g, 2.01, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  ck_assert(tau[1] == kT[1]);
  out(&g, 3.0, tau);
  ck_assert_int_eq(g.trips, 2);
}
END_TEST

/* The watchdog guards torque: after an accepted IDLE (a controller's clean end) or ESTOP the
   torques are zero already and silence is no trip; the next TORQUE command re-arms it. */
START_TEST(gate_watchdog_disarmed_after_idle) {
  wmr_gate g;
  double tau[3];
  const double zero[3] = {0, 0, 0};
  wmr_gate_init(&g, 3, 5.0, 0.1);
  for (int k = 0; k < 10; k++) wmr_gate_command(&g, 0.01 * k, S1, k, kT, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(wmr_gate_command(&g, 0.1, S1, 10, zero, WMR_GATE_MODE_IDLE), WMR_GATE_ACCEPTED);
  for (double t = 0.1; t < 5.0; t += 0.01) { /* the controller is gone: 4.9 s of silence */
    out(&g, t, tau);
    ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
    for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  }
  ck_assert_int_eq(g.trips, 0);
  /* TORQUE after IDLE: applied and the watchdog re-armed, so silence trips again */
  ck_assert_int_eq(wmr_gate_command(&g, 5.0, S1, 11, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  out(&g, 5.05, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == kT[i]);
  out(&g, 5.11, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  ck_assert_int_eq(g.trips, 1);
  /* IDLE while tripped: the trip stays counted, the watchdog is disarmed, no second trip */
  ck_assert_int_eq(wmr_gate_command(&g, 5.2, S1, 12, zero, WMR_GATE_MODE_IDLE), WMR_GATE_ACCEPTED);
  out(&g, 5.21, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  out(&g, 9.0, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  ck_assert_int_eq(g.trips, 1);
}
END_TEST

/* Only an accepted IDLE disarms: a rejected or late one changes nothing, so the silence after it
   still trips. ESTOP disarms as IDLE does (its latch keeps the torques zero). */
START_TEST(gate_watchdog_only_an_accepted_idle_disarms) {
  wmr_gate g;
  double tau[3];
  const double nan3[3] = {NAN, 0, 0}, zero[3] = {0, 0, 0};
  wmr_gate_init(&g, 3, 5.0, 0.1);
  wmr_gate_command(&g, 0.0, S1, 5, kT, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(wmr_gate_command(&g, 0.05, S1, 6, nan3, WMR_GATE_MODE_IDLE), WMR_GATE_REJECTED);
  ck_assert_int_eq(wmr_gate_command(&g, 0.05, S1, 5, zero, WMR_GATE_MODE_IDLE), WMR_GATE_LATE);
  out(&g, 0.11, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
  ck_assert_int_eq(g.trips, 1);
  /* ESTOP: no trip in the silence after it, the latch holds through a later TORQUE... */
  wmr_gate_init(&g, 3, 5.0, 0.1);
  wmr_gate_command(&g, 0.0, S1, 0, kT, WMR_GATE_MODE_TORQUE);
  ck_assert_int_eq(wmr_gate_command(&g, 0.05, S1, 1, kT, WMR_GATE_MODE_ESTOP), WMR_GATE_ACCEPTED);
  out(&g, 3.0, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_OK);
  ck_assert_int_eq(g.estop, 1);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  ck_assert_int_eq(g.trips, 0);
  /* ...which re-arms the watchdog all the same */
  wmr_gate_command(&g, 3.0, S1, 2, kT, WMR_GATE_MODE_TORQUE);
  out(&g, 3.05, tau);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  out(&g, 3.2, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
  ck_assert_int_eq(g.trips, 1);
}
END_TEST

START_TEST(gate_estop_latches_until_idle) {
  wmr_gate g;
  double tau[3];
  wmr_gate_init(&g, 3, 5.0, 0.1);
  wmr_gate_command(&g, 0.0, S1, 0, kT, WMR_GATE_MODE_ESTOP);
  ck_assert_int_eq(g.estop, 1);
  wmr_gate_command(&g, 0.01, S1, 1, kT, WMR_GATE_MODE_TORQUE);
  out(&g, 0.02, tau);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0);
  wmr_gate_command(&g, 0.03, S1, 2, kT, WMR_GATE_MODE_IDLE);
  out(&g, 0.04, tau);
  ck_assert_int_eq(g.estop, 0);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == 0.0); /* idle: zero */
  wmr_gate_command(&g, 0.05, S1, 3, kT, WMR_GATE_MODE_TORQUE);
  out(&g, 0.06, tau);
  for (int i = 0; i < 3; i++) ck_assert(tau[i] == kT[i]);
  /* one latch counted, however many ESTOP commands hold it; a second episode is a second */
  ck_assert_int_eq(g.estops, 1);
  wmr_gate_command(&g, 0.07, S1, 4, kT, WMR_GATE_MODE_ESTOP);
  wmr_gate_command(&g, 0.08, S1, 5, kT, WMR_GATE_MODE_ESTOP);
  ck_assert_int_eq(g.estops, 2);
  /* a rejected ESTOP (a torque over the limit) latches nothing */
  wmr_gate_command(&g, 0.09, S1, 6, kT, WMR_GATE_MODE_IDLE);
  const double big[3] = {99.0, 0.0, 0.0};
  ck_assert_int_eq(wmr_gate_command(&g, 0.10, S1, 7, big, WMR_GATE_MODE_ESTOP), WMR_GATE_REJECTED);
  ck_assert_int_eq(g.estops, 2);
  ck_assert_int_eq(g.estop, 0);
  ck_assert_str_eq(wmr_gate_reason_str(WMR_GATE_R_DECODE), "decode");
  ck_assert_str_eq(wmr_gate_reason_str(WMR_GATE_R_NU), "nu");
}
END_TEST

START_TEST(latency_percentiles) {
  wmr_latency l;
  ck_assert_int_eq(wmr_latency_init(&l, 1000, 1000.0), 0);
  /* 1..1000 us in a scrambled order: nearest-rank p50 = 500, p99 = 990, max = 1000 */
  for (int i = 0; i < 1000; i++) wmr_latency_add(&l, (double)((i * 617) % 1000 + 1));
  ck_assert_int_eq(l.overruns, 1); /* 1000 us >= the period */
  ck_assert(l.min == 1.0 && l.max == 1000.0);
  double hp = wmr_latency_hist_percentile(&l, 0.5);
  ck_assert_msg(hp >= 500.0 && hp <= 501.0, "histogram p50 %g", hp);
  double p[4] = {0.0, 0.5, 0.99, 1.0}, v[4];
  wmr_latency_exact(&l, p, 4, v);
  ck_assert(v[0] == 1.0 && v[1] == 500.0 && v[2] == 990.0 && v[3] == 1000.0);
  wmr_latency_free(&l);
  ck_assert_int_eq(wmr_latency_init(&l, 0, 1000.0), -1);
}
END_TEST

START_TEST(latency_ring_keeps_the_last) {
  wmr_latency l;
  ck_assert_int_eq(wmr_latency_init(&l, 10, 1000.0), 0);
  for (int i = 0; i < 25; i++) wmr_latency_add(&l, (double)i);
  double p[2] = {0.0, 1.0}, v[2];
  wmr_latency_exact(&l, p, 2, v);
  ck_assert(v[0] == 15.0 && v[1] == 24.0); /* the buffer holds the last 10 */
  ck_assert(l.min == 0.0);                 /* min/max over all */
  ck_assert_int_eq(l.n, 25);
  wmr_latency_free(&l);
}
END_TEST

static char g_path[64];
static void write_bytes(const char *text, size_t n) {
  strcpy(g_path, "/tmp/wmr_cmds_XXXXXX");
  int fd = mkstemp(g_path);
  ck_assert_int_ge(fd, 0);
  ck_assert_int_eq((int)write(fd, text, n), (int)n);
  close(fd);
}
static void write_text(const char *text) { write_bytes(text, strlen(text)); }

START_TEST(commands_round_trip) {
  strcpy(g_path, "/tmp/wmr_cmds_XXXXXX");
  close(mkstemp(g_path));
  wmr_out o;
  ck_assert_int_eq(wmr_out_open(&o, g_path, 1), 0);
  ck_assert_int_eq(wmr_cmds_header(&o, 3), 0);
  const double u[2][3] = {{0.1, -1.0 / 3.0, 1e-300}, {4.999999999999999, -0.0, 2.5}};
  ck_assert_int_eq(wmr_cmds_row(&o, 0, 3, u[0]), 0);
  ck_assert_int_eq(wmr_cmds_row(&o, 1, 3, u[1]), 0);
  ck_assert_int_eq(wmr_out_close(&o), 0);
  ck_assert_int_eq(wmr_out_data_rows(&o), 2);
  ck_assert_str_eq(o.last, "1");
  double *got = NULL;
  long long n = 0;
  char err[256];
  ck_assert_int_eq(wmr_cmds_read(g_path, 3, &got, &n, err, sizeof err), 0);
  ck_assert_int_eq(n, 2);
  for (int i = 0; i < 6; i++) ck_assert(got[i] == u[i / 3][i % 3]); /* %.17g round-trips */
  free(got);
  unlink(g_path);
}
END_TEST

START_TEST(commands_bad_files) {
  static const struct { const char *text, *want; } cases[] = {
      {"", ":1: expected the header"},
      {"step,tau_1,tau_2,tau_3\n", "no command rows"},
      {"step,tau_1,tau_2,tau_3\n0,1,2,3\n2,1,2,3\n", ":3: field 'step': expected 1"},
      {"step,tau_1,tau_2,tau_3\n0,1,2\n", ":2: field 'tau_3' missing"},
      {"step,tau_1,tau_2,tau_3\n0,1,nan,3\n", ":2: field 'tau_2' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n0,1,2,3,4\n", ":2: trailing characters"},
      /* strict numbers: what %.17g writes, nothing strtod merely tolerates */
      {"step,tau_1,tau_2,tau_3\n0,0x1p1,2,3\n", ":2: field 'tau_1' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n0,1, 2,3\n", ":2: field 'tau_2' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n0,1,2,+3\n", ":2: field 'tau_3' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n0,1,2,3e\n", ":2: field 'tau_3' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n0,.,2,3\n", ":2: field 'tau_1' is not a finite decimal number"},
      {"step,tau_1,tau_2,tau_3\n 0,1,2,3\n", ":2: field 'step': expected 0"},
      {"step,tau_1,tau_2,tau_3\n+0,1,2,3\n", ":2: field 'step': expected 0"},
      /* the whole header, not only its first field */
      {"step,tau_1,tau_2,tau_3,tau_4\n0,1,2,3,4\n", ":1: the header has 4 torque columns (tau_1..tau_4), the scenario's model takes 3"},
      {"step,tau_1\n0,1\n", ":1: the header has 1 torque column (tau_1..tau_1), the scenario's model takes 3"},
      {"step,a,b,c\n0,1,2,3\n", ":1: expected the header 'step,tau_1,tau_2,tau_3'"},
      {"step,tau_1,tau_2,tau_3 \n0,1,2,3\n", ":1: expected the header"},
      /* a last row without its end of line may be cut inside a number */
      {"step,tau_1,tau_2,tau_3\n0,1,2,3\n1,1,2,0.2", ":3: line cut short"},
      {"step,tau_1,tau_2,tau_3\n0,1,2,3\n\n1,1,2,3\n", ":3: empty line"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    write_text(cases[k].text);
    double *got = NULL;
    long long n = 0;
    char err[256] = "";
    ck_assert_int_eq(wmr_cmds_read(g_path, 3, &got, &n, err, sizeof err), -1);
    ck_assert_ptr_null(got);
    ck_assert_msg(strstr(err, cases[k].want) != NULL, "case %zu: '%s' lacks '%s'", k, err, cases[k].want);
    ck_assert_ptr_null(strchr(err, '\n'));
    unlink(g_path);
  }
  char err[256];
  double *got;
  long long n;
  ck_assert_int_eq(wmr_cmds_read("/nonexistent/commands.csv", 3, &got, &n, err, sizeof err), -1);
  ck_assert(strstr(err, "/nonexistent/commands.csv") != NULL);
}
END_TEST

/* The bytes no text editor shows, and lines longer than any fixed buffer. */
START_TEST(commands_nul_bytes_and_long_lines) {
  /* NUL bytes: at the start of a line (once skipped as an empty line) and inside one (once cut it) */
  static const char nul1[] = "step,tau_1,tau_2,tau_3\n0,1,2,3\n\0001,1,2,3\n";
  static const char nul2[] = "step,tau_1,tau_2,tau_3\n0,1,2\0,3\n";
  const struct { const char *b; size_t n; const char *want; } nuls[] = {
      {nul1, sizeof nul1 - 1, ":3: NUL byte in line"}, {nul2, sizeof nul2 - 1, ":2: NUL byte in line"}};
  for (size_t k = 0; k < 2; k++) {
    write_bytes(nuls[k].b, nuls[k].n);
    double *got = NULL;
    long long n = 0;
    char err[256] = "";
    ck_assert_int_eq(wmr_cmds_read(g_path, 3, &got, &n, err, sizeof err), -1);
    ck_assert_msg(strstr(err, nuls[k].want) && strstr(err, g_path), "NUL case %zu: '%s'", k, err);
    unlink(g_path);
  }
  /* a line longer than any fixed buffer: once split into two rows (0 and 1) and both applied */
  {
    static char big[16384];
    int k = snprintf(big, sizeof big, "step,tau_1,tau_2,tau_3\n0,1,2,3.");
    memset(big + k, '0', 5000);
    k += 5000;
    k += snprintf(big + k, sizeof big - (size_t)k, "1,1,2,3\n");
    write_bytes(big, (size_t)k);
    double *got = NULL;
    long long n = 0;
    char err[256] = "";
    ck_assert_int_eq(wmr_cmds_read(g_path, 3, &got, &n, err, sizeof err), -1);
    ck_assert_msg(strstr(err, ":2: trailing characters after tau_3") != NULL, "long line: '%s'", err);
    unlink(g_path);
    /* and a long valid line is one row */
    k = snprintf(big, sizeof big, "step,tau_1,tau_2,tau_3\n0,1,2,3.");
    memset(big + k, '0', 5000);
    k += 5000;
    k += snprintf(big + k, sizeof big - (size_t)k, "1\n1,4,5,6\n");
    write_bytes(big, (size_t)k);
    ck_assert_int_eq(wmr_cmds_read(g_path, 3, &got, &n, err, sizeof err), 0);
    ck_assert_int_eq(n, 2);
    ck_assert(got[2] == 3.0 && got[3] == 4.0);
    free(got);
    unlink(g_path);
  }
}
END_TEST

/* A write that fails part-way (here the file size limit, as a full disk does): the file keeps
   whole rows only, the error and the last kept row are reported, and later rows are dropped. */
START_TEST(out_keeps_whole_rows_on_a_failed_write) {
  strcpy(g_path, "/tmp/wmr_out_XXXXXX");
  close(mkstemp(g_path));
  struct rlimit old;
  ck_assert_int_eq(getrlimit(RLIMIT_FSIZE, &old), 0);
  void (*oldsig)(int) = signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim = old;
  lim.rlim_cur = 10050; /* 100 rows of 100 bytes and half of the next one */
  ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &lim), 0);
  wmr_out o;
  ck_assert_int_eq(wmr_out_open(&o, g_path, 0), 0);
  int failed_at = -1;
  for (int i = 0; i < 1500 && failed_at < 0; i++) {
    wmr_out_printf(&o, "%05d,%093d\n", i, 0);
    if (wmr_out_row(&o) != 0) failed_at = i;
  }
  ck_assert_int_eq(failed_at, 655); /* the first batch of 64 KB is written after row 655 */
  ck_assert_int_eq(wmr_out_row(&o), -1); /* and nothing after it */
  ck_assert_int_eq(wmr_out_close(&o), -1);
  ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, oldsig);
  ck_assert_int_eq(o.err, EFBIG);
  ck_assert_int_eq(o.rows, 100);
  ck_assert_int_eq(o.bytes, 10000);
  ck_assert_str_eq(o.last, "00099");
  struct stat sb;
  ck_assert_int_eq(stat(g_path, &sb), 0);
  ck_assert_int_eq((long long)sb.st_size, 10000);
  unlink(g_path);
  /* whole or nothing */
  ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &lim), 0);
  signal(SIGXFSZ, SIG_IGN);
  static char big[20000];
  memset(big, 'x', sizeof big);
  ck_assert_int_eq(wmr_write_whole(g_path, big, sizeof big), -1);
  ck_assert_int_eq(errno, EFBIG);
  ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, oldsig);
  ck_assert_int_eq(stat(g_path, &sb), 0);
  ck_assert_int_eq((long long)sb.st_size, 0);
  /* a reserved file is overwritten in place and cut to its text */
  ck_assert_int_eq(wmr_reserve(g_path, 4096), 0);
  ck_assert_int_eq(stat(g_path, &sb), 0);
  ck_assert_int_eq((long long)sb.st_size, 4096);
  ck_assert_int_eq(wmr_write_reserved(g_path, "{}\n", 3), 0);
  ck_assert_int_eq(stat(g_path, &sb), 0);
  ck_assert_int_eq((long long)sb.st_size, 3);
  unlink(g_path);
}
END_TEST

/* A restarted controller (a new session, seq from 0 again) is taken at once and counted, live or
   tripped; within a session late and duplicate commands stay late; the old process' late packet
   after the new one started is late too, not a restart back. */
START_TEST(gate_sessions_restart) {
  wmr_gate g;
  double tau[3];
  const double other[3] = {0.1, 0.2, 0.3}, zero3[3] = {0, 0, 0};
  wmr_gate_init(&g, 3, 2.0, 0.1);
  for (int k = 0; k < 100; k++) ck_assert_int_eq(wmr_gate_command(&g, 0.01 * k, 11, k, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(g.restarts, 0); /* the first session is no restart */
  /* the controller dies; 0.5 s later its new process counts from 0 */
  out(&g, 1.5, tau);
  ck_assert_int_eq(g.watchdog, WMR_WATCHDOG_TRIPPED);
  ck_assert_int_eq(wmr_gate_command(&g, 1.5, 22, 0, other, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(g.restarts, 1);
  ck_assert_int_eq(g.session, 22);
  ck_assert_int_eq(g.prev_session, 11);
  out(&g, 1.501, tau);
  ck_assert(tau[0] == 0.1 && tau[2] == 0.3 && g.watchdog == WMR_WATCHDOG_OK); /* recovered at once */
  /* the old process' packet, late: still late (no restart back) */
  ck_assert_int_eq(wmr_gate_command(&g, 1.502, 11, 99, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE); /* a duplicate */
  ck_assert_int_eq(wmr_gate_command(&g, 1.502, 11, 42, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE); /* a stale one */
  ck_assert_int_eq(g.restarts, 1);
  /* within the new session: duplicates and older seqs late, newer accepted */
  ck_assert_int_eq(wmr_gate_command(&g, 1.503, 22, 0, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE);
  ck_assert_int_eq(wmr_gate_command(&g, 1.504, 22, 1, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  /* a restart of a live controller (no silence, a reboot between two commands) is taken too */
  ck_assert_int_eq(wmr_gate_command(&g, 1.505, 33, 0, other, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(g.restarts, 2);
  /* an estop stays latched across a restart: only MODE_IDLE clears it */
  ck_assert_int_eq(wmr_gate_command(&g, 1.506, 33, 1, kT, WMR_GATE_MODE_ESTOP), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(wmr_gate_command(&g, 1.507, 44, 0, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  out(&g, 1.508, tau);
  ck_assert(g.estop && tau[0] == 0.0 && tau[1] == 0.0 && tau[2] == 0.0);
  ck_assert_int_eq(g.restarts, 3);
  ck_assert_int_eq(g.accepted, 100 + 5); /* the first session, then 22:0, 22:1, 33:0, 33:1, 44:0 */
  ck_assert_int_eq(g.late, 3);         /* 11:99, 11:42 and 22:0 */
  /* a stray command of a third sender does not lock the controller out: the controller's next
     command (past its session's last seq) is its session coming back */
  ck_assert_int_eq(wmr_gate_command(&g, 1.509, 44, 1, zero3, WMR_GATE_MODE_IDLE), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(wmr_gate_command(&g, 1.510, 99, 1000000, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  ck_assert_int_eq(wmr_gate_command(&g, 1.511, 44, 1, kT, WMR_GATE_MODE_TORQUE), WMR_GATE_LATE); /* not past 1 */
  ck_assert_int_eq(wmr_gate_command(&g, 1.512, 44, 2, other, WMR_GATE_MODE_TORQUE), WMR_GATE_ACCEPTED);
  out(&g, 1.513, tau);
  ck_assert(tau[0] == 0.1 && g.session == 44 && g.restarts == 5);
}
END_TEST

Suite *gate_suite(void) {
  Suite *s = suite_create("gate");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, gate_init_rejects_bad_settings);
  tcase_add_test(tc, gate_waits_then_applies);
  tcase_add_test(tc, gate_rejects_nonfinite_and_out_of_range);
  tcase_add_test(tc, gate_drops_late_commands);
  tcase_add_test(tc, gate_watchdog_trips_once_and_recovers);
  tcase_add_test(tc, gate_watchdog_disarmed_after_idle);
  tcase_add_test(tc, gate_watchdog_only_an_accepted_idle_disarms);
  tcase_add_test(tc, gate_estop_latches_until_idle);
  tcase_add_test(tc, gate_sessions_restart);
  tcase_add_test(tc, latency_percentiles);
  tcase_add_test(tc, latency_ring_keeps_the_last);
  tcase_add_test(tc, commands_round_trip);
  tcase_add_test(tc, commands_bad_files);
  tcase_add_test(tc, commands_nul_bytes_and_long_lines);
  tcase_add_test(tc, out_keeps_whole_rows_on_a_failed_write);
  suite_add_tcase(s, tc);
  return s;
}
