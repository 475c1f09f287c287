/* Check suite for the rig's own LCM event log (rig/lcm/lcm_log.c): what is put comes back from the
 * file in order and byte for byte, a full ring drops and counts (never blocks), and a log read by
 * LCM's own reader is a valid lcm_eventlog. */
#include <check.h>
#include <lcm/eventlog.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lcm_log.h"

static void fill(uint8_t *b, size_t n, unsigned seed) {
  for (size_t i = 0; i < n; i++) b[i] = (uint8_t)((seed * 2654435761u + i * 40503u) >> 7);
}

/* puts of n messages of sizes 1.. on two channels; reads the file back; returns the number read
   and checks each against what was put, skipping the ones the log counted as dropped */
static long long round_trip(size_t ring, int n, int max_len, long long *dropped) {
  char path[] = "/tmp/wmr_lcmlog_XXXXXX";
  int fd = mkstemp(path);
  ck_assert_int_ge(fd, 0);
  close(fd);
  wmr_lcmlog l;
  char err[256];
  ck_assert_msg(wmr_lcmlog_open(&l, path, ring, err, sizeof err) == 0, "%s", err);
  int a = wmr_lcmlog_channel(&l, "WMR_STATE"), b = wmr_lcmlog_channel(&l, "WMR_COMMAND");
  ck_assert(a == 0 && b == 1 && wmr_lcmlog_channel(&l, "WMR_STATE") == 0);
  static uint8_t buf[70000];
  char *ok = calloc((size_t)n, 1);
  for (int i = 0; i < n; i++) {
    size_t len = 1 + (size_t)(i * 7919) % (size_t)max_len;
    fill(buf, len, (unsigned)i);
    ok[i] = wmr_lcmlog_put(&l, i % 2 ? b : a, buf, len, 1000000 + i) == 0;
  }
  wmr_lcmlog_close(&l);
  *dropped = l.dropped;
  ck_assert_int_eq(l.write_errors, 0);
  long long puts_ok = 0;
  for (int i = 0; i < n; i++) puts_ok += ok[i];
  ck_assert_int_eq(l.written, puts_ok);
  ck_assert_int_eq(l.written + l.dropped, n);
  lcm_eventlog_t *ev = lcm_eventlog_create(path, "r");
  ck_assert_ptr_nonnull(ev);
  long long got = 0;
  int i = 0;
  lcm_eventlog_event_t *e;
  while ((e = lcm_eventlog_read_next_event(ev)) != NULL) {
    while (i < n && !ok[i]) i++; /* the dropped ones are not in the file */
    ck_assert_int_lt(i, n);
    size_t len = 1 + (size_t)(i * 7919) % (size_t)max_len;
    fill(buf, len, (unsigned)i);
    ck_assert_str_eq(e->channel, i % 2 ? "WMR_COMMAND" : "WMR_STATE");
    ck_assert_int_eq(e->timestamp, 1000000 + i);
    ck_assert_int_eq(e->datalen, (int)len);
    ck_assert(memcmp(e->data, buf, len) == 0);
    ck_assert_int_eq(e->eventnum, got);
    lcm_eventlog_free_event(e);
    got++, i++;
  }
  lcm_eventlog_destroy(ev);
  unlink(path);
  free(ok);
  return got;
}

/* a ring that holds the whole run: nothing dropped, whatever the writer's pace */
START_TEST(lossless_when_the_ring_holds_it) {
  long long dropped = -1;
  ck_assert_int_eq(round_trip((size_t)16 << 20, 5000, 3000, &dropped), 5000); /* < 8 MB in all */
  ck_assert_int_eq(dropped, 0);
}
END_TEST

/* a small ring under a producer flat out: it wraps many times; what it could not hold is dropped
   and counted, what it wrote is whole and in order */
START_TEST(small_ring_wraps_and_counts) {
  long long dropped = -1;
  long long got = round_trip(65536, 20000, 2500, &dropped);
  ck_assert_int_eq(got + dropped, 20000);
  ck_assert_int_gt(got, 65536 / 2600); /* at least a ring's worth */
}
END_TEST

/* a message larger than half the ring, an unknown channel, a closed log: refused, never written */
START_TEST(refusals) {
  char path[] = "/tmp/wmr_lcmlog_XXXXXX";
  int fd = mkstemp(path);
  close(fd);
  wmr_lcmlog l;
  char err[256];
  ck_assert_int_eq(wmr_lcmlog_open(&l, path, 65536, err, sizeof err), 0);
  int c = wmr_lcmlog_channel(&l, "X");
  static uint8_t big[40000];
  ck_assert_int_eq(wmr_lcmlog_put(&l, c, big, sizeof big, 0), -1);
  ck_assert_int_eq(wmr_lcmlog_put(&l, 3, big, 10, 0), -1);
  char name[200];
  memset(name, 'a', sizeof name - 1);
  name[sizeof name - 1] = 0;
  ck_assert_int_eq(wmr_lcmlog_channel(&l, name), -1);
  wmr_lcmlog_close(&l);
  ck_assert_int_eq(wmr_lcmlog_put(&l, c, big, 10, 0), -1);
  wmr_lcmlog_close(&l); /* twice: harmless */
  ck_assert_int_eq(l.written, 0);
  unlink(path);
  ck_assert_int_eq(wmr_lcmlog_open(&l, "/nonexistent/dir/x.lcmlog", 65536, err, sizeof err), -1);
  ck_assert_str_eq(err, "--lcm-log /nonexistent/dir/x.lcmlog: No such file or directory");
}
END_TEST

Suite *lcm_log_suite(void) {
  Suite *s = suite_create("lcm_log");
  TCase *tc = tcase_create("log");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, lossless_when_the_ring_holds_it);
  tcase_add_test(tc, small_ring_wraps_and_counts);
  tcase_add_test(tc, refusals);
  suite_add_tcase(s, tc);
  return s;
}
