/* The candump -L log lines of CAN frames (can_log.c): format, parse, round trip, refusals. Part of odrive_can_suite (test_odrive_can.c). */
#include "test_odrive_can.h"

/* ------------------------------------------------------------------ candump -L log lines */

static void log_roundtrip(const struct can_frame *f, long long sec, long usec, const char *iface,
                          const char *want) {
  char line[128];
  int n = wmr_can_log_format(line, sizeof line, sec, usec, iface, f);
  ck_assert_int_eq(n, (int)strlen(want));
  ck_assert_str_eq(line, want);
  long long s2 = -1;
  long u2 = -1;
  char ifc[16];
  struct can_frame g;
  memset(&g, 0x77, sizeof g);
  ck_assert_msg(wmr_can_log_parse(line, &s2, &u2, ifc, sizeof ifc, &g) == 0, "'%s' did not parse",
                line);
  ck_assert_int_eq(s2, sec);
  ck_assert_int_eq(u2, usec);
  ck_assert_str_eq(ifc, iface);
  ck_assert_uint_eq(g.can_id, f->can_id);
  ck_assert_uint_eq(g.len, f->len);
  if (!(f->can_id & CAN_RTR_FLAG)) ck_assert_mem_eq(g.data, f->data, f->len);
  char nl[130];
  snprintf(nl, sizeof nl, "%s\n", line);
  ck_assert_int_eq(wmr_can_log_parse(nl, &s2, &u2, ifc, sizeof ifc, &g), 0);
  ck_assert_uint_eq(g.can_id, f->can_id);
  /* format is exact about the buffer: n + 1 fits, n does not */
  ck_assert_int_eq(wmr_can_log_format(line, (size_t)n + 1, sec, usec, iface, f), n);
  ck_assert_int_eq(wmr_can_log_format(line, (size_t)n, sec, usec, iface, f), -1);
  ck_assert_str_eq(line, "");
}

START_TEST(log_format_parse_roundtrip) {
  struct can_frame f;
  wmr_odrv_cmd_torque(0, 1.0f, 4, &f);
  log_roundtrip(&f, 1700000000, 123456, "vcan0", "(1700000000.123456) vcan0 00E#0000803F");
  wmr_odrv_cmd_torque(7, -2.5f, 8, &f);
  log_roundtrip(&f, 1, 0, "can0", "(0000000001.000000) can0 0EE#000020C000000000");
  wmr_odrv_encoder_request(1, &f);
  log_roundtrip(&f, 0, 999999, "vcan0", "(0000000000.999999) vcan0 029#R");
  f.len = 8;
  log_roundtrip(&f, 0, 1, "vcan0", "(0000000000.000001) vcan0 029#R8");
  wmr_odrv_cmd_sync(&f);
  log_roundtrip(&f, 12345678901LL, 42, "vcan0", "(12345678901.000042) vcan0 080#");
  wmr_odrv_cmd_estop(63, &f);
  log_roundtrip(&f, 5, 5, "a", "(0000000005.000005) a 7E2#");
  wmr_odrv_cmd_clear_errors(2, &f);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 058#00");
  ck_assert_int_eq(wmr_odrv_heartbeat(&g_bus, 2, &f), 0);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 7E1#0000000001000100");
  wmr_odrv_cmd_input_vel(1, 1.0f, 0.0f, &f);
  log_roundtrip(&f, 5, 5, "vcan0", "(0000000005.000005) vcan0 02D#0000803F00000000");
  f = mk(CAN_EFF_FLAG | 0x1ABCDEF0, 3, (const uint8_t[]){0xDE, 0xAD, 0x01});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 1ABCDEF0#DEAD01");
  f = mk(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x00000123, 2, NULL);
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 00000123#R2");
  f = mk(CAN_ERR_FLAG | 0x004, 8, (const uint8_t[]){0, 4, 0, 0, 0, 0, 0, 0});
  log_roundtrip(&f, 7, 7, "vcan0", "(0000000007.000007) vcan0 20000004#0004000000000000");
  f = mk(0x7FF, 0, NULL);
  log_roundtrip(&f, 7, 7, "fifteen_chars15", "(0000000007.000007) fifteen_chars15 7FF#");
  const uint8_t d[8] = {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF};
  const char *want[9] = {"", "01", "0123", "012345", "01234567", "0123456789",
                         "0123456789AB", "0123456789ABCD", "0123456789ABCDEF"};
  for (int len = 0; len <= 8; len++) {
    f = mk(0x123, len, d);
    char w[64];
    snprintf(w, sizeof w, "(1700000000.000000) vcan0 123#%s", want[len]);
    log_roundtrip(&f, 1700000000, 0, "vcan0", w);
  }
}
END_TEST

