/* Check suite for the generated model metadata (generated/wmr_*_meta.{h,c}, from tools/model/model_*.py)
 * as the library applies it: defaults, bounds, names and the input map. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "wmr.h"

static void check_bounds(wmr_model *m, const wmr_gen_model *g) {
  ck_assert_int_eq(m->np, g->np);
  ck_assert_int_eq(m->nq, g->nq);
  ck_assert_int_eq(m->nu, g->nu);
  for (int i = 0; i < g->np; i++) {
    const wmr_gen_param *p = &g->param[i];
    ck_assert(m->param[i] == p->def); /* the defaults are the table's, bit for bit */
    ck_assert_str_eq(wmr_param_name(m, i), p->name);
    ck_assert_int_eq(wmr_param_index(m, p->name), i);
    wmr_model t = *m;
    /* the bound itself: refused if strict, allowed if not (radii: the cross rule aside) */
    t.param[i] = p->bound == WMR_GEN_BOUND_NONE ? -1e3 : p->lower;
    const int at_ok = wmr_model_check(&t) == WMR_OK;
    ck_assert_msg(at_ok == (p->bound != WMR_GEN_BOUND_GT), "%s at its bound", p->name);
    if (p->bound != WMR_GEN_BOUND_NONE) {
      t.param[i] = nextafter(p->lower, -INFINITY);
      ck_assert_msg(wmr_model_check(&t) != WMR_OK, "%s below its bound", p->name);
    }
    t.param[i] = NAN;
    ck_assert(wmr_model_check(&t) != WMR_OK);
  }
}

START_TEST(meta_bounds_and_defaults) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0, 0, 0), WMR_OK);
  wmr_model m;
  ck_assert_int_eq(wmr_model_wheel(&m, &t, NULL), WMR_OK);
  check_bounds(&m, &wmr_gen_wheel);
  ck_assert_int_eq(wmr_model_robot(&m, &t, NULL), WMR_OK);
  check_bounds(&m, &wmr_gen_robot);
  /* what the bounds leave to the hand-written rule: a tube as thick as the rim */
  m.param[WMR_ROBOT_P_TUBE_RADIUS] = m.param[WMR_ROBOT_P_RIM_RADIUS];
  ck_assert_int_eq(wmr_model_check(&m), WMR_ERR_ARG);
}
END_TEST

START_TEST(meta_names_and_inputs) {
  wmr_terrain t;
  ck_assert_int_eq(wmr_terrain_plane(&t, 0, 0, 0), WMR_OK);
  wmr_model m;
  ck_assert_int_eq(wmr_model_robot(&m, &t, NULL), WMR_OK);
  /* the layout docs/design.md section 4.1 fixes (and wmr.state_t, trajectory.csv carry) */
  ck_assert_int_eq(m.nq, 27);
  ck_assert_int_eq(m.nh, 18);
  ck_assert_int_eq(m.nc, 24);
  ck_assert_str_eq(wmr_coord_name(&m, 0), "u_1");
  ck_assert_str_eq(wmr_coord_name(&m, WMR_ROBOT_THETA1), "theta_1");
  ck_assert_str_eq(wmr_coord_name(&m, WMR_ROBOT_ZC), "z_c");
  ck_assert_ptr_null(wmr_coord_name(&m, m.nq));
  static const char *const in[3] = {"tau_1", "tau_2", "tau_3"};
  static const int coord[3] = {WMR_ROBOT_THETA1, WMR_ROBOT_THETA2, WMR_ROBOT_PHI3};
  for (int i = 0; i < 3; i++) {
    ck_assert_str_eq(wmr_input_name(&m, i), in[i]);
    ck_assert_int_eq(wmr_input_coord(&m, i), coord[i]);
  }
  ck_assert_ptr_null(wmr_input_name(&m, 3));
  ck_assert_int_eq(wmr_input_coord(&m, -1), -1);
  /* the input map is the applied force's: tau_k lands on its coordinate and nowhere else */
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ] = {0}, Q[WMR_MAX_NQ];
  ck_assert_int_eq(wmr_robot_place(&m, 0, 0, 0, NULL, q), WMR_OK);
  wmr_data d;
  ck_assert_int_eq(wmr_data_reset(&m, &d, q, qd), WMR_OK);
  for (int i = 0; i < m.nu; i++) {
    memset(d.u, 0, sizeof d.u);
    d.u[i] = 1.5;
    ck_assert_int_eq(wmr_applied_force(&m, &d, Q), WMR_OK);
    for (int k = 0; k < m.nq; k++) ck_assert(Q[k] == (k == wmr_input_coord(&m, i) ? 1.5 : 0.0));
  }
  ck_assert_int_eq(wmr_model_wheel(&m, &t, NULL), WMR_OK);
  ck_assert_int_eq(m.nu, 0);
  ck_assert_ptr_null(wmr_input_name(&m, 0));
}
END_TEST

Suite *meta_suite(void) {
  Suite *s = suite_create("meta");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, meta_bounds_and_defaults);
  tcase_add_test(tc, meta_names_and_inputs);
  suite_add_tcase(s, tc);
  return s;
}
