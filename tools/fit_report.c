/* wmr-fit's report (see fit_report.h): the table on stdout, fit.json, fit_channels.csv and
 * scenario_fitted.toml. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit_report.h"
#include "trajlog.h"

/* ------------------------------------------------------------------ names, JSON */

const char *const fit_algo_names[3] = {"bobyqa", "sbplx", "isres+bobyqa"};

const char *fit_result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_UNKNOWN";
  }
}

void fit_json_str(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
    else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
    else fputc(*s, f);
  }
  fputc('"', f);
}

void fit_json_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fprintf(f, "null");
}

/* ------------------------------------------------------------------ the fit */

/* -1 at the lower bound, 1 at the upper, 0 inside (1e-9 of the bounds' magnitude, at least 1) */
static int at_bound(const problem *P, const fit_result *R, int j) {
  double tol = 1e-9 * fmax(1.0, fmax(fabs(P->lo[j]), fabs(P->hi[j])));
  return R->x[j] <= P->lo[j] + tol ? -1 : R->x[j] >= P->hi[j] - tol ? 1 : 0;
}

void fit_print(FILE *out, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const char *scenario = ctx->scenario, *input = ctx->input, *prefix = ctx->prefix, *outdir = ctx->outdir;
  const int algo = o->algo, whitening = o->whitening, gn_start = o->gn_start;
  const double window0 = o->window0, cost0 = R->cost0, cost = R->cost;
  const int failed = R->failed, nst = R->nst, first = R->first;
  const long long nevals = R->nevals;
  const nlopt_result res = R->res, res_global = R->res_global;
  const stage_info *st = R->st;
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
  fprintf(out, "  %-14s %14s %20s %10s %10s %6s %12s\n", "name", "initial", "fitted", "lower", "upper", "bound", "std_error");
  for (int j = 0; j < P->np; j++) {
    char se[32];
    if (!gn->ok) snprintf(se, sizeof se, "n/a");
    else if (gn->poor[j]) snprintf(se, sizeof se, "poorly-ident.");
    else snprintf(se, sizeof se, "%.3e", gn->se[j]);
    fprintf(out, "  %-14s %14.8g %20.15g %10g %10g %6s %12s\n", P->pname[j], P->x0[j], R->x[j], P->lo[j], P->hi[j],
           at_bound(P, R, j) < 0 ? "lower" : at_bound(P, R, j) > 0 ? "upper" : "-", se);
  }
  fprintf(out, "  cost %.6e -> %.6e%s, %lld evaluations (+%lld for the Jacobian), %s%s%s\n", cost0, cost,
         failed ? " (plant failed at the optimum)" : "", nevals, P->nevals - nevals - 1, fit_result_name(res),
         algo == 2 ? ", ISRES: " : "", algo == 2 ? fit_result_name(res_global) : "");
  if (gn->ok)
    fprintf(out, "  sigma^2 %.3e over %zu residuals, cond(scaled J^T J) %.3e%s\n", gn->sigma2, nres, gn->cond,
           gn->cond > COND_MAX ? " (poorly identified)" : "");
  else
    fprintf(out, "  standard errors not available: the plant failed at a finite-difference point\n");
  /* the schedule */
  long long sims_total = P->nevals, steps_total = P->nplant;
  double simsec = (double)steps_total * P->m0.dt;
  fprintf(out, "  schedule: windows from %g s doubling to the whole log, %s %s\n", window0 > 0 ? window0 : P->t[P->nrows - 1] - P->t[0],
         fit_algo_names[algo], !whitening ? "in the parameters" : gn_start ? "whitened, Gauss-Newton start" : "whitened");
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
           st[s].global_evals ? fit_result_name(res_global) : "");
    if (st[s].global_evals) fprintf(out, " (%lld evaluations)", st[s].global_evals);
    fprintf(out, "\n");
  }
  fprintf(out, "  %lld plant simulations, %lld plant steps (%.1f simulated s, %.1f x the log), wall %.2f s; output in %s/\n",
         sims_total, steps_total, simsec, simsec / (P->t[P->nrows - 1] - P->t[0]), R->wall, outdir);
}

