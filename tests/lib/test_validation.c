/* validation_suite: physics of the single torus wheel (lib/wmr.h) against closed-form results on
 * flat ground and on an inclined plane.
 *
 *   1. upright straight rolling (three headings)                      exact uniform motion
 *   2. a tilted wheel released at rest falls                          exact first integral + rate
 *   3. steady circular rolling (tilt, spin -> required precession)    derived below, three cases
 *      and the same with the precession rate off by +-1 % (must drift)
 *   4. straight rolling on the incline z = 0.1 x                      a = g sin(alpha)/(1 + A/(mR^2))
 *
 * Set WMR_VALIDATION_VERBOSE=1 to print the measured errors next to their tolerances.
 *
 * ---------------------------------------------------------------------------------------------
 * Kinematics used throughout (derived from docs/design.md §3.3, flat ground, {1} = {0}):
 *   R_12 = Rz(-psi) Rx(pi),  R_23 = Ry(pi/2 - u),  R_34 = Rx(-v - pi/2),  R_4w = Ry(pi), so
 *   axle   a  = x_w = (-cos psi sin u, sin psi sin u, -cos u)
 *   omega     = -psi_dot k + u_dot e1 + v_dot a        (world frame)
 * with the horizontal frame  e2 = (-cos psi, sin psi, 0) (horizontal part of the axle),
 * e1 = e2 x k = (sin psi, cos psi, 0) (the rolling direction), k = (0, 0, 1).
 * Tilt theta = u - pi/2:  a = cos(theta) e2 + sin(theta) k.  The torus normal at the contact is
 * cos(u) a + sin(u) d = -k with d = sin(theta) e2 - cos(theta) k (in the wheel plane, from the
 * centre C toward the tube-centre circle).  With P the contact point and T = P + r1 k the centre of
 * the tube cross-section through P:
 *   C - P = r1 k - r2 d = -r2 sin(theta) e2 + (r1 + r2 cos(theta)) k.             (K1)
 * So the torus is a disk of radius r2 (the tube-centre circle) whose contact point is pushed down
 * by r1 along the ground normal.  The perpendicular distance from P to the axle line is
 * r2 + r1 cos(theta) (the rolling radius about the axle); the centre height is r1 + r2 cos(theta).
 * Inertia about C:  A = m(3 r1^2 + 4 r2^2)/4 (axle),  B = m(5 r1^2 + 4 r2^2)/8 (diameter).
 */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wmr.h"

static const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------- helpers */

static int verbose(void) {
  const char *v = getenv("WMR_VALIDATION_VERBOSE");
  return v && *v && *v != '0';
}

typedef struct {
  double g, m, r1, r2, R; /* R = r1 + r2, the upright rolling radius */
  double A, B;            /* axle and diametral moments of inertia about the centre */
} wheel_c;

static wheel_c wheel_consts(const wmr_model *m) {
  wheel_c w;
  w.g = m->param[WMR_WHEEL_P_G];
  w.m = m->param[WMR_WHEEL_P_MASS];
  w.r1 = m->param[WMR_WHEEL_P_TUBE_RADIUS];
  w.r2 = m->param[WMR_WHEEL_P_RIM_RADIUS];
  w.R = w.r1 + w.r2;
  w.A = w.m * (3 * w.r1 * w.r1 + 4 * w.r2 * w.r2) / 4;
  w.B = w.m * (5 * w.r1 * w.r1 + 4 * w.r2 * w.r2) / 8;
  return w;
}

/* Parameter sets: 0 = the library defaults (g 9.81, mass 1, r1 0.05, r2 0.25); 1 = a heavier wheel
   with a fatter tube, so that a term with a wrong power of the mass or a swapped radius cannot hide
   behind m = 1 (the motion itself is mass-independent, the energies are not). */
#define NPSETS 2
static const double psets[NPSETS][4] = {{0, 0, 0, 0}, {9.81, 2.5, 0.07, 0.20}};

static void make_model(wmr_model *m, const wmr_terrain *t, int pset) {
  ck_assert_int_eq(wmr_model_wheel(m, t, pset == 0 ? NULL : psets[pset]), WMR_OK);
  if (pset == 0) { /* the defaults this file's comments quote */
    ck_assert(m->param[WMR_WHEEL_P_G] == 9.81 && m->param[WMR_WHEEL_P_MASS] == 1.0);
    ck_assert(m->param[WMR_WHEEL_P_TUBE_RADIUS] == 0.05 && m->param[WMR_WHEEL_P_RIM_RADIUS] == 0.25);
  }
}

/* Reset to (q, qd), solve u_g_dot, v_g_dot from the given (u_w_dot, v_w_dot, psi_dot). */
static void start(const wmr_model *m, wmr_data *d, const double q[5], const double qd[5]) {
  static const int given[3] = {0, 1, 4};
  ck_assert_int_eq(wmr_data_reset(m, d, q, qd), WMR_OK);
  ck_assert_int_eq(wmr_consistent_rates(m, d, given, 3), WMR_OK);
  for (int i = 0; i < 3; i++) ck_assert(d->qd[given[i]] == qd[given[i]]); /* untouched */
}

static void step_ok(const wmr_model *m, wmr_data *d) {
  wmr_status s = wmr_step(m, d);
  ck_assert_msg(s == WMR_OK, "wmr_step failed (%s) at t = %g", wmr_status_name(s), d->t);
}

