/* wmr-fit's report (see fit_report.h): the table on stdout, and the output files in DIR, in their
 * order (fit.json's text: fit_json.c; scenario_fitted.toml's: fit_fitted.c). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_fitted.h"
#include "fit_read.h"
#include "fit_report.h"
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
