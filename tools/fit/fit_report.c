/* wmr-fit's report (see fit_report.h): the table on stdout, fit.json, fit_channels.csv and
 * scenario_fitted.toml. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_read.h"
#include "fit_report.h"
#include "json.h"
#include "scenario.h"
#include "trajlog.h"

/* ------------------------------------------------------------------ names */

/* ------------------------------------------------------------------ the fit */

/* Fit quality: the residual per channel against its noise, its whiteness, the parameters left
   out that could explain the rest, and the warnings (fit_assess). */
static void print_assessment(FILE *out, const problem *P, const fit_result *R) {
  const fit_assessment *A = &R->qa;
  if (!A->done) return;
  fprintf(out, "  fit quality (Ljung-Box over %d lags; sandwich bandwidth %d rows):\n", A->lags, A->hac_lag);
  fprintf(out, "    %-14s %12s %12s %10s %10s  %s\n", "channel", "residual_rms", "noise", "ratio", "whiteness_p", "noise from");
  for (int c = 0; c < P->nch; c++) {
    char p[32];
    if (A->roundoff[c]) snprintf(p, sizeof p, "round-off");
    else snprintf(p, sizeof p, "%.3g", A->lb_p[c]);
    fprintf(out, "    %-14s %12.4g %12.4g %10.3g %10s  %s\n", P->chname[c], A->rms[c], A->noise[c], A->rms[c] / A->noise[c], p,
            A->noise_given[c] ? "--noise" : "the log");
  }
  const int show = A->ncand < 5 ? A->ncand : 5;
  if (show > 0) {
    fprintf(out, "    parameters not fitted, by the share of the cost one Gauss-Newton step of each would remove:\n");
    for (int k = 0; k < show; k++)
      fprintf(out, "      %-16s %8.3g %%  (%.6g -> %.6g)\n", wmr_param_name(&P->m0, A->cand[k]), 100 * A->cand_gain[k], P->m0.param[A->cand[k]],
              A->cand_value[k]);
  }
  if (A->nwarn == 0) fprintf(out, "  no warnings: the residual is at the noise level and white\n");
  for (int k = 0; k < A->nwarn; k++) fprintf(out, "  WARNING: %s\n", A->warn[k]);
}

/* The continuation schedule's table: the probes, then each stage fitted. */
static void print_schedule(FILE *out, const problem *P, const fit_opts *o, const fit_result *R) {
  const int nst = R->nst, first = R->first;
  const stage_info *st = R->st;
  fprintf(out, "  schedule: windows from %g s doubling to the whole log, %s %s\n", o->window0 > 0 ? o->window0 : P->t[P->nrows - 1] - P->t[0],
         fit_algo_names[o->algo], !o->whitening ? "in the parameters" : o->gn_start ? "whitened, Gauss-Newton start" : "whitened");
  fprintf(out, "    %-6s %9s %7s %6s %6s %6s %6s %6s %12s %12s  %s\n", "stage", "window_s", "rows", "evals", "probe", "gn", "whiten", "local",
         "plant_steps", "cost", "result / probe condition");
  for (int s = 0; s < nst; s++) {
    if (s < first) {
      if (st[s].probe_evals == 0) continue;
      fprintf(out, "    %-6s %9.3f %7d %6lld %6lld %6s %6s %6s %12lld %12s  cond %.3e\n", "probe", st[s].t_end, st[s].rows, st[s].probe_evals,
             st[s].probe_evals, "-", "-", "-", st[s].steps, "-", st[s].probe_cond);
      continue;
    }
    if (!st[s].done) continue;
    char nm[16];
    snprintf(nm, sizeof nm, "%d", s - first + 1);
    fprintf(out, "    %-6s %9.3f %7d %6lld %6lld %6lld %6lld %6lld %12lld %12.4e  %s%s%s", nm, st[s].t_end, st[s].rows,
           st[s].evals + st[s].probe_evals, st[s].probe_evals, st[s].gn_evals, st[s].whiten_evals, st[s].local_evals, st[s].steps,
           st[s].cost, fit_result_name(st[s].res), st[s].global_evals ? ", ISRES " : "",
           st[s].global_evals ? fit_result_name(R->res_global) : "");
    if (st[s].global_evals) fprintf(out, " (%lld evaluations)", st[s].global_evals);
    fprintf(out, "\n");
  }
}

