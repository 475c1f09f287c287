/* Check suite for --odrive-config (rig/odrive/odrive_config.c): the shipped files load to what they say,
 * both backup-config layouts give the same configuration, and every kind of bad input is one
 * line naming the file, the line and the key. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "odrive_config.h"

static wmr_odrv_config stock(int protocol) {
  wmr_odrv_config c;
  wmr_odrv_config_stock(&c, protocol);
  return c;
}

/* the shipped files: the stock configuration with this plant's gains, nothing else changed */
START_TEST(shipped_files_load) {
  const char *files[2] = {"rig/odrive/plant_tuned.json", "rig/odrive/plant_tuned-0.5.json"};
  const int proto[2] = {WMR_ODRV_PROTO_06, WMR_ODRV_PROTO_05};
  for (int i = 0; i < 2; i++) {
    wmr_odrv_config c = stock(proto[i]), s = stock(proto[i]);
    char err[512] = "";
    int ign = -1;
    ck_assert_msg(wmr_odrv_config_load(files[i], &c, &ign, err, sizeof err) == 0, "%s", err);
    ck_assert_int_eq(ign, 0);
    for (int k = 0; k < WMR_ODRV_NAXES; k++) {
      wmr_odrv_axis_config *a = &c.axis[k];
      ck_assert(a->pos_gain == 10.0f && a->vel_gain == 80.0f && a->vel_integrator_gain == 800.0f);
      ck_assert(a->vel_limit == 10.0f && a->vel_ramp_rate == 0.5f && a->torque_ramp_rate == 10.0f);
      /* the rest is the firmware's */
      a->pos_gain = s.axis[k].pos_gain, a->vel_gain = s.axis[k].vel_gain;
      a->vel_integrator_gain = s.axis[k].vel_integrator_gain, a->vel_limit = s.axis[k].vel_limit;
      a->vel_ramp_rate = s.axis[k].vel_ramp_rate, a->torque_ramp_rate = s.axis[k].torque_ramp_rate;
      ck_assert(memcmp(a, &s.axis[k], sizeof *a) == 0);
      ck_assert_uint_eq(a->control_mode, WMR_ODRV_CONTROL_POSITION);
      ck_assert_int_eq(a->enable_watchdog, 0);
    }
    wmr_odrv_bus b;
    ck_assert_int_eq(wmr_odrv_bus_init(&b, &c, 0.0), 0);
  }
}
END_TEST

/* 0.6's flat layout and 0.5's nested one are the same keys */
START_TEST(flat_and_nested_agree) {
  const char *flat = "{\n  \"axis1.controller.config.vel_gain\": 2.5,\n  \"axis1.config.can.node_id\": 9,\n"
                     "  \"axis1.config.enable_watchdog\": true,\n  \"axis1.config.watchdog_timeout\": 0.25,\n"
                     "  \"axis1.controller.config.vel_integrator_limit\": Infinity,\n"
                     "  \"axis1.config.can.heartbeat_rate_ms\": 50\n}\n";
  const char *nested = "{\"axis1\": {\"controller\": {\"config\": {\"vel_gain\": 2.5, \"vel_integrator_limit\": Infinity}},"
                       " \"config\": {\"can\": {\"node_id\": 9, \"heartbeat_rate_ms\": 50}, \"enable_watchdog\": true,"
                       " \"watchdog_timeout\": 0.25}}}";
  wmr_odrv_config a = stock(WMR_ODRV_PROTO_05), b = stock(WMR_ODRV_PROTO_05);
  char err[512] = "";
  ck_assert_msg(wmr_odrv_config_parse(flat, "flat.json", &a, NULL, err, sizeof err) == 0, "%s", err);
  ck_assert_msg(wmr_odrv_config_parse(nested, "nested.json", &b, NULL, err, sizeof err) == 0, "%s", err);
  ck_assert(memcmp(&a, &b, sizeof a) == 0);
  ck_assert(a.axis[1].vel_gain == 2.5f && a.axis[1].node_id == 9 && a.axis[1].enable_watchdog == 1);
  ck_assert(a.axis[1].watchdog_timeout == 0.25f && isinf(a.axis[1].vel_integrator_limit));
  ck_assert_uint_eq(a.axis[1].msg_rate_ms[WMR_ODRV_MSG_HEARTBEAT], 50);
  ck_assert(a.axis[0].vel_gain == 1.0f / 6.0f); /* untouched axes stay stock */
}
END_TEST

/* keys of the firmware the plant does not use are read and ignored; board-level keys too */
START_TEST(firmware_keys_ignored) {
  const char *t = "{\"config.brake_resistance\": 2.0, \"axis0.encoder.config.cpr\": 8192,"
                  " \"axis0.motor.config.pole_pairs\": 7, \"axis0.config.load_encoder\": \"axis0.encoder\","
                  " \"axis0.controller.config.anticogging.cogging_map\": [0.0, 0.1],"
                  " \"axis0.config.startup_closed_loop_control\": false, \"axis0.motor.config.current_lim\": 7.5}";
  wmr_odrv_config c = stock(WMR_ODRV_PROTO_05);
  char err[512] = "";
  int ign = 0;
  ck_assert_msg(wmr_odrv_config_parse(t, "x.json", &c, &ign, err, sizeof err) == 0, "%s", err);
  ck_assert_int_eq(ign, 6); /* brake, cpr, pole_pairs, load_encoder, the map (one key), startup flag */
  ck_assert(c.axis[0].current_lim == 7.5f);
}
END_TEST

