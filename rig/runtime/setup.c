#include "setup.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dem_asc.h"
#include "json.h"

/* Getter results: 0 found, 1 absent, -1 error (scenario.h). */
#define TRY(expr)              \
  do {                         \
    if ((expr) < 0) return -1; \
  } while (0)

/* terrain.smoothing: a number >= 0 [m^10] or "auto" (WMR_TERRAIN_SMOOTH_GCV); absent = 0. */
static int read_smoothing(wmr_scn *s, double *lambda, char *err, size_t errlen) {
  const wmr_scn_entry *e = wmr_scn_find(s, "terrain.smoothing");
  if (!e) return 1;
  if (e->type == WMR_SCN_STRING) {
    const char *v = NULL;
    TRY(wmr_scn_str(s, "terrain.smoothing", &v, 1, err, errlen));
    if (strcmp(v, "auto") == 0) {
      *lambda = WMR_TERRAIN_SMOOTH_GCV;
      return 0;
    }
  } else if (e->type == WMR_SCN_NUMBER) {
    double v = -1.0;
    TRY(wmr_scn_num(s, "terrain.smoothing", &v, 1, err, errlen));
    if (v >= 0.0) {
      *lambda = v;
      return 0;
    }
  }
  return wmr_scn_errorf(s, "terrain.smoothing", err, errlen, "expected a number >= 0 or \"auto\""), -1;
}

void wmr_setup_smoothing_json(const wmr_setup *su, wmr_json *j) {
  const wmr_setup_smoothing *m = &su->smoothing;
  if (!m->on) return;
  wmr_json_object(j, "terrain", 1);
  wmr_json_num(j, "smoothing_lambda", "%.6e", m->lambda);
  wmr_json_bool(j, "by_gcv", m->by_gcv);
  wmr_json_num(j, "dof", "%.6e", m->dof);
  wmr_json_num(j, "rms_deviation", "%.6e", m->rms_dev);
  wmr_json_num(j, "max_deviation", "%.6e", m->max_dev);
  wmr_json_num(j, "rms_laplacian_interpolated", "%.6e", m->rms_laplacian[0]);
  wmr_json_num(j, "rms_laplacian_smoothed", "%.6e", m->rms_laplacian[1]);
  wmr_json_num(j, "rms_third_interpolated", "%.6e", m->rms_third[0]);
  wmr_json_num(j, "rms_third_smoothed", "%.6e", m->rms_third[1]);
  wmr_json_num(j, "setup_s", "%.3f", m->seconds);
  wmr_json_end(j);
}

void wmr_setup_smoothing_text(const wmr_setup *su, FILE *f) {
  const wmr_setup_smoothing *m = &su->smoothing;
  if (!m->on) return;
  fprintf(f,
          "  terrain smoothed: lambda %.3e m^10%s, deviation at the nodes rms %.3e max %.3e m, "
          "rms fxx+fyy %.3e -> %.3e 1/m, rms third partials %.3e -> %.3e 1/m^2 (%.3f s)\n",
          m->lambda, m->by_gcv ? " (GCV)" : "", m->rms_dev, m->max_dev, m->rms_laplacian[0],
          m->rms_laplacian[1], m->rms_third[0], m->rms_third[1], m->seconds);
}

