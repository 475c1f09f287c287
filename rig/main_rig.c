/* wmr-rig: the plant as a real-time process for hardware-in-the-loop tests. The firmware under test
 * sends torque commands over LCM (wmr.command_t) or SocketCAN (ODrive CAN Simple, rig/wmr.dbc);
 * the rig steps the plant at a fixed rate and publishes its state (wmr.state_t) and its own health
 * (wmr.rig_status_t). Clocks: realtime (absolute-deadline sleeps) or lockstep (one period per LCM
 * command or per CAN SYNC frame, so closed-loop runs are bit-reproducible on a loaded machine).
 *
 * Every torque passes the command gate (rig/loop/gate.h): non-finite or out-of-range commands are
 * rejected and counted, the watchdog zeroes the torques when the controller goes silent.
 * A plant error is published and the rig keeps answering with the last valid state.
 * Exit status: 0 ok (including SIGINT/SIGTERM), 1 the plant stopped with an error, 2 bad input,
 * 3 an output could not be created or written (the run ends at the first failed log write).
 * With --out DIR: trajectory.csv (every step, wmr-sim's format), commands.csv (the torques held
 * over each step: wmr-sim --commands replays it), can.log (candump -L format), summary.json; all
 * flushed at exit, whatever ends the run, in whole rows.
 *
 * This file: the options, the outputs, the ports, the start and the exit status. The rig itself
 * is rig_loop.c (state, cycle, loops, summary) and its ports (rig_port.h): rig_lcm.c (commands
 * in, state and status out) and rig_can.c (the emulated ODrive bus). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <lcm/lcm.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "rig_can.h"
#include "rig_lcm.h"
#include "rig_loop.h"

#define SUMMARY_RESERVE 16384 /* bytes: the summary is ~1 kB */

static volatile sig_atomic_t running = 1;
static void on_signal(int sig) {
  (void)sig;
  running = 0;
}

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-rig SCENARIO [options]\n"
          "  Runs the plant of SCENARIO (a robot scenario, see docs/scenario.md) as a real-time process.\n"
          "  --lcm URL          LCM provider (default: LCM's default, $LCM_DEFAULT_URL or udpm)\n"
          "  --prefix P         channel prefix (default WMR_): PCOMMAND in, PSTATE and PSTATUS out\n"
          "  --can IFACE        torque commands over SocketCAN (ODrive CAN Simple) on IFACE; off by default\n"
          "  --nodes A,B,C      CAN node ids of theta_1, theta_2, phi_3 (default 0,1,2)\n"
          "  --odrive-protocol 0.5|0.6  ODrive firmware the CAN frames follow (default 0.6)\n"
          "  --odrive-config FILE  the axes' configuration, an odrivetool backup-config JSON (axisK = axis K;\n"
          "                     default: the firmware's defaults; rig/odrive/plant_tuned.json suits this plant)\n"
          "  --axis-dir A,B,C   direction of each axis, +1 or -1 (default -1,-1,1: positive velocity on\n"
          "                     both drive axes drives forward)\n"
          "  --calibration S    how long an emulated calibration state lasts (default 1 s)\n"
          "  --torque-constant KT  N m/A: Get_Iq reports torque / KT, Set_Limits' current limit x KT (default 0.5)\n"
          "  --bus-voltage V    Get_Bus_Voltage_Current (default 24)\n"
          "  --clock realtime|lockstep   (default realtime)\n"
          "  --rate HZ          plant step rate, dt = 1/HZ (default 1000)\n"
          "  --state-rate HZ    LCM state publishing in realtime mode (default 100; lockstep: every step)\n"
          "  --encoder-rate HZ  CAN Get_Encoder_Estimates on every axis (default: encoder_msg_rate_ms, 10 ms; at most --rate)\n"
          "  --heartbeat-rate HZ  CAN Heartbeat on every axis (default: heartbeat_msg_rate_ms, 100 ms; at most --rate)\n"
          "  --duration S       plant time to run (default the scenario's solver.duration; 0: until SIGINT)\n"
          "  --watchdog MS      zero torque after MS without a valid command (default 100); over CAN, when\n"
          "                     given, every axis' watchdog_timeout with enable_watchdog (0: off; default: the config's)\n"
          "  --torque-limit NM  commands with |tau| above this are rejected (default 5)\n"
          "  --set KEY=VALUE    override a scenario key\n"
          "  --out DIR          write trajectory.csv, commands.csv, can.log, summary.json\n"
          "  --summary FILE     write the summary (counters, lateness) to FILE instead of DIR/summary.json;\n"
          "                     without --out the only file (long runs: make soak)\n"
          "  --lcm-log FILE     the rig's own LCM event log: every command received, every state and status\n"
          "                     published (lossless; lcm-logger's format)\n"
          "  --no-rt            do not try SCHED_FIFO and mlockall\n"
          "  --quiet            no start/exit summary on stdout\n"
          "  More in docs/rig.md and docs/executables.md.\n");
}

