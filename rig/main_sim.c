/* wmr-sim: the offline runner. Runs a scenario as fast as possible and writes
 *   DIR/trajectory.csv  (t, coordinates, rates, observables; one row every output.every steps)
 *   DIR/summary.json    (status, constraint and energy figures, timing)
 * Exit status: 0 ok, 1 the plant stopped with an error (files kept up to the last valid state),
 * 2 bad command line or scenario (nothing written), 3 an output could not be written (the run
 * stops at the first failed write; the trajectory keeps whole rows, the summary says how many).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"
#include "json.h"
#include "plant.h"
#include "trajlog.h"
#include "wmr.h"

#define SUMMARY_RESERVE 16384 /* bytes: the robot's summary is ~2.5 kB */

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-sim SCENARIO [--out DIR] [--set KEY=VALUE]... [--commands FILE] [--quiet]\n"
          "  Runs SCENARIO (TOML, see docs/scenario.md) and writes DIR/trajectory.csv and DIR/summary.json\n"
          "  (default DIR: out/<scenario name>). --set overrides a scenario key by its dotted name,\n"
          "  e.g. --set solver.dt=0.0005. --commands replays a rig's commands.csv (the torques it held over\n"
          "  each step) instead of the scenario's inputs, for as many steps as the file has rows.\n"
          "  More in docs/executables.md.\n");
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int unexpected(const char *a) {
  fprintf(stderr, "wmr-sim: unexpected argument '%s'\n", a);
  usage();
  return 2;
}

enum { O_OUT = 256, O_SET, O_COMMANDS, O_QUIET };
static const struct option kOptions[] = {
    {"help", no_argument, NULL, 'h'},
    {"out", required_argument, NULL, O_OUT},
    {"set", required_argument, NULL, O_SET},
    {"commands", required_argument, NULL, O_COMMANDS},
    {"quiet", no_argument, NULL, O_QUIET},
    {NULL, 0, NULL, 0},
};

/* One run: the options, the plant, the replayed commands, the outputs and the result. */
typedef struct {
  const char *scenario, *outdir, *cmdfile;
  const char *sets[256];
  int nsets, quiet;
  wmr_scn scn;
  wmr_setup su;
  long every;
  double *cmds;          /* (steps x nu) replayed inputs, or NULL: the scenario's */
  char dir[4096], path[4200], jspath[4200];
  wmr_out csv;
  wmr_data d;
  wmr_metrics mt;
  wmr_status st;
  double wall;
} sim;

/* Returns -1 to go on, or the exit status (0 after --help, 2 for bad input). */
static int parse_options(int argc, char **argv, sim *S) {
  int c, at;
  const char *v;
  while ((c = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    switch (c) {
    case WMR_CLI_ARG:
      if (v[0] == '-' || S->scenario) return unexpected(v);
      S->scenario = v;
      break;
    case 'h':
      usage();
      return 0;
    case O_OUT:
      S->outdir = v;
      break;
    case O_SET:
      if (S->nsets == 256) {
        fprintf(stderr, "wmr-sim: too many --set options (max 256)\n");
        return 2;
      }
      S->sets[S->nsets++] = v;
      break;
    case O_COMMANDS:
      S->cmdfile = v;
      break;
    case O_QUIET:
      S->quiet = 1;
      break;
    default: /* unknown, not spelled exactly, or without its value */
      return unexpected(argv[at]);
    }
  }
  if (!S->scenario) {
    usage();
    return 2;
  }
  if (S->outdir && !S->outdir[0]) {
    fprintf(stderr, "wmr-sim: option --out: empty directory name\n");
    return 2;
  }
  return -1;
}

/* The plant and the commands to replay. 0, or the exit status (2) with the message out. */
static int open_plant(sim *S) {
  char err[1024] = "";
  const wmr_plant_opts po = {.scenario = S->scenario, .sets = S->sets, .nsets = S->nsets, .check_every = 1};
  if (wmr_plant_open(&S->scn, &S->su, &po, &S->every, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-sim: %s\n", err);
    return 2;
  }
  if (S->cmdfile && S->su.model.nu == 0) {
    fprintf(stderr, "wmr-sim: --commands '%s': the scenario's model is the %s, which has no inputs to replay (commands.csv holds the robot's torques)\n",
            S->cmdfile, S->su.model_name);
    wmr_plant_close(&S->scn, &S->su);
    return 2;
  }
  if (S->cmdfile) {
    long long ncmd = 0;
    if (wmr_cmds_read(S->cmdfile, S->su.model.nu, &S->cmds, &ncmd, err, sizeof err) != 0) {
      fprintf(stderr, "wmr-sim: %s\n", err);
      wmr_plant_close(&S->scn, &S->su);
      return 2;
    }
    S->su.steps = ncmd;
  }
  return 0;
}

/* The output directory, the summary's reserved space and trajectory.csv. 0, or -1 with the
   message out (exit 3: an output that cannot be created or written, docs/executables.md). */
static int open_outputs(sim *S) {
  if (S->outdir) {
    snprintf(S->dir, sizeof S->dir, "%s", S->outdir);
  } else {
    const char *base = strrchr(S->scenario, '/');
    base = base ? base + 1 : S->scenario;
    snprintf(S->dir, sizeof S->dir, "out/%.*s", (int)strcspn(base, "."), base);
  }
  if (wmr_mkdir_p(S->dir) != 0) {
    fprintf(stderr, "wmr-sim: cannot create output directory '%s': %s\n", S->dir, strerror(errno));
    return -1;
  }
  snprintf(S->jspath, sizeof S->jspath, "%s/summary.json", S->dir);
  /* the summary's space is taken before the run: a disk that fills during the run still gets it */
  if (wmr_reserve(S->jspath, SUMMARY_RESERVE) != 0) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", S->jspath, strerror(errno));
    return -1;
  }
  snprintf(S->path, sizeof S->path, "%s/trajectory.csv", S->dir);
  if (wmr_out_open(&S->csv, S->path, 1) != 0) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", S->path, strerror(errno));
    return -1;
  }
  return 0;
}

