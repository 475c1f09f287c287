/* wmr: a fixed-step, allocation-free plant of torus wheels rolling without slip on uneven terrain
 * (Chakraborty & Ghosal 2005). C ABI; every function returns a wmr_status.
 *
 * Usage (MuJoCo-style: a constant model, a mutable data):
 *     wmr_terrain terrain;  wmr_terrain_plane(&terrain, 0, 0, 0);
 *     wmr_model m;          wmr_model_wheel(&m, &terrain, NULL);      // default parameters
 *     wmr_data d;           wmr_data_reset(&m, &d, q0, qd0);
 *     int given[3] = {0, 1, 4};  wmr_consistent_rates(&m, &d, given, 3);  // solve the other 2
 *     for (...) if (wmr_step(&m, &d) != WMR_OK) break;                  // d keeps the last valid state
 *
 * The library does no I/O, allocates nothing (both structs are plain values the caller owns), has
 * no global state and no threads. Equal inputs give bit-identical trajectories.
 */
#ifndef WMR_H
#define WMR_H

#include "wmr_robot_meta.h" /* sizes, indices, names, defaults, bounds: generated from tools/model/model_*.py */
#include "wmr_status.h"
#include "wmr_terrain.h"
#include "wmr_wheel_meta.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Capacities of wmr_model and wmr_data: literal, because they fix the structs' layout (the ABI); a
   model that outgrows them fails to compile (static_assert in lib/api.cpp against the generated
   sizes WMR_GEN_*_NQ, ...). */
#define WMR_MAX_NQ 27       /* generalized coordinates (the robot has WMR_GEN_ROBOT_NQ) */
#define WMR_MAX_NC 24       /* constraints, holonomic + non-holonomic */
#define WMR_MAX_NP 64       /* run-time physical parameters */
#define WMR_MAX_NU 3        /* actuator inputs */
#define WMR_MAX_CONTACTS 3  /* ground contact points */
#define WMR_CACHE_N 720     /* doubles of wmr_data's step cache (the robot's Psi factorization, jets) */

typedef enum { WMR_MODEL_WHEEL = 1, WMR_MODEL_ROBOT = 2 } wmr_model_kind;
typedef enum { WMR_INTEGRATOR_RK4 = 0 } wmr_integrator;
/* How the inputs vary over a step (docs/design.md §6.5). ZERO: d->u is held, as a controller's
   command is between two updates. LINEAR: first-order hold from d->u at t to d->u_end at t + dt,
   exact for ramps and for piecewise-linear inputs whose knots fall on steps, so such inputs keep
   the integrator's fourth order (under ZERO they are first order). */
typedef enum { WMR_HOLD_ZERO = 0, WMR_HOLD_LINEAR = 1 } wmr_input_hold;

