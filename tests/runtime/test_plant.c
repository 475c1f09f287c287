/* plant_suite: the plant runner (rig/runtime/plant.c) every executable opens its plant with: the order of
   the checks and their messages (--set, a forced key, output.every, a robot-only executable, an
   unused key), and the run's metrics against the physics (no slip, constraints at rounding level,
   energy balanced by the work of the torques). */
#include <check.h>
#include <math.h>
#include <string.h>

#include "plant.h"

#define WHEEL "rig/scenarios/paper_wheel.toml"
#define ROBOT "rig/scenarios/paper_wmr.toml"

static wmr_scn g_scn;
static wmr_setup g_su;

/* open with o; err receives the message */
static int open_with(wmr_plant_opts o, long *every, char *err, size_t n) {
  err[0] = '\0';
  return wmr_plant_open(&g_scn, &g_su, &o, every, err, n);
}

START_TEST(test_open) {
  char err[1024];
  long every = 0;
  const char *sets[] = {"solver.duration=0.5"};
  ck_assert_msg(open_with((wmr_plant_opts){.scenario = WHEEL, .sets = sets, .nsets = 1, .check_every = 1}, &every, err, sizeof err) == 0,
                "%s", err);
  ck_assert_int_eq(every, 10); /* the file's output.every */
  ck_assert_int_eq(g_su.steps, 500);
  ck_assert_int_eq(g_su.model.kind, WMR_MODEL_WHEEL);
  wmr_plant_close(&g_scn, &g_su);
  wmr_plant_close(&g_scn, &g_su); /* twice: harmless */
}
END_TEST

START_TEST(test_forced_key) {
  char err[1024];
  long every;
  wmr_plant_opts o = {.scenario = ROBOT, .force_key = "solver.dt", .force_value = "0.002", .force_why = "set by the caller"};
  ck_assert_msg(open_with(o, &every, err, sizeof err) == 0, "%s", err);
  ck_assert(g_su.model.dt == 0.002); /* the file's 0.001 replaced */
  wmr_plant_close(&g_scn, &g_su);
  const char *sets[] = {"solver.duration=1", "solver.dt=0.0005"};
  o.sets = sets, o.nsets = 2;
  ck_assert_int_eq(open_with(o, &every, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'solver.dt': set by the caller");
}
END_TEST

START_TEST(test_refusals) {
  char err[1024];
  long every;
  /* a bad --set is reported before anything else is looked at */
  const char *bad[] = {"solver.dt=fast", "output.every=0"};
  ck_assert_int_eq(open_with((wmr_plant_opts){.scenario = WHEEL, .sets = bad, .nsets = 2, .check_every = 1}, &every, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "key 'solver.dt': expected a number"));
  /* output.every: checked only where rows are written by it */
  const char *zero[] = {"output.every=0"};
  ck_assert_int_eq(open_with((wmr_plant_opts){.scenario = WHEEL, .sets = zero, .nsets = 1, .check_every = 1}, &every, err, sizeof err), -1);
  ck_assert_str_eq(err, "--set: key 'output.every': must be >= 1");
  ck_assert_int_eq(open_with((wmr_plant_opts){.scenario = WHEEL, .sets = zero, .nsets = 1}, &every, err, sizeof err), 0);
  ck_assert_int_eq(every, 0);
  wmr_plant_close(&g_scn, &g_su);
  /* the model before the unused keys: a wheel scenario for the rig says what is wrong with it */
  const char *typo[] = {"solver.dtt=1"};
  wmr_plant_opts o = {.scenario = WHEEL, .sets = typo, .nsets = 1, .robot_only = "robots only"};
  ck_assert_int_eq(open_with(o, &every, err, sizeof err), -1);
  ck_assert_str_eq(err, WHEEL ": key 'model': robots only (model = \"robot\")");
  o.robot_only = NULL;
  ck_assert_int_eq(open_with(o, &every, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "unknown key 'solver.dtt'"));
  ck_assert_int_eq(open_with((wmr_plant_opts){.scenario = "rig/scenarios/nope.toml"}, &every, err, sizeof err), -1);
  ck_assert_ptr_nonnull(strstr(err, "cannot open 'rig/scenarios/nope.toml'"));
}
END_TEST

/* 2 s of the paper's robot: the metrics are the maxima over every state of the run, and they are
   what the model promises (rolling without slip, constraints and energy at rounding level) */
START_TEST(test_metrics) {
  char err[1024];
  long every;
  const char *sets[] = {"solver.duration=2"};
  ck_assert_msg(open_with((wmr_plant_opts){.scenario = ROBOT, .sets = sets, .nsets = 1}, &every, err, sizeof err) == 0, "%s", err);
  const wmr_model *m = &g_su.model;
  wmr_data d = g_su.data0;
  wmr_metrics mt;
  wmr_metrics_init(&mt, &d);
  ck_assert(mt.e0 == d.energy && mt.max_bal == 0.0 && mt.max_slip == d.slip_speed);
  double slip = d.slip_speed, hres = d.residual_holonomic, vres = d.residual_velocity, bal = 0.0, ke = d.ke;
  for (long long i = 0; i < g_su.steps; i++) {
    wmr_setup_inputs(&g_su, &g_su.model, &d);
    ck_assert_int_eq(wmr_plant_step(m, &d, &mt), WMR_OK);
    slip = fmax(slip, d.slip_speed), hres = fmax(hres, d.residual_holonomic), vres = fmax(vres, d.residual_velocity);
    bal = fmax(bal, fabs(d.energy - mt.e0 - d.work));
    ke = fmax(ke, d.ke);
  }
  ck_assert(mt.max_slip == slip && mt.max_hres == hres && mt.max_vres == vres && mt.max_bal == bal && mt.max_ke == ke);
  ck_assert_msg(ke > 0.0, "the robot moves: kinetic energy %g J", ke);
  ck_assert_msg(mt.max_slip < 1e-12, "slip %g m/s", mt.max_slip);
  ck_assert_msg(mt.max_hres < 1e-10 && mt.max_vres < 1e-10, "residuals %g %g", mt.max_hres, mt.max_vres);
  ck_assert_msg(fabs(d.work) > 1e-3 && mt.max_bal < 1e-6 * fmax(1.0, fabs(mt.e0)), "balance %g J, work %g J", mt.max_bal, d.work);
  /* a failed step leaves the metrics alone */
  wmr_metrics before = mt;
  d.q[0] = NAN;
  ck_assert_int_ne(wmr_plant_step(m, &d, &mt), WMR_OK);
  ck_assert(memcmp(&before, &mt, sizeof mt) == 0);
  wmr_plant_close(&g_scn, &g_su);
}
END_TEST

Suite *plant_suite(void) {
  Suite *s = suite_create("plant");
  TCase *tc = tcase_create("core");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_open);
  tcase_add_test(tc, test_forced_key);
  tcase_add_test(tc, test_refusals);
  tcase_add_test(tc, test_metrics);
  suite_add_tcase(s, tc);
  return s;
}
