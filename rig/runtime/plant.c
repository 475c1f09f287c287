/* The plant runner (plant.h). */
#include "plant.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int wmr_plant_open(wmr_scn *scn, wmr_setup *su, const wmr_plant_opts *o, long *every, char *err, size_t errlen) {
  memset(su, 0, sizeof *su); /* freeable whichever step fails */
  *every = 1;
  if (wmr_scn_load(scn, o->scenario, err, errlen) != 0) return -1;
  int rc = 0;
  for (int i = 0; rc == 0 && i < o->nsets; i++) rc = wmr_scn_set(scn, o->sets[i], err, errlen);
  if (rc == 0 && o->force_key) {
    /* line 0: the value came from a --set, not from the file (whose value the override replaces) */
    const wmr_scn_entry *e = wmr_scn_find(scn, o->force_key);
    char kv[WMR_SCN_MAX_KEY + 128];
    if (e && e->line == 0) {
      snprintf(err, errlen, "--set: key '%s': %s", o->force_key, o->force_why);
      rc = -1;
    } else if (snprintf(kv, sizeof kv, "%s=%s", o->force_key, o->force_value) >= (int)sizeof kv) {
      snprintf(err, errlen, "--set: key '%s': value too long", o->force_key);
      rc = -1;
    } else {
      rc = wmr_scn_set(scn, kv, err, errlen);
    }
  }
  if (rc == 0) rc = wmr_setup_from_scenario(scn, su, err, errlen);
  if (rc == 0 && wmr_scn_int(scn, "output.every", every, 0, err, errlen) < 0) rc = -1;
  if (rc == 0 && o->check_every && *every < 1) {
    wmr_scn_errorf(scn, "output.every", err, errlen, "must be >= 1");
    rc = -1;
  }
  if (rc == 0 && o->robot_only && su->model.kind != WMR_MODEL_ROBOT) {
    snprintf(err, errlen, "%s: key 'model': %s (model = \"robot\")", o->scenario, o->robot_only);
    rc = -1;
  }
  if (rc == 0 && wmr_scn_check_unused(scn, err, errlen) != 0) rc = -1;
  if (rc != 0) {
    wmr_plant_close(scn, su);
    return -1;
  }
  return 0;
}

void wmr_plant_close(wmr_scn *scn, wmr_setup *su) {
  wmr_setup_free(su);
  wmr_scn_free(scn);
}

void wmr_metrics_init(wmr_metrics *mt, const wmr_data *d0) {
  mt->e0 = d0->energy;
  mt->max_slip = d0->slip_speed;
  mt->max_hres = d0->residual_holonomic;
  mt->max_vres = d0->residual_velocity;
  mt->max_bal = 0.0;
  mt->max_ke = d0->ke;
}

void wmr_metrics_update(wmr_metrics *mt, const wmr_data *d) {
  if (d->slip_speed > mt->max_slip) mt->max_slip = d->slip_speed;
  if (d->residual_holonomic > mt->max_hres) mt->max_hres = d->residual_holonomic;
  if (d->residual_velocity > mt->max_vres) mt->max_vres = d->residual_velocity;
  if (d->ke > mt->max_ke) mt->max_ke = d->ke;
  const double bal = fabs(d->energy - mt->e0 - d->work);
  if (bal > mt->max_bal) mt->max_bal = bal;
}

wmr_status wmr_plant_step(const wmr_model *m, wmr_data *d, wmr_metrics *mt) {
  const wmr_status st = wmr_step(m, d);
  if (st == WMR_OK) wmr_metrics_update(mt, d);
  return st;
}
