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
 * 3. is in test_validation_steady.c; both share the helpers of test_validation.h.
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
#include "test_validation.h"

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
  tcase_add_loop_test(tc, test_incline_rolling, 0, NPSETS);
  tcase_add_test(tc, test_self_intersecting_torus_rejected);
  suite_add_tcase(s, tc);
  suite_add_tcase(s, validation_steady_tcase());
  return s;
}