/* Parameter indices of the wheel (tools/model/model_wheel.py; names by wmr_param_name). */
enum {
  WMR_WHEEL_P_G = WMR_GEN_WHEEL_P_G, WMR_WHEEL_P_MASS = WMR_GEN_WHEEL_P_MASS,
  WMR_WHEEL_P_TUBE_RADIUS = WMR_GEN_WHEEL_P_TUBE_RADIUS, WMR_WHEEL_P_RIM_RADIUS = WMR_GEN_WHEEL_P_RIM_RADIUS
};
/* Parameter indices of the robot (tools/model/model_robot.py; names by wmr_param_name). */
enum {
  WMR_ROBOT_P_G = WMR_GEN_ROBOT_P_G, WMR_ROBOT_P_PLATFORM_MASS = WMR_GEN_ROBOT_P_PLATFORM_MASS,
  WMR_ROBOT_P_PLATFORM_IXX = WMR_GEN_ROBOT_P_PLATFORM_IXX, WMR_ROBOT_P_PLATFORM_IYY = WMR_GEN_ROBOT_P_PLATFORM_IYY,
  WMR_ROBOT_P_PLATFORM_IZZ = WMR_GEN_ROBOT_P_PLATFORM_IZZ, WMR_ROBOT_P_WHEEL_MASS = WMR_GEN_ROBOT_P_WHEEL_MASS,
  WMR_ROBOT_P_TUBE_RADIUS = WMR_GEN_ROBOT_P_TUBE_RADIUS, WMR_ROBOT_P_RIM_RADIUS = WMR_GEN_ROBOT_P_RIM_RADIUS,
  WMR_ROBOT_P_ACTUATOR_IXX = WMR_GEN_ROBOT_P_ACTUATOR_IXX, WMR_ROBOT_P_ACTUATOR_IYY = WMR_GEN_ROBOT_P_ACTUATOR_IYY,
  WMR_ROBOT_P_ACTUATOR_IZZ = WMR_GEN_ROBOT_P_ACTUATOR_IZZ, WMR_ROBOT_P_LINK_IXX = WMR_GEN_ROBOT_P_LINK_IXX,
  WMR_ROBOT_P_LINK_IYY = WMR_GEN_ROBOT_P_LINK_IYY, WMR_ROBOT_P_LINK_IZZ = WMR_GEN_ROBOT_P_LINK_IZZ,
  WMR_ROBOT_P_K1 = WMR_GEN_ROBOT_P_K_1, WMR_ROBOT_P_K2 = WMR_GEN_ROBOT_P_K_2, WMR_ROBOT_P_C1 = WMR_GEN_ROBOT_P_C_1,
  WMR_ROBOT_P_C2 = WMR_GEN_ROBOT_P_C_2,
  WMR_ROBOT_P_P1 /* x, y, z follow */ = WMR_GEN_ROBOT_P_P1_X, WMR_ROBOT_P_P2 = WMR_GEN_ROBOT_P_P2_X,
  WMR_ROBOT_P_P3 = WMR_GEN_ROBOT_P_P3_X, WMR_ROBOT_NPARAM = WMR_GEN_ROBOT_NP
};
/* Robot coordinate indices (docs/design.md §4.1): wheel i in q[5i .. 5i+4] = (u, v, u_g, v_g, psi). */
enum {
  WMR_ROBOT_THETA1 = WMR_GEN_ROBOT_Q_THETA_1, WMR_ROBOT_THETA2 = WMR_GEN_ROBOT_Q_THETA_2,
  WMR_ROBOT_THETA3 = WMR_GEN_ROBOT_Q_THETA_3, WMR_ROBOT_DELTA1 = WMR_GEN_ROBOT_Q_DELTA_1,
  WMR_ROBOT_DELTA2 = WMR_GEN_ROBOT_Q_DELTA_2, WMR_ROBOT_PHI3 = WMR_GEN_ROBOT_Q_PHI_3,
  WMR_ROBOT_ALPHA = WMR_GEN_ROBOT_Q_ALPHA, WMR_ROBOT_BETA = WMR_GEN_ROBOT_Q_BETA, WMR_ROBOT_GAMMA = WMR_GEN_ROBOT_Q_GAMMA,
  WMR_ROBOT_XC = WMR_GEN_ROBOT_Q_X_C, WMR_ROBOT_YC = WMR_GEN_ROBOT_Q_Y_C, WMR_ROBOT_ZC = WMR_GEN_ROBOT_Q_Z_C
};

typedef struct {
  int kind;                     /* wmr_model_kind */
  int nq;                       /* coordinates */
  int nh;                       /* holonomic constraints (position level) */
  int nc;                       /* all constraints (velocity level rows of Psi), nc >= nh */
  int nu;                       /* actuator inputs */
  int ncontact;                 /* ground contact points */
  int np;                       /* parameters in use */
  double param[WMR_MAX_NP];     /* (np x 1) physical parameters, see wmr_param_name */
  const wmr_terrain *terrain;   /* not owned; must outlive the model */
  double dt;                    /* fixed step [s], default 1e-3 */
  int integrator;               /* wmr_integrator */
  int position_iterations;      /* Gauss-Newton iterations on the holonomic residuals per step */
  int velocity_projection;      /* 1: project qd onto ker Psi after each step (mass-weighted) */
  double singular_tol;          /* rank-loss threshold on the Cholesky pivots (relative) */
  double max_tilt;              /* [rad] largest |u_w - pi/2| of any wheel before WMR_ERR_FALLEN */
  int input_hold;               /* wmr_input_hold, default WMR_HOLD_ZERO */
} wmr_model;

