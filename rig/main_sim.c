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

/* exit 3 after an output could not be created or written; the message is out already */
static int io_fail(double *cmds, wmr_setup *su, wmr_scn *scn) {
  free(cmds);
  wmr_plant_close(scn, su);
  return 3;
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

int main(int argc, char **argv) {
  const char *scenario = NULL, *outdir = NULL, *cmdfile = NULL;
  const char *sets[256];
  int nsets = 0, quiet = 0;
  int c, at;
  const char *v;
  while ((c = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    switch (c) {
    case WMR_CLI_ARG:
      if (v[0] == '-' || scenario) return unexpected(v);
      scenario = v;
      break;
    case 'h':
      usage();
      return 0;
    case O_OUT:
      outdir = v;
      break;
    case O_SET:
      if (nsets == 256) {
        fprintf(stderr, "wmr-sim: too many --set options (max 256)\n");
        return 2;
      }
      sets[nsets++] = v;
      break;
    case O_COMMANDS:
      cmdfile = v;
      break;
    case O_QUIET:
      quiet = 1;
      break;
    default: /* unknown, not spelled exactly, or without its value */
      return unexpected(argv[at]);
    }
  }
  if (!scenario) {
    usage();
    return 2;
  }
  if (outdir && !outdir[0]) {
    fprintf(stderr, "wmr-sim: option --out: empty directory name\n");
    return 2;
  }

  char err[1024] = "";
  static wmr_scn scn; /* ~50 kB: keep it off the stack */
  static wmr_setup su;
  long every = 1;
  const wmr_plant_opts po = {.scenario = scenario, .sets = sets, .nsets = nsets, .check_every = 1};
  if (wmr_plant_open(&scn, &su, &po, &every, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-sim: %s\n", err);
    return 2;
  }

  double *cmds = NULL; /* (steps x nu) replayed inputs, or NULL: the scenario's */
  if (cmdfile && su.model.nu == 0) {
    fprintf(stderr, "wmr-sim: --commands '%s': the scenario's model is the %s, which has no inputs to replay (commands.csv holds the robot's torques)\n",
            cmdfile, su.model_name);
    wmr_plant_close(&scn, &su);
    return 2;
  }
  if (cmdfile) {
    long long ncmd = 0;
    if (wmr_cmds_read(cmdfile, su.model.nu, &cmds, &ncmd, err, sizeof err) != 0) {
      fprintf(stderr, "wmr-sim: %s\n", err);
      wmr_plant_close(&scn, &su);
      return 2;
    }
    su.steps = ncmd;
  }

  char dir[4096], path[4200];
  if (outdir) {
    snprintf(dir, sizeof dir, "%s", outdir);
  } else {
    const char *base = strrchr(scenario, '/');
    base = base ? base + 1 : scenario;
    snprintf(dir, sizeof dir, "out/%.*s", (int)strcspn(base, "."), base);
  }
  /* exit 3 from here on: an output that cannot be created or written (docs/executables.md, "Full disk") */
  if (wmr_mkdir_p(dir) != 0) {
    fprintf(stderr, "wmr-sim: cannot create output directory '%s': %s\n", dir, strerror(errno));
    return io_fail(cmds, &su, &scn);
  }
  char jspath[4200];
  snprintf(jspath, sizeof jspath, "%s/summary.json", dir);
  /* the summary's space is taken before the run: a disk that fills during the run still gets it */
  if (wmr_reserve(jspath, SUMMARY_RESERVE) != 0) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", jspath, strerror(errno));
    return io_fail(cmds, &su, &scn);
  }
  snprintf(path, sizeof path, "%s/trajectory.csv", dir);
  static wmr_out csv;
  if (wmr_out_open(&csv, path, 1) != 0) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", path, strerror(errno));
    return io_fail(cmds, &su, &scn);
  }

  /* the scenario's own inputs are functions of time: they take the hold the scenario names
     (default linear); commands, like a controller's, are held over each step */
  su.model.input_hold = cmds ? WMR_HOLD_ZERO : su.input_hold;
  const wmr_model *m = &su.model;
  wmr_data d = su.data0;
  wmr_metrics mt;
  wmr_metrics_init(&mt, &d);
  wmr_status st = WMR_OK;
  int io = wmr_traj_header(&csv, m);
  /* inputs of the first step; each row carries the next step's */
  if (cmds) memcpy(d.u, cmds, sizeof(double) * (size_t)m->nu);
  else wmr_setup_inputs(&su, m, &d);
  if (io == 0) io = wmr_traj_row(&csv, m, &d);
  double t0 = now_s();
  for (long long i = 0; io == 0 && i < su.steps; i++) { /* a failed write ends the run: nothing more is kept */
    st = wmr_plant_step(m, &d, &mt);
    if (st != WMR_OK) break;
    if (!cmds) wmr_setup_inputs(&su, m, &d);
    else if (i + 1 < su.steps) memcpy(d.u, cmds + (i + 1) * m->nu, sizeof(double) * (size_t)m->nu);
    if (d.step % every == 0 || i + 1 == su.steps) io = wmr_traj_row(&csv, m, &d);
  }
  double wall = now_s() - t0;
  if (io == 0 && st != WMR_OK && d.step % every != 0) io = wmr_traj_row(&csv, m, &d); /* the last valid state */
  wmr_out_close(&csv);
  if (csv.err) wmr_out_report("wmr-sim", path, &csv, "t");

  char *jtext = NULL;
  size_t jlen = 0;
  FILE *js = open_memstream(&jtext, &jlen);
  if (!js) {
    fprintf(stderr, "wmr-sim: cannot write '%s': %s\n", jspath, strerror(errno));
    return io_fail(cmds, &su, &scn);
  }
  double sim_t = d.t;
  double rtf = wall > 0 ? sim_t / wall : 0.0;
  wmr_json j;
  wmr_json_begin(&j, js);
  wmr_json_str(&j, "model", su.model_name);
  wmr_setup_smoothing_json(&su, &j);
  wmr_json_str(&j, "status", wmr_status_name(st));
  if (csv.err) {
    char why[300];
    snprintf(why, sizeof why, "writing trajectory.csv: %s", strerror(csv.err));
    wmr_json_str(&j, "io_error", why);
  }
  wmr_json_int(&j, "steps", d.step);
  wmr_json_int(&j, "trajectory_rows", wmr_out_data_rows(&csv));
  wmr_json_num(&j, "dt", "%.17g", m->dt);
  if (m->nu > 0) wmr_json_str(&j, "input_hold", m->input_hold == WMR_HOLD_LINEAR ? "linear" : "zero");
  wmr_json_num(&j, "duration", "%.17g", sim_t);
  wmr_json_num(&j, "max_slip_speed", "%.6e", mt.max_slip);
  wmr_json_num(&j, "max_holonomic_residual", "%.6e", mt.max_hres);
  wmr_json_num(&j, "max_nonholonomic_residual", "%.6e", mt.max_vres);
  wmr_json_num(&j, "energy_start", "%.17g", mt.e0);
  wmr_json_num(&j, "energy_end", "%.17g", d.energy);
  wmr_json_num(&j, "work", "%.17g", d.work);
  wmr_json_num(&j, "max_energy_balance_error", "%.6e", mt.max_bal);
  wmr_json_num(&j, "max_kinetic_energy", "%.17g", mt.max_ke);
  wmr_json_num(&j, "max_energy_balance_error_per_max_ke", "%.6e", mt.max_ke > 0 ? mt.max_bal / mt.max_ke : 0.0);
  wmr_json_num(&j, "wall_time_s", "%.6f", wall);
  wmr_json_num(&j, "realtime_factor", "%.3f", rtf);
  wmr_json_object(&j, "final_state", 1);
  char name[80];
  for (int i = 0; i < m->nq; i++) wmr_json_num(&j, wmr_coord_name(m, i), "%.17g", d.q[i]);
  for (int i = 0; i < m->nq; i++) {
    snprintf(name, sizeof name, "%s_dot", wmr_coord_name(m, i));
    wmr_json_num(&j, name, "%.17g", d.qd[i]);
  }
  const int jdoc = wmr_json_finish(&j);
  int jrc = fclose(js) != 0 ? -1 : 0;
  if (jrc == 0 && jdoc != 0) errno = EINVAL, jrc = -1; /* not a document (a bug here): kept out of the file */
  if (jrc == 0) jrc = wmr_write_reserved(jspath, jtext, jlen);
  const int jerr = errno;
  free(jtext);
  if (jrc != 0) {
    fprintf(stderr, "wmr-sim: error writing '%s': %s; it holds a placeholder, not the summary\n", jspath, strerror(jerr));
    return io_fail(cmds, &su, &scn);
  }
  if (csv.err) {
    fprintf(stderr, "wmr-sim: stopped at t = %.6f s (step %lld) at the failed write; %s has the summary\n", d.t, d.step, jspath);
    return io_fail(cmds, &su, &scn);
  }
  if (!quiet) {
    printf("wmr-sim: %s, %s: %lld steps of %g s (t = %.3f s), status %s\n", scenario, su.model_name, d.step, m->dt,
           sim_t, wmr_status_name(st));
    printf("  max slip speed %.3e m/s, max |Psi qd| %.3e, max holonomic residual %.3e\n", mt.max_slip, mt.max_vres, mt.max_hres);
    printf("  energy %.9f -> %.9f J (relative change %.3e), max energy-balance error %.3e J\n", mt.e0, d.energy,
           fabs(d.energy - mt.e0) / (fabs(mt.e0) > 0 ? fabs(mt.e0) : 1.0), mt.max_bal);
    printf("  largest kinetic energy %.6e J; the balance error is %.3e of it\n", mt.max_ke,
           mt.max_ke > 0 ? mt.max_bal / mt.max_ke : 0.0);
    wmr_setup_smoothing_text(&su, stdout);
    printf("  wall %.3f s, %.0fx real time; output in %s/\n", wall, rtf, dir);
  }
  if (st != WMR_OK) fprintf(stderr, "wmr-sim: plant stopped at t = %.6f s: %s (files keep the last valid state)\n", d.t, wmr_status_name(st));
  free(cmds);
  wmr_plant_close(&scn, &su);
  return st == WMR_OK ? 0 : 1;
}