void fit_print(FILE *out, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const char *scenario = ctx->scenario, *input = ctx->input, *prefix = ctx->prefix, *outdir = ctx->outdir;
  const int algo = o->algo;
  const double cost0 = R->cost0, cost = R->cost;
  const int failed = R->failed;
  const long long nevals = R->nevals;
  const nlopt_result res = R->res, res_global = R->res_global;
  const gn_result *gn = &R->gn;
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  char inputdesc[1200];
  if (ctx->lcm)
    snprintf(inputdesc, sizeof inputdesc, "%s (LCM log: %lld events, %d states on %sSTATE from step %lld, %lld repeated)", input,
             P->lcm_events, P->nrows, prefix, P->lcm_step0, P->lcm_dups);
  else
    snprintf(inputdesc, sizeof inputdesc, "%s", input);
  fprintf(out, "wmr-fit: %s against %s: %d rows x %d channels, %d parameters, %s\n", scenario, inputdesc, P->nrows, P->nch, P->np,
         fit_algo_names[algo]);
  if (P->nmissing > 0)
    fprintf(out, "  a partial log: %d of the %d coordinates and rates not logged, taken from the scenario's [initial]; placed by the closure\n",
            P->nmissing, 2 * P->nq);
  if (P->first_projected && P->nmissing == 0) {
    char rate[160] = "none";
    if (P->first_dqd_i >= 0) fit_state_name(&P->m0, P->nq + P->first_dqd_i, rate, sizeof rate);
    fprintf(out, "  the first state was off the constraints (holonomic residual %.3g, velocity residual %.3g): projected,\n"
                 "  largest correction of a coordinate %.3g (%s), of a rate %.3g (%s)\n",
            P->first_hres, P->first_vres, P->first_dq, P->first_dq_i >= 0 ? wmr_coord_name(&P->m0, P->first_dq_i) : "none",
            P->first_dqd, rate);
  }
  fprintf(out, "  %-14s %14s %20s %10s %10s %6s %13s %10s\n", "name", "initial", "fitted", "lower", "upper", "bound", "std_error", "robust_se");
  for (int j = 0; j < P->np; j++) {
    char se[32], rse[32] = "-";
    if (!gn->ok) snprintf(se, sizeof se, "n/a");
    else if (gn->poor[j]) snprintf(se, sizeof se, "poorly-ident.");
    else snprintf(se, sizeof se, "%.3e", gn->se[j]);
    if (R->qa.done && isfinite(R->qa.se_robust[j])) snprintf(rse, sizeof rse, "%.3e", R->qa.se_robust[j]);
    fprintf(out, "  %-14s %14.8g %20.15g %10g %10g %6s %13s %10s\n", P->pname[j], P->x0[j], R->x[j], P->lo[j], P->hi[j],
           R->bound[j] < 0 ? "lower" : R->bound[j] > 0 ? "upper" : "-", se, rse);
  }
  fprintf(out, "  cost %.6e -> %.6e%s, %lld evaluations (+%lld for the Jacobian, +%lld for the candidates), %s%s%s\n", cost0, cost,
         failed ? " (plant failed at the optimum)" : "", nevals, P->nevals - nevals - 1 - R->qa.evals, R->qa.evals, fit_result_name(res),
         algo == 2 ? ", ISRES: " : "", algo == 2 ? fit_result_name(res_global) : "");
  if (gn->ok)
    fprintf(out, "  sigma^2 %.3e over %zu residuals, cond(scaled J^T J) %.3e%s\n", gn->sigma2, nres, gn->cond,
           gn->cond > COND_MAX ? " (poorly identified)" : "");
  else
    fprintf(out, "  standard errors not available: the plant failed at a finite-difference point\n");
  if (R->nstarts > 1) {
    fprintf(out, "  %d starts (the guess, then drawn in the box), each fitted; the lowest over the whole log reported:\n", R->nstarts);
    for (int k = 0; k < R->nstarts; k++) {
      const start_info *si = &R->starts[k];
      fprintf(out, "    %-4d %12.6e %8lld evals  %-24s x0", k, si->cost, si->evals, si->failed ? "plant fails at x0" : fit_result_name(si->res));
      for (int j = 0; j < P->np; j++) fprintf(out, " %.6g", si->x0[j]);
      fprintf(out, "%s\n", k == R->start_best ? "  <- reported" : "");
    }
  }
  print_assessment(out, P, R);
  print_schedule(out, P, o, R);
  long long sims_total = P->nevals, steps_total = P->nplant;
  double simsec = (double)steps_total * P->m0.dt;
  fprintf(out, "  %lld plant simulations, %lld plant steps (%.1f simulated s, %.1f x the log), wall %.2f s; output in %s/\n",
         sims_total, steps_total, simsec, simsec / (P->t[P->nrows - 1] - P->t[0]), R->wall, outdir);
}

