/* wmr-fit's fit.json (see fit_report.h): every number with 17 digits, deterministic (no timings). */
#include <math.h>
#include <stdio.h>

#include "fit_read.h"
#include "fit_report.h"
#include "json.h"

/* fit.json "quality": what the table's print_assessment prints (fit_report.c) */
static void write_quality(wmr_json *j, const problem *P, const fit_result *R) {
  const fit_assessment *A = &R->qa;
  const char *const G = "%.17g";
  wmr_json_object(j, "quality", 0);
  wmr_json_bool(j, "assessed", A->done);
  if (A->done) {
    wmr_json_int(j, "ljung_box_lags", A->lags);
    wmr_json_int(j, "sandwich_bandwidth_rows", A->hac_lag);
    wmr_json_array(j, "channels", 0);
    for (int c = 0; c < P->nch; c++) {
      wmr_json_object(j, NULL, 1);
      wmr_json_str(j, "name", P->chname[c]);
      wmr_json_num(j, "residual_rms", G, A->rms[c]);
      wmr_json_num(j, "noise", G, A->noise[c]);
      wmr_json_str(j, "noise_from", A->noise_given[c] ? "option" : "log");
      wmr_json_bool(j, "at_roundoff", A->roundoff[c]);
      wmr_json_num(j, "ljung_box_q", G, A->lb_q[c]);
      wmr_json_num(j, "ljung_box_p", G, A->lb_p[c]);
      wmr_json_end(j);
    }
    wmr_json_end(j);
    wmr_json_array(j, "candidates", 0);
    for (int k = 0; k < A->ncand; k++) {
      wmr_json_object(j, NULL, 1);
      wmr_json_str(j, "name", wmr_param_name(&P->m0, A->cand[k]));
      wmr_json_num(j, "cost_share", G, A->cand_gain[k]);
      wmr_json_num(j, "value", G, P->m0.param[A->cand[k]]);
      wmr_json_num(j, "gauss_newton_value", G, A->cand_value[k]);
      wmr_json_end(j);
    }
    wmr_json_end(j);
    wmr_json_int(j, "candidates_failed", A->cand_failed);
  }
  wmr_json_array(j, "warnings", 0);
  for (int k = 0; k < A->nwarn; k++) wmr_json_str(j, NULL, A->warn[k]);
  wmr_json_end(j);
  wmr_json_end(j);
}

static void json_input(wmr_json *j, const problem *P, const fit_report_ctx *ctx) {
  /* the input on one line (the rest of the file does not depend on the input's format) */
  wmr_json_object(j, "input", 1);
  wmr_json_str(j, "format", ctx->lcm ? "lcm" : "csv");
  wmr_json_str(j, "input_hold", P->m0.input_hold == WMR_HOLD_LINEAR ? "linear" : "zero");
  wmr_json_str(j, "path", ctx->input);
  if (ctx->lcm) {
    char chn[256];
    snprintf(chn, sizeof chn, "%sSTATE", ctx->prefix);
    wmr_json_str(j, "channel", chn);
    wmr_json_int(j, "events", P->lcm_events);
    wmr_json_int(j, "other_channel_events", P->lcm_other);
    wmr_json_int(j, "repeated_states", P->lcm_dups);
    wmr_json_int(j, "first_step", P->lcm_step0);
  }
  wmr_json_end(j);
}

static void json_first_state(wmr_json *j, const problem *P) {
  const char *const G = "%.17g";
  /* the replay's initial state: the log's, or its projection onto the constraints */
  wmr_json_object(j, "first_state", 1);
  wmr_json_bool(j, "projected", P->first_projected);
  wmr_json_int(j, "not_logged", P->nmissing);
  wmr_json_int(j, "initial_state_parameters", P->ninit);
  wmr_json_num(j, "holonomic_residual", G, P->first_hres);
  wmr_json_num(j, "velocity_residual", G, P->first_vres);
  if (P->first_projected) { /* which coordinate and rate: only when one changed */
    wmr_json_num(j, "max_correction", G, P->first_dq);
    if (P->first_dq_i >= 0) wmr_json_str(j, "max_correction_of", wmr_coord_name(&P->m0, P->first_dq_i));
    wmr_json_num(j, "max_rate_correction", G, P->first_dqd);
    if (P->first_dqd_i >= 0) {
      char rate[160];
      wmr_json_str(j, "max_rate_correction_of", fit_state_name(&P->m0, P->nq + P->first_dqd_i, rate, sizeof rate));
    }
  }
  wmr_json_end(j);
}