void fit_write_json(FILE *js, const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const char *scenario = ctx->scenario, *input = ctx->input, *prefix = ctx->prefix;
  const int algo = o->algo, whitening = o->whitening, gn_start = o->gn_start;
  const unsigned long seed = o->seed;
  const long maxeval = o->maxeval;
  const double xtol = o->xtol, window0 = o->window0, cost0 = R->cost0, cost = R->cost;
  const int failed = R->failed, nst = R->nst, first = R->first;
  const long long nevals = R->nevals;
  const nlopt_result res = R->res, res_global = R->res_global;
  const stage_info *st = R->st;
  const gn_result *gn = &R->gn;
  const size_t nres = (size_t)(P->nrows - 1) * P->nch;
  const long long sims_total = P->nevals, steps_total = P->nplant;
  const double simsec = (double)steps_total * P->m0.dt;
  fprintf(js, "{\n  \"scenario\": ");
  fit_json_str(js, scenario);
  /* the input on one line (the rest of the file does not depend on the input's format) */
  fprintf(js, ",\n  \"input\": {\"format\": \"%s\", \"path\": ", ctx->lcm ? "lcm" : "csv");
  fit_json_str(js, input);
  if (ctx->lcm) {
    fprintf(js, ", \"channel\": ");
    char chn[256];
    snprintf(chn, sizeof chn, "%sSTATE", prefix);
    fit_json_str(js, chn);
    fprintf(js, ", \"events\": %lld, \"other_channel_events\": %lld, \"repeated_states\": %lld, \"first_step\": %lld", P->lcm_events,
            P->lcm_other, P->lcm_dups, P->lcm_step0);
  }
  fprintf(js, "},\n");
  fprintf(js, "  \"algorithm\": \"%s\",\n  \"seed\": %lu,\n  \"maxeval\": %ld,\n  \"xtol_rel\": %.17g,\n", fit_algo_names[algo],
          seed, maxeval, xtol);
  fprintf(js, "  \"rows\": %d,\n  \"residuals\": %zu,\n  \"channels\": [", P->nrows, nres);
  for (int c = 0; c < P->nch; c++) {
    fprintf(js, "%s{\"name\": ", c ? ", " : "");
    fit_json_str(js, P->chname[c]);
    fprintf(js, ", \"weight\": %.17g}", P->chw[c]);
  }
  fprintf(js, "],\n  \"parameters\": [\n");
  for (int j = 0; j < P->np; j++) {
    fprintf(js, "    {\"name\": ");
    fit_json_str(js, P->pname[j]);
    fprintf(js, ", \"initial\": %.17g, \"fitted\": %.17g, \"lower\": %.17g, \"upper\": %.17g, ", P->x0[j], R->x[j], P->lo[j], P->hi[j]);
    fprintf(js, "\"at_bound\": \"%s\", \"std_error\": ", at_bound(P, R, j) < 0 ? "lower" : at_bound(P, R, j) > 0 ? "upper" : "none");
    fit_json_num(js, gn->ok && !gn->poor[j] ? gn->se[j] : NAN);
    fprintf(js, ", \"sensitivity\": ");
    fit_json_num(js, gn->ok ? gn->sens[j] : NAN);
    fprintf(js, ", \"identified\": %s}%s\n", gn->ok && !gn->poor[j] ? "true" : "false", j + 1 < P->np ? "," : "");
  }
  fprintf(js, "  ],\n  \"initial_cost\": %.17g,\n  \"cost\": %.17g,\n  \"plant_failed_at_optimum\": %s,\n", cost0, cost,
          failed ? "true" : "false");
  fprintf(js, "  \"evaluations\": %lld,\n  \"jacobian_evaluations\": %lld,\n", nevals, P->nevals - nevals - 1);
  fprintf(js, "  \"nlopt_result\": \"%s\",\n", fit_result_name(res));
  fprintf(js, "  \"simulations\": %lld,\n  \"plant_steps\": %lld,\n  \"simulated_seconds\": %.17g,\n", sims_total, steps_total, simsec);
  fprintf(js, "  \"schedule\": {\"window0\": %.17g, \"precondition\": \"%s\", \"start_condition\": %.17g, \"stages\": [\n",
          window0, !whitening ? "none" : gn_start ? "gn" : "whiten", (double)START_COND);
  {
    int firstline = 1;
    for (int s = 0; s < nst; s++) {
      if (s < first && st[s].probe_evals == 0) continue;
      if (s >= first && !st[s].done) continue;
      fprintf(js, "%s    {\"window_s\": %.17g, \"rows\": %d, \"role\": \"%s\", \"probe_condition\": ", firstline ? "" : ",\n", st[s].t_end,
              st[s].rows, s < first ? "probe" : "fit");
      firstline = 0;
      fit_json_num(js, st[s].probe_evals ? st[s].probe_cond : NAN);
      fprintf(js, ", \"evaluations\": %lld, \"probe_evaluations\": %lld", (s < first ? 0 : st[s].evals) + st[s].probe_evals, st[s].probe_evals);
      if (s >= first) {
        fprintf(js, ", \"global_evaluations\": %lld, \"gauss_newton_evaluations\": %lld, \"gauss_newton_steps\": %d, \"whitening_evaluations\": %lld, "
                "\"local_evaluations\": %lld, \"local_runs\": %d, \"cost\": %.17g, \"nlopt_result\": \"%s\", \"x\": [",
                st[s].global_evals, st[s].gn_evals, st[s].gn_steps, st[s].whiten_evals, st[s].local_evals, st[s].passes, st[s].cost,
                fit_result_name(st[s].res));
        for (int j = 0; j < P->np; j++) fprintf(js, "%s%.17g", j ? ", " : "", st[s].x[j]);
        fprintf(js, "]");
      }
      fprintf(js, ", \"plant_steps\": %lld}", st[s].steps);
    }
  }
  fprintf(js, "\n  ]},\n");
  if (algo == 2) fprintf(js, "  \"nlopt_result_global\": \"%s\",\n", fit_result_name(res_global));
  fprintf(js, "  \"sigma2\": ");
  fit_json_num(js, gn->ok ? gn->sigma2 : NAN);
  fprintf(js, ",\n  \"condition\": ");
  fit_json_num(js, gn->ok ? gn->cond : NAN);
  int any_poor = !gn->ok || gn->cond > COND_MAX;
  for (int j = 0; j < P->np; j++) any_poor = any_poor || gn->poor[j];
  fprintf(js, ",\n  \"poorly_identified\": %s\n}\n", any_poor ? "true" : "false");
}