/* The steps, a row every output.every steps and at the last; trajectory.csv closed. */
static void run(sim *S) {
  /* the scenario's own inputs are functions of time: they take the hold the scenario names
     (default linear); commands, like a controller's, are held over each step */
  S->su.model.input_hold = S->cmds ? WMR_HOLD_ZERO : S->su.input_hold;
  const wmr_model *m = &S->su.model;
  wmr_data *d = &S->d;
  *d = S->su.data0;
  wmr_metrics_init(&S->mt, d);
  S->st = WMR_OK;
  int io = wmr_traj_header(&S->csv, m);
  /* inputs of the first step; each row carries the next step's */
  if (S->cmds) memcpy(d->u, S->cmds, sizeof(double) * (size_t)m->nu);
  else wmr_setup_inputs(&S->su, m, d);
  if (io == 0) io = wmr_traj_row(&S->csv, m, d);
  double t0 = now_s();
  for (long long i = 0; io == 0 && i < S->su.steps; i++) { /* a failed write ends the run: nothing more is kept */
    S->st = wmr_plant_step(m, d, &S->mt);
    if (S->st != WMR_OK) break;
    if (!S->cmds) wmr_setup_inputs(&S->su, m, d);
    else if (i + 1 < S->su.steps) memcpy(d->u, S->cmds + (i + 1) * m->nu, sizeof(double) * (size_t)m->nu);
    if (d->step % S->every == 0 || i + 1 == S->su.steps) io = wmr_traj_row(&S->csv, m, d);
  }
  S->wall = now_s() - t0;
  if (io == 0 && S->st != WMR_OK && d->step % S->every != 0) io = wmr_traj_row(&S->csv, m, d); /* the last valid state */
  wmr_out_close(&S->csv);
  if (S->csv.err) wmr_out_report("wmr-sim", S->path, &S->csv, "t");
}

static void summary_fields(const sim *S, wmr_json *j) {
  const wmr_model *m = &S->su.model;
  const wmr_data *d = &S->d;
  const wmr_metrics *mt = &S->mt;
  wmr_json_str(j, "model", S->su.model_name);
  wmr_setup_smoothing_json(&S->su, j);
  wmr_json_str(j, "status", wmr_status_name(S->st));
  if (S->csv.err) {
    char why[300];
    snprintf(why, sizeof why, "writing trajectory.csv: %s", strerror(S->csv.err));
    wmr_json_str(j, "io_error", why);
  }
  wmr_json_int(j, "steps", d->step);
  wmr_json_int(j, "trajectory_rows", wmr_out_data_rows(&S->csv));
  wmr_json_num(j, "dt", "%.17g", m->dt);
  if (m->nu > 0) wmr_json_str(j, "input_hold", m->input_hold == WMR_HOLD_LINEAR ? "linear" : "zero");
  wmr_json_num(j, "duration", "%.17g", d->t);
  wmr_json_num(j, "max_slip_speed", "%.6e", mt->max_slip);
  wmr_json_num(j, "max_holonomic_residual", "%.6e", mt->max_hres);
  wmr_json_num(j, "max_nonholonomic_residual", "%.6e", mt->max_vres);
  wmr_json_num(j, "energy_start", "%.17g", mt->e0);
  wmr_json_num(j, "energy_end", "%.17g", d->energy);
  wmr_json_num(j, "work", "%.17g", d->work);
  wmr_json_num(j, "max_energy_balance_error", "%.6e", mt->max_bal);
  wmr_json_num(j, "max_kinetic_energy", "%.17g", mt->max_ke);
  wmr_json_num(j, "max_energy_balance_error_per_max_ke", "%.6e", mt->max_ke > 0 ? mt->max_bal / mt->max_ke : 0.0);
  wmr_json_num(j, "wall_time_s", "%.6f", S->wall);
  wmr_json_num(j, "realtime_factor", "%.3f", S->wall > 0 ? d->t / S->wall : 0.0);
  wmr_json_object(j, "final_state", 1);
  char name[80];
  for (int i = 0; i < m->nq; i++) wmr_json_num(j, wmr_coord_name(m, i), "%.17g", d->q[i]);
  for (int i = 0; i < m->nq; i++) {
    snprintf(name, sizeof name, "%s_dot", wmr_coord_name(m, i));
    wmr_json_num(j, name, "%.17g", d->qd[i]);
  }
}