static void json_parameters(wmr_json *j, const problem *P, const fit_result *R) {
  const char *const G = "%.17g";
  const gn_result *gn = &R->gn;
  wmr_json_array(j, "parameters", 0);
  for (int k = 0; k < P->np; k++) {
    const int b = R->bound[k], ident = gn->ok && !gn->poor[k];
    wmr_json_object(j, NULL, 1);
    wmr_json_str(j, "name", P->pname[k]);
    wmr_json_str(j, "kind", P->pinit[k] ? "initial_state" : "model");
    wmr_json_num(j, "initial", G, P->x0[k]);
    wmr_json_num(j, "fitted", G, R->x[k]);
    wmr_json_num(j, "lower", G, P->lo[k]);
    wmr_json_num(j, "upper", G, P->hi[k]);
    wmr_json_str(j, "at_bound", b < 0 ? "lower" : b > 0 ? "upper" : "none");
    wmr_json_num(j, "std_error", G, ident ? gn->se[k] : NAN);
    wmr_json_num(j, "std_error_robust", G, R->qa.done ? R->qa.se_robust[k] : NAN);
    wmr_json_num(j, "sensitivity", G, gn->ok ? gn->sens[k] : NAN);
    wmr_json_bool(j, "identified", ident);
    wmr_json_end(j);
  }
  wmr_json_end(j);
}

static void json_starts(wmr_json *j, const problem *P, const fit_result *R) {
  const char *const G = "%.17g";
  if (R->nstarts > 1) {
    wmr_json_array(j, "starts", 0);
    for (int k = 0; k < R->nstarts; k++) {
      const start_info *si = &R->starts[k];
      wmr_json_object(j, NULL, 1);
      wmr_json_bool(j, "plant_failed", si->failed);
      wmr_json_num(j, "cost", G, si->failed ? NAN : si->cost);
      wmr_json_int(j, "evaluations", si->evals);
      wmr_json_array(j, "initial", 1);
      for (int p = 0; p < P->np; p++) wmr_json_num(j, NULL, G, si->x0[p]);
      wmr_json_end(j);
      wmr_json_array(j, "fitted", 1);
      for (int p = 0; p < P->np; p++) wmr_json_num(j, NULL, G, si->x[p]);
      wmr_json_end(j);
      wmr_json_end(j);
    }
    wmr_json_end(j);
  }
}

