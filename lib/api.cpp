// The C API: argument checks, dispatch on the model kind, and the halting rule (a data that
// holds an error is not stepped again until it is reset).
#include <cmath>
#include <cstring>

#include "model_robot.hpp"
#include "model_wheel.hpp"
#include "solver.hpp"
#include "wmr.h"

namespace {

const char *const kWheelParams[] = {"g", "mass", "tube_radius", "rim_radius"};
const double kWheelDefaults[] = {9.81, 1.0, 0.05, 0.25};  // docs/design.md §3.1
const char *const kWheelCoords[] = {"u_w", "v_w", "u_g", "v_g", "psi"};

// The order of generated/wmr_robot_kernels.txt (tools/model_robot.py PARAMS).
const char *const kRobotParams[] = {
    "g", "platform_mass", "platform_ixx", "platform_iyy", "platform_izz", "wheel_mass", "tube_radius",
    "rim_radius", "actuator_ixx", "actuator_iyy", "actuator_izz", "link_ixx", "link_iyy", "link_izz", "k_1", "k_2",
    "c_1", "c_2", "p1_x", "p1_y", "p1_z", "p2_x", "p2_y", "p2_z", "p3_x", "p3_y", "p3_z"};
// docs/design.md §4.8 defaults: the paper's masses, inertias, k and c; a 1 m x 1 m plate; rear track 1 m,
// wheelbase 1 m, the platform centre at the centroid of the wheel centres.
const double kRobotDefaults[] = {9.81, 10.0, 10.0 / 12, 10.0 / 12, 10.0 / 6, 1.0, 0.05, 0.25, 0.1, 0.1, 0.1, 0.1,
                                 0.1, 0.1, 16.2376, 16.2376, 0.574, 0.574, 0.5, -1.0 / 3, 0.0, -0.5, -1.0 / 3, 0.0,
                                 0.0, 2.0 / 3, 0.0};
static_assert(sizeof kRobotParams / sizeof kRobotParams[0] == WMR_ROBOT_NPARAM, "robot parameter names");
static_assert(sizeof kRobotDefaults / sizeof kRobotDefaults[0] == WMR_ROBOT_NPARAM, "robot defaults");
static_assert(WMR_ROBOT_NP == WMR_ROBOT_NPARAM, "generated parameter count");
const char *const kRobotCoords[] = {"u_1", "v_1", "ug_1", "vg_1", "psi_1", "u_2", "v_2", "ug_2", "vg_2", "psi_2",
                                    "u_3", "v_3", "ug_3", "vg_3", "psi_3", "theta_1", "theta_2", "theta_3",
                                    "delta_1", "delta_2", "phi_3", "alpha", "beta", "gamma", "x_c", "y_c", "z_c"};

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
  if (m->position_iterations < 0 || m->position_iterations > 100) return WMR_ERR_ARG;
  if (!(m->singular_tol > 0.0) || !(m->singular_tol < 1.0)) return WMR_ERR_ARG;
  if (!(m->max_tilt > 0.0) || !(m->max_tilt < 1.5707963267948966)) return WMR_ERR_ARG;
  if (m->np < 0 || m->np > WMR_MAX_NP || !all_finite(m->param, m->np)) return WMR_ERR_ARG;
  if (m->kind == WMR_MODEL_WHEEL) {
    const double *p = m->param;
    if (!(p[WMR_WHEEL_P_G] >= 0.0) || !(p[WMR_WHEEL_P_MASS] > 0.0) || !(p[WMR_WHEEL_P_TUBE_RADIUS] > 0.0) ||
        !(p[WMR_WHEEL_P_RIM_RADIUS] > 0.0))
      return WMR_ERR_ARG;
    // a tube as thick as the rim radius self-intersects: the surface is no longer a ring torus
    if (!(p[WMR_WHEEL_P_TUBE_RADIUS] < p[WMR_WHEEL_P_RIM_RADIUS])) return WMR_ERR_ARG;
    return WMR_OK;
  }
  if (m->kind == WMR_MODEL_ROBOT) {
    const double *p = m->param;
    if (!(p[WMR_ROBOT_P_G] >= 0.0)) return WMR_ERR_ARG;
    for (int i = WMR_ROBOT_P_PLATFORM_MASS; i <= WMR_ROBOT_P_LINK_IZZ; i++)
      if (!(p[i] > 0.0)) return WMR_ERR_ARG;  // every body needs mass/inertia: M must be definite
    for (int i = WMR_ROBOT_P_K1; i <= WMR_ROBOT_P_C2; i++)
      if (!(p[i] >= 0.0)) return WMR_ERR_ARG;
    if (!(p[WMR_ROBOT_P_TUBE_RADIUS] < p[WMR_ROBOT_P_RIM_RADIUS])) return WMR_ERR_ARG;  // as for the wheel
    return WMR_OK;
  }
  return WMR_ERR_ARG;
}