static double maxd(double a, double b) { return a > b ? a : b; }

/* Algebraic (Kasa / Bullock) least-squares circle through n points: centre (*cx, *cy), radius. */
static double fit_circle(const double *x, const double *y, int n, double *cx, double *cy) {
  double mx = 0, my = 0;
  for (int i = 0; i < n; i++) mx += x[i], my += y[i];
  mx /= n;
  my /= n;
  double suu = 0, svv = 0, suv = 0, suuu = 0, svvv = 0, suvv = 0, svuu = 0;
  for (int i = 0; i < n; i++) {
    double u = x[i] - mx, v = y[i] - my;
    suu += u * u, svv += v * v, suv += u * v;
    suuu += u * u * u, svvv += v * v * v, suvv += u * v * v, svuu += v * u * u;
  }
  double b1 = 0.5 * (suuu + suvv), b2 = 0.5 * (svvv + svuu);
  double det = suu * svv - suv * suv;
  ck_assert(det > 0);
  double uc = (b1 * svv - b2 * suv) / det, vc = (suu * b2 - suv * b1) / det;
  *cx = mx + uc;
  *cy = my + vc;
  return sqrt(uc * uc + vc * vc + (suu + svv) / n);
}

/* ============================================================ 1. upright straight rolling
 *
 * u = pi/2, u_dot = psi_dot = 0, v_dot = s: omega = s a with a = e2 horizontal; by (K1)
 * C - P = R k, the centre velocity is omega x (C - P) = s R (e2 x k) = s R e1, e1 = (sin psi,
 * cos psi, 0).  KE = 1/2 (A + m R^2) s^2, PE = m g R: no force does work, nothing drives u, psi or
 * s, so the motion is exactly uniform: displacement s R t e1.  (Check: psi = -pi, s > 0 gives -y,
 * as the brief's example says.)
 *
 * The speeds are chosen above the gyroscopic-stability threshold of upright rolling (measured with
 * this plant between v_w_dot = 2.8 and 3.2 rad/s: a 1e-9 tilt grows to 0.8 rad within 10 s at
 * v_w_dot = 2), so the result does not rest on the symmetry being kept bit-exactly.
 *
 * Tolerances: the motion is uniform, so RK4 is exact up to rounding; over N = 1e4 steps position
 * rounding accumulates to ~N eps |x| ~ 1e4 * 1.1e-16 * 25 m ~ 3e-11 m, hence 1e-9 m on the
 * displacement (a rolling radius of r2 instead of r1 + r2 would be off by 17 %, i.e. metres).
 * Angles, heights and energy only see rounding: 1e-12 (absolute, rad / m; relative for energy). */
START_TEST(test_upright_straight_rolling) {
  static const struct { double psi, s, x0, y0, v0; } cases[] = {
      {-PI, 5.0, 4.0, 0.5, 3 * PI / 2},
      {0.3, -6.0, -1.0, 2.0, 0.1},
      {2.0, 8.0, 0.0, 0.0, -1.0},
  };
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0.0, 0.0, 0.0), WMR_OK);
  wmr_model m;
  make_model(&m, &t, _i);
  const wheel_c w = wheel_consts(&m);
  const int nsteps = (int)lround((_i == 0 ? 10.0 : 2.0) / m.dt); /* 10 s; 2 s for the 2nd set (CPU) */

  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    const double psi = cases[c].psi, s = cases[c].s;
    double q[5] = {PI / 2, cases[c].v0, cases[c].x0, cases[c].y0, psi}, qd[5] = {0, s, 0, 0, 0};
    wmr_data d;
    start(&m, &d, q, qd);
    const double e1[2] = {sin(psi), cos(psi)};
    const double p0[2] = {d.contact[0][0], d.contact[0][1]};
    /* rolling-without-slip rates of the contact point */
    ck_assert_double_eq_tol(d.qd[2], s * w.R * e1[0], 1e-14);
    ck_assert_double_eq_tol(d.qd[3], s * w.R * e1[1], 1e-14);
    /* energies from the inertia of docs/design.md §3.1 (a wrong axle inertia fails here) */
    const double ke0 = 0.5 * (w.A + w.m * w.R * w.R) * s * s, pe0 = w.m * w.g * w.R;
    ck_assert_msg(fabs(d.ke - ke0) <= 1e-12 * ke0, "KE %.17g, expected %.17g", d.ke, ke0);
    ck_assert_msg(fabs(d.pe - pe0) <= 1e-12 * pe0, "PE %.17g, expected %.17g", d.pe, pe0);
    const double E0 = d.energy;

    double e_u = 0, e_psi = 0, e_s = 0, e_h = 0, e_pos = 0, e_E = 0, e_slip = 0;
    for (int i = 1; i <= nsteps; i++) {
      step_ok(&m, &d);
      e_u = maxd(e_u, maxd(fabs(d.q[0] - PI / 2), fabs(d.qd[0])));
      e_psi = maxd(e_psi, maxd(fabs(d.q[4] - psi), fabs(d.qd[4])));
      e_s = maxd(e_s, fabs(d.qd[1] - s));
      e_h = maxd(e_h, fabs(d.center[0][2] - d.contact[0][2] - w.R));
      e_h = maxd(e_h, maxd(fabs(d.center[0][0] - d.contact[0][0]), fabs(d.center[0][1] - d.contact[0][1])));
      e_h = maxd(e_h, fabs(d.contact[0][2]));
      const double dist = s * w.R * d.t;
      e_pos = maxd(e_pos, hypot(d.contact[0][0] - p0[0] - dist * e1[0], d.contact[0][1] - p0[1] - dist * e1[1]));
      e_E = maxd(e_E, fabs(d.energy - E0) / E0);
      e_slip = maxd(e_slip, d.slip_speed);
    }
    /* travelled distance and direction against the heading */
    const double dx = d.contact[0][0] - p0[0], dy = d.contact[0][1] - p0[1];
    const double travelled = hypot(dx, dy), want = fabs(s) * w.R * d.t;
    const double cosang = (dx * e1[0] + dy * e1[1]) / travelled * (s > 0 ? 1 : -1);
    if (verbose())
      printf("validation[p%d] upright psi=%+.3f s=%+.1f: |u-pi/2| %.1e  psi %.1e  s %.1e  height %.1e  "
             "pos %.1e m  travelled %.12f (want %.12f)  cos %.16f  dE/E %.1e  slip %.1e\n",
             _i, psi, s, e_u, e_psi, e_s, e_h, e_pos, travelled, want, cosang, e_E, e_slip);
    ck_assert_msg(e_u <= 1e-12, "heading %g: tilt left pi/2 by %g", psi, e_u);
    ck_assert_msg(e_psi <= 1e-12, "heading %g: psi drifted by %g", psi, e_psi);
    ck_assert_msg(e_s <= 1e-12 * fabs(s), "heading %g: spin rate drifted by %g", psi, e_s);
    ck_assert_msg(e_h <= 1e-12, "heading %g: centre not (r1 + r2) above the contact: %g", psi, e_h);
    ck_assert_msg(e_pos <= 1e-9, "heading %g: contact off the straight line s R t e1 by %g m", psi, e_pos);
    ck_assert_msg(fabs(travelled - want) <= 1e-9, "heading %g: travelled %.15g, want %.15g", psi, travelled, want);
    ck_assert_msg(cosang >= 1 - 1e-12, "heading %g: wrong direction (cos %.17g)", psi, cosang);
    ck_assert_msg(e_E <= 1e-12, "heading %g: energy drift %g relative", psi, e_E);
    ck_assert_msg(e_slip <= 1e-12, "heading %g: slip speed %g", psi, e_slip);
  }
}
END_TEST

