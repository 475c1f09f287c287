/* --odrive-config: a backup-config JSON onto the emulated axes (odrive_config.h). A small
 * recursive-descent JSON reader: objects are walked with their dotted path, so the flat (0.6)
 * and nested (0.5) layouts are one case. */
#include "odrive_config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PATH_MAX_LEN 256

typedef struct {
  const char *s, *name;
  int line;
  wmr_odrv_config *c;
  int ignored;
  int in_array; /* inside an array: its elements are not keys of their own */
  char *err;
  size_t errlen;
} reader;

static int fail(reader *r, const char *fmt, const char *a) {
  char msg[640];
  snprintf(msg, sizeof msg, fmt, a);
  snprintf(r->err, r->errlen, "%s:%d: %.600s", r->name, r->line, msg);
  return -1;
}

static void ws(reader *r) {
  while (*r->s == ' ' || *r->s == '\t' || *r->s == '\n' || *r->s == '\r') {
    if (*r->s == '\n') r->line++;
    r->s++;
  }
}

/* a JSON string into out (escapes kept as the character after the backslash, except \uXXXX,
   which a key never needs: refused) */
static int string(reader *r, char *out, size_t n) {
  size_t k = 0;
  if (*r->s != '"') return fail(r, "expected a string%s", "");
  r->s++;
  while (*r->s && *r->s != '"') {
    char ch = *r->s++;
    if (ch == '\n') return fail(r, "newline in a string%s", "");
    if (ch == '\\') {
      ch = *r->s++;
      if (ch == 'u' || ch == 0) return fail(r, "\\u escapes are not read in keys or values%s", "");
      ch = ch == 'n' ? '\n' : ch == 't' ? '\t' : ch;
    }
    if (k + 1 >= n) return fail(r, "string longer than %s characters", "255");
    out[k++] = ch;
  }
  if (*r->s != '"') return fail(r, "unterminated string%s", "");
  r->s++;
  out[k] = 0;
  return 0;
}

/* Keys of the firmware (0.5.6's odrive-interface.yaml, 0.6.10's flat_endpoints.json) that the
   plant has no use for. A subtree (ending in '.') or one key, after "axisN.": read and ignored. */
static const char *const kUnused[] = {
    "encoder.", "sensorless_estimator.", "min_endstop.", "max_endstop.", "mechanical_brake.", "fet_thermistor.",
    "motor_thermistor.", "acim_estimator.", "motor.config.", "config.motor.", "commutation_mapper.", "pos_vel_mapper.",
    "harmonic_compensation.", "interpolator.", "thermal_current_limiter.", "motor_thermistor_current_limiter.",
    "config.calibration_lockin.", "config.sensorless_ramp.", "config.general_lockin.", "controller.config.anticogging.",
    "controller.config.circular_setpoint_range", "controller.config.commutation_vel_scale",
    "controller.config.gain_scheduling_width", "controller.config.homing_speed", "controller.config.steps_per_circular_range",
    "controller.config.spinout_electrical_power_bandwidth", "controller.config.spinout_electrical_power_threshold",
    "controller.config.spinout_mechanical_power_bandwidth", "controller.config.spinout_mechanical_power_threshold",
    "controller.config.mechanical_power_bandwidth", "controller.config.electrical_power_bandwidth",
    "controller.config.use_commutation_vel", "controller.config.use_load_encoder_for_commutation_vel",
    "controller.config.load_encoder_axis", "controller.config.absolute_setpoints", "config.I_bus_hard_max",
    "config.I_bus_hard_min", "config.I_bus_soft_max", "config.I_bus_soft_min", "config.P_bus_soft_max", "config.P_bus_soft_min",
    "config.calib_range", "config.calib_scan_distance", "config.calib_scan_vel", "config.commutation_encoder",
    "config.commutation_encoder_bandwidth", "config.dir_gpio_pin", "config.step_gpio_pin", "config.enable_error_gpio",
    "config.error_gpio_pin", "config.encoder_bandwidth", "config.index_search_at_target_vel_only", "config.init_pos",
    "config.init_torque", "config.init_vel", "config.load_encoder", "config.startup_max_wait_for_ready",
    "config.step_dir_always_on", NULL};

