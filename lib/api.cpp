// The C API: argument checks, dispatch on the model kind, and the halting rule (a data that
// holds an error is not stepped again until it is reset).
#include <cmath>
#include <cstring>

#include "model_robot.hpp"
#include "model_wheel.hpp"
#include "solver.hpp"
#include "wmr.h"

namespace {

// Names, defaults and bounds are the model files' (tools/model/model_*.py), emitted with the kernels.
static_assert(WMR_MAX_NQ >= WMR_GEN_ROBOT_NQ && WMR_MAX_NQ >= WMR_GEN_WHEEL_NQ, "WMR_MAX_NQ");
static_assert(WMR_MAX_NC >= WMR_GEN_ROBOT_NC && WMR_MAX_NC >= WMR_GEN_WHEEL_NC, "WMR_MAX_NC");
static_assert(WMR_MAX_NP >= WMR_GEN_ROBOT_NP && WMR_MAX_NP >= WMR_GEN_WHEEL_NP, "WMR_MAX_NP");
static_assert(WMR_MAX_NU >= WMR_GEN_ROBOT_NU && WMR_MAX_NU >= WMR_GEN_WHEEL_NU, "WMR_MAX_NU");
static_assert(WMR_MAX_CONTACTS >= WMR_GEN_ROBOT_NCONTACT && WMR_MAX_CONTACTS >= WMR_GEN_WHEEL_NCONTACT,
              "WMR_MAX_CONTACTS");

const wmr_gen_model *meta(const wmr_model *m) {
  if (!m) return nullptr;
  if (m->kind == WMR_MODEL_WHEEL) return &wmr_gen_wheel;
  if (m->kind == WMR_MODEL_ROBOT) return &wmr_gen_robot;
  return nullptr;
}

// The sizes and the defaults (or param) of g into m.
void model_init(wmr_model *m, int kind, const wmr_gen_model &g, const wmr_terrain *terrain, const double *param) {
  std::memset(m, 0, sizeof *m);
  m->kind = kind;
  m->nq = g.nq;
  m->nh = g.nh;
  m->nc = g.nc;
  m->nu = g.nu;
  m->ncontact = g.ncontact;
  m->np = g.np;
  for (int i = 0; i < g.np; i++) m->param[i] = param ? param[i] : g.param[i].def;
  m->terrain = terrain;
}

bool in_bounds(const wmr_gen_param &g, double v) {
  if (g.bound == WMR_GEN_BOUND_GT) return v > g.lower;
  if (g.bound == WMR_GEN_BOUND_GE) return v >= g.lower;
  return true;
}

template <class F>
wmr_status dispatch(const wmr_model *m, F &&f) {
  if (!m) return WMR_ERR_ARG;
  switch (m->kind) {
    case WMR_MODEL_WHEEL: return f(wmr::Solver<wmr::WheelModel>{});
    case WMR_MODEL_ROBOT: return f(wmr::Solver<wmr::RobotModel>{});
    default: return WMR_ERR_ARG;
  }
}

bool all_finite(const double *x, int n) {
  for (int i = 0; i < n; i++)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace

extern "C" {

wmr_status wmr_model_check(const wmr_model *m) {
  if (!m || !m->terrain) return WMR_ERR_ARG;
  if (!(m->dt > 0.0) || !std::isfinite(m->dt)) return WMR_ERR_ARG;
  if (m->integrator != WMR_INTEGRATOR_RK4) return WMR_ERR_ARG;
  if (m->input_hold != WMR_HOLD_ZERO && m->input_hold != WMR_HOLD_LINEAR) return WMR_ERR_ARG;
  if (m->position_iterations < 0 || m->position_iterations > 100) return WMR_ERR_ARG;
  if (!(m->singular_tol > 0.0) || !(m->singular_tol < 1.0)) return WMR_ERR_ARG;
  if (!(m->max_tilt > 0.0) || !(m->max_tilt < 1.5707963267948966)) return WMR_ERR_ARG;
  if (m->np < 0 || m->np > WMR_MAX_NP || !all_finite(m->param, m->np)) return WMR_ERR_ARG;
  const wmr_gen_model *g = meta(m);
  if (!g || m->np != g->np) return WMR_ERR_ARG;
  const double *p = m->param;
  // the generated bounds: every body needs mass/inertia (M must be definite), a torus its radii
  for (int i = 0; i < g->np; i++)
    if (!in_bounds(g->param[i], p[i])) return WMR_ERR_ARG;
  // a tube as thick as the rim radius self-intersects: the surface is no longer a ring torus
  if (m->kind == WMR_MODEL_WHEEL && !(p[WMR_WHEEL_P_TUBE_RADIUS] < p[WMR_WHEEL_P_RIM_RADIUS])) return WMR_ERR_ARG;
  if (m->kind == WMR_MODEL_ROBOT && !(p[WMR_ROBOT_P_TUBE_RADIUS] < p[WMR_ROBOT_P_RIM_RADIUS])) return WMR_ERR_ARG;
  return WMR_OK;
}

// Shared defaults of the solver settings.
static void solver_defaults(wmr_model *m) {
  m->dt = 1e-3;
  m->integrator = WMR_INTEGRATOR_RK4;
  m->input_hold = WMR_HOLD_ZERO;
  m->position_iterations = 3;
  m->velocity_projection = 1;
  m->singular_tol = 1e-9;
  // 80 degrees: past this the contact runs onto the flat top of the tube, where the torus and
  // the ground curve alike and the contact rates blow up (the wheel is lying down).
  m->max_tilt = 1.4;
}

wmr_status wmr_model_robot(wmr_model *m, const wmr_terrain *terrain, const double *param) {
  if (!m || !terrain) return WMR_ERR_ARG;
  model_init(m, WMR_MODEL_ROBOT, wmr_gen_robot, terrain, param);
  solver_defaults(m);
  return wmr_model_check(m);
}

wmr_status wmr_model_wheel(wmr_model *m, const wmr_terrain *terrain, const double *param) {
  if (!m || !terrain) return WMR_ERR_ARG;
  model_init(m, WMR_MODEL_WHEEL, wmr_gen_wheel, terrain, param);
  solver_defaults(m);
  return wmr_model_check(m);
}

const char *wmr_param_name(const wmr_model *m, int i) {
  const wmr_gen_model *g = meta(m);
  if (!g || i < 0 || i >= m->np || i >= g->np) return nullptr;
  return g->param[i].name;
}

int wmr_param_index(const wmr_model *m, const char *name) {
  if (!m || !name) return -1;
  for (int i = 0; i < m->np; i++) {
    const char *n = wmr_param_name(m, i);
    if (n && std::strcmp(n, name) == 0) return i;
  }
  return -1;
}

const char *wmr_coord_name(const wmr_model *m, int i) {
  const wmr_gen_model *g = meta(m);
  if (!g || i < 0 || i >= m->nq || i >= g->nq) return nullptr;
  return g->coord[i].name;
}

const char *wmr_input_name(const wmr_model *m, int i) {
  const wmr_gen_model *g = meta(m);
  if (!g || i < 0 || i >= m->nu || i >= g->nu) return nullptr;
  return g->input[i].name;
}

int wmr_input_coord(const wmr_model *m, int i) {
  const wmr_gen_model *g = meta(m);
  if (!g || i < 0 || i >= m->nu || i >= g->nu) return -1;
  return g->input[i].coord;
}

wmr_status wmr_observe(const wmr_model *m, wmr_data *d) {
  if (!d) return WMR_ERR_ARG;
  return dispatch(m, [&](auto S) { return decltype(S)::observe(m, d); });
}

wmr_status wmr_data_reset(const wmr_model *m, wmr_data *d, const double *q, const double *qd) {
  if (!m || !d || !q || !qd) return WMR_ERR_ARG;
  wmr_status s = wmr_model_check(m);
  if (s != WMR_OK) return s;
  if (!all_finite(q, m->nq) || !all_finite(qd, m->nq)) return WMR_ERR_NONFINITE;
  std::memset(d, 0, sizeof *d);
  std::memcpy(d->q, q, sizeof(double) * (size_t)m->nq);
  std::memcpy(d->qd, qd, sizeof(double) * (size_t)m->nq);
  s = wmr_observe(m, d);
  d->status = s;
  return s;
}

wmr_status wmr_consistent_rates(const wmr_model *m, wmr_data *d, const int *given, int ngiven) {
  if (!d) return WMR_ERR_ARG;
  return dispatch(m, [&](auto S) { return decltype(S)::consistent_rates(m, d, given, ngiven); });
}

wmr_status wmr_forward(const wmr_model *m, wmr_data *d) {
  if (!d) return WMR_ERR_ARG;
  return dispatch(m, [&](auto S) { return decltype(S)::forward(m, d); });
}

wmr_status wmr_applied_force(const wmr_model *m, const wmr_data *d, double *Q) {
  if (!m || !d || !Q) return WMR_ERR_ARG;
  if (m->kind == WMR_MODEL_WHEEL) {
    wmr::WheelModel::applied(m, d->q, d->qd, d->u, Q);
    return WMR_OK;
  }
  if (m->kind == WMR_MODEL_ROBOT) {
    wmr::RobotModel::applied(m, d->q, d->qd, d->u, Q);
    return WMR_OK;
  }
  return WMR_ERR_ARG;
}

wmr_status wmr_solve_closure(const wmr_model *m, double *q, const int *unknown, int n) {
  if (!q) return WMR_ERR_ARG;
  if (!all_finite(q, m ? m->nq : 0)) return WMR_ERR_NONFINITE;
  return dispatch(m, [&](auto S) { return decltype(S)::solve_closure(m, q, unknown, n); });
}

wmr_status wmr_robot_place(const wmr_model *m, double x_c, double y_c, double gamma, const double *joints,
                           double *q) {
  if (!m || !q || m->kind != WMR_MODEL_ROBOT) return WMR_ERR_ARG;
  if (!std::isfinite(x_c) || !std::isfinite(y_c) || !std::isfinite(gamma)) return WMR_ERR_NONFINITE;
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  const double *j = joints ? joints : zero;
  if (!all_finite(j, 6)) return WMR_ERR_NONFINITE;
  const double *p = m->param;
  const double pi = 3.14159265358979323846, rr = p[WMR_ROBOT_P_TUBE_RADIUS] + p[WMR_ROBOT_P_RIM_RADIUS];
  static_assert(WMR_ROBOT_PHI3 - WMR_ROBOT_THETA1 == 5, "joints = q[theta_1 .. phi_3]");
  for (int i = 0; i < 6; i++) q[WMR_ROBOT_THETA1 + i] = j[i];
  q[WMR_ROBOT_ALPHA] = q[WMR_ROBOT_BETA] = 0.0;
  q[WMR_ROBOT_GAMMA] = gamma;
  q[WMR_ROBOT_XC] = x_c;
  q[WMR_ROBOT_YC] = y_c;
  // Guess: a level platform with upright wheels straight below their attachment points. On flat
  // ground the contact chain equals Rz(gamma) Ry(delta) Rx(theta) at u = pi/2 - delta,
  // v = 3 pi/2 + theta, psi = -pi - gamma (the chain of docs/design.md §3.3); the front wheel steers
  // by phi_3.
  const double theta[3] = {j[0], j[1], j[2]}, delta[3] = {j[3], j[4], 0.0}, steer[3] = {0.0, 0.0, j[5]};
  double zsum = 0.0;
  for (int i = 0; i < 3; i++) {
    const double *P = p + WMR_ROBOT_P_P1 + 3 * i;
    double cx = x_c + std::cos(gamma) * P[0] - std::sin(gamma) * P[1];
    double cy = y_c + std::sin(gamma) * P[0] + std::cos(gamma) * P[1];
    double jet[WMR_JET_N];
    wmr_status s = wmr_terrain_jet(m->terrain, cx, cy, jet);
    if (s != WMR_OK) return s;
    q[5 * i + 0] = pi / 2 - delta[i];
    q[5 * i + 1] = 1.5 * pi + theta[i];
    q[5 * i + 2] = cx;
    q[5 * i + 3] = cy;
    q[5 * i + 4] = -pi - gamma - steer[i];
    zsum += jet[WMR_JET_F] + rr - P[2];
  }
  q[WMR_ROBOT_ZC] = zsum / 3.0;
  int unknown[18], n = 0;
  for (int i = 0; i < WMR_GEN_ROBOT_IPLAT; i++) unknown[n++] = i;  // the wheels' contact coordinates
  unknown[n++] = WMR_ROBOT_ALPHA;
  unknown[n++] = WMR_ROBOT_BETA;
  unknown[n++] = WMR_ROBOT_ZC;
  return wmr_solve_closure(m, q, unknown, n);
}

wmr_status wmr_step(const wmr_model *m, wmr_data *d) {
  if (!m || !d) return WMR_ERR_ARG;
  if (d->status != WMR_OK) return WMR_ERR_HALTED;
  if (!all_finite(d->u, m->nu) || (m->input_hold == WMR_HOLD_LINEAR && !all_finite(d->u_end, m->nu))) {
    // a bad input never reaches the solver
    d->nfault++;
    return WMR_ERR_NONFINITE;
  }
  wmr_status s = dispatch(m, [&](auto S) { return decltype(S)::step(m, d); });
  if (s != WMR_OK) {
    d->status = s;
    d->nfault++;
  }
  return s;
}

}  // extern "C"