/* summary.json over its reserved space. 0, or -1 with the message out. */
static int write_summary(const sim *S) {
  char *jtext = NULL;
  size_t jlen = 0;
  FILE *js = open_memstream(&jtext, &jlen);
  if (!js) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", S->jspath, strerror(errno));
    return -1;
  }
  wmr_json j;
  wmr_json_begin(&j, js);
  summary_fields(S, &j);
  const int jdoc = wmr_json_finish(&j);
  int jrc = fclose(js) != 0 ? -1 : 0;
  if (jrc == 0 && jdoc != 0) errno = EINVAL, jrc = -1; /* not a document (a bug here): kept out of the file */
  if (jrc == 0) jrc = wmr_write_reserved(S->jspath, jtext, jlen);
  const int jerr = errno;
  free(jtext);
  if (jrc != 0) {
    fprintf(stderr, "wmr-sim: error writing '%s': %s; it holds a placeholder, not the summary\n", S->jspath, strerror(jerr));
    return -1;
  }
  return 0;
}

static void report(const sim *S) {
  const wmr_model *m = &S->su.model;
  const wmr_data *d = &S->d;
  const wmr_metrics *mt = &S->mt;
  printf("wmr-sim: %s, %s: %lld steps of %g s (t = %.3f s), status %s\n", S->scenario, S->su.model_name, d->step, m->dt,
         d->t, wmr_status_name(S->st));
  printf("  max slip speed %.3e m/s, max |Psi qd| %.3e, max holonomic residual %.3e\n", mt->max_slip, mt->max_vres, mt->max_hres);
  printf("  energy %.9f -> %.9f J (relative change %.3e), max energy-balance error %.3e J\n", mt->e0, d->energy,
         fabs(d->energy - mt->e0) / (fabs(mt->e0) > 0 ? fabs(mt->e0) : 1.0), mt->max_bal);
  printf("  largest kinetic energy %.6e J; the balance error is %.3e of it\n", mt->max_ke,
         mt->max_ke > 0 ? mt->max_bal / mt->max_ke : 0.0);
  wmr_setup_smoothing_text(&S->su, stdout);
  printf("  wall %.3f s, %.0fx real time; output in %s/\n", S->wall, S->wall > 0 ? d->t / S->wall : 0.0, S->dir);
}

/* parse, open, run, report */
int main(int argc, char **argv) {
  static sim S; /* the scenario is ~50 kB: off the stack */
  S.every = 1;
  int rc = parse_options(argc, argv, &S);
  if (rc >= 0) return rc;
  if ((rc = open_plant(&S)) != 0) return rc;
  rc = open_outputs(&S) != 0 ? 3 : 0;
  if (rc == 0) {
    run(&S);
    if (write_summary(&S) != 0) rc = 3;
    else if (S.csv.err) {
      fprintf(stderr, "wmr-sim: stopped at t = %.6f s (step %lld) at the failed write; %s has the summary\n", S.d.t, S.d.step, S.jspath);
      rc = 3;
    }
  }
  if (rc == 0) {
    if (!S.quiet) report(&S);
    if (S.st != WMR_OK) fprintf(stderr, "wmr-sim: plant stopped at t = %.6f s: %s (files keep the last valid state)\n", S.d.t, wmr_status_name(S.st));
    rc = S.st == WMR_OK ? 0 : 1;
  }
  free(S.cmds);
  wmr_plant_close(&S.scn, &S.su);
  return rc;
}
