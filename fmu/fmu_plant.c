/* The FMU's plant (fmu_plant.h). */
#include "fmu_plant.h"

#include <dirent.h>
#include <stddef.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant.h"

struct fmu_plant {
  char resdir[4096];
  char scenario[4200];    /* resdir/scenario.toml */
  char terrain_set[4500]; /* the override terrain.file = "resdir/NAME", or "" (no DEM) */
  char terrain_name[256]; /* NAME, or the terrain's kind when it is analytic */
  char scenario_name[256];
  wmr_scn scn;
  wmr_setup su;
  int built;              /* su is open */
  int have_p0;            /* p0 is known (the first build succeeded) */
  double p0[WMR_MAX_NP];  /* the scenario's parameters */
  double bpar[WMR_MAX_NP];/* the parameters su was built with */
  double par[WMR_MAX_NP]; /* the parameters as the tool set them */
  double u[WMR_MAX_NU];   /* the inputs, held over each plant step */
  wmr_data d;
  int mode;
  char err[1024];
};

struct fmu_state {
  wmr_data d;
  double par[WMR_MAX_NP];
  double u[WMR_MAX_NU];
  int mode;
};

static int fail(fmu_plant *p, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(fmu_plant *p, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(p->err, sizeof p->err, fmt, ap);
  va_end(ap);
  return -1;
}

const char *fmu_plant_error(const fmu_plant *p) { return p->err; }
int fmu_plant_mode(const fmu_plant *p) { return p->mode; }
void fmu_plant_set_mode(fmu_plant *p, int mode) { p->mode = mode; }
double fmu_plant_time(const fmu_plant *p) { return p->d.t; }

/* ---- variables ------------------------------------------------------------------------------ */

static const wmr_gen_model *meta(void) { return &wmr_gen_robot; }

/* Lengths fix the constraints' geometry (wheel sizes, attachment points): changing one during a
   run would leave the state off its constraint manifold, so they are set before initialization
   only (variability fixed) and the initial placement is solved again with them. */
static int param_is_geometry(int i) { return strcmp(meta()->param[i].unit, "m") == 0; }

static const char *const kContactField[9] = {"xw", "yw", "zw", "xc", "yc", "zc", "slip_x", "slip_y", "slip_z"};
static const char *const kContactDoc[9] = {
    "wheel centre x in {0}", "wheel centre y in {0}", "wheel centre z in {0}",
    "ground contact point x in {0}", "ground contact point y in {0}", "ground contact point z in {0}",
    "velocity of the wheel's material contact point along x1", "the same along y1",
    "the same along the ground normal z1"};
#define SCALAR_(field, unit, in_csv, meaning) {#field, unit, meaning, offsetof(wmr_data, field)},
static const struct {
  const char *name, *unit, *doc;
  size_t off;
} kScalars[] = {WMR_OBSERVABLES(SCALAR_)};
#undef SCALAR_
enum { NSCALAR = sizeof kScalars / sizeof kScalars[0] };

static void var_init(fmu_var *v, unsigned vr, int type, int caus, int var, const char *unit) {
  memset(v, 0, sizeof *v);
  v->vr = vr;
  v->type = type;
  v->causality = caus;
  v->variability = var;
  snprintf(v->unit, sizeof v->unit, "%s", unit);
}

/* Order: time, inputs, parameters, constants, q, qd, contacts, scalars, status. */
int fmu_var_at(int k, fmu_var *v) {
  const wmr_gen_model *g = meta();
  if (k == 0) {
    var_init(v, FMU_VR_TIME, FMU_T_FLOAT64, FMU_C_INDEPENDENT, FMU_V_CONTINUOUS, "s");
    snprintf(v->name, sizeof v->name, "time");
    snprintf(v->desc, sizeof v->desc, "simulation time");
    return 1;
  }
  k -= 1;
  if (k < g->nu) {
    /* discrete: the plant holds an input over each step and never interpolates it, so it changes
       at communication points only (and masters such as FMPy then hold it too) */
    var_init(v, FMU_VR_U + (unsigned)k, FMU_T_FLOAT64, FMU_C_INPUT, FMU_V_DISCRETE, g->input[k].unit);
    snprintf(v->name, sizeof v->name, "%s", g->input[k].name);
    snprintf(v->desc, sizeof v->desc, "%s, on %s, held over each communication step", g->input[k].doc, g->coord[g->input[k].coord].name);
    return 1;
  }
  k -= g->nu;
  if (k < g->np) {
    const wmr_gen_param *pm = &g->param[k];
    var_init(v, FMU_VR_P + (unsigned)k, FMU_T_FLOAT64, FMU_C_PARAMETER, param_is_geometry(k) ? FMU_V_FIXED : FMU_V_TUNABLE, pm->unit);
    snprintf(v->name, sizeof v->name, "%s", pm->name);
    snprintf(v->desc, sizeof v->desc, "%s", pm->doc);
    v->has_min = pm->bound != WMR_GEN_BOUND_NONE;
    v->min_strict = pm->bound == WMR_GEN_BOUND_GT;
    v->min = pm->lower;
    return 1;
  }
  k -= g->np;
  if (k < 3) {
    static const char *const names[3] = {"dt", "terrain", "scenario"};
    static const char *const docs[3] = {"the plant's fixed step (the scenario's solver.dt): communication steps are whole multiples of it",
                                        "the terrain: the DEM file packed in resources/ (or the analytic kind)",
                                        "the scenario the FMU was exported from (packed in resources/ under this name)"};
    var_init(v, FMU_VR_DT + (unsigned)k, k == 0 ? FMU_T_FLOAT64 : FMU_T_STRING, FMU_C_LOCAL, FMU_V_CONSTANT, k == 0 ? "s" : "");
    snprintf(v->name, sizeof v->name, "%s", names[k]);
    snprintf(v->desc, sizeof v->desc, "%s", docs[k]);
    return 1;
  }
  k -= 3;
  if (k < 2 * g->nq) {
    const int rate = k >= g->nq, i = k % g->nq;
    char unit[24];
    snprintf(unit, sizeof unit, rate ? "%s/s" : "%s", g->coord[i].unit);
    var_init(v, (rate ? FMU_VR_QD : FMU_VR_Q) + (unsigned)i, FMU_T_FLOAT64, FMU_C_OUTPUT, FMU_V_CONTINUOUS, unit);
    snprintf(v->name, sizeof v->name, rate ? "%s_dot" : "%s", g->coord[i].name);
    snprintf(v->desc, sizeof v->desc, rate ? "rate of coordinate %d (docs/design.md section 4.1)" : "coordinate %d (docs/design.md section 4.1)", i);
    return 1;
  }
  k -= 2 * g->nq;
  if (k < 9 * g->ncontact) {
    const int c = k / 9, f = k % 9;
    var_init(v, FMU_VR_CONTACT + (unsigned)k, FMU_T_FLOAT64, FMU_C_OUTPUT, FMU_V_CONTINUOUS, f < 6 ? "m" : "m/s");
    snprintf(v->name, sizeof v->name, "%s%d", kContactField[f], c + 1);
    snprintf(v->desc, sizeof v->desc, "wheel %d: %s", c + 1, kContactDoc[f]);
    return 1;
  }
  k -= 9 * g->ncontact;
  if (k < NSCALAR) {
    var_init(v, FMU_VR_OBS + (unsigned)k, FMU_T_FLOAT64, FMU_C_OUTPUT, FMU_V_CONTINUOUS, kScalars[k].unit);
    snprintf(v->name, sizeof v->name, "%s", kScalars[k].name);
    snprintf(v->desc, sizeof v->desc, "%s", kScalars[k].doc);
    return 1;
  }
  k -= NSCALAR;
  if (k == 0) {
    var_init(v, FMU_VR_STATUS, FMU_T_INT32, FMU_C_OUTPUT, FMU_V_DISCRETE, "");
    snprintf(v->name, sizeof v->name, "status");
    snprintf(v->desc, sizeof v->desc,
             "wmr_status of the last plant step: 0 ok, 3 off_terrain, 4 singular, 5 nonfinite, 6 no_convergence, 8 fallen (lib/wmr_status.h)");
    return 1;
  }
  return 0;
}

int fmu_var_find(unsigned vr, fmu_var *v) {
  /* the groups are contiguous: decode the index, then enumerate only that far */
  const wmr_gen_model *g = meta();
  int k = -1;
  if (vr == FMU_VR_TIME) k = 0;
  else if (vr >= FMU_VR_U && vr < FMU_VR_U + (unsigned)g->nu) k = 1 + (int)(vr - FMU_VR_U);
  else if (vr >= FMU_VR_P && vr < FMU_VR_P + (unsigned)g->np) k = 1 + g->nu + (int)(vr - FMU_VR_P);
  else if (vr >= FMU_VR_DT && vr <= FMU_VR_SCENARIO) k = 1 + g->nu + g->np + (int)(vr - FMU_VR_DT);
  else if (vr >= FMU_VR_Q && vr < FMU_VR_Q + (unsigned)g->nq) k = 4 + g->nu + g->np + (int)(vr - FMU_VR_Q);
  else if (vr >= FMU_VR_QD && vr < FMU_VR_QD + (unsigned)g->nq) k = 4 + g->nu + g->np + g->nq + (int)(vr - FMU_VR_QD);
  else if (vr >= FMU_VR_CONTACT && vr < FMU_VR_CONTACT + 9u * (unsigned)g->ncontact)
    k = 4 + g->nu + g->np + 2 * g->nq + (int)(vr - FMU_VR_CONTACT);
  else if (vr >= FMU_VR_OBS && vr < FMU_VR_OBS + (unsigned)NSCALAR)
    k = 4 + g->nu + g->np + 2 * g->nq + 9 * g->ncontact + (int)(vr - FMU_VR_OBS);
  else if (vr == FMU_VR_STATUS) k = 4 + g->nu + g->np + 2 * g->nq + 9 * g->ncontact + NSCALAR;
  return k >= 0 && fmu_var_at(k, v) && v->vr == vr;
}

/* ---- setup ---------------------------------------------------------------------------------- */

/* A TOML basic string of s (quotes and backslashes escaped); -1 for a control character. */
static int toml_string(const char *s, char *out, size_t outlen) {
  size_t n = 0;
  if (outlen < 3) return -1;
  out[n++] = '"';
  for (; *s; s++) {
    if ((unsigned char)*s < 0x20) return -1;
    if (n + 4 >= outlen) return -1;
    if (*s == '"' || *s == '\\') out[n++] = '\\';
    out[n++] = *s;
  }
  out[n++] = '"';
  out[n] = 0;
  return 0;
}

/* Opens su from the scenario with the DEM from resdir and every parameter that differs from the
   scenario's as an override: exactly what `wmr-sim --set robot.NAME=VALUE` builds (%.17g
   round-trips a double). */
static int build(fmu_plant *p) {
  const char *sets[2 + WMR_MAX_NP];
  char pset[WMR_MAX_NP][96];
  int nsets = 0;
  if (p->terrain_set[0]) sets[nsets++] = p->terrain_set;
  const wmr_gen_model *g = meta();
  for (int i = 0; p->have_p0 && i < g->np; i++) {
    if (memcmp(&p->par[i], &p->p0[i], sizeof(double)) == 0) continue;
    snprintf(pset[i], sizeof pset[i], "robot.%s=%.17g", g->param[i].name, p->par[i]);
    sets[nsets++] = pset[i];
  }
  if (p->built) wmr_plant_close(&p->scn, &p->su);
  p->built = 0;
  const wmr_plant_opts o = {.scenario = p->scenario, .sets = sets, .nsets = nsets,
                            .robot_only = "the FMU is the robot's plant"};
  long every = 1;
  char err[1024];
  if (wmr_plant_open(&p->scn, &p->su, &o, &every, err, sizeof err) != 0) {
    /* the runner names an override by its --set key: name a parameter the tool's way */
    static const char kSet[] = "--set: key 'robot.";
    if (strncmp(err, kSet, sizeof kSet - 1) == 0) return fail(p, "parameter '%s", err + sizeof kSet - 1);
    return fail(p, "%s", err);
  }
  p->built = 1;
  /* the tool's inputs are commands, held over the communication step (zero-order hold, as
     wmr-sim --commands and the rig hold them); the scenario's inputs.hold is for its own inputs,
     which the FMU does not use */
  p->su.model.input_hold = WMR_HOLD_ZERO;
  memcpy(p->bpar, p->su.model.param, sizeof p->bpar);
  p->d = p->su.data0;
  memcpy(p->d.u, p->u, sizeof p->u);
  return 0;
}

/* The scenario is the one *.toml in resdir, packed under its own name (which the variable
   "scenario" shows). */
static int find_scenario(fmu_plant *p) {
  DIR *dir = opendir(p->resdir);
  if (!dir) return fail(p, "cannot open the resource folder '%.900s'", p->resdir);
  int found = 0;
  const struct dirent *e;
  while ((e = readdir(dir)) != NULL) {
    const size_t len = strlen(e->d_name);
    if (len <= 5 || strcmp(e->d_name + len - 5, ".toml") != 0) continue;
    if (found++ == 0) snprintf(p->scenario_name, sizeof p->scenario_name, "%s", e->d_name);
  }
  closedir(dir);
  if (found != 1) return fail(p, "'%.900s' holds %d scenario files (*.toml), expected 1", p->resdir, found);
  if (snprintf(p->scenario, sizeof p->scenario, "%s/%s", p->resdir, p->scenario_name) >= (int)sizeof p->scenario)
    return fail(p, "resource path too long");
  return 0;
}

fmu_plant *fmu_plant_new(const char *resdir, char *err, size_t errlen) {
  fmu_plant *p = calloc(1, sizeof *p);
  if (!p) {
    snprintf(err, errlen, "out of memory");
    return NULL;
  }
  size_t n = strlen(resdir);
  while (n > 1 && resdir[n - 1] == '/') n--;
  if (n >= sizeof p->resdir) {
    snprintf(err, errlen, "resource path too long");
    free(p);
    return NULL;
  }
  memcpy(p->resdir, resdir, n);
  if (find_scenario(p) != 0) goto bad;
  /* the packed scenario keeps its terrain.file as written; the DEM beside it is resdir/BASENAME */
  if (wmr_scn_load(&p->scn, p->scenario, p->err, sizeof p->err) != 0) goto bad;
  const wmr_scn_entry *f = wmr_scn_find(&p->scn, "terrain.file");
  const wmr_scn_entry *kind = wmr_scn_find(&p->scn, "terrain.kind");
  if (f && f->type == WMR_SCN_STRING) {
    const char *base = strrchr(f->str, '/');
    base = base ? base + 1 : f->str;
    char path[4400], quoted[4400];
    snprintf(p->terrain_name, sizeof p->terrain_name, "%s", base);
    if (snprintf(path, sizeof path, "%s/%s", p->resdir, base) >= (int)sizeof path || toml_string(path, quoted, sizeof quoted) != 0) {
      wmr_scn_free(&p->scn);
      snprintf(p->err, sizeof p->err, "resource path '%.900s' cannot be passed to the scenario", p->resdir);
      goto bad;
    }
    snprintf(p->terrain_set, sizeof p->terrain_set, "terrain.file=%s", quoted);
  } else {
    snprintf(p->terrain_name, sizeof p->terrain_name, "%s", kind && kind->type == WMR_SCN_STRING ? kind->str : "dem");
  }
  wmr_scn_free(&p->scn);
  if (build(p) != 0) goto bad;
  memcpy(p->p0, p->bpar, sizeof p->p0);
  memcpy(p->par, p->bpar, sizeof p->par);
  p->have_p0 = 1;
  p->mode = FMU_MODE_INSTANTIATED;
  return p;
bad:
  snprintf(err, errlen, "%s", p->err);
  free(p);
  return NULL;
}

void fmu_plant_free(fmu_plant *p) {
  if (!p) return;
  if (p->built) wmr_plant_close(&p->scn, &p->su);
  free(p);
}

/* Rebuild when a parameter differs from those su was built with (outputs read during
   initialization show the state the tool's parameters give). */
static int ensure_built(fmu_plant *p) {
  if (memcmp(p->par, p->bpar, sizeof p->par) == 0) return 0;
  return build(p);
}

int fmu_plant_enter_init(fmu_plant *p) {
  p->mode = FMU_MODE_INIT;
  return 0;
}

int fmu_plant_exit_init(fmu_plant *p) {
  if (ensure_built(p) != 0) return -1;
  p->d = p->su.data0;
  memcpy(p->d.u, p->u, sizeof p->u);
  p->mode = FMU_MODE_STEP;
  return 0;
}

int fmu_plant_reset(fmu_plant *p) {
  memcpy(p->par, p->p0, sizeof p->par);
  memset(p->u, 0, sizeof p->u);
  /* a tunable parameter set during the run changed su.model in place: give it back the built ones */
  memcpy(p->su.model.param, p->bpar, sizeof p->bpar);
  if (ensure_built(p) != 0) return -1;
  p->d = p->su.data0;
  p->mode = FMU_MODE_INSTANTIATED;
  return 0;
}

/* ---- values --------------------------------------------------------------------------------- */

int fmu_plant_get_f64(fmu_plant *p, unsigned vr, double *v) {
  const wmr_gen_model *g = meta();
  const wmr_data *d = &p->d;
  if (p->mode == FMU_MODE_INIT && vr >= FMU_VR_Q && ensure_built(p) != 0) return -1;
  if (vr == FMU_VR_TIME) *v = d->t;
  else if (vr >= FMU_VR_U && vr < FMU_VR_U + (unsigned)g->nu) *v = p->u[vr - FMU_VR_U];
  else if (vr >= FMU_VR_P && vr < FMU_VR_P + (unsigned)g->np) *v = p->par[vr - FMU_VR_P];
  else if (vr == FMU_VR_DT) *v = p->su.model.dt;
  else if (vr >= FMU_VR_Q && vr < FMU_VR_Q + (unsigned)g->nq) *v = d->q[vr - FMU_VR_Q];
  else if (vr >= FMU_VR_QD && vr < FMU_VR_QD + (unsigned)g->nq) *v = d->qd[vr - FMU_VR_QD];
  else if (vr >= FMU_VR_CONTACT && vr < FMU_VR_CONTACT + 9u * (unsigned)g->ncontact) {
    const unsigned k = vr - FMU_VR_CONTACT, c = k / 9, f = k % 9;
    *v = f < 3 ? d->center[c][f] : f < 6 ? d->contact[c][f - 3] : d->slip[c][f - 6];
  } else if (vr >= FMU_VR_OBS && vr < FMU_VR_OBS + (unsigned)NSCALAR) {
    double x;
    memcpy(&x, (const char *)d + kScalars[vr - FMU_VR_OBS].off, sizeof x);
    *v = x;
  }
  else return fail(p, "no Float64 variable with value reference %u", vr);
  return 0;
}

int fmu_plant_get_i32(fmu_plant *p, unsigned vr, int *v) {
  if (vr != FMU_VR_STATUS) return fail(p, "no Int32 variable with value reference %u", vr);
  if (p->mode == FMU_MODE_INIT && ensure_built(p) != 0) return -1;
  *v = p->d.status;
  return 0;
}

int fmu_plant_get_str(fmu_plant *p, unsigned vr, const char **v) {
  if (vr == FMU_VR_TERRAIN) *v = p->terrain_name;
  else if (vr == FMU_VR_SCENARIO) *v = p->scenario_name;
  else return fail(p, "no String variable with value reference %u", vr);
  return 0;
}

int fmu_plant_set_f64(fmu_plant *p, unsigned vr, double v) {
  const wmr_gen_model *g = meta();
  fmu_var var;
  if (!fmu_var_find(vr, &var) || var.type != FMU_T_FLOAT64) return fail(p, "no Float64 variable with value reference %u", vr);
  if (var.causality == FMU_C_INPUT) {
    /* NaN is taken here and refused by the next step, which is where it would do harm */
    p->u[vr - FMU_VR_U] = v;
    return 0;
  }
  if (var.causality != FMU_C_PARAMETER) return fail(p, "variable '%s' cannot be set", var.name);
  const int i = (int)(vr - FMU_VR_P);
  const int before_init = p->mode == FMU_MODE_INSTANTIATED || p->mode == FMU_MODE_INIT;
  if (!before_init && (var.variability == FMU_V_FIXED || p->mode != FMU_MODE_STEP))
    return fail(p, "parameter '%s' can only be set before initialization ends (it is %s)", var.name,
                var.variability == FMU_V_FIXED ? "fixed: it changes the constraints' geometry" : "not settable in this state");
  if (!isfinite(v) || (var.has_min && (var.min_strict ? !(v > var.min) : !(v >= var.min))))
    return fail(p, "parameter '%s' = %.17g: must be %s %g", var.name, v, var.min_strict ? ">" : ">=", var.min);
  if (before_init) {
    p->par[i] = v;
    return 0;
  }
  /* a tunable parameter during the run: into the model at once, validated as a whole */
  const double old = p->su.model.param[i];
  p->su.model.param[i] = v;
  if (wmr_model_check(&p->su.model) != WMR_OK) {
    p->su.model.param[i] = old;
    return fail(p, "parameter '%s' = %.17g: refused by the model (wmr_model_check)", g->param[i].name, v);
  }
  p->par[i] = v;
  return 0;
}

/* ---- stepping ------------------------------------------------------------------------------- */

int fmu_plant_do_step(fmu_plant *p, double t, double h, double *last_ok) {
  *last_ok = p->d.t;
  if (p->mode != FMU_MODE_STEP) return fail(p, "doStep outside step mode");
  const double dt = p->su.model.dt;
  const double r = h / dt, n = nearbyint(r);
  if (!(n >= 1.0) || !(fabs(r - n) <= FMU_STEP_TOL) || n > 1e12)
    return fail(p, "communication step %.17g s is not a whole multiple of the plant step dt = %.17g s (h / dt = %.17g; tolerance %g)",
                h, dt, r, FMU_STEP_TOL);
  for (int i = 0; i < meta()->nu; i++)
    if (!isfinite(p->u[i]))
      return fail(p, "input '%s' is %g at t = %.17g s: refused, the state is kept", meta()->input[i].name, p->u[i], p->d.t);
  if (p->d.status != WMR_OK)
    return fail(p, "the plant stopped earlier (%s at t = %.17g s): reset the FMU or restore a saved state", wmr_status_name(p->d.status), p->d.t);
  (void)t; /* the plant's own clock is the time: the tool's sum of step sizes may drift from it by rounding */
  const long long steps = (long long)n;
  memcpy(p->d.u, p->u, sizeof p->u);
  for (long long k = 0; k < steps; k++) {
    const wmr_status st = wmr_step(&p->su.model, &p->d);
    if (st != WMR_OK) {
      *last_ok = p->d.t;
      return fail(p, "plant error %s in the step from t = %.17g s (kept that state, the last valid one)", wmr_status_name(st), p->d.t);
    }
  }
  *last_ok = p->d.t;
  return 0;
}

/* ---- states --------------------------------------------------------------------------------- */

fmu_state *fmu_state_get(fmu_plant *p, fmu_state *s) {
  if (!s) s = malloc(sizeof *s);
  if (!s) return NULL;
  s->d = p->d;
  memcpy(s->par, p->par, sizeof s->par);
  memcpy(s->u, p->u, sizeof s->u);
  s->mode = p->mode;
  return s;
}

int fmu_state_set(fmu_plant *p, const fmu_state *s) {
  /* the state's geometry (its fixed parameters) must be the setup's: rebuilt only when it is not,
     since the state's data replaces the setup's initial state anyway */
  memcpy(p->par, s->par, sizeof p->par);
  int geometry_differs = 0;
  for (int i = 0; i < meta()->np; i++)
    if (param_is_geometry(i) && memcmp(&p->par[i], &p->bpar[i], sizeof(double)) != 0) geometry_differs = 1;
  if (s->mode == FMU_MODE_STEP && geometry_differs && build(p) != 0) return -1;
  memcpy(p->su.model.param, s->par, sizeof s->par);
  p->d = s->d;
  memcpy(p->u, s->u, sizeof p->u);
  p->mode = s->mode;
  return 0;
}

void fmu_state_free(fmu_state *s) { free(s); }
size_t fmu_state_size(void) { return sizeof(fmu_state); }

int fmu_state_from_bytes(fmu_plant *p, const void *bytes, size_t n, fmu_state **out) {
  if (n != sizeof(fmu_state)) return fail(p, "serialized state of %zu bytes, expected %zu", n, sizeof(fmu_state));
  fmu_state *s = malloc(sizeof *s);
  if (!s) return fail(p, "out of memory");
  memcpy(s, bytes, n);
  *out = s;
  return 0;
}