/* ============================================================ 2. a tilted wheel falls
 *
 * Start at rest with u = pi/2 + theta0.  Symmetry: the plane through P spanned by e2 and k (it
 * contains the axle) maps the torus and the initial state to themselves, so the motion keeps it:
 * omega stays along e1 (psi_dot = v_dot = 0 for all time) and the fall is one-dimensional,
 * omega = theta_dot e1.  By (K1), with rho_c = C - P:
 *   v_C = theta_dot e1 x rho_c,  e1 . rho_c = 0  =>  KE = 1/2 I_c(theta) theta_dot^2,
 *   I_c(theta) = B + m |rho_c|^2 = B + m (r1^2 + r2^2 + 2 r1 r2 cos theta),
 *   PE = m g (r1 + r2 cos theta).
 * Note the two lengths: the pivot inertia is about the contact point (|rho_c| -> r1 + r2), but the
 * gravitational lever is only r2: the body rocks on the tube of radius r1 like a ball, the centre
 * of mass sitting r2 above the centre of curvature T.  Hence
 *   exact first integral:  I_c(theta) theta_dot^2 = 2 m g r2 (cos theta0 - cos theta)
 *   exact initial accel.:  theta_ddot(0) = m g r2 sin(theta0) / I_c(theta0)
 *   linearized:            theta(t) = theta0 cosh(lambda t),  lambda = sqrt(m g r2 / (B + m (r1+r2)^2))
 * (lambda = 4.469 1/s for the defaults; the naive lever r1 + r2 would give 4.895 1/s, the axle
 * inertia A in place of B 3.986 1/s: both >= 10 % off.)  Kinematics: the contact point rolls
 * over the tube, so it moves by -r1 (theta - theta0) e2 on the ground, and by (K1) the centre sits
 * at -r2 sin(theta) e2 + (r1 + r2 cos theta) k from it.
 *
 * The run stops at t = 0.6 s (theta = 0.73 rad), well before the torus would lie flat
 * (theta = pi/2) and before the plant's max_tilt (default 1.4 rad, WMR_ERR_FALLEN).  Tolerances: energy <= 1e-9 relative (brief; measured ~5e-14); the first integral
 * compared in joules to 1e-9 J (3e-10 of the energy); the cosh law to 1 % while theta <= ~0.2
 * (t <= 0.3 s; its own error is the sin/cos nonlinearity, ~3e-4), then a second run from
 * theta0 = 1e-3 measures lambda itself to 1e-3 (linearization error ~theta^2 ~ 1e-4 there). */
START_TEST(test_tilted_wheel_falls) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0.0, 0.0, 0.0), WMR_OK);
  wmr_model m;
  make_model(&m, &t, _i);
  const wheel_c w = wheel_consts(&m);
  const double lambda = sqrt(w.m * w.g * w.r2 / (w.B + w.m * w.R * w.R));