START_TEST(log_parse_variants_and_malformed) {
  long long s;
  long u;
  char ifc[16];
  struct can_frame f;
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 00e#0000803f\r\n", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x00E);
  ck_assert_uint_eq(f.data[3], 0x3F);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 123#01.23.45", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.len, 3);
  ck_assert_uint_eq(f.data[2], 0x45);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#r", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x029 | CAN_RTR_FLAG);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R0", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.len, 0);
  ck_assert_int_eq(s, 1);
  ck_assert_int_eq(u, 1);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 7FF#", &s, &u, ifc, 16, &f), 0);
  ck_assert_uint_eq(f.can_id, 0x7FF);

  const char *bad[] = {
      "",
      "\n",
      "vcan0 00E#0000803F",
      "(1700000000.123456)vcan0 00E#0000803F",
      "(1700000000.123456) vcan0  00E#0000803F",
      "(1700000000.12345) vcan0 00E#0000803F",
      "(1700000000.1234567) vcan0 00E#0000803F",
      "(1700000000) vcan0 00E#0000803F",
      "(.123456) vcan0 00E#0000803F",
      "(-1.123456) vcan0 00E#0000803F",
      "(1234567890123456789.000000) vcan0 00E#",
      "(1700000000.123456 vcan0 00E#0000803F",
      "(1700000000.123456) 00E#0000803F",
      "(1700000000.123456) sixteen_chars_16 00E#00",
      "(1700000000.123456) vcan0 00E0000803F",
      "(1700000000.123456) vcan0 0E#0000803F",
      "(1700000000.123456) vcan0 000E#0000803F",
      "(1700000000.123456) vcan0 800#00",
      "(1700000000.123456) vcan0 FFF#R",
      "(1700000000.123456) vcan0 00000000E#00",
      "(1700000000.123456) vcan0 80000001#00",
      "(1700000000.123456) vcan0 40000001#00",
      "(1700000000.123456) vcan0 G0E#0000803F",
      "(1700000000.123456) vcan0 00E#0000803",
      "(1700000000.123456) vcan0 00E#0000803G",
      "(1700000000.123456) vcan0 00E#000102030405060708",
      "(1700000000.123456) vcan0 00E##10000803F",
      "(1700000000.123456) vcan0 00E#00.",
      "(1700000000.123456) vcan0 00E#.00",
      "(1700000000.123456) vcan0 00E#00..01",
      "(1700000000.123456) vcan0 029#R9",
      "(1700000000.123456) vcan0 029#R88",
      "(1700000000.123456) vcan0 20000004#R",
      "(1700000000.123456) vcan0 00E#0000803F T",
      "(1700000000.123456) vcan0 00E#0000803F ",
      "(1700000000.123456) vcan0 00E#0000803F\n\n",
      "(1700000000.123456) vcan0 123#0102030405060708_9",
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    ck_assert_msg(wmr_can_log_parse(bad[i], &s, &u, ifc, 16, &f) == -1, "accepted '%s'", bad[i]);
  }
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R", &s, &u, ifc, 6, &f), 0);
  ck_assert_int_eq(wmr_can_log_parse("(1.000001) vcan0 029#R", &s, &u, ifc, 5, &f), -1);
}
END_TEST

START_TEST(log_format_rejects) {
  char buf[128];
  struct can_frame f;
  wmr_odrv_cmd_torque(0, 1.0f, 4, &f);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, -1, 0, "vcan0", &f), -1);
  ck_assert_str_eq(buf, "");
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, -1, "vcan0", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 1000000, "vcan0", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "v can", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "sixteen_chars_16", &f), -1);
  ck_assert_int_eq(wmr_can_log_format(buf, 0, 0, 0, "vcan0", &f), -1);
  f.len = 9;
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(0x800, 0, NULL);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(CAN_ERR_FLAG | CAN_RTR_FLAG | 1, 8, NULL);
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), -1);
  f = mk(0x123, 1, (const uint8_t[]){0xAB});
  ck_assert_int_eq(wmr_can_log_format(buf, sizeof buf, 0, 0, "vcan0", &f), 32);
  ck_assert_str_eq(buf, "(0000000000.000000) vcan0 123#AB");
}
END_TEST

TCase *odrive_can_log_tcase(void) {
  TCase *tc = tcase_create("log");
  tcase_add_checked_fixture(tc, reset_clock, NULL);
  tcase_add_test(tc, log_format_parse_roundtrip);
  tcase_add_test(tc, log_parse_variants_and_malformed);
  tcase_add_test(tc, log_format_rejects);
  return tc;
}