/* terrain kind "sines": the sines and the bumps, each a set of equal-length lists */
static int read_sines(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  double z0 = 0, a[WMR_TERRAIN_MAX_TERMS], kx[WMR_TERRAIN_MAX_TERMS], ky[WMR_TERRAIN_MAX_TERMS],
         ph[WMR_TERRAIN_MAX_TERMS];
  int n[4] = {0, 0, 0, 0};
  wmr_sine_term st[WMR_TERRAIN_MAX_TERMS];
  wmr_bump_term bt[WMR_TERRAIN_MAX_TERMS];
  TRY(wmr_scn_num(s, "terrain.z0", &z0, 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.sine_a", a, WMR_TERRAIN_MAX_TERMS, &n[0], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.sine_kx", kx, WMR_TERRAIN_MAX_TERMS, &n[1], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.sine_ky", ky, WMR_TERRAIN_MAX_TERMS, &n[2], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.sine_phase", ph, WMR_TERRAIN_MAX_TERMS, &n[3], 0, err, errlen));
  if (n[1] != n[0] || n[2] != n[0] || n[3] != n[0])
    return wmr_scn_errorf(s, "terrain.sine_a", err, errlen,
                          "sine_a, sine_kx, sine_ky, sine_phase must have the same length"),
           -1;
  for (int i = 0; i < n[0]; i++) st[i] = (wmr_sine_term){a[i], kx[i], ky[i], ph[i]};
  int m[4] = {0, 0, 0, 0};
  TRY(wmr_scn_nums(s, "terrain.bump_a", a, WMR_TERRAIN_MAX_TERMS, &m[0], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.bump_x", kx, WMR_TERRAIN_MAX_TERMS, &m[1], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.bump_y", ky, WMR_TERRAIN_MAX_TERMS, &m[2], 0, err, errlen));
  TRY(wmr_scn_nums(s, "terrain.bump_sigma", ph, WMR_TERRAIN_MAX_TERMS, &m[3], 0, err, errlen));
  if (m[1] != m[0] || m[2] != m[0] || m[3] != m[0])
    return wmr_scn_errorf(s, "terrain.bump_a", err, errlen,
                          "bump_a, bump_x, bump_y, bump_sigma must have the same length"),
           -1;
  for (int i = 0; i < m[0]; i++) {
    if (!(ph[i] > 0))
      return wmr_scn_errorf(s, "terrain.bump_sigma", err, errlen, "element %d must be > 0", i + 1), -1;
    bt[i] = (wmr_bump_term){a[i], kx[i], ky[i], ph[i]};
  }
  return wmr_terrain_sines(&su->terrain, z0, n[0], st, m[0], bt) == WMR_OK ? 0 : -1;
}

/* terrain kind "dem": the DEM file, smoothed (terrain.smoothing) or as it is */
static int read_dem(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  char path[4096];
  TRY(wmr_scn_path(s, "terrain.file", path, sizeof path, 1, err, errlen));
  double lambda = 0.0;
  TRY(read_smoothing(s, &lambda, err, errlen));
  wmr_dem dem;
  if (wmr_dem_read(path, &dem, err, errlen) != 0) return -1;
  int rc;
  if (lambda == 0.0) {
    rc = wmr_dem_to_terrain(&dem, &su->terrain, &su->terrain_mem, err, errlen);
  } else {
    wmr_terrain_smooth_info info;
    wmr_terrain_nodes nodes[2];
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    rc = wmr_dem_to_terrain_smoothed(&dem, lambda, &su->terrain, &su->terrain_mem, &info, nodes,
                                     err, errlen);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (rc == 0) {
      wmr_setup_smoothing *sm = &su->smoothing;
      sm->on = 1;
      sm->by_gcv = info.by_gcv;
      sm->lambda = info.lambda;
      sm->dof = info.dof;
      sm->rms_dev = nodes[1].rms_dev;
      sm->max_dev = nodes[1].max_dev;
      for (int k = 0; k < 2; k++) {
        sm->rms_laplacian[k] = nodes[k].rms_laplacian;
        sm->rms_third[k] = nodes[k].rms_third;
      }
      sm->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    }
  }
  wmr_dem_free(&dem);
  return rc == 0 ? 0 : -1;
}

static int read_terrain(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  const char *kind = "dem";
  TRY(wmr_scn_str(s, "terrain.kind", &kind, 1, err, errlen));
  if ((strcmp(kind, "plane") == 0 || strcmp(kind, "sines") == 0) && wmr_scn_has(s, "terrain.smoothing"))
    return wmr_scn_errorf(s, "terrain.smoothing", err, errlen,
                          "only for kind = \"dem\" (kind is \"%s\")", kind),
           -1;
  if (strcmp(kind, "plane") == 0) {
    double z0 = 0, sx = 0, sy = 0;
    TRY(wmr_scn_num(s, "terrain.z0", &z0, 0, err, errlen));
    TRY(wmr_scn_num(s, "terrain.slope_x", &sx, 0, err, errlen));
    TRY(wmr_scn_num(s, "terrain.slope_y", &sy, 0, err, errlen));
    return wmr_terrain_plane(&su->terrain, z0, sx, sy) == WMR_OK ? 0 : -1;
  }
  if (strcmp(kind, "sines") == 0) return read_sines(s, su, err, errlen);
  if (strcmp(kind, "dem") == 0) return read_dem(s, su, err, errlen);
  return wmr_scn_errorf(s, "terrain.kind", err, errlen, "expected \"dem\", \"plane\" or \"sines\", got \"%s\"", kind),
         -1;
}