#define I_C(th) (w.B + w.m * (w.r1 * w.r1 + w.r2 * w.r2 + 2 * w.r1 * w.r2 * cos(th)))

  const double th0 = 0.1, psi = 0.9, v0 = 0.4;
  double q[5] = {PI / 2 + th0, v0, 0.5, -0.2, psi}, qd[5] = {0, 0, 0, 0, 0};
  wmr_data d;
  start(&m, &d, q, qd);
  ck_assert(fabs(d.qd[2]) <= 1e-15 && fabs(d.qd[3]) <= 1e-15);
  ck_assert_int_eq(wmr_forward(&m, &d), WMR_OK);
  const double a0 = w.m * w.g * w.r2 * sin(th0) / I_C(th0);
  ck_assert_msg(fabs(d.qdd[0] - a0) <= 1e-12 * a0, "theta_ddot(0) = %.17g, expected %.17g", d.qdd[0], a0);
  ck_assert_msg(fabs(d.qdd[1]) <= 1e-12 && fabs(d.qdd[4]) <= 1e-12, "spin/heading accelerate from rest");

  const double e2[2] = {-cos(psi), sin(psi)};
  const double p0[2] = {d.contact[0][0], d.contact[0][1]};
  const double E0 = d.energy;
  double prev_th = th0, prev_pe = d.pe, prev_ke = d.ke;
  double e_E = 0, e_int = 0, e_sym = 0, e_kin = 0, e_cosh = 0;
  const int nsteps = (int)lround(0.6 / m.dt);
  for (int i = 1; i <= nsteps; i++) {
    step_ok(&m, &d);
    const double th = d.q[0] - PI / 2;
    ck_assert_msg(th > prev_th, "tilt not growing at t = %g: %.17g after %.17g", d.t, th, prev_th);
    ck_assert_msg(d.pe < prev_pe, "PE not decreasing at t = %g", d.t);
    ck_assert_msg(d.ke > prev_ke, "KE not increasing at t = %g", d.t);
    prev_th = th, prev_pe = d.pe, prev_ke = d.ke;
    e_E = maxd(e_E, fabs(d.energy - E0) / E0);
    e_int = maxd(e_int, fabs(I_C(th) * d.qd[0] * d.qd[0] - 2 * w.m * w.g * w.r2 * (cos(th0) - cos(th))));
    e_sym = maxd(e_sym, maxd(maxd(fabs(d.q[1] - v0), fabs(d.q[4] - psi)), maxd(fabs(d.qd[1]), fabs(d.qd[4]))));
    const double sh = -w.r1 * (th - th0); /* contact displacement along e2 */
    e_kin = maxd(e_kin, hypot(d.contact[0][0] - p0[0] - sh * e2[0], d.contact[0][1] - p0[1] - sh * e2[1]));
    const double cx = -w.r2 * sin(th), cz = w.r1 + w.r2 * cos(th); /* (K1) */
    e_kin = maxd(e_kin, hypot(d.center[0][0] - d.contact[0][0] - cx * e2[0], d.center[0][1] - d.contact[0][1] - cx * e2[1]));
    e_kin = maxd(e_kin, fabs(d.center[0][2] - d.contact[0][2] - cz));
    if (d.t <= 0.3 + 1e-12) e_cosh = maxd(e_cosh, fabs(th / (th0 * cosh(lambda * d.t)) - 1));
  }
  if (verbose())
    printf("validation[p%d] fall: theta(0.6 s) %.4f  dE/E %.1e  first integral %.1e J  symmetry %.1e  "
           "kinematics %.1e m  cosh law (t<=0.3 s) %.1e  theta_ddot(0) %.15g\n",
           _i, prev_th, e_E, e_int, e_sym, e_kin, e_cosh, a0);
  ck_assert_msg(prev_th > 0.7, "the wheel did not fall: theta(0.6 s) = %g", prev_th);
  ck_assert_msg(e_E <= 1e-9, "energy drift %g relative", e_E);
  ck_assert_msg(e_int <= 1e-9, "I_c theta_dot^2 = 2 m g r2 (cos th0 - cos th) violated by %g J", e_int);
  ck_assert_msg(e_sym <= 1e-12, "the fall left its symmetry plane: %g", e_sym);
  ck_assert_msg(e_kin <= 1e-10, "contact/centre kinematics off by %g m", e_kin);
  ck_assert_msg(e_cosh <= 0.01, "theta(t) / (theta0 cosh(lambda t)) off by %g (lambda %g)", e_cosh, lambda);

  /* small tilt: the linearized rate itself */
  const double th1 = 1e-3, T1 = 0.8;
  q[0] = PI / 2 + th1;
  start(&m, &d, q, qd);
  for (int i = 1; i <= (int)lround(T1 / m.dt); i++) step_ok(&m, &d);
  const double lam_meas = acosh((d.q[0] - PI / 2) / th1) / d.t;
  if (verbose()) printf("validation[p%d] fall: lambda measured %.6f, predicted %.6f\n", _i, lam_meas, lambda);
  ck_assert_msg(fabs(lam_meas / lambda - 1) <= 1e-3, "falling rate %.6f 1/s, predicted %.6f 1/s", lam_meas, lambda);
#undef I_C
}
END_TEST