/* The scalar observables, one row each: X(field of wmr_data, unit, in wmr-sim's trajectory.csv,
   meaning). The only list of them: wmr_data's fields, the trajectory CSV, the FMU's variables and
   Python's names expand it, in this order (docs/design.md section 4.7). work is not a function of
   (q, qd): it is integrated with the step. */
#define WMR_OBSERVABLES(X)                                                                              \
  X(ke, "J", 1, "kinetic energy")                                                                      \
  X(pe, "J", 1, "potential energy of gravity only (the suspension springs' is in energy)")            \
  X(energy, "J", 1, "ke + pe + the energy stored in the suspension springs (the robot's tilt springs)") \
  X(work, "J", 1, "work of the non-conservative forces since the start (actuators minus dampers)")    \
  X(residual_velocity, "", 1, "max |Psi qd| (no-slip and closure constraints at velocity level)")     \
  X(residual_holonomic, "", 1, "max |holonomic residual| (m or rad)")                                 \
  X(slip_speed, "m/s", 0, "max over the contacts of |slip| (0 when rolling without slip)")
#define WMR_OBS_COUNT_(field, unit, in_csv, meaning) +1
enum { WMR_NOBS = 0 WMR_OBSERVABLES(WMR_OBS_COUNT_) }; /* how many */
#undef WMR_OBS_COUNT_

typedef struct {
  double t;                             /* time [s] */
  long long step;                       /* steps taken since reset */
  double q[WMR_MAX_NQ];                 /* (nq x 1) coordinates */
  double qd[WMR_MAX_NQ];                /* (nq x 1) rates */
  double qdd[WMR_MAX_NQ];               /* (nq x 1) accelerations at the start of the last step */
  double lambda[WMR_MAX_NC];            /* (nc x 1) constraint multipliers, same instant */
  double u[WMR_MAX_NU];                 /* (nu x 1) actuator inputs at the step's start t */
  double u_end[WMR_MAX_NU];             /* (nu x 1) inputs at t + dt; read only under WMR_HOLD_LINEAR */
  /* observables at (t, q, qd), refreshed by wmr_observe and after every successful step */
  double jet[WMR_MAX_CONTACTS][WMR_JET_N];  /* terrain jet at each ground contact */
  double contact[WMR_MAX_CONTACTS][3];  /* ground contact points in {0} [m] */
  double center[WMR_MAX_CONTACTS][3];   /* wheel centres in {0} [m] */
  double slip[WMR_MAX_CONTACTS][3];     /* material contact-point velocity in {1}: x1, y1, z1 [m/s] */
#define WMR_OBS_FIELD_(field, unit, in_csv, meaning) double field;
  WMR_OBSERVABLES(WMR_OBS_FIELD_)       /* the scalars of WMR_OBSERVABLES, in its order */
#undef WMR_OBS_FIELD_
  /* health */
  int status;                           /* wmr_status of the last step; non-zero halts stepping */
  long long nfault;                     /* steps refused (the state was left as it was) */
  /* The step cache (opaque): the terrain jets and the factorization of Psi at q that the last
     step's velocity projection used and the next step's first stage would compute again (the
     robot; the wheel keeps none). It is used only while d->q, m->param (np values), m->terrain and
     m->singular_tol are, bit for bit, what it was made with, and it holds the very bits the
     stage would compute (tests/lib/test_solver.cpp), so writing q or qd, changing the model or
     copying a wmr_data needs no care. wmr_data_reset and wmr_observe clear it: call one after
     changing a terrain in place. */
  struct {
    int valid;                          /* 1: made at the key below */
    const wmr_terrain *terrain;         /* the key: m->terrain, */
    double singular_tol;                /* m->singular_tol, */
    double param[WMR_MAX_NP];           /* (np x 1) m->param, */
    double q[WMR_MAX_NQ];               /* (nq x 1) and q */
    double factor[WMR_CACHE_N];         /* the model's factorization at the key */
  } cache;
} wmr_data;