/* fit.json "quality": what print_assessment prints */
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

int fit_write_outputs(const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const char *outdir = ctx->outdir;
  const double *simv = R->simv;
  /* exit 3: an output that cannot be created or written (docs/executables.md, "Full disk"); the fit is
     printed above, and each file is whole or says what it kept */
  char path[4200];
  if (wmr_mkdir_p(outdir) != 0) {
    fprintf(stderr, "wmr-fit: cannot create output directory '%s': %s\n", outdir, strerror(errno));
    return 3;
  }
  snprintf(path, sizeof path, "%s/fit.json", outdir);
  char *jtext = NULL;
  size_t jlen = 0;
  FILE *js = open_memstream(&jtext, &jlen);
  if (!js) {
    fprintf(stderr, "wmr-fit: cannot write '%s': %s\n", path, strerror(errno));
    return 3;
  }
  const int doc = fit_write_json(js, P, o, R, ctx);
  if (fclose(js) != 0 || (doc != 0 && (errno = EINVAL)) || wmr_write_whole(path, jtext, jlen) != 0) {
    const int e = errno;
    free(jtext);
    errno = e;
    fprintf(stderr, "wmr-fit: error writing '%s': %s; kept nothing of it (written whole or not at all), "
            "fit_channels.csv and scenario_fitted.toml not written; the fit is printed above\n", path, strerror(errno));
    return 3;
  }
  free(jtext);

  /* measured vs fitted channels: row 0 is the log's first state, where the replay starts */
  snprintf(path, sizeof path, "%s/fit_channels.csv", outdir);
  static wmr_out cf;
  if (wmr_out_open(&cf, path, 1) != 0) {
    fprintf(stderr, "wmr-fit: cannot write '%s': %s\n", path, strerror(errno));
    return 3;
  }
  wmr_out_printf(&cf, "t");
  for (int c = 0; c < P->nch; c++) wmr_out_printf(&cf, ",%s_measured,%s_fitted", P->chname[c], P->chname[c]);
  wmr_out_printf(&cf, "\n");
  int io = wmr_out_row(&cf);
  for (int k = 0; io == 0 && k < P->nrows; k++) {
    wmr_out_printf(&cf, "%.17g", P->t[k]);
    for (int c = 0; c < P->nch; c++) {
      double ob = P->obs[(size_t)k * P->nch + c];
      double v = k == 0 ? ob : simv[(size_t)(k - 1) * P->nch + c];
      wmr_out_printf(&cf, ",%.17g,", ob);
      if (isfinite(v)) wmr_out_printf(&cf, "%.17g", v);
      else wmr_out_printf(&cf, "nan");
    }
    wmr_out_printf(&cf, "\n");
    io = wmr_out_row(&cf);
  }
  if (wmr_out_close(&cf) != 0) {
    wmr_out_report("wmr-fit", path, &cf, "t");
    fprintf(stderr, "wmr-fit: scenario_fitted.toml not written; fit.json is complete\n");
    return 3;
  }

  snprintf(path, sizeof path, "%s/scenario_fitted.toml", outdir);
  char ferr[1024];
  const int frc = fit_write_fitted(P, ctx->scenario, ctx->section, ctx->terrain_abs, R->x, ctx->nsets, ctx->sets, path, ferr,
                                   sizeof ferr);
  if (frc == -2)
    return fprintf(stderr, "wmr-fit: cannot write '%s': %s; not written; fit.json and fit_channels.csv are complete\n", path,
                   ferr), 3;
  if (frc != 0)
    return fprintf(stderr, "wmr-fit: error writing '%s': %s; kept nothing of it (written whole or not at all); fit.json and "
                   "fit_channels.csv are complete\n", path, strerror(errno)), 3;
  return 0;
}