/* Physical parameters by name under [section]; defaults from the library. */
static int read_params(wmr_scn *s, const char *section, wmr_model *m, char *err, size_t errlen) {
  for (int i = 0; i < m->np; i++) {
    char key[128];
    snprintf(key, sizeof key, "%s.%s", section, wmr_param_name(m, i));
    TRY(wmr_scn_num(s, key, &m->param[i], 0, err, errlen));
  }
  const int tube = wmr_param_index(m, "tube_radius"), rim = wmr_param_index(m, "rim_radius");
  if (tube >= 0 && rim >= 0 && m->param[tube] > 0 && m->param[rim] > 0 && !(m->param[tube] < m->param[rim])) {
    char key[128], rkey[128];
    /* name a key the scenario set (either may be the default), so the message has its line */
    snprintf(key, sizeof key, "%s.tube_radius", section);
    snprintf(rkey, sizeof rkey, "%s.rim_radius", section);
    if (!wmr_scn_has(s, key) && wmr_scn_has(s, rkey)) snprintf(key, sizeof key, "%s", rkey);
    return wmr_scn_errorf(s, key, err, errlen,
                          "tube_radius %g >= rim_radius %g: the torus self-intersects (the tube must be thinner than the rim radius)",
                          m->param[tube], m->param[rim]),
           -1;
  }
  if (wmr_model_check(m) != WMR_OK) {
    /* name the culprit: the first parameter whose default value makes the model valid again */
    wmr_model probe = *m;
    for (int i = 0; i < m->np; i++) {
      wmr_model def;
      if ((m->kind == WMR_MODEL_ROBOT ? wmr_model_robot(&def, m->terrain, NULL) : wmr_model_wheel(&def, m->terrain, NULL)) != WMR_OK)
        break;
      probe.param[i] = def.param[i];
      if (wmr_model_check(&probe) == WMR_OK) {
        char key[128];
        snprintf(key, sizeof key, "%s.%s", section, wmr_param_name(m, i));
        return wmr_scn_errorf(s, key, err, errlen, "%g is out of range (masses, inertias and radii must be > 0; g, stiffness and damping >= 0)", m->param[i]), -1;
      }
    }
    snprintf(err, errlen, "%s: [%s] parameters out of range (masses, inertias and radii must be > 0; g, stiffness and damping >= 0)",
             s->path ? s->path : "scenario", section);
    return -1;
  }
  return 0;
}

static int read_solver(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  wmr_model *m = &su->model;
  long it = m->position_iterations;
  int vp = m->velocity_projection;
  const char *integ = "rk4";
  TRY(wmr_scn_num(s, "solver.dt", &m->dt, 0, err, errlen));
  TRY(wmr_scn_num(s, "solver.duration", &su->duration, 1, err, errlen));
  TRY(wmr_scn_int(s, "solver.position_iterations", &it, 0, err, errlen));
  TRY(wmr_scn_bool(s, "solver.velocity_projection", &vp, 0, err, errlen));
  TRY(wmr_scn_str(s, "solver.integrator", &integ, 0, err, errlen));
  if (!(m->dt > 0 && m->dt <= 0.1))
    return wmr_scn_errorf(s, "solver.dt", err, errlen, "must be in (0, 0.1] s"), -1;
  if (!(su->duration >= 0 && su->duration <= 1e7))
    return wmr_scn_errorf(s, "solver.duration", err, errlen, "must be in [0, 1e7] s"), -1;
  if (it < 0 || it > 100)
    return wmr_scn_errorf(s, "solver.position_iterations", err, errlen, "must be in [0, 100]"), -1;
  if (strcmp(integ, "rk4") != 0)
    return wmr_scn_errorf(s, "solver.integrator", err, errlen, "only \"rk4\" is available"), -1;
  /* llround of a quotient beyond LLONG_MAX is undefined (it gave 0 steps: a run that did nothing
     and said ok), so the count is bounded before it is rounded */
  const double n = nearbyint(su->duration / m->dt);
  if (!(n <= WMR_SETUP_MAX_STEPS))
    return wmr_scn_errorf(s, "solver.duration", err, errlen,
                          "%g s at dt = %g s is %.3g steps, more than the limit of %.0e", su->duration, m->dt, n,
                          WMR_SETUP_MAX_STEPS),
           -1;
  m->position_iterations = (int)it;
  m->velocity_projection = vp;
  su->steps = (long long)n;
  return 0;
}