static int parse_double(const char *opt, const char *s, double lo, double hi, double *out) {
  char *e;
  errno = 0;
  double v = strtod(s, &e);
  if (e == s || *e || errno || !isfinite(v) || v < lo || v > hi) {
    fprintf(stderr, "wmr-rig: option %s: '%s' is not a number in [%g, %g]\n", opt, s, lo, hi);
    return -1;
  }
  *out = v;
  return 0;
}

enum {
  O_LCM = 256, O_PREFIX, O_CAN, O_NODES, O_PROTOCOL, O_AXIS_DIR, O_CALIBRATION, O_TORQUE_CONSTANT,
  O_BUS_VOLTAGE, O_CLOCK, O_RATE, O_STATE_RATE, O_ENCODER_RATE, O_HEARTBEAT_RATE, O_DURATION,
  O_WATCHDOG, O_TORQUE_LIMIT, O_SET, O_OUT, O_NO_RT, O_QUIET, O_ODRIVE_CONFIG, O_LCM_LOG, O_SUMMARY
};
static const struct option kOptions[] = {
    {"help", no_argument, NULL, 'h'},
    {"lcm", required_argument, NULL, O_LCM},
    {"prefix", required_argument, NULL, O_PREFIX},
    {"can", required_argument, NULL, O_CAN},
    {"nodes", required_argument, NULL, O_NODES},
    {"odrive-protocol", required_argument, NULL, O_PROTOCOL},
    {"odrive-config", required_argument, NULL, O_ODRIVE_CONFIG},
    {"lcm-log", required_argument, NULL, O_LCM_LOG},
    {"axis-dir", required_argument, NULL, O_AXIS_DIR},
    {"calibration", required_argument, NULL, O_CALIBRATION},
    {"torque-constant", required_argument, NULL, O_TORQUE_CONSTANT},
    {"bus-voltage", required_argument, NULL, O_BUS_VOLTAGE},
    {"clock", required_argument, NULL, O_CLOCK},
    {"rate", required_argument, NULL, O_RATE},
    {"state-rate", required_argument, NULL, O_STATE_RATE},
    {"encoder-rate", required_argument, NULL, O_ENCODER_RATE},
    {"heartbeat-rate", required_argument, NULL, O_HEARTBEAT_RATE},
    {"duration", required_argument, NULL, O_DURATION},
    {"watchdog", required_argument, NULL, O_WATCHDOG},
    {"torque-limit", required_argument, NULL, O_TORQUE_LIMIT},
    {"set", required_argument, NULL, O_SET},
    {"out", required_argument, NULL, O_OUT},
    {"summary", required_argument, NULL, O_SUMMARY},
    {"no-rt", no_argument, NULL, O_NO_RT},
    {"quiet", no_argument, NULL, O_QUIET},
    {NULL, 0, NULL, 0},
};

static int unexpected(const char *tok, int last) {
  fprintf(stderr, "wmr-rig: unexpected argument '%s'%s\n", tok, tok[0] == '-' && last ? " (missing value?)" : "");
  usage();
  return 2;
}

/* wmr-rig's parts: the loop and its two transports */
typedef struct {
  wmr_rig r;
  wmr_rig_lcm lcm;
  wmr_rig_can can;
  const char *lcm_url; /* --lcm URL, or NULL: LCM's default */
  const char *sets[256];
  int nsets;
  lcm_t *lcm_inst;     /* owned */
  char path[4200], tpath[4200], cpath[4200], lpath[4200]; /* summary.json (or ""), the logs */
} rig_parts;

/* The options of the CAN bus (--can, --nodes, ... into c; --nodes and --axis-dir as given, parsed
   after the loop). 1 handled, 0 not a CAN option, 2 bad input (message out). */