/* Keys that change behaviour the plant does not emulate: taken only at the firmware's default. */
static const struct {
  const char *key;
  double value;
} kDefaultOnly[] = {{"config.startup_motor_calibration", 0},    {"config.startup_encoder_index_search", 0},
                    {"config.startup_encoder_offset_calibration", 0}, {"config.startup_closed_loop_control", 0},
                    {"config.startup_homing", 0},               {"config.enable_step_dir", 0},
                    {"config.enable_sensorless_mode", 0},       {"config.can.is_extended", 0},
                    {"controller.config.circular_setpoints", 0}, {"controller.config.enable_gain_scheduling", 0},
                    {"config.can.input_vel_scale", 1000},      {"config.can.input_torque_scale", 1000},
                    {"config.torque_soft_max", INFINITY},      {"config.torque_soft_min", -INFINITY},
                    {NULL, 0}};

static int unused(const char *rest) {
  for (int i = 0; kUnused[i]; i++) {
    size_t n = strlen(kUnused[i]);
    if (kUnused[i][n - 1] == '.' ? strncmp(rest, kUnused[i], n) == 0 : strcmp(rest, kUnused[i]) == 0) return 1;
  }
  return 0;
}

static int leaf(reader *r, const char *path, double v) {
  if (r->in_array) return 0; /* judged once, as the array's key */
  if (strncmp(path, "axis", 4) != 0 || !isdigit((unsigned char)path[4]) || path[5] != '.') {
    r->ignored++; /* board-level: config.*, can.config.*, ... */
    return 0;
  }
  int k = path[4] - '0';
  const char *rest = path + 6;
  const wmr_odrv_key *key = wmr_odrv_key_find(r->c->protocol, rest);
  int known = key != NULL || unused(rest);
  for (int i = 0; !known && kDefaultOnly[i].key; i++)
    if (strcmp(rest, kDefaultOnly[i].key) == 0) {
      if (v != kDefaultOnly[i].value) {
        char msg[PATH_MAX_LEN + 96];
        snprintf(msg, sizeof msg, "%s = %.17g: only the firmware's default %g is emulated", path, v, kDefaultOnly[i].value);
        return fail(r, "%s", msg);
      }
      known = 1;
    }
  if (!known)
    return fail(r, "unknown key '%s' (not a firmware key of this protocol version; docs/can.md lists the emulated ones)", path);
  if (k >= WMR_ODRV_NAXES || !key) { /* a fourth axis' slot, or a key the plant does not use */
    r->ignored++;
    return 0;
  }
  int why = wmr_odrv_key_set(&r->c->axis[k], key, v);
  if (why) {
    char msg[PATH_MAX_LEN + 64];
    snprintf(msg, sizeof msg, "%s: %.17g is %s", path, v, wmr_odrv_reason_str(why));
    return fail(r, "%s", msg);
  }
  return 0;
}

static int value(reader *r, char *path, size_t plen);

static int object(reader *r, char *path, size_t plen) {
  r->s++; /* '{' */
  ws(r);
  if (*r->s == '}') {
    r->s++;
    return 0;
  }
  for (;;) {
    char key[PATH_MAX_LEN];
    ws(r);
    if (string(r, key, sizeof key)) return -1;
    size_t klen = strlen(key);
    if (plen + (plen ? 1 : 0) + klen >= PATH_MAX_LEN) return fail(r, "key path too long at '%s'", key);
    if (plen) path[plen] = '.';
    memcpy(path + plen + (plen ? 1 : 0), key, klen + 1);
    ws(r);
    if (*r->s != ':') return fail(r, "expected ':' after \"%s\"", key);
    r->s++;
    ws(r);
    if (value(r, path, plen + (plen ? 1 : 0) + klen)) return -1;
    path[plen] = 0;
    ws(r);
    if (*r->s == ',') {
      r->s++;
      continue;
    }
    if (*r->s == '}') {
      r->s++;
      return 0;
    }
    return fail(r, "expected ',' or '}' after \"%s\"", key);
  }
}