/* ------------------------------------------------------------------ scenario_fitted.toml */

/* The edits go by the lines the scenario module gives for each key and each [table] header
   (scenario.h): no TOML is scanned here. */

static int refuse(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int refuse(char *err, size_t errlen, const char *fmt, ...) {
  if (err && errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return -2;
}

/* The key of e as written on its line: relative to the [table] it is written in. */
static const char *written_key(const wmr_scn *s, const wmr_scn_entry *e) {
  const char *t = wmr_scn_table_at(s, e->line);
  size_t n = strlen(t);
  return n && strncmp(e->key, t, n) == 0 && e->key[n] == '.' ? e->key + n + 1 : e->key;
}

static int under_table(const char *key, const char *table) {
  size_t n = strlen(table);
  return strncmp(key, table, n) == 0 && key[n] == '.';
}

/* Copies the scenario's text, replacing the lines of SECTION.NAME of each fitted parameter (a key
   of [SECTION] or a dotted key; every line of a multi-line value) and of a relative terrain.file
   (made absolute, since the copy lives elsewhere); adds the parameters not found right after the
   [SECTION] header, else after the dotted keys that define SECTION (TOML opens no [SECTION] after
   them), else in a [SECTION] appended. A key inside an inline table is not edited: refused. The
   result is parsed again and must hold the fitted values before it is written. */
int fit_write_fitted(const problem *P, const char *scenario, const char *section, const char *terrain_abs,
                     const double *x, int nsets, char **sets, const char *path, char *err, size_t errlen) {
  if (err && errlen) err[0] = '\0';
  char perr[512];
  char *text = NULL;
  size_t tlen = 0;
  int rc = -1;
  wmr_scn *s = malloc(sizeof *s), *v = malloc(sizeof *v);
  if (s) wmr_scn_init(s);
  if (v) wmr_scn_init(v);
  if (!s || !v) goto out;
  /* the file as it is now, without the --set overrides: the lines are the file's */
  if (wmr_scn_load(s, scenario, perr, sizeof perr) != 0) {
    rc = refuse(err, errlen, "reading the scenario again: %s", perr);
    goto out;
  }

  /* the replacements: lines first..last become one line (j: a parameter, -1: terrain.file) */
  struct { int first, last, j; const char *key; } ed[MAX_FIT + 1];
  int ned = 0, done[MAX_FIT] = {0};
  for (int j = 0; j <= P->np; j++) {
    char full[600];
    if (j < P->np && P->pinit[j]) { /* the log's initial state: not the scenario's */
      done[j] = 1;
      continue;
    }
    if (j < P->np) snprintf(full, sizeof full, "%s.%s", section, P->pname[j]);
    else if (terrain_abs) snprintf(full, sizeof full, "terrain.file");
    else break;
    const wmr_scn_entry *e = wmr_scn_find(s, full);
    if (!e) continue;
    if (e->in_inline) {
      rc = refuse(err, errlen, "key '%s' (%s:%d) is inside an inline table, which wmr-fit cannot edit: write it as "
                  "a plain key", full, scenario, e->line);
      goto out;
    }
    ed[ned].first = e->line;
    ed[ned].last = e->last_line;
    ed[ned].j = j < P->np ? j : -1;
    ed[ned].key = written_key(s, e);
    ned++;
    if (j < P->np) done[j] = 1;
  }

  /* where the missing parameters go: after line ins (0: a [SECTION] appended), as keys prefix + NAME */
  int missing = 0, ins = 0;
  char prefix[300] = "";
  for (int j = 0; j < P->np; j++) missing |= !done[j];
  if (missing && (ins = wmr_scn_table_line(s, section)) == 0) {
    const wmr_scn_entry *last = NULL;
    int inl = 0;
    for (int i = 0; i < s->n; i++) {
      const wmr_scn_entry *e = &s->e[i];
      if (!under_table(e->key, section)) continue;
      const char *scope = wmr_scn_table_at(s, e->line);
      if (e->in_inline) inl = 1;
      else if ((!scope[0] || under_table(section, scope)) && (!last || e->last_line > last->last_line)) last = e;
    }
    if (last) {
      const char *scope = wmr_scn_table_at(s, last->line);
      snprintf(prefix, sizeof prefix, "%s.", section + (scope[0] ? strlen(scope) + 1 : 0));
      ins = last->last_line;
    } else if (inl) {
      rc = refuse(err, errlen, "[%s] is an inline table, to which wmr-fit cannot add the parameters it does not set",
                  section);
      goto out;
    }
  }

  /* built in memory and written whole: a full disk leaves no half scenario behind */
  FILE *out = open_memstream(&text, &tlen);
  if (!out) goto out;
  fprintf(out, "# %s with the parameters fitted by wmr-fit written in\n", scenario);
  for (int i = 0; i < nsets; i++) fprintf(out, "# (wmr-fit ran with --set %s, not written here)\n", sets[i]);
  const char *p = s->text;
  for (int line = 1; *p; line++) {
    const char *nl = strchr(p, '\n');
    const size_t len = nl ? (size_t)(nl - p) + 1 : strlen(p);
    int k = 0;
    while (k < ned && !(ed[k].first <= line && line <= ed[k].last)) k++;
    if (k == ned) {
      fwrite(p, 1, len, out);
      if (!nl) fputc('\n', out);
    } else if (line == ed[k].first) {
      if (ed[k].j >= 0) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", ed[k].key, x[ed[k].j]);
      else fprintf(out, "%s = \"%s\"  # made absolute by wmr-fit\n", ed[k].key, terrain_abs);
    }
    if (missing && line == ins)
      for (int j = 0; j < P->np; j++)
        if (!done[j]) fprintf(out, "%s%s = %.17g  # fitted by wmr-fit\n", prefix, P->pname[j], x[j]);
    p += len;
  }
  if (missing && ins == 0) {
    fprintf(out, "\n[%s]  # added by wmr-fit\n", section);
    for (int j = 0; j < P->np; j++)
      if (!done[j]) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
  }
  if (fclose(out) != 0) goto out;

  /* the copy must read back with the fitted values (and the absolute terrain file) */
  if (wmr_scn_parse(v, path, text, tlen, perr, sizeof perr) != 0) {
    rc = refuse(err, errlen, "the edited scenario would not parse: %s", perr);
    goto out;
  }
  for (int j = 0; j <= P->np; j++) {
    char full[600];
    const wmr_scn_entry *e;
    if (j < P->np) {
      if (P->pinit[j]) continue;
      snprintf(full, sizeof full, "%s.%s", section, P->pname[j]);
      e = wmr_scn_find(v, full);
      if (e && e->type == WMR_SCN_NUMBER && e->num == x[j]) continue;
    } else {
      snprintf(full, sizeof full, "terrain.file");
      e = wmr_scn_find(v, full);
      if (!terrain_abs || !wmr_scn_find(s, full) || (e && e->type == WMR_SCN_STRING && strcmp(e->str, terrain_abs) == 0))
        continue;
    }
    rc = refuse(err, errlen, "the edited scenario would not hold the value of '%s'", full);
    goto out;
  }
  rc = wmr_write_whole(path, text, tlen);
out:
  if (s) wmr_scn_free(s);
  if (v) wmr_scn_free(v);
  free(s);
  free(v);
  free(text);
  return rc;
}
