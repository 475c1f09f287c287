/* The scenario module (rig/runtime/scenario.cpp, toml++) with --set overrides, and the plant setup from it
 * (rig/runtime/setup.c, rig/runtime/inputs.c), as wmr-sim runs them.
 * Input: the scenario file, then NUL-separated --set assignments (at most 8). The file lives in
 * DIR/scenarios/ beside DIR/terrains/hills.asc, a small stand-in for the shipped hills (so the
 * shipped scenarios set up as they do in the repository, only faster). A terrain.file other than
 * that one is not opened (the fuzzer must not read arbitrary files or devices).
 * Invariants:
 *   - every error comes with a message (one line, free of control characters with
 *     WMR_FUZZ_EXPECT_CLEAN_MESSAGES: issue 9 item 7 echoes raw strings);
 *   - every entry parsed (file or --set) formats back to an assignment that --set parses to the
 *     same type and the same bits;
 *   - an accepted setup has a valid model (wmr_model_check), dt in (0, 0.1], duration in
 *     [0, 1e7], a finite initial state at t = 0 satisfying the constraints; table inputs are
 *     exact at their points and bounded by their values, limits hold; with
 *     WMR_FUZZ_EXPECT_STEPS_EXACT (item 2) steps * dt is the duration, with
 *     WMR_FUZZ_EXPECT_TORUS_CHECK (item 7) tube_radius < rim_radius. */
#include <math.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "fuzz.h"
#include "setup.h"

static char scn_path[512];

static void init_layout(void) {
  if (scn_path[0]) return;
  char d[512];
  snprintf(d, sizeof d, "%s/terrains", fuzz_dir());
  FUZZ_CHECK(mkdir(d, 0700) == 0);
  snprintf(d, sizeof d, "%s/scenarios", fuzz_dir());
  FUZZ_CHECK(mkdir(d, 0700) == 0);
  /* 21 x 21 nodes over the shipped map's extent (x -1..9, y -5..5) */
  char dem[16384];
  int n = snprintf(dem, sizeof dem, "ncols 21\nnrows 21\nxllcenter -1\nyllcenter -5\ncellsize 0.5\n");
  for (int j = 20; j >= 0; j--)
    for (int i = 0; i < 21; i++)
      n += snprintf(dem + n, sizeof dem - (size_t)n, "%.6f%c", 0.2 * sin(0.5 * (-1 + 0.5 * i)) * cos(0.4 * (-5 + 0.5 * j)),
                    i < 20 ? ' ' : '\n');
  fuzz_write("terrains/hills.asc", dem, (size_t)n);
  snprintf(scn_path, sizeof scn_path, "%s", fuzz_write("scenarios/fuzz.toml", "", 0));
}

/* An assignment that the value grammar reads back as e exactly. */
static void put_str(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
    else if (*p < 0x20 || *p == 0x7f) fprintf(f, "\\u%04X", *p);
    else fputc(*p, f);
  }
  fputc('"', f);
}
static void put_num(FILE *f, double v, int is_int, long long iv) {
  if (is_int) {
    fprintf(f, "%lld", iv);
    return;
  }
  char b[64];
  snprintf(b, sizeof b, "%.17g", v);
  /* keep it a float literal, or -0.0 would come back as the integer 0 */
  fprintf(f, "%s%s", b, strpbrk(b, ".eE") ? "" : ".0");
}