static int skip_array(reader *r, char *path, size_t plen) {
  r->s++;
  ws(r);
  if (*r->s == ']') {
    r->s++;
    return 0;
  }
  for (;;) {
    ws(r);
    if (value(r, path, plen)) return -1;
    ws(r);
    if (*r->s == ',') {
      r->s++;
      continue;
    }
    if (*r->s == ']') {
      r->s++;
      return 0;
    }
    return fail(r, "expected ',' or ']' in the array at '%s'", path);
  }
}

/* a string, array or null at `path`: fine for a key the plant ignores (endpoint references,
   names), an error for a key it uses */
static int nonnumber(reader *r, const char *path, const char *what) {
  if (strncmp(path, "axis", 4) == 0 && path[4] && path[5] == '.' && wmr_odrv_key_find(r->c->protocol, path + 6)) {
    char msg[PATH_MAX_LEN + 48];
    snprintf(msg, sizeof msg, "%s: %s where a number is wanted", path, what);
    return fail(r, "%s", msg);
  }
  return leaf(r, path, 0.0);
}

static int value(reader *r, char *path, size_t plen) {
  const char *s = r->s;
  if (*s == '{') return object(r, path, plen);
  if (*s == '[') {
    r->in_array++;
    int bad = skip_array(r, path, plen);
    r->in_array--;
    return bad ? -1 : nonnumber(r, path, "an array");
  }
  if (*s == '"') {
    char tmp[PATH_MAX_LEN];
    return string(r, tmp, sizeof tmp) ? -1 : nonnumber(r, path, "a string");
  }
  if (strncmp(s, "null", 4) == 0) {
    r->s += 4;
    return nonnumber(r, path, "null");
  }
  double v;
  if (strncmp(s, "true", 4) == 0) v = 1, r->s += 4;
  else if (strncmp(s, "false", 5) == 0) v = 0, r->s += 5;
  else if (strncmp(s, "Infinity", 8) == 0) v = INFINITY, r->s += 8;
  else if (strncmp(s, "-Infinity", 9) == 0) v = -INFINITY, r->s += 9;
  else if (strncmp(s, "NaN", 3) == 0) v = NAN, r->s += 3;
  else {
    char *e;
    errno = 0;
    v = strtod(s, &e);
    if (e == s || (*s != '-' && !isdigit((unsigned char)*s))) return fail(r, "expected a value at '%s'", path);
    r->s = e;
  }
  return leaf(r, path, v);
}

int wmr_odrv_config_parse(const char *text, const char *name, wmr_odrv_config *c, int *n_ignored, char *err, size_t errlen) {
  wmr_odrv_config work = *c;
  reader r = {text, name, 1, &work, 0, 0, err, errlen};
  char path[PATH_MAX_LEN] = "";
  ws(&r);
  if (*r.s != '{') return fail(&r, "the file must be one JSON object (odrivetool backup-config)%s", "");
  if (object(&r, path, 0)) return -1;
  ws(&r);
  if (*r.s) return fail(&r, "text after the JSON object%s", "");
  for (int k = 0; k < WMR_ODRV_NAXES; k++)
    for (int j = 0; j < k; j++)
      if (work.axis[j].node_id == work.axis[k].node_id) {
        char msg[96];
        snprintf(msg, sizeof msg, "axis%d.config.can.node_id %d is also axis%d's", k, work.axis[k].node_id, j);
        return fail(&r, "%s", msg);
      }
  *c = work;
  if (n_ignored) *n_ignored = r.ignored;
  return 0;
}

int wmr_odrv_config_load(const char *path, wmr_odrv_config *c, int *n_ignored, char *err, size_t errlen) {
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
    return -1;
  }
  static char buf[1 << 20]; /* read before the loop, by one thread: a backup is a few kB */
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  int rd_err = ferror(f), too_big = n == sizeof buf - 1 && !feof(f);
  fclose(f);
  if (rd_err || too_big) {
    snprintf(err, errlen, "%s: %s", path, rd_err ? "read error" : "larger than 1 MB");
    return -1;
  }
  buf[n] = 0;
  return wmr_odrv_config_parse(buf, path, c, n_ignored, err, errlen);
}