static int can_option(int c, const char *a, const char *v, wmr_rig_can *cn, const char **nodes_s, const char **dir_s) {
  switch (c) {
  case O_CAN:
    cn->iface = v;
    return 1;
  case O_NODES:
    *nodes_s = v;
    return 1;
  case O_AXIS_DIR:
    *dir_s = v;
    return 1;
  case O_PROTOCOL:
    if (strcmp(v, "0.5") == 0) cn->ocfg.protocol = WMR_ODRV_PROTO_05;
    else if (strcmp(v, "0.6") == 0) cn->ocfg.protocol = WMR_ODRV_PROTO_06;
    else {
      fprintf(stderr, "wmr-rig: option --odrive-protocol: '%s' is not 0.5 or 0.6\n", v);
      return 2;
    }
    return 1;
  case O_ODRIVE_CONFIG:
    cn->odrive_config = v;
    return 1;
  case O_CALIBRATION:
    return parse_double(a, v, 0, 3600, &cn->ocfg.calib_s) ? 2 : 1;
  case O_TORQUE_CONSTANT:
    return parse_double(a, v, 1e-6, 1e3, &cn->ocfg.torque_constant) ? 2 : 1;
  case O_BUS_VOLTAGE:
    return parse_double(a, v, 0.1, 1e4, &cn->ocfg.bus_voltage) ? 2 : 1;
  case O_ENCODER_RATE:
    return parse_double(a, v, 0.01, 100000, &cn->encoder_rate) ? 2 : 1;
  case O_HEARTBEAT_RATE:
    return parse_double(a, v, 0.01, 100000, &cn->heartbeat_rate) ? 2 : 1;
  }
  return 0;
}