/* Models. param: np values in the documented layout, or NULL for the defaults. */
wmr_status wmr_model_wheel(wmr_model *m, const wmr_terrain *terrain, const double *param);
/* The three-wheeled robot: 27 coordinates, 18 holonomic + 6 no-slip constraints, inputs
   u = (tau_1, tau_2, tau_3) on theta_1, theta_2, phi_3. */
wmr_status wmr_model_robot(wmr_model *m, const wmr_terrain *terrain, const double *param);
/* Solve the holonomic constraints for the coordinates listed in unknown[0..n-1] (n = nh), the
   others held: Newton from q, at most 50 iterations, to max |residual| <= 1e-12. */
wmr_status wmr_solve_closure(const wmr_model *m, double *q, const int *unknown, int n);
/* Place the robot by platform x_c, y_c, yaw gamma and the joint angles
   joints = (theta_1, theta_2, theta_3, delta_1, delta_2, phi_3) (NULL: all zero): builds a guess
   and solves the closure for the 15 contact coordinates, alpha, beta and z_c. q: (27 x 1) out. */
wmr_status wmr_robot_place(const wmr_model *m, double x_c, double y_c, double gamma, const double *joints, double *q);
/* Parameter names ("mass", "tube_radius", ...) and lookup by name (-1 if unknown). */
const char *wmr_param_name(const wmr_model *m, int i);
int wmr_param_index(const wmr_model *m, const char *name);
/* Coordinate names in the order of docs/design.md §3.2, §4.1 ("u_w", "v_w", ...). */
const char *wmr_coord_name(const wmr_model *m, int i);
/* Actuator input i (0 <= i < nu): its name ("tau_1", ...: the scenario's inputs.NAME) and the
   coordinate it acts on (WMR_ROBOT_THETA1, ...); NULL / -1 if there is no such input. */
const char *wmr_input_name(const wmr_model *m, int i);
int wmr_input_coord(const wmr_model *m, int i);
/* Re-derive anything that depends on param after the caller changed it (validates values:
   WMR_ERR_ARG also for a self-intersecting torus, tube_radius >= rim_radius). */
wmr_status wmr_model_check(const wmr_model *m);

/* Set the state (no consistency enforced), zero time/work/inputs (u and u_end), compute the observables. */
wmr_status wmr_data_reset(const wmr_model *m, wmr_data *d, const double *q, const double *qd);
/* Solve the rates not listed in given[0..ngiven-1] (ngiven = nq - nc) so that Psi qd = 0. */
wmr_status wmr_consistent_rates(const wmr_model *m, wmr_data *d, const int *given, int ngiven);
/* Accelerations and multipliers at the current state (M qdd + h = Q + Psi^T lambda, Psi qdd +
   Psidot qd = 0); fills d->qdd, d->lambda. */
wmr_status wmr_forward(const wmr_model *m, wmr_data *d);
/* One fixed step of length m->dt: inputs d->u held (WMR_HOLD_ZERO) or ramped to d->u_end
   (WMR_HOLD_LINEAR); the caller sets them before each step. On failure d keeps its previous state. */
wmr_status wmr_step(const wmr_model *m, wmr_data *d);
/* Refresh the observables of d from (q, qd). */
wmr_status wmr_observe(const wmr_model *m, wmr_data *d);
/* Generalized applied force Q at the current state and inputs ((nq x 1) out). */
wmr_status wmr_applied_force(const wmr_model *m, const wmr_data *d, double *Q);

#ifdef __cplusplus
}
#endif
#endif