int fit_write_outputs(const problem *P, const fit_opts *o, const fit_result *R, const fit_report_ctx *ctx) {
  const char *outdir = ctx->outdir;
  const double *simv = R->simv;
  /* exit 3: an output that cannot be created or written (README, "Executables"); the fit is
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
  fit_write_json(js, P, o, R, ctx);
  if (fclose(js) != 0 || wmr_write_whole(path, jtext, jlen) != 0) {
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
  if (fit_write_fitted(P, ctx->scenario, ctx->section, ctx->terrain_abs, R->x, ctx->nsets, ctx->sets, path) != 0)
    return fprintf(stderr, "wmr-fit: error writing '%s': %s; kept nothing of it (written whole or not at all); fit.json and "
                   "fit_channels.csv are complete\n", path, strerror(errno)), 3;
  return 0;
}

/* ------------------------------------------------------------------ scenario_fitted.toml */

/* Copies the scenario's text, replacing the lines that define SECTION.NAME of a fitted parameter
   (in [SECTION] or as a dotted key) and a relative terrain.file (made absolute, since the copy
   lives elsewhere); inserts the parameters not found right after the [SECTION] header, or
   appends the section. */
int fit_write_fitted(const problem *P, const char *scenario, const char *section, const char *terrain_abs,
                        const double *x, int nsets, char **sets, const char *path) {
  FILE *in = fopen(scenario, "r");
  if (!in) return -1;
  /* built in memory and written whole: a full disk leaves no half scenario behind */
  char *text = NULL;
  size_t tlen = 0;
  FILE *out = open_memstream(&text, &tlen);
  if (!out) {
    fclose(in);
    return -1;
  }
  int done[MAX_FIT] = {0}, header_seen = 0;
  char cur[256] = "";
  char *line = NULL;
  size_t cap = 0;
  ssize_t len;
  fprintf(out, "# %s with the parameters fitted by wmr-fit written in\n", scenario);
  for (int i = 0; i < nsets; i++) fprintf(out, "# (wmr-fit ran with --set %s, not written here)\n", sets[i]);
  while ((len = getline(&line, &cap, in)) > 0) {
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '[' && p[1] != '[') { /* a table header */
      const char *e = strchr(p, ']');
      char nm[256];
      int k = 0;
      for (const char *c = p + 1; e && c < e && k < 255; c++)
        if (*c != ' ' && *c != '\t') nm[k++] = *c;
      nm[k] = '\0';
      snprintf(cur, sizeof cur, "%s", nm);
      fputs(line, out);
      if (len > 0 && line[len - 1] != '\n') fputc('\n', out);
      if (strcmp(cur, section) == 0) header_seen = 1;
      continue;
    }
    /* key = value ? */
    char key[256];
    int k = 0;
    const char *c = p;
    while (*c && *c != '=' && *c != '#' && *c != '"' && *c != '\'' && *c != '\n' && k < 255) {
      if (*c != ' ' && *c != '\t') key[k++] = *c;
      c++;
    }
    key[k] = '\0';
    int replaced = 0;
    if (*c == '=' && k > 0) {
      char full[600];
      if (cur[0]) snprintf(full, sizeof full, "%s.%s", cur, key);
      else snprintf(full, sizeof full, "%s", key);
      for (int j = 0; j < P->np; j++) {
        char want[300];
        snprintf(want, sizeof want, "%s.%s", section, P->pname[j]);
        if (strcmp(full, want) == 0) {
          fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", key, x[j]);
          done[j] = replaced = 1;
        }
      }
      if (!replaced && terrain_abs && strcmp(full, "terrain.file") == 0) {
        fprintf(out, "%s = \"%s\"  # made absolute by wmr-fit\n", key, terrain_abs);
        replaced = 1;
      }
    }
    if (!replaced) {
      fputs(line, out);
      if (len > 0 && line[len - 1] != '\n') fputc('\n', out);
    }
  }
  free(line);
  /* the second pass below reuses line/cap: getline must see a fresh buffer, not the freed one */
  line = NULL;
  cap = 0;
  fclose(in);
  /* Parameters the file did not define: a dotted key at the end would land in the last table and
     a table may not be opened twice, so: append a [SECTION] table when there is none, else a
     second pass inserts them right after its header. */
  int missing = 0;
  for (int j = 0; j < P->np; j++) missing |= !done[j];
  if (missing && !header_seen) {
    fprintf(out, "\n[%s]  # added by wmr-fit\n", section);
    for (int j = 0; j < P->np; j++)
      if (!done[j]) fprintf(out, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
  }
  if (fclose(out) != 0) {
    free(text);
    return -1;
  }
  if (!missing || !header_seen) {
    int rc = wmr_write_whole(path, text, tlen);
    free(text);
    return rc;
  }
  /* insert after the [SECTION] header line of the copy */
  FILE *f = fmemopen(text, tlen, "r");
  char *text2 = NULL;
  size_t tlen2 = 0;
  FILE *mem = f ? open_memstream(&text2, &tlen2) : NULL;
  if (!mem) {
    if (f) fclose(f);
    free(text);
    return -1;
  }
  cur[0] = '\0';
  while ((len = getline(&line, &cap, f)) > 0) {
    fputs(line, mem);
    const char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '[' && p[1] != '[') {
      const char *e = strchr(p, ']');
      char nm[256];
      int k = 0;
      for (const char *c = p + 1; e && c < e && k < 255; c++)
        if (*c != ' ' && *c != '\t') nm[k++] = *c;
      nm[k] = '\0';
      if (strcmp(nm, section) == 0)
        for (int j = 0; j < P->np; j++)
          if (!done[j]) fprintf(mem, "%s = %.17g  # fitted by wmr-fit\n", P->pname[j], x[j]);
    }
  }
  free(line);
  fclose(f);
  free(text);
  if (fclose(mem) != 0) {
    free(text2);
    return -1;
  }
  int rc = wmr_write_whole(path, text2, tlen2);
  free(text2);
  return rc;
}