static void json_schedule(wmr_json *j, const problem *P, const fit_opts *o, const fit_result *R) {
  const char *const G = "%.17g";
  const int nst = R->nst, first = R->first;
  const stage_info *st = R->st;
  wmr_json_object(j, "schedule", 1);
  wmr_json_num(j, "window0", G, o->window0);
  wmr_json_str(j, "precondition", !o->whitening ? "none" : o->gn_start ? "gn" : "whiten");
  wmr_json_num(j, "start_condition", G, (double)START_COND);
  wmr_json_array(j, "stages", 0);
  for (int s = 0; s < nst; s++) {
    if (s < first && st[s].probe_evals == 0) continue;
    if (s >= first && !st[s].done) continue;
    wmr_json_object(j, NULL, 1);
    wmr_json_num(j, "window_s", G, st[s].t_end);
    wmr_json_int(j, "rows", st[s].rows);
    wmr_json_str(j, "role", s < first ? "probe" : "fit");
    wmr_json_num(j, "probe_condition", G, st[s].probe_evals ? st[s].probe_cond : NAN);
    wmr_json_int(j, "evaluations", (s < first ? 0 : st[s].evals) + st[s].probe_evals);
    wmr_json_int(j, "probe_evaluations", st[s].probe_evals);
    if (s >= first) {
      wmr_json_int(j, "global_evaluations", st[s].global_evals);
      wmr_json_int(j, "gauss_newton_evaluations", st[s].gn_evals);
      wmr_json_int(j, "gauss_newton_steps", st[s].gn_steps);
      wmr_json_int(j, "whitening_evaluations", st[s].whiten_evals);
      wmr_json_int(j, "local_evaluations", st[s].local_evals);
      wmr_json_int(j, "local_runs", st[s].passes);
      wmr_json_num(j, "cost", G, st[s].cost);
      wmr_json_str(j, "nlopt_result", fit_result_name(st[s].res));
      wmr_json_array(j, "x", 1);
      for (int k = 0; k < P->np; k++) wmr_json_num(j, NULL, G, st[s].x[k]);
      wmr_json_end(j);
    }
    wmr_json_int(j, "plant_steps", st[s].steps);
    wmr_json_end(j);
  }
  wmr_json_end(j);
  wmr_json_end(j);
}

int fit_write_json(FILE *js, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const int algo = o->algo;
  const gn_result *gn = &R->gn;
  const long long nevals = R->nevals, sims_total = P->nevals, steps_total = P->nplant;
  const char *const G = "%.17g"; /* every number of the file: it round-trips */
  wmr_json j;
  wmr_json_begin(&j, js);
  wmr_json_str(&j, "scenario", ctx->scenario);
  json_input(&j, P, ctx);
  json_first_state(&j, P);
  wmr_json_str(&j, "algorithm", fit_algo_names[algo]);
  wmr_json_int(&j, "seed", (long long)o->seed);
  wmr_json_int(&j, "maxeval", o->maxeval);
  wmr_json_num(&j, "xtol_rel", G, o->xtol);
  wmr_json_int(&j, "rows", P->nrows);
  wmr_json_int(&j, "residuals", (long long)((size_t)(P->nrows - 1) * P->nch));
  wmr_json_array(&j, "channels", 1);
  for (int c = 0; c < P->nch; c++) {
    wmr_json_object(&j, NULL, 1);
    wmr_json_str(&j, "name", P->chname[c]);
    wmr_json_num(&j, "weight", G, P->chw[c]);
    wmr_json_end(&j);
  }
  wmr_json_end(&j);
  json_parameters(&j, P, R);
  json_starts(&j, P, R);
  write_quality(&j, P, R);
  wmr_json_num(&j, "initial_cost", G, R->cost0);
  wmr_json_num(&j, "cost", G, R->cost);
  wmr_json_bool(&j, "plant_failed_at_optimum", R->failed);
  wmr_json_int(&j, "evaluations", nevals);
  wmr_json_int(&j, "jacobian_evaluations", P->nevals - nevals - 1 - R->qa.evals);
  wmr_json_int(&j, "candidate_evaluations", R->qa.evals);
  wmr_json_str(&j, "nlopt_result", fit_result_name(R->res));
  wmr_json_int(&j, "simulations", sims_total);
  wmr_json_int(&j, "plant_steps", steps_total);
  wmr_json_num(&j, "simulated_seconds", G, (double)steps_total * P->m0.dt);
  json_schedule(&j, P, o, R);
  if (algo == 2) wmr_json_str(&j, "nlopt_result_global", fit_result_name(R->res_global));
  wmr_json_num(&j, "sigma2", G, gn->ok ? gn->sigma2 : NAN);
  wmr_json_num(&j, "condition", G, gn->ok ? gn->cond : NAN);
  int any_poor = !gn->ok || gn->cond > COND_MAX;
  for (int k = 0; k < P->np; k++) any_poor = any_poor || gn->poor[k];
  wmr_json_bool(&j, "poorly_identified", any_poor);
  return wmr_json_finish(&j);
}