static void check_entry_round_trip(const wmr_scn_entry *e) {
  static wmr_scn t;
  char *a;
  size_t alen;
  FILE *f = open_memstream(&a, &alen);
  FUZZ_CHECK(f != NULL);
  fprintf(f, "%s=", e->key);
  switch (e->type) {
    case WMR_SCN_NUMBER: put_num(f, e->num, e->is_int, e->ival); break;
    case WMR_SCN_STRING: put_str(f, e->str); break;
    case WMR_SCN_BOOL: fprintf(f, "%s", e->boolean ? "true" : "false"); break;
    case WMR_SCN_NUMBERS:
    case WMR_SCN_STRINGS:
    case WMR_SCN_EMPTY_ARRAY:
      fputc('[', f);
      for (int i = 0; e->type != WMR_SCN_EMPTY_ARRAY && i < e->count; i++) {
        if (i) fputs(", ", f);
        if (e->type == WMR_SCN_NUMBERS) put_num(f, e->nums[i], 0, 0);
        else put_str(f, e->strs[i]);
      }
      fputc(']', f);
      break;
    default: FUZZ_CHECK(0);
  }
  FUZZ_CHECK(fclose(f) == 0);
  wmr_scn_init(&t);
  char err[512];
  int rc = wmr_scn_set(&t, a, err, sizeof err);
  if (rc != 0) fprintf(stderr, "round trip of '%s' failed: %s\n", a, err);
  FUZZ_CHECK(rc == 0);
  const wmr_scn_entry *g = wmr_scn_find(&t, e->key);
  FUZZ_CHECK(g != NULL);
  /* an array of integers reads back as floats: compare the values, not the literal kind */
  FUZZ_CHECK(g->type == e->type);
  switch (e->type) {
    case WMR_SCN_NUMBER:
      FUZZ_CHECK(fuzz_same_bits(&g->num, &e->num, 1) && g->is_int == e->is_int && (!e->is_int || g->ival == e->ival));
      break;
    case WMR_SCN_STRING: FUZZ_CHECK(strcmp(g->str, e->str) == 0); break;
    case WMR_SCN_BOOL: FUZZ_CHECK(g->boolean == e->boolean); break;
    case WMR_SCN_NUMBERS: FUZZ_CHECK(g->count == e->count && fuzz_same_bits(g->nums, e->nums, (size_t)e->count)); break;
    case WMR_SCN_STRINGS:
      FUZZ_CHECK(g->count == e->count);
      for (int i = 0; i < e->count; i++) FUZZ_CHECK(strcmp(g->strs[i], e->strs[i]) == 0);
      break;
    default: break;
  }
  free(a);
  wmr_scn_free(&t);
}

static void check_inputs(const wmr_setup *su) {
  for (int i = 0; i < su->ninputs; i++) {
    const wmr_input *in = &su->inputs[i];
    FUZZ_CHECK(in->kind == WMR_INPUT_POLY || in->kind == WMR_INPUT_TABLE);
    FUZZ_CHECK(in->limit >= 0 && isfinite(in->limit));
    const double ts[4] = {0, su->duration, 0.5 * su->duration, -1};
    for (int k = 0; k < 4; k++) {
      double u = wmr_input_eval(in, ts[k]);
      if (in->limit > 0 && !isnan(u)) FUZZ_CHECK(fabs(u) <= in->limit);
      if (in->kind == WMR_INPUT_POLY && in->c1 == 0) FUZZ_CHECK(u == (in->limit > 0 ? fmax(-in->limit, fmin(in->limit, in->c0)) : in->c0));
    }
    if (in->kind != WMR_INPUT_TABLE) continue;
    FUZZ_CHECK(in->n >= 1 && in->n <= WMR_INPUT_MAX_POINTS);
    double lo = in->v[0], hi = in->v[0];
    for (int k = 0; k < in->n; k++) {
      if (k) FUZZ_CHECK(in->t[k] > in->t[k - 1]);
      lo = fmin(lo, in->v[k]), hi = fmax(hi, in->v[k]);
      double u = wmr_input_eval(in, in->t[k]);
      double want = in->limit > 0 ? fmax(-in->limit, fmin(in->limit, in->v[k])) : in->v[k];
      FUZZ_CHECK(u == want);
    }
    for (int k = 0; k < 4; k++) {
      double u = wmr_input_eval(in, ts[k]);
      FUZZ_CHECK(isfinite(u) && u >= fmin(lo, in->limit > 0 ? -in->limit : lo) && u <= fmax(hi, in->limit > 0 ? in->limit : hi));
      if (in->limit > 0) FUZZ_CHECK(fabs(u) <= in->limit);
      else FUZZ_CHECK(u >= lo && u <= hi);
    }
    FUZZ_CHECK(isnan(wmr_input_eval(in, NAN)));
  }
}