// Shared defaults of the solver settings.
static void solver_defaults(wmr_model *m) {
  m->dt = 1e-3;
  m->integrator = WMR_INTEGRATOR_RK4;
  m->position_iterations = 3;
  m->velocity_projection = 1;
  m->singular_tol = 1e-9;
  // 80 degrees: past this the contact runs onto the flat top of the tube, where the torus and
  // the ground curve alike and the contact rates blow up (the wheel is lying down).
  m->max_tilt = 1.4;
}

wmr_status wmr_model_robot(wmr_model *m, const wmr_terrain *terrain, const double *param) {
  if (!m || !terrain) return WMR_ERR_ARG;
  std::memset(m, 0, sizeof *m);
  m->kind = WMR_MODEL_ROBOT;
  m->nq = WMR_ROBOT_NQ;
  m->nh = 18;
  m->nc = 24;
  m->nu = 3;
  m->ncontact = 3;
  m->np = WMR_ROBOT_NPARAM;
  for (int i = 0; i < WMR_ROBOT_NPARAM; i++) m->param[i] = param ? param[i] : kRobotDefaults[i];
  m->terrain = terrain;
  solver_defaults(m);
  return wmr_model_check(m);
}

wmr_status wmr_model_wheel(wmr_model *m, const wmr_terrain *terrain, const double *param) {
  if (!m || !terrain) return WMR_ERR_ARG;
  std::memset(m, 0, sizeof *m);
  m->kind = WMR_MODEL_WHEEL;
  m->nq = WMR_WHEEL_NQ;
  m->nh = 0;
  m->nc = WMR_WHEEL_NC;
  m->nu = 0;
  m->ncontact = 1;
  m->np = WMR_WHEEL_NP;
  for (int i = 0; i < WMR_WHEEL_NP; i++) m->param[i] = param ? param[i] : kWheelDefaults[i];
  m->terrain = terrain;
  solver_defaults(m);
  return wmr_model_check(m);
}

const char *wmr_param_name(const wmr_model *m, int i) {
  if (!m || i < 0 || i >= m->np) return nullptr;
  if (m->kind == WMR_MODEL_WHEEL) return kWheelParams[i];
  if (m->kind == WMR_MODEL_ROBOT) return kRobotParams[i];
  return nullptr;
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
  if (!m || i < 0 || i >= m->nq) return nullptr;
  if (m->kind == WMR_MODEL_WHEEL) return kWheelCoords[i];
  if (m->kind == WMR_MODEL_ROBOT) return kRobotCoords[i];
  return nullptr;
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
  for (int i = 0; i < 6; i++) q[15 + i] = j[i];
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
  for (int i = 0; i < 15; i++) unknown[n++] = i;
  unknown[n++] = WMR_ROBOT_ALPHA;
  unknown[n++] = WMR_ROBOT_BETA;
  unknown[n++] = WMR_ROBOT_ZC;
  return wmr_solve_closure(m, q, unknown, n);
}

wmr_status wmr_step(const wmr_model *m, wmr_data *d) {
  if (!m || !d) return WMR_ERR_ARG;
  if (d->status != WMR_OK) return WMR_ERR_HALTED;
  if (!all_finite(d->u, m->nu)) {  // a bad input never reaches the solver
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