/* ============================================================ 3. steady circular rolling
 *
 * Source followed: the vectorial (Newton-Euler about the centre) treatment of the steady motion of
 * a rolling disk in K. T. McDonald, "The Rolling Motion of a Disk on a Horizontal Plane"
 * (arXiv:physics/0008227, sec. 2.2), which follows Routh, "Advanced Rigid Dynamics", art. 244; the
 * torus adaptation below is ours (what changes: rolling radius, lever of the friction force).
 * Steady motion: theta constant,
 * the frame (e1, e2, k) precesses at Omega about k (Omega = -psi_dot, see the kinematics above),
 * spin s = v_dot relative to that frame, omega = Omega k + s a.
 *   No slip: v_C = omega x (C - P) = [Omega r2 sin(th) + s (r2 + r1 cos th)] e1.  The contact point
 *   runs on a circle of (signed) radius rho about O, P - O = rho e2, C - O = rho_C e2 + h k with
 *   rho_C = rho - r2 sin th; v_C = Omega k x (C - O) = -Omega rho_C e1, hence
 *       s (r2 + r1 cos th) = -Omega rho                                              (S1)
 *   (the rolling radius is r2 + r1 cos th: for a disk it would be r2, for a "disk of radius
 *   r1 + r2" it would be r1 + r2).
 *   Momentum: m a_C = F - m g k with a_C = -Omega^2 rho_C e2, so F = m g k - m Omega^2 rho_C e2.
 *   Angular momentum about C: omega = (Omega sin th + s) a - Omega cos th d, so
 *       H = A (Omega sin th + s) a - B Omega cos th d,  dH/dt = Omega k x H
 *         = Omega cos th [(B - A) Omega sin th - A s] e1.
 *   Moment of F about C: (P - C) x F = [m g r2 sin th - m Omega^2 rho_C (r1 + r2 cos th)] e1
 *   (gravity's lever is the horizontal offset r2 sin th, unchanged by the tube; the friction
 *   force's lever is the centre height r1 + r2 cos th).  Equating and eliminating rho_C with (S1):
 *       a2 Omega^2 + a1 Omega + a0 = 0,                                              (S2)
 *       a2 = m r2 sin th (r1 + r2 cos th) - (B - A) sin th cos th,
 *       a1 = s [m (r1 + r2 cos th)(r2 + r1 cos th) + A cos th],
 *       a0 = m g r2 sin th.
 *   For r1 = 0 and a uniform disk of radius a (A = m a^2/2, B = m a^2/4) it reduces to the classic
 *   Omega^2 = 4 g cot(alpha) / (6 b + a cos alpha), b = rho_C the radius of the centre's circle and
 *   alpha = pi/2 - th the disk-to-plane angle; b = 0 (s = -Omega sin th) is Euler's disk,
 *   Omega^2 = 4 g / (a sin alpha).
 *   Two roots: the slow one (large circle, ordinary rolling) and the fast one (small circle, the
 *   spinning-coin regime).  Predicted quantities: Omega from (S2), then rho from (S1), rho_C, and
 *   KE = 1/2 m Omega^2 rho_C^2 + 1/2 A (Omega sin th + s)^2 + 1/2 B Omega^2 cos^2 th.
 *   For the first case, models that are wrong give Omega off by: disk of radius r2 (r1 dropped)
 *   +49 %, disk of radius r1 + r2 +62 %, A and B swapped +11 %, thin-ring inertia +2.3 %.
 *
 * Set-up: q = (pi/2 + th, v0, x0, y0, psi0), given rates (u_dot, v_dot, psi_dot) = (0, s, -Omega);
 * wmr_consistent_rates solves the contact rates.  Assertions over a few revolutions:
 *   theta_ddot(0) ~ 0 and theta constant to 1e-8 rad (measured ~2e-12; an Omega off by 1 % gives
 *   theta_ddot(0) = 0.05 rad/s^2 and a tilt swing of ~7e-3 rad within one revolution, asserted
 *   below to exceed 1e-3), psi_dot and v_dot constant to 1e-8 relative, energy to 1e-10 relative
 *   (measured ~2e-14), the contact points on a circle: fitted radius = |rho| to 1e-6 relative,
 *   every point within 1e-8 m of it (RK4 error per revolution ~ (Omega dt)^4 of the radius), the
 *   fitted centre at the predicted O = P0 - rho e2(psi0) to 1e-6 m (turn side), the wheel centre on
 *   the concentric circle |rho_C| (1e-6 relative), the contact swept angle = Omega t (1e-6 rad). */
typedef struct {
  double th, s;
  int fast_root;
} steady_case;

static double steady_omega(const wheel_c *w, double th, double s, int fast_root) {
  const double c = cos(th), sn = sin(th);
  const double a2 = w->m * w->r2 * sn * (w->r1 + w->r2 * c) - (w->B - w->A) * sn * c;
  const double a1 = s * (w->m * (w->r1 + w->r2 * c) * (w->r2 + w->r1 * c) + w->A * c);
  const double a0 = w->m * w->g * w->r2 * sn;
  const double disc = a1 * a1 - 4 * a2 * a0;
  ck_assert_msg(disc > 0, "no steady motion for th = %g, s = %g", th, s);
  const double qq = -0.5 * (a1 + copysign(sqrt(disc), a1)); /* cancellation-free roots */
  const double W = fast_root ? qq / a2 : a0 / qq;
  ck_assert(fabs(a2 * W * W + a1 * W + a0) <= 1e-12 * (fabs(a2 * W * W) + fabs(a1 * W) + fabs(a0)));
  return W;
}