static void check_setup(const wmr_setup *su) {
  const wmr_model *m = &su->model;
  FUZZ_CHECK(strcmp(su->model_name, m->kind == WMR_MODEL_ROBOT ? "robot" : "wheel") == 0);
  FUZZ_CHECK(wmr_model_check(m) == WMR_OK);
  FUZZ_CHECK(m->dt > 0 && m->dt <= 0.1 && su->duration >= 0 && su->duration <= 1e7);
  FUZZ_CHECK(m->position_iterations >= 0 && m->position_iterations <= 100);
  FUZZ_CHECK(su->ninputs == m->nu);
#if WMR_FUZZ_EXPECT_STEPS_EXACT
  FUZZ_CHECK(su->steps >= 0 && fabs((double)su->steps * m->dt - su->duration) <= 0.5 * m->dt * (1 + 1e-9));
#endif
#if WMR_FUZZ_EXPECT_TORUS_CHECK
  const int tube = m->kind == WMR_MODEL_ROBOT ? WMR_ROBOT_P_TUBE_RADIUS : WMR_WHEEL_P_TUBE_RADIUS;
  const int rim = m->kind == WMR_MODEL_ROBOT ? WMR_ROBOT_P_RIM_RADIUS : WMR_WHEEL_P_RIM_RADIUS;
  FUZZ_CHECK(m->param[tube] < m->param[rim]);
#endif
  const wmr_data *d = &su->data0;
  FUZZ_CHECK(d->t == 0 && d->step == 0 && d->status == WMR_OK);
  double qdmax = 0;
  for (int i = 0; i < m->nq; i++) {
    FUZZ_CHECK(isfinite(d->q[i]) && isfinite(d->qd[i]));
    qdmax = fmax(qdmax, fabs(d->qd[i]));
  }
  if (m->nh > 0) FUZZ_CHECK(d->residual_holonomic <= 1e-9);
  FUZZ_CHECK(d->residual_velocity <= 1e-6 * (1 + qdmax));
  FUZZ_CHECK(isfinite(d->energy) && isfinite(d->ke) && isfinite(d->pe));
  check_inputs(su);
}

/* Opening only the stand-in terrain: see the header. */
static int terrain_allowed(const wmr_scn *s) {
  const wmr_scn_entry *e = wmr_scn_find(s, "terrain.file");
  if (!e || e->type != WMR_SCN_STRING) return 1;
  return e->line > 0 && strcmp(e->str, "../terrains/hills.asc") == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  init_layout();
  const uint8_t *nul = memchr(data, '\0', size);
  size_t flen = nul ? (size_t)(nul - data) : size;
  fuzz_write("scenarios/fuzz.toml", data, flen);
  static wmr_scn s;
  static wmr_setup su;
  char err[512];
  memset(err, 0, sizeof err);
  if (wmr_scn_load(&s, scn_path, err, sizeof err) != 0) {
    fuzz_note("refused: %s", err);
    fuzz_check_message_echo(err, sizeof err);
    wmr_scn_free(&s);
    return 0;
  }
  /* the --set assignments */
  int nset = 0;
  for (size_t p = flen + 1; nul && p <= size && nset < 8; nset++) {
    const uint8_t *q = memchr(data + p, '\0', size - p);
    size_t l = q ? (size_t)(q - (data + p)) : size - p;
    char *a = strndup((const char *)data + p, l);
    FUZZ_CHECK(a != NULL);
    memset(err, 0, sizeof err);
    int rc = wmr_scn_set(&s, a, err, sizeof err);
    free(a);
    if (rc != 0) {
      fuzz_note("--set refused: %s", err);
      fuzz_check_message_echo(err, sizeof err);
      wmr_scn_free(&s);
      return 0;
    }
    p += l + 1;
  }
  for (int i = 0; i < s.n; i++) check_entry_round_trip(&s.e[i]);
  if (!terrain_allowed(&s)) fuzz_note("terrain file not opened");
  else {
    memset(err, 0, sizeof err);
    int rc = wmr_setup_from_scenario(&s, &su, err, sizeof err);
    if (rc == 0) {
      fuzz_note("set up: %s, %lld steps", su.model_name, su.steps);
      check_setup(&su);
      long every = 1;
      if (wmr_scn_int(&s, "output.every", &every, 0, err, sizeof err) < 0) fuzz_check_message_echo(err, sizeof err);
      memset(err, 0, sizeof err);
      if (wmr_scn_check_unused(&s, err, sizeof err) != 0) fuzz_check_message_echo(err, sizeof err);
    } else {
      fuzz_note("setup refused: %s", err);
      fuzz_check_message_echo(err, sizeof err);
    }
    wmr_setup_free(&su);
  }
  wmr_scn_free(&s);
  wmr_scn_free(&s); /* documented as safe */
  FUZZ_CHECK(s.n == 0 && s.arena == NULL);
  return 0;
}