/* The rates a caller gives when the scenario gives none (the model at rest). */
int wmr_setup_default_given(const wmr_model *m, int *given) {
  if (m->kind == WMR_MODEL_ROBOT) {
    given[0] = WMR_ROBOT_THETA1;
    given[1] = WMR_ROBOT_THETA2;
    given[2] = WMR_ROBOT_PHI3;
    return 3;
  }
  given[0] = WMR_GEN_WHEEL_Q_U_W; /* u_w, v_w, psi: psi_dot must be given (its column of Psi is zero) */
  given[1] = WMR_GEN_WHEEL_Q_V_W;
  given[2] = WMR_GEN_WHEEL_Q_PSI;
  return 3;
}

static int is_placement_key(const wmr_model *m, int i) {
  return m->kind == WMR_MODEL_ROBOT && i >= WMR_ROBOT_THETA1 && i != WMR_ROBOT_ALPHA && i != WMR_ROBOT_BETA &&
         i != WMR_ROBOT_ZC;
}

static int read_initial(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  const wmr_model *m = &su->model;
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ];
  int given[WMR_MAX_NQ], ngiven = 0, nq_given = 0, place_ok = 1;
  int have[WMR_MAX_NQ];
  for (int i = 0; i < m->nq; i++) {
    char key[128];
    snprintf(key, sizeof key, "initial.%s", wmr_coord_name(m, i));
    q[i] = 0.0;
    int r = wmr_scn_num(s, key, &q[i], 0, err, errlen);
    TRY(r);
    have[i] = r == 0;
    nq_given += have[i];
    if (have[i] && !is_placement_key(m, i)) place_ok = 0;
    snprintf(key, sizeof key, "initial.%s_dot", wmr_coord_name(m, i));
    qd[i] = 0.0;
    r = wmr_scn_num(s, key, &qd[i], 0, err, errlen);
    TRY(r);
    if (r == 0) given[ngiven++] = i;
  }
  if (nq_given != m->nq) {
    int placed = place_ok && have[WMR_ROBOT_XC] && have[WMR_ROBOT_YC] && have[WMR_ROBOT_GAMMA];
    if (!placed) {
      if (m->kind == WMR_MODEL_ROBOT)
        snprintf(err, errlen, "%s: [initial] give all %d coordinates, or a placement: x_c, y_c, gamma (and optionally theta_1..3, delta_1..2, phi_3)",
                 s->path, m->nq);
      else
        snprintf(err, errlen, "%s: [initial] all %d coordinates are required (got %d)", s->path, m->nq, nq_given);
      return -1;
    }
    wmr_status st = wmr_robot_place(m, q[WMR_ROBOT_XC], q[WMR_ROBOT_YC], q[WMR_ROBOT_GAMMA], q + WMR_ROBOT_THETA1, q);
    if (st != WMR_OK) {
      snprintf(err, errlen, "%s: [initial] cannot place the robot there: %s", s->path, wmr_status_name(st));
      return -1;
    }
  }
  wmr_status st = wmr_data_reset(m, &su->data0, q, qd);
  if (st != WMR_OK) {
    snprintf(err, errlen, "%s: [initial] state rejected by the plant: %s", s->path, wmr_status_name(st));
    return -1;
  }
  if (m->nh > 0 && !(su->data0.residual_holonomic <= 1e-9)) {
    snprintf(err, errlen, "%s: [initial] coordinates violate the closure constraints (max residual %.3g); give a placement instead",
             s->path, su->data0.residual_holonomic);
    return -1;
  }
  if (ngiven == m->nq) {  // a full state: it must already be consistent
    if (!(su->data0.residual_velocity <= 1e-9)) {
      snprintf(err, errlen, "%s: [initial] rates violate the constraints (|Psi qd| = %.3g); give %d of them and let the plant solve the rest",
               s->path, su->data0.residual_velocity, m->nq - m->nc);
      return -1;
    }
    return 0;
  }
  if (ngiven == 0) ngiven = wmr_setup_default_given(m, given);
  if (ngiven != m->nq - m->nc) {
    snprintf(err, errlen, "%s: [initial] give all %d rates, exactly %d of them or none (got %d); the plant solves the rest",
             s->path, m->nq, m->nq - m->nc, ngiven);
    return -1;
  }
  st = wmr_consistent_rates(m, &su->data0, given, ngiven);
  if (st != WMR_OK) {
    snprintf(err, errlen, "%s: [initial] cannot solve the remaining rates from the given ones: %s", s->path,
             wmr_status_name(st));
    return -1;
  }
  return 0;
}