#define MAXPTS 4096

/* Runs the steady-turning initial state with precession Omega * factor for nrev revolutions.
   Returns the largest tilt deviation; with factor == 1 asserts steadiness. */
static double run_steady(const wmr_model *m, const steady_case *sc, double factor, double nrev) {
  static double px[MAXPTS], py[MAXPTS], cxs[MAXPTS], cys[MAXPTS];
  const wheel_c w = wheel_consts(m);
  const double th = sc->th, s = sc->s;
  const double W = steady_omega(&w, th, s, sc->fast_root) * factor;
  const double rho = -s * (w.r2 + w.r1 * cos(th)) / W, rhoC = rho - w.r2 * sin(th);
  const double ke_pred = 0.5 * w.m * W * W * rhoC * rhoC + 0.5 * w.A * pow(W * sin(th) + s, 2) +
                         0.5 * w.B * pow(W * cos(th), 2);
  const double psi0 = 0.7;
  double q[5] = {PI / 2 + th, 0.3, 1.0, -2.0, psi0}, qd[5] = {0, s, 0, 0, -W};
  wmr_data d;
  start(m, &d, q, qd);
  ck_assert_int_eq(wmr_forward(m, &d), WMR_OK);
  const double thdd0 = d.qdd[0];
  const double e2[2] = {-cos(psi0), sin(psi0)};
  const double O[2] = {d.contact[0][0] - rho * e2[0], d.contact[0][1] - rho * e2[1]};
  /* (K1) at the start: the centre leans toward -e2 by r2 sin th, at height r1 + r2 cos th */
  const double ckin = maxd(hypot(d.center[0][0] - d.contact[0][0] + w.r2 * sin(th) * e2[0],
                                 d.center[0][1] - d.contact[0][1] + w.r2 * sin(th) * e2[1]),
                           fabs(d.center[0][2] - d.contact[0][2] - (w.r1 + w.r2 * cos(th))));
  const double ke0 = d.ke, E0 = d.energy, psid0 = d.qd[4];

  const int nsteps = (int)lround(nrev * 2 * PI / fabs(W) / m->dt);
  const int stride = nsteps / (MAXPTS - 1) + 1;
  int np = 0;
  double e_th = 0, e_psid = 0, e_s = 0, e_E = 0, e_slip = 0, swept = 0;
  double ang_prev = atan2(d.contact[0][1] - O[1], d.contact[0][0] - O[0]);
  for (int i = 1; i <= nsteps; i++) {
    step_ok(m, &d);
    e_th = maxd(e_th, fabs(d.q[0] - q[0]));
    e_psid = maxd(e_psid, fabs(d.qd[4] - psid0));
    e_s = maxd(e_s, fabs(d.qd[1] - s));
    e_E = maxd(e_E, fabs(d.energy - E0) / E0);
    e_slip = maxd(e_slip, d.slip_speed);
    const double ang = atan2(d.contact[0][1] - O[1], d.contact[0][0] - O[0]);
    double da = ang - ang_prev;
    da -= 2 * PI * floor((da + PI) / (2 * PI));
    swept += da;
    ang_prev = ang;
    if (i % stride == 0 && np < MAXPTS) {
      px[np] = d.contact[0][0], py[np] = d.contact[0][1];
      cxs[np] = d.center[0][0], cys[np] = d.center[0][1];
      np++;
    }
  }
  if (factor != 1.0) {
    if (verbose())
      printf("validation steady th=%+.2f s=%+.1f %s Omega x %.3f: theta_ddot(0) %.3e, tilt swing %.3e rad\n",
             th, s, sc->fast_root ? "fast" : "slow", factor, thdd0, e_th);
    return e_th;
  }
  double fx, fy;
  const double Rfit = fit_circle(px, py, np, &fx, &fy);
  double e_round = 0, e_rc = 0;
  for (int i = 0; i < np; i++) {
    e_round = maxd(e_round, fabs(hypot(px[i] - fx, py[i] - fy) - Rfit));
    e_rc = maxd(e_rc, fabs(hypot(cxs[i] - fx, cys[i] - fy) - fabs(rhoC)));
  }
  const double e_O = hypot(fx - O[0], fy - O[1]);
  const double e_swept = fabs(swept - W * d.t);
  if (verbose())
    printf("validation steady [m %.1f r1 %.2f r2 %.2f] th=%+.2f s=%+.1f %s: Omega %.9f rho %.6f rho_C %.6f (%d steps)\n"
           "    theta_ddot(0) %.1e  tilt %.1e  psi_dot %.1e  v_dot %.1e  dE/E %.1e  slip %.1e  KE %.1e\n"
           "    R_fit - |rho| %.1e  roundness %.1e  centre %.1e m  wheel-centre circle %.1e  swept %.1e rad  (K1) %.1e\n",
           w.m, w.r1, w.r2, th, s, sc->fast_root ? "fast" : "slow", W, rho, rhoC, nsteps, thdd0, e_th, e_psid, e_s, e_E,
           e_slip, fabs(ke0 - ke_pred) / ke_pred, Rfit - fabs(rho), e_round, e_O, e_rc, e_swept, ckin);
  ck_assert_msg(fabs(ke0 - ke_pred) <= 1e-12 * ke_pred, "KE %.17g, predicted %.17g", ke0, ke_pred);
  ck_assert_msg(ckin <= 1e-14, "centre not at -r2 sin(th) e2 + (r1 + r2 cos th) k from the contact: %g", ckin);
  ck_assert_msg(fabs(thdd0) <= 1e-10, "theta_ddot = %g at the predicted steady state", thdd0);
  ck_assert_msg(e_th <= 1e-8, "tilt drifted by %g rad", e_th);
  ck_assert_msg(e_psid <= 1e-8 * fabs(W), "psi_dot drifted by %g", e_psid);
  ck_assert_msg(e_s <= 1e-8 * fabs(s), "v_dot drifted by %g", e_s);
  ck_assert_msg(e_E <= 1e-10, "energy drift %g relative", e_E);
  ck_assert_msg(e_slip <= 1e-12, "slip speed %g", e_slip);
  ck_assert_msg(fabs(Rfit - fabs(rho)) <= 1e-6 * fabs(rho), "contact circle radius %.12g, predicted %.12g", Rfit, fabs(rho));
  ck_assert_msg(e_round <= 1e-8, "contact path not a circle: %g m", e_round);
  ck_assert_msg(e_O <= 1e-6, "circle centre (%.9g, %.9g), predicted (%.9g, %.9g)", fx, fy, O[0], O[1]);
  ck_assert_msg(e_rc <= 1e-6 * fabs(rhoC), "wheel centre off its circle |rho_C| = %g by %g", fabs(rhoC), e_rc);
  ck_assert_msg(e_swept <= 1e-6, "contact swept %.12g rad, predicted Omega t = %.12g", swept, W * d.t);
  return e_th;
}

