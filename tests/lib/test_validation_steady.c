/* validation_suite's 3.: steady circular rolling of the torus wheel on flat ground (tilt, spin ->
   the required precession), and the same with the precession rate off by +-1 % (must drift). */
#include "test_validation.h"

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

/* run_steady's samples: contact points (px, py) and wheel centres (cxs, cys) */
static double px[MAXPTS], py[MAXPTS], cxs[MAXPTS], cys[MAXPTS];

/* run_steady's circle: the contact points' fitted circle (returns its radius, its centre in *fx,
   *fy), the points' largest distance from it (*e_round), the wheel centres' from |rho_C| (*e_rc) */
static double steady_circle(int np, double rhoC, double *fx, double *fy, double *e_round, double *e_rc) {
  const double Rfit = fit_circle(px, py, np, fx, fy);
  *e_round = 0, *e_rc = 0;
  for (int i = 0; i < np; i++) {
    *e_round = maxd(*e_round, fabs(hypot(px[i] - *fx, py[i] - *fy) - Rfit));
    *e_rc = maxd(*e_rc, fabs(hypot(cxs[i] - *fx, cys[i] - *fy) - fabs(rhoC)));
  }
  return Rfit;
}

/* Runs the steady-turning initial state with precession Omega * factor for nrev revolutions.
   Returns the largest tilt deviation; with factor == 1 asserts steadiness. */
static double run_steady(const wmr_model *m, const steady_case *sc, double factor, double nrev) {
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
  double fx, fy, e_round, e_rc;
  const double Rfit = steady_circle(np, rhoC, &fx, &fy, &e_round, &e_rc);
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

TCase *validation_steady_tcase(void) {
  TCase *tc = tcase_create("steady");
  tcase_set_timeout(tc, 120);
  tcase_add_loop_test(tc, test_steady_circular_rolling, 0, NPSETS * NSTEADY);
  tcase_add_test(tc, test_steady_circular_rolling_perturbed);
  return tc;
}