static void bad(int protocol, const char *text, const char *want) {
  wmr_odrv_config c = stock(protocol), keep = c;
  char err[512] = "";
  ck_assert_int_eq(wmr_odrv_config_parse(text, "cfg.json", &c, NULL, err, sizeof err), -1);
  ck_assert_msg(strcmp(err, want) == 0, "got \"%s\", want \"%s\"", err, want);
  ck_assert(strchr(err, '\n') == NULL);
  ck_assert(memcmp(&c, &keep, sizeof c) == 0); /* unchanged */
}

START_TEST(bad_input_one_line) {
  bad(WMR_ODRV_PROTO_06, "{\n\"axis0.controller.config.vel_gian\": 1\n}",
      "cfg.json:2: unknown key 'axis0.controller.config.vel_gian' (not a firmware key of this protocol version; docs/can.md lists the emulated ones)");
  /* the other version's spelling is unknown */
  bad(WMR_ODRV_PROTO_06, "{\"axis0.config.can.heartbeat_rate_ms\": 5}",
      "cfg.json:1: unknown key 'axis0.config.can.heartbeat_rate_ms' (not a firmware key of this protocol version; docs/can.md lists the emulated ones)");
  bad(WMR_ODRV_PROTO_06, "{\"axis2.controller.config.vel_limit\": 0}",
      "cfg.json:1: axis2.controller.config.vel_limit: 0 is out of range");
  /* the planner divides by its limits: 0 refused in the file as on the bus */
  bad(WMR_ODRV_PROTO_06, "{\"axis1.trap_traj.config.accel_limit\": 0}",
      "cfg.json:1: axis1.trap_traj.config.accel_limit: 0 is out of range");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.controller.config.input_mode\": 256}", /* a uint8 endpoint */
      "cfg.json:1: axis0.controller.config.input_mode: 256 is out of range");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.controller.config.pos_gain\": -1}",
      "cfg.json:1: axis0.controller.config.pos_gain: -1 is out of range");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.controller.config.control_mode\": 0}",
      "cfg.json:1: axis0.controller.config.control_mode: 0 is unsupported mode");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.controller.config.vel_gain\": NaN}",
      "cfg.json:1: axis0.controller.config.vel_gain: nan is non-finite");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.controller.config.vel_gain\": \"fast\"}",
      "cfg.json:1: axis0.controller.config.vel_gain: a string where a number is wanted");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.config.startup_closed_loop_control\": true}",
      "cfg.json:1: axis0.config.startup_closed_loop_control = 1: only the firmware's default 0 is emulated");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.config.can.node_id\": 1}", "cfg.json:1: axis1.config.can.node_id 1 is also axis0's");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.config.can.node_id\": 64}", "cfg.json:1: axis0.config.can.node_id: 64 is out of range");
  bad(WMR_ODRV_PROTO_06, "{\"axis0.config.enable_watchdog\": 2}", "cfg.json:1: axis0.config.enable_watchdog: 2 is out of range");
  bad(WMR_ODRV_PROTO_06, "[1, 2]", "cfg.json:1: the file must be one JSON object (odrivetool backup-config)");
  bad(WMR_ODRV_PROTO_06, "{\"a\": 1,\n\n \"b\" 2}", "cfg.json:3: expected ':' after \"b\"");
  bad(WMR_ODRV_PROTO_06, "{\"a\": 1} x", "cfg.json:1: text after the JSON object");
  bad(WMR_ODRV_PROTO_06, "{\"a\": tru}", "cfg.json:1: expected a value at 'a'");
  bad(WMR_ODRV_PROTO_05, "{\"axis0\": {\"controller\": {\"config\": {\"input_mode\": 4}}}}",
      "cfg.json:1: axis0.controller.config.input_mode: 4 is unsupported mode");
  char err[512];
  wmr_odrv_config c = stock(WMR_ODRV_PROTO_06);
  ck_assert_int_eq(wmr_odrv_config_load("rig/odrive/none.json", &c, NULL, err, sizeof err), -1);
  ck_assert_str_eq(err, "rig/odrive/none.json: No such file or directory");
}
END_TEST

Suite *odrive_config_suite(void) {
  Suite *s = suite_create("odrive_config");
  TCase *tc = tcase_create("config");
  tcase_add_test(tc, shipped_files_load);
  tcase_add_test(tc, flat_and_nested_agree);
  tcase_add_test(tc, firmware_keys_ignored);
  tcase_add_test(tc, bad_input_one_line);
  suite_add_tcase(s, tc);
  return s;
}
