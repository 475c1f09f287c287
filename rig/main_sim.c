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

#include "scenario.h"
#include "setup.h"
#include "trajlog.h"
#include "wmr.h"

#define SUMMARY_RESERVE 16384 /* bytes: the robot's summary is ~2.5 kB */

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-sim SCENARIO [--out DIR] [--set KEY=VALUE]... [--commands FILE] [--quiet]\n"
          "  Runs SCENARIO (TOML, see README) and writes DIR/trajectory.csv and DIR/summary.json\n"
          "  (default DIR: out/<scenario name>). --set overrides a scenario key by its dotted name,\n"
          "  e.g. --set solver.dt=0.0005. --commands replays a rig's commands.csv (the torques it held over\n"
          "  each step) instead of the scenario's inputs, for as many steps as the file has rows.\n");
}

/* exit 3 after an output could not be created or written; the message is out already */
static int io_fail(double *cmds, wmr_setup *su, wmr_scn *scn) {
  free(cmds);
  wmr_setup_free(su);
  wmr_scn_free(scn);
  return 3;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
  const char *scenario = NULL, *outdir = NULL, *cmdfile = NULL;
  const char *sets[256];
  int nsets = 0, quiet = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      outdir = argv[++i];
    } else if (strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
      if (nsets == 256) {
        fprintf(stderr, "wmr-sim: too many --set options (max 256)\n");
        return 2;
      }
      sets[nsets++] = argv[++i];
    } else if (strcmp(argv[i], "--commands") == 0 && i + 1 < argc) {
      cmdfile = argv[++i];
    } else if (strcmp(argv[i], "--quiet") == 0) {
      quiet = 1;
    } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      usage();
      return 0;
    } else if (argv[i][0] == '-' || scenario) {
      fprintf(stderr, "wmr-sim: unexpected argument '%s'\n", argv[i]);
      usage();
      return 2;
    } else {
      scenario = argv[i];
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
  if (wmr_scn_load(&scn, scenario, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-sim: %s\n", err);
    return 2;
  }
  for (int i = 0; i < nsets; i++) {
    if (wmr_scn_set(&scn, sets[i], err, sizeof err) != 0) {
      fprintf(stderr, "wmr-sim: %s\n", err);
      wmr_scn_free(&scn);
      return 2;
    }
  }
  long every = 1;
  int rc = wmr_setup_from_scenario(&scn, &su, err, sizeof err);
  if (rc == 0 && wmr_scn_int(&scn, "output.every", &every, 0, err, sizeof err) < 0) rc = -1;
  if (rc == 0 && every < 1) {
    wmr_scn_errorf(&scn, "output.every", err, sizeof err, "must be >= 1");
    rc = -1;
  }
  if (rc == 0 && wmr_scn_check_unused(&scn, err, sizeof err) != 0) rc = -1;
  if (rc != 0) {
    fprintf(stderr, "wmr-sim: %s\n", err);
    wmr_setup_free(&su);
    wmr_scn_free(&scn);
    return 2;
  }

  double *cmds = NULL; /* (steps x nu) replayed inputs, or NULL: the scenario's */
  if (cmdfile && su.model.nu == 0) {
    fprintf(stderr, "wmr-sim: --commands '%s': the scenario's model is the %s, which has no inputs to replay (commands.csv holds the robot's torques)\n",
            cmdfile, su.model_name);
    wmr_setup_free(&su);
    wmr_scn_free(&scn);
    return 2;
  }
  if (cmdfile) {
    long long ncmd = 0;
    if (wmr_cmds_read(cmdfile, su.model.nu, &cmds, &ncmd, err, sizeof err) != 0) {
      fprintf(stderr, "wmr-sim: %s\n", err);
      wmr_setup_free(&su);
      wmr_scn_free(&scn);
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

  const wmr_model *m = &su.model;
  wmr_data d = su.data0;
  const double e0 = d.energy;
  double max_slip = d.slip_speed, max_hres = d.residual_holonomic, max_vres = d.residual_velocity, max_bal = 0.0;
  wmr_status st = WMR_OK;
  int io = wmr_traj_header(&csv, m);
  /* inputs of the first step; each row carries the next step's */
  if (cmds) memcpy(d.u, cmds, sizeof(double) * (size_t)m->nu);
  else wmr_setup_inputs(&su, d.t, &d);
  if (io == 0) io = wmr_traj_row(&csv, m, &d);
  double t0 = now_s();
  for (long long i = 0; io == 0 && i < su.steps; i++) { /* a failed write ends the run: nothing more is kept */
    st = wmr_step(m, &d); /* with d.u sampled at the step's start, held over it */
    if (st != WMR_OK) break;
    if (!cmds) wmr_setup_inputs(&su, d.t, &d);
    else if (i + 1 < su.steps) memcpy(d.u, cmds + (i + 1) * m->nu, sizeof(double) * (size_t)m->nu);
    if (d.slip_speed > max_slip) max_slip = d.slip_speed;
    if (d.residual_holonomic > max_hres) max_hres = d.residual_holonomic;
    if (d.residual_velocity > max_vres) max_vres = d.residual_velocity;
    double bal = fabs(d.energy - e0 - d.work);
    if (bal > max_bal) max_bal = bal;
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
  fprintf(js, "{\n");
  fprintf(js, "  \"model\": \"%s\",\n", su.model_name);
  fprintf(js, "  \"status\": \"%s\",\n", wmr_status_name(st));
  if (csv.err) fprintf(js, "  \"io_error\": \"writing trajectory.csv: %s\",\n", strerror(csv.err));
  fprintf(js, "  \"steps\": %lld,\n", d.step);
  fprintf(js, "  \"trajectory_rows\": %lld,\n", wmr_out_data_rows(&csv));
  fprintf(js, "  \"dt\": %.17g,\n", m->dt);
  fprintf(js, "  \"duration\": %.17g,\n", sim_t);
  fprintf(js, "  \"max_slip_speed\": %.6e,\n", max_slip);
  fprintf(js, "  \"max_holonomic_residual\": %.6e,\n", max_hres);
  fprintf(js, "  \"max_nonholonomic_residual\": %.6e,\n", max_vres);
  fprintf(js, "  \"energy_start\": %.17g,\n", e0);
  fprintf(js, "  \"energy_end\": %.17g,\n", d.energy);
  fprintf(js, "  \"work\": %.17g,\n", d.work);
  fprintf(js, "  \"max_energy_balance_error\": %.6e,\n", max_bal);
  fprintf(js, "  \"wall_time_s\": %.6f,\n", wall);
  fprintf(js, "  \"realtime_factor\": %.3f,\n", rtf);
  fprintf(js, "  \"final_state\": {");
  for (int i = 0; i < m->nq; i++) fprintf(js, "%s\"%s\": %.17g", i ? ", " : "", wmr_coord_name(m, i), d.q[i]);
  for (int i = 0; i < m->nq; i++) fprintf(js, ", \"%s_dot\": %.17g", wmr_coord_name(m, i), d.qd[i]);
  fprintf(js, "}\n}\n");
  fclose(js);
  const int jrc = wmr_write_reserved(jspath, jtext, jlen), jerr = errno;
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
    printf("  max slip speed %.3e m/s, max |Psi qd| %.3e, max holonomic residual %.3e\n", max_slip, max_vres, max_hres);
    printf("  energy %.9f -> %.9f J (relative change %.3e), max energy-balance error %.3e J\n", e0, d.energy,
           fabs(d.energy - e0) / (fabs(e0) > 0 ? fabs(e0) : 1.0), max_bal);
    printf("  wall %.3f s, %.0fx real time; output in %s/\n", wall, rtf, dir);
  }
  if (st != WMR_OK) fprintf(stderr, "wmr-sim: plant stopped at t = %.6f s: %s (files keep the last valid state)\n", d.t, wmr_status_name(st));
  free(cmds);
  wmr_setup_free(&su);
  wmr_scn_free(&scn);
  return st == WMR_OK ? 0 : 1;
}