/* (figures for the default parameters) */
static const steady_case steady_cases[] = {
    {0.5, 4.0, 0},   /* slow root: Omega = -2.848 rad/s, rho = 0.413 m */
    {-0.3, 3.0, 0},  /* leaning the other way: Omega = +1.879 rad/s, rho = -0.475 m */
    {0.5, 4.0, 1},   /* fast root: Omega = -9.061 rad/s, rho = 0.130 m */
};
static const double steady_revs[] = {3, 2, 4};
#define NSTEADY ((int)(sizeof steady_cases / sizeof steady_cases[0]))

/* loop index = parameter set * NSTEADY + case */
START_TEST(test_steady_circular_rolling) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0.0, 0.0, 0.0), WMR_OK);
  wmr_model m;
  make_model(&m, &t, _i / NSTEADY);
  run_steady(&m, &steady_cases[_i % NSTEADY], 1.0, steady_revs[_i % NSTEADY]);
}
END_TEST

/* The same initial state with the precession rate 1 % off: no longer steady, the tilt must swing
   far beyond the 1e-8 tolerance above (measured 7e-3 rad within one revolution). */
START_TEST(test_steady_circular_rolling_perturbed) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0.0, 0.0, 0.0), WMR_OK);
  wmr_model m;
  make_model(&m, &t, 0);
  const double factors[2] = {1.01, 0.99};
  for (int k = 0; k < 2; k++) {
    const double swing = run_steady(&m, &steady_cases[0], factors[k], 1.0);
    ck_assert_msg(swing >= 1e-3, "Omega x %g still looks steady: tilt swing %g rad", factors[k], swing);
  }
}
END_TEST

/* ============================================================ 4. the incline z = z0 + s x
 *
 * The plane rises along +x with slope s = 0.1: sin(alpha) = s / sqrt(1 + s^2), downhill = -x1,
 * x1 = (1, 0, s)/sqrt(1 + s^2), y1 = (0, 1, 0), z1 = n.  An upright wheel (u = pi/2 with respect to
 * n) with its axle along y1 (psi = +-pi/2: e1 = (sin psi, cos psi) in {1} = +-x1) has gravity in
 * its plane of symmetry, so it keeps rolling straight.  Energy: KE = 1/2 (A + m R^2) (xi_dot/R)^2,
 * PE = m g sin(alpha) xi + const (xi the distance along x1), d/dt(KE + PE) = 0 gives
 *     xi_ddot = -a,  a = g sin(alpha) / (1 + A / (m R^2))      (= 0.56908 m/s^2 for the defaults),
 * constant, so xi(t) = xi0 + xi_dot0 t - a t^2/2 exactly and RK4 reproduces it to rounding.
 * Along-slope speed: xi_dot = u_g_dot sqrt(1 + s^2) = +-R v_dot (for psi = +-pi/2).
 * Tolerances: speeds to 1e-10 m/s, distance to 1e-10 m (rounding over 3000 steps), energy 1e-11
 * relative, symmetry 1e-12.  Using s for sin(alpha) would be 0.5 % off, B for A 20 %. */