void wmr_setup_inputs(const wmr_setup *su, const wmr_model *m, wmr_data *d) {
  wmr_inputs_eval(su->inputs, su->ninputs, d->t, d->u);
  if (m->input_hold == WMR_HOLD_LINEAR) wmr_inputs_eval(su->inputs, su->ninputs, (double)(d->step + 1) * m->dt, d->u_end);
}

/* inputs.hold: a string naming the hold; absent is "linear" (the inputs are known functions of
   time, so the runner can sample the step's end as well as its start) */
static int read_hold(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  const char *hold = "linear";
  TRY(wmr_scn_str(s, "inputs.hold", &hold, 0, err, errlen));
  if (strcmp(hold, "linear") == 0) su->input_hold = WMR_HOLD_LINEAR;
  else if (strcmp(hold, "zero") == 0) su->input_hold = WMR_HOLD_ZERO;
  else return wmr_scn_errorf(s, "inputs.hold", err, errlen, "expected \"linear\" or \"zero\", got \"%s\"", hold), -1;
  return 0;
}

int wmr_setup_from_scenario(wmr_scn *s, wmr_setup *su, char *err, size_t errlen) {
  memset(su, 0, sizeof *su);
  if (err && errlen) err[0] = '\0';
  const char *model = NULL;
  TRY(wmr_scn_str(s, "model", &model, 1, err, errlen));
  const int robot = strcmp(model, "robot") == 0;
  if (!robot && strcmp(model, "wheel") != 0)
    return wmr_scn_errorf(s, "model", err, errlen, "expected \"wheel\" or \"robot\", got \"%s\"", model), -1;
  snprintf(su->model_name, sizeof su->model_name, "%s", model);
  if (read_terrain(s, su, err, errlen) < 0) {
    if (!err[0]) snprintf(err, errlen, "%s: [terrain] invalid", s->path);
    return -1;
  }
  if ((robot ? wmr_model_robot(&su->model, &su->terrain, NULL) : wmr_model_wheel(&su->model, &su->terrain, NULL)) !=
      WMR_OK) {
    snprintf(err, errlen, "%s: cannot build the %s model", s->path, model);
    return -1;
  }
  TRY(read_params(s, robot ? "robot" : "wheel", &su->model, err, errlen));
  su->ninputs = su->model.nu;
  if (su->model.nu > 0) { /* inputs.<name> by the model's input names (tau_1 ..) */
    const char *names[WMR_MAX_NU];
    for (int i = 0; i < su->model.nu; i++) names[i] = wmr_input_name(&su->model, i);
    TRY(wmr_inputs_read(s, names, su->model.nu, su->inputs, err, errlen));
    TRY(read_hold(s, su, err, errlen));
  }
  TRY(read_solver(s, su, err, errlen));
  TRY(read_initial(s, su, err, errlen));
  return 0;
}

void wmr_setup_free(wmr_setup *su) {
  if (!su) return;
  free(su->terrain_mem);
  su->terrain_mem = NULL;
}