/* The loop's and LCM's options. 1 handled, 0 not one of them, 2 bad input (message out). */
static int rig_option(int c, const char *a, const char *v, rig_parts *P) {
  wmr_rig *r = &P->r;
  wmr_rig_lcm *l = &P->lcm;
  switch (c) {
  case O_LCM:
    P->lcm_url = v;
    return 1;
  case O_PREFIX:
    if (strlen(v) >= sizeof l->prefix - 1 || strspn(v, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./") != strlen(v)) {
      fprintf(stderr, "wmr-rig: option --prefix: '%s' must be at most 62 characters of [A-Za-z0-9_-./]\n", v);
      return 2;
    }
    snprintf(l->prefix, sizeof l->prefix, "%s", v);
    return 1;
  case O_LCM_LOG:
    l->lcm_log_path = v;
    return 1;
  case O_CLOCK:
    if (strcmp(v, "realtime") == 0) r->lockstep = 0;
    else if (strcmp(v, "lockstep") == 0) r->lockstep = 1;
    else {
      fprintf(stderr, "wmr-rig: option --clock: '%s' is not realtime or lockstep\n", v);
      return 2;
    }
    return 1;
  case O_RATE:
    return parse_double(a, v, 1, 100000, &r->rate) ? 2 : 1;
  case O_STATE_RATE:
    return parse_double(a, v, 0.01, 100000, &r->state_rate) ? 2 : 1;
  case O_DURATION:
    return parse_double(a, v, 0, 1e7, &r->duration) ? 2 : 1;
  case O_WATCHDOG:
    if (parse_double(a, v, 0, 1e7, &r->watchdog_ms)) return 2;
    P->can.watchdog_set = 1;
    return 1;
  case O_TORQUE_LIMIT:
    return parse_double(a, v, 1e-9, 1e6, &r->torque_limit) ? 2 : 1;
  case O_SET:
    if (P->nsets == 256) {
      fprintf(stderr, "wmr-rig: too many --set options (max 256)\n");
      return 2;
    }
    P->sets[P->nsets++] = v;
    return 1;
  case O_OUT:
    r->outdir = v;
    return 1;
  case O_SUMMARY:
    r->summary_path = v;
    return 1;
  case O_NO_RT:
    r->no_rt = 1;
    return 1;
  case O_QUIET:
    r->quiet = 1;
    return 1;
  }
  return 0;
}

/* What the options say together. -1 to go on, or 2 (message out). */
static int check_options(rig_parts *P, const char *nodes_s, const char *dir_s) {
  wmr_rig *r = &P->r;
  wmr_rig_can *cn = &P->can;
  if (!r->scenario) {
    usage();
    return 2;
  }
  if (r->outdir && !r->outdir[0]) {
    fprintf(stderr, "wmr-rig: option --out: empty directory name\n");
    return 2;
  }
  if (r->summary_path && !r->summary_path[0]) {
    fprintf(stderr, "wmr-rig: option --summary: empty file name\n");
    return 2;
  }
  char nw[16];
  if (nodes_s && (cn->nodes_set = 1, wmr_cli_ints(nodes_s, WMR_ODRV_NAXES, cn->nodes) != 0)) {
    fprintf(stderr, "wmr-rig: option --nodes: '%s' is not %s comma-separated integers\n", nodes_s, wmr_cli_count_word(WMR_ODRV_NAXES, nw));
    return 2;
  }
  int dir_ok = dir_s && wmr_cli_ints(dir_s, WMR_ODRV_NAXES, cn->ocfg.dir) == 0;
  for (int k = 0; dir_ok && k < WMR_ODRV_NAXES; k++) dir_ok = abs(cn->ocfg.dir[k]) == 1;
  if (dir_s && !dir_ok) {
    fprintf(stderr, "wmr-rig: option --axis-dir: '%s' is not %s comma-separated values of 1 or -1\n", dir_s,
            wmr_cli_count_word(WMR_ODRV_NAXES, nw));
    return 2;
  }
  /* the configuration's rates follow a slow plant down (at most one frame a cycle); a rate asked
     for explicitly is checked */
  if (cn->encoder_rate > r->rate || cn->heartbeat_rate > r->rate) {
    fprintf(stderr, "wmr-rig: option --%s-rate: %g Hz is above the plant rate %g Hz\n", cn->encoder_rate > r->rate ? "encoder" : "heartbeat",
            cn->encoder_rate > r->rate ? cn->encoder_rate : cn->heartbeat_rate, r->rate);
    return 2;
  }
  return -1;
}

/* Parses the command line into P. Returns -1 to go on, or the exit status (0 after --help, 2 for
   bad input). */
static int parse_options(int argc, char **argv, rig_parts *P) {
  const char *nodes_s = NULL, *dir_s = NULL;
  /* an option is only its exact name ("--rate 5"): abbreviations ("--dur"), "--rate=5" and
     clustered short options ("-hq") stay errors, as they always were (rig/runtime/cli.h) */
  int c, at;
  const char *v;
  while ((c = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    const char *a = argv[at];
    if (c == WMR_CLI_ARG) { /* the scenario */
      if (v[0] == '-' || P->r.scenario) return unexpected(v, at + 1 >= argc);
      P->r.scenario = v;
      continue;
    }
    if (c == WMR_CLI_BAD || c == WMR_CLI_NOVAL) return unexpected(a, at + 1 >= argc);
    if (c == 'h') {
      usage();
      return 0;
    }
    int h = can_option(c, a, v, &P->can, &nodes_s, &dir_s);
    if (h == 0) h = rig_option(c, a, v, P);
    if (h == 2) return 2;
  }
  return check_options(P, nodes_s, dir_s);
}

/* The plant, then the transports' options (checked with or without --can). 0, or exit 2. */
static int setup(rig_parts *P) {
  wmr_rig *r = &P->r;
  char err[1024] = "";
  if (wmr_rig_setup(r, P->sets, P->nsets, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    return 2;
  }
  /* the LCM gate's watchdog cannot be off: --watchdog 0 turns off the CAN axes' only */
  if (wmr_rig_can_setup(&P->can, r->watchdog_ms, r->torque_limit, err, sizeof err) != 0 ||
      wmr_rig_lcm_setup(&P->lcm, r->su.model.nu, r->torque_limit, r->watchdog_ms, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    wmr_rig_free(r);
    return 2;
  }
  return 0;
}

/* The outputs first, so that nothing runs that could not be logged. 0, or exit 3: an output that
   cannot be created or written (docs/executables.md, "Full disk"). */
static int open_outputs(rig_parts *P) {
  wmr_rig *r = &P->r;
  wmr_rig_can *cp = &P->can;
  if (r->summary_path) snprintf(P->path, sizeof P->path, "%s", r->summary_path);
  else if (r->outdir) snprintf(P->path, sizeof P->path, "%s/summary.json", r->outdir);
  if (r->outdir) {
    if (wmr_mkdir_p(r->outdir) != 0) {
      fprintf(stderr, "wmr-rig: cannot create output directory '%s': %s\n", r->outdir, strerror(errno));
      return 3;
    }
    snprintf(P->tpath, sizeof P->tpath, "%s/trajectory.csv", r->outdir);
    snprintf(P->cpath, sizeof P->cpath, "%s/commands.csv", r->outdir);
    snprintf(P->lpath, sizeof P->lpath, "%s/can.log", r->outdir);
  }
  if (P->path[0] || r->outdir) {
    /* the summary's space is taken first: a disk that fills during the run still gets it */
    const char *failed = P->path[0] && wmr_reserve(P->path, SUMMARY_RESERVE) != 0 ? P->path
                         : !r->outdir                                            ? NULL
                         : wmr_out_open(&r->traj, P->tpath, 1) != 0              ? P->tpath
                         : wmr_out_open(&r->cmds, P->cpath, 1) != 0              ? P->cpath
                         : cp->iface && wmr_out_open(&cp->canlog, P->lpath, 0) != 0 ? P->lpath : NULL;
    if (failed) {
      fprintf(stderr, "wmr-rig: cannot write '%s': %s\n", failed, strerror(errno));
      return 3;
    }
  }
  if (r->outdir) {
    /* the trajectory is written by the row writer's flush (commands first); commands.csv and
       can.log also on their own (a halted plant still logs CAN frames) */
    r->traj.batch = SIZE_MAX;
    r->cmds.batch = cp->canlog.batch = 4 * WMR_OUT_BATCH;
    if (wmr_traj_header(&r->traj, &r->su.model) != 0 || wmr_cmds_header(&r->cmds, r->su.model.nu) != 0) r->io_failed = 1;
    /* a second of rows: the writer may stall that long (a busy disk) before the loop drops one */
    char err[1024] = "";
    if (wmr_rowlog_open(&r->rows, &r->traj, &r->cmds, &r->su.model, (size_t)ceil(r->rate), r->lockstep, err, sizeof err) != 0) {
      fprintf(stderr, "wmr-rig: option --out: %s\n", err);
      return 3;
    }
  }
  return 0;
}

/* LCM (always the output port, the input port without --can) and CAN, wired to the loop. 0, or
   the exit status. */
static int open_transports(rig_parts *P) {
  wmr_rig_lcm *lp = &P->lcm;
  wmr_rig_can *cp = &P->can;
  char err[1024] = "";
  P->lcm_inst = lcm_create(P->lcm_url);
  if (!P->lcm_inst) {
    fprintf(stderr, "wmr-rig: option --lcm: cannot create an LCM instance for '%s'\n", P->lcm_url ? P->lcm_url : "(default)");
    return 2;
  }
  lp->commands = !cp->iface; /* with --can the torques come from CAN only */
  wmr_rig_lcm_attach(lp, P->lcm_inst);
  if (wmr_rig_lcm_log_open(lp, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-rig: option %s\n", err);
    return 3;
  }
  if (cp->iface && wmr_rig_can_open(cp, err, sizeof err) != 0) {
    fprintf(stderr, "wmr-rig: %s\n", err);
    return 2;
  }
  P->r.out = wmr_rig_lcm_port(lp);
  P->r.in = cp->iface ? wmr_rig_can_port(cp) : P->r.out;
  return 0;
}

static void run(rig_parts *P) {
  wmr_rig *r = &P->r;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);
  if (!r->quiet)
    printf("wmr-rig: %s, %s clock at %g Hz, commands on %s%s, state on %s, status on %s\n", r->scenario,
           r->lockstep ? "lockstep" : "realtime", r->rate, P->can.fd >= 0 ? "CAN " : "",
           P->can.fd >= 0 ? P->can.iface : P->lcm.ch_cmd, P->lcm.ch_state, P->lcm.ch_status);
  fflush(stdout);
  if (!r->lockstep) wmr_rig_try_realtime(r);
  r->t_start = wmr_rig_mono_s();
  if (r->lockstep) wmr_rig_run_lockstep(r, &running);
  else wmr_rig_run_realtime(r, &running);
}

/* The end, whatever caused it: the rows in the ring, the last state row, the final status,
   flushed logs, the summary. Returns 1 when an output failed or has gaps (exit 3). */
static int finish(rig_parts *P, double pct[5], int *have_pct) {
  wmr_rig *r = &P->r;
  wmr_rig_lcm *lp = &P->lcm;
  wmr_rowlog_close(&r->rows);
  if (r->rows.dropped)
    fprintf(stderr, "wmr-rig: --out: %lld trajectory rows dropped in %lld gaps (marked in the files): the log writer fell behind\n",
            (long long)r->rows.dropped, r->rows.gaps);
  if (wmr_rowlog_failed(&r->rows)) r->io_failed = 1;
  if (r->traj.fd >= 0 && !r->io_failed && !r->row_written && wmr_traj_row(&r->traj, &r->su.model, &r->d) != 0) r->io_failed = 1;
  wmr_rig_publish_state(r);
  wmr_rig_publish_status(r, 1);
  wmr_lcmlog_close(&lp->lcmlog); /* drained: the summary has its counts */
  if (lp->lcm_log_path && (lp->lcmlog.dropped || lp->lcmlog.write_errors)) {
    fprintf(stderr, "wmr-rig: --lcm-log %s: %lld messages written, %lld dropped (the writer fell behind), %lld write errors\n",
            lp->lcm_log_path, (long long)lp->lcmlog.written, (long long)lp->lcmlog.dropped, (long long)lp->lcmlog.write_errors);
    r->io_failed = 1; /* the log is not the whole run: exit 3, as for any output that failed */
  }
  const double p[5] = {0, 0.5, 0.99, 0.999, 1.0};
  *have_pct = !r->lockstep && r->lat.n > 0;
  if (*have_pct) wmr_latency_exact(&r->lat, p, 5, pct);
  int io_err = r->io_failed || r->rows.dropped > 0; /* a log with gaps is not the whole run: exit 3 */
  if (r->outdir) {
    /* a log that failed keeps its whole rows; the others are closed where they are */
    if (wmr_out_close(&r->cmds) != 0) io_err = 1, wmr_out_report("wmr-rig", P->cpath, &r->cmds, "step");
    if (P->can.iface && wmr_out_close(&P->can.canlog) != 0) io_err = 1, wmr_out_report("wmr-rig", P->lpath, &P->can.canlog, "time");
    if (wmr_out_close(&r->traj) != 0) io_err = 1, wmr_out_report("wmr-rig", P->tpath, &r->traj, "t");
  }
  if (P->path[0]) {
    if (wmr_rig_write_summary(r, P->path, pct, *have_pct) != 0) {
      fprintf(stderr, "wmr-rig: error writing '%s': %s; it holds a placeholder, not the summary\n", P->path, strerror(errno));
      io_err = 1;
    }
    if (r->io_failed)
      fprintf(stderr, "wmr-rig: stopped at t = %.6f s (step %lld) at the failed write; %s has the summary\n", r->d.t, r->d.step, P->path);
  }
  return io_err;
}

static void report(const rig_parts *P, const double pct[5], int have_pct) {
  const wmr_rig *r = &P->r;
  const wmr_rig_can *cp = &P->can;
  printf("wmr-rig: t = %.3f s, %lld steps, plant %s; commands accepted %lld, rejected %lld, late %lld; watchdog trips %lld\n",
         r->d.t, r->d.step, wmr_status_name(r->plant_status), wmr_rig_cmd_accepted(r), wmr_rig_cmd_rejected(r), P->lcm.gate.late,
         wmr_rig_trips(r));
  if (cp->fd >= 0)
    printf("  CAN: rx %lld (accepted %lld, rejected %lld, ignored %lld), tx %lld, tx errors %lld\n", cp->bus.rx,
           cp->bus.accepted, cp->bus.rejected, cp->bus.ignored, cp->can_tx, cp->can_tx_err);
  if (have_pct)
    printf("  lateness [us]: min %.1f  p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f; overruns %lld of %lld cycles; longest step %.1f us\n",
           pct[0], pct[1], pct[2], pct[3], pct[4], r->lat.overruns, r->lat.n, r->step_max_us);
}

/* parse, set up, open, run, report */
int main(int argc, char **argv) {
  static rig_parts P; /* large (scenario, setup, latency histogram): not on the stack */
  wmr_rig_defaults(&P.r);
  wmr_rig_lcm_defaults(&P.lcm);
  wmr_rig_can_defaults(&P.can);
  int rc = parse_options(argc, argv, &P);
  if (rc >= 0) return rc;
  if ((rc = setup(&P)) != 0 || (rc = open_outputs(&P)) != 0 || (rc = open_transports(&P)) != 0) return rc;
  run(&P);
  double pct[5] = {0};
  int have_pct = 0;
  const int io_err = finish(&P, pct, &have_pct);
  if (!P.r.quiet) report(&P, pct, have_pct);
  wmr_rig_lcm_detach(&P.lcm);
  lcm_destroy(P.lcm_inst);
  wmr_rig_can_close(&P.can);
  wmr_rig_free(&P.r);
  if (io_err) return 3;
  return P.r.plant_status == WMR_OK ? 0 : 1;
}