START_TEST(test_incline_rolling) {
  const double sl = 0.1, z0 = 0.2;
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, z0, sl, 0.0), WMR_OK);
  wmr_model m;
  make_model(&m, &t, _i);
  const wheel_c w = wheel_consts(&m);
  const double sec = sqrt(1 + sl * sl), sin_a = sl / sec;
  const double acc = w.g * sin_a / (1 + w.A / (w.m * w.R * w.R));
  /* psi = +pi/2 starting uphill (decelerates, stops, rolls back); psi = -pi/2 released at rest */
  static const struct { double psi, s; } cases[] = {{PI / 2, 3.0}, {-PI / 2, 0.0}};
  for (size_t c = 0; c < 2; c++) {
    const double psi = cases[c].psi, sgn = psi > 0 ? 1.0 : -1.0;
    double q[5] = {PI / 2, 1.0, 2.0, 0.3, psi}, qd[5] = {0, cases[c].s, 0, 0, 0};
    wmr_data d;
    start(&m, &d, q, qd);
    ck_assert_int_eq(wmr_forward(&m, &d), WMR_OK);
    ck_assert_msg(fabs(d.qdd[1] + sgn * acc / w.R) <= 1e-12 * acc / w.R, "v_ddot(0) = %.17g, expected %.17g",
                  d.qdd[1], -sgn * acc / w.R);
    const double xi_dot0 = d.qd[2] * sec, xi0 = d.q[2] * sec;
    ck_assert_double_eq_tol(xi_dot0, sgn * w.R * cases[c].s, 1e-14);
    const double E0 = d.energy;
    double e_v = 0, e_xi = 0, e_E = 0, e_sym = 0, e_n = 0;
    for (int i = 1; i <= (int)lround(3.0 / m.dt); i++) {
      step_ok(&m, &d);
      const double xi_dot = xi_dot0 - acc * d.t, xi = xi0 + xi_dot0 * d.t - 0.5 * acc * d.t * d.t;
      e_v = maxd(e_v, maxd(fabs(d.qd[2] * sec - xi_dot), fabs(sgn * w.R * d.qd[1] - xi_dot)));
      e_xi = maxd(e_xi, fabs(d.q[2] * sec - xi));
      e_E = maxd(e_E, fabs(d.energy - E0) / fabs(E0));
      e_sym = maxd(e_sym, maxd(maxd(fabs(d.q[0] - PI / 2), fabs(d.q[4] - psi)), fabs(d.q[3] - 0.3)));
      e_sym = maxd(e_sym, maxd(maxd(fabs(d.qd[0]), fabs(d.qd[4])), fabs(d.qd[3])));
      /* centre R along the plane's normal (-s, 0, 1)/sec from the contact */
      e_n = maxd(e_n, maxd(fabs(d.center[0][0] - d.contact[0][0] + w.R * sl / sec),
                           fabs(d.center[0][2] - d.contact[0][2] - w.R / sec)));
      e_n = maxd(e_n, fabs(d.contact[0][2] - (z0 + sl * d.contact[0][0])));
    }
    if (verbose())
      printf("validation[p%d] incline psi=%+.3f: a %.12f m/s^2  speed %.1e m/s  distance %.1e m  dE/E %.1e  "
             "symmetry %.1e  normal %.1e  final xi_dot %.6f\n",
             _i, psi, acc, e_v, e_xi, e_E, e_sym, e_n, d.qd[2] * sec);
    ck_assert_msg(e_v <= 1e-10, "speed off v0 - a t (a = %.12g) by %g m/s", acc, e_v);
    ck_assert_msg(e_xi <= 1e-10, "distance off by %g m", e_xi);
    ck_assert_msg(e_E <= 1e-11, "energy drift %g relative", e_E);
    ck_assert_msg(e_sym <= 1e-12, "left the straight downhill line: %g", e_sym);
    ck_assert_msg(e_n <= 1e-12, "centre not R along the plane normal: %g", e_n);
  }
}
END_TEST

/* tube_radius >= rim_radius: the torus self-intersects, so the library refuses it with a status
   (never an abort), for the wheel and for the robot, and a thinner tube is still accepted. */
START_TEST(test_self_intersecting_torus_rejected) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0, 0, 0), WMR_OK);
  wmr_model m;
  const double wheel[4][4] = {{9.81, 1, 0.25, 0.25}, {9.81, 1, 0.3, 0.25}, {9.81, 1, 0.2499, 0.25}, {9.81, 1, 0.05, 0.25}};
  const wmr_status want[4] = {WMR_ERR_ARG, WMR_ERR_ARG, WMR_OK, WMR_OK};
  for (int i = 0; i < 4; i++) ck_assert_int_eq(wmr_model_wheel(&m, &t, wheel[i]), want[i]);
  ck_assert_int_eq(wmr_model_robot(&m, &t, NULL), WMR_OK);
  m.param[wmr_param_index(&m, "tube_radius")] = m.param[wmr_param_index(&m, "rim_radius")];
  ck_assert_int_eq(wmr_model_check(&m), WMR_ERR_ARG);
  wmr_data d;
  double q[WMR_MAX_NQ] = {0}, qd[WMR_MAX_NQ] = {0};
  ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_ERR_ARG);
}
END_TEST

Suite *validation_suite(void) {
  Suite *s = suite_create("validation");
  TCase *tc = tcase_create("validation");
  tcase_set_timeout(tc, 120);
  tcase_add_loop_test(tc, test_upright_straight_rolling, 0, NPSETS);
  tcase_add_loop_test(tc, test_tilted_wheel_falls, 0, NPSETS);
  tcase_add_loop_test(tc, test_steady_circular_rolling, 0, NPSETS * NSTEADY);
  tcase_add_test(tc, test_steady_circular_rolling_perturbed);
  tcase_add_loop_test(tc, test_incline_rolling, 0, NPSETS);
  tcase_add_test(tc, test_self_intersecting_torus_rejected);
  suite_add_tcase(s, tc);
  return s;
}
