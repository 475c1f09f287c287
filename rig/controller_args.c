/* wmr-demo-controller's command line (see controller_args.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "controller_args.h"

const char *const kFaultNames[FAULT_COUNT] = {"none", "silent", "nan", "garbage", "overlimit", "estop"};

static void usage(void) {
  fprintf(stderr,
          "usage: wmr-demo-controller [--lcm URL] [--prefix P] [--can IFACE] [--nodes A,B,C] [--axis-dir A,B,C] [--lockstep]\n"
          "         [--rate HZ] [--plant-rate HZ] [--duration S] [--path lane|weave|straight] [--speed M/S]\n"
          "         [--fault KIND@T[+D]] [--pace S] [--quiet]\n"
          "  Closes the loop around wmr-rig: PI on the drive wheel rates, PD on the steering angle.\n"
          "  --rate: control rate (default 100 Hz); --plant-rate: the rig's --rate (default 1000), in\n"
          "  lockstep the controller advances plant-rate/rate periods per control tick; --pace S (lockstep\n"
          "  over LCM): at most one plant period per S seconds of wall time (default 0: as fast as it can),\n"
          "  for recorders such as lcm-logger that drop messages when they fall a few ms behind.\n"
          "  With --can the commands go out as ODrive torque frames (nodes of theta_1, theta_2, phi_3), else\n"
          "  on LCM; --axis-dir: the rig's axis directions (default -1,-1,1), motor = dir * joint.\n"
          "  --fault KIND@T[+D]: from T for D s (default: to the end) KIND = silent, nan, garbage,\n"
          "  overlimit or estop; then the controller recovers (estop cleared, axes re-armed).\n"
          "  A run that ends cleanly leaves the plant safe: IDLE on every axis (CAN), a MODE_IDLE command\n"
          "  (LCM, real time).\n");
}

enum { O_LCM = 256, O_PREFIX, O_CAN, O_NODES, O_AXIS_DIR, O_LOCKSTEP, O_RATE, O_PLANT_RATE, O_DURATION, O_PATH, O_SPEED,
       O_FAULT, O_PACE, O_QUIET };
static const struct option kOptions[] = {
    {"help", no_argument, NULL, 'h'},
    {"lcm", required_argument, NULL, O_LCM},
    {"prefix", required_argument, NULL, O_PREFIX},
    {"can", required_argument, NULL, O_CAN},
    {"nodes", required_argument, NULL, O_NODES},
    {"axis-dir", required_argument, NULL, O_AXIS_DIR},
    {"lockstep", no_argument, NULL, O_LOCKSTEP},
    {"rate", required_argument, NULL, O_RATE},
    {"plant-rate", required_argument, NULL, O_PLANT_RATE},
    {"duration", required_argument, NULL, O_DURATION},
    {"path", required_argument, NULL, O_PATH},
    {"speed", required_argument, NULL, O_SPEED},
    {"fault", required_argument, NULL, O_FAULT},
    {"pace", required_argument, NULL, O_PACE},
    {"quiet", no_argument, NULL, O_QUIET},
    {NULL, 0, NULL, 0},
};

/* KIND@T or KIND@T+D */
static int parse_fault(const char *s, int *kind, double *t, double *d) {
  const char *at = strchr(s, '@');
  if (!at) return -1;
  size_t n = (size_t)(at - s);
  *kind = FAULT_NONE;
  for (int k = FAULT_SILENT; k < FAULT_COUNT; k++)
    if (n == strlen(kFaultNames[k]) && strncmp(s, kFaultNames[k], n) == 0) *kind = k;
  if (*kind == FAULT_NONE) return -1;
  char *e;
  *t = strtod(at + 1, &e);
  if (e == at + 1 || !isfinite(*t) || *t < 0) return -1;
  *d = INFINITY;
  if (*e == '+') {
    const char *ds = e + 1;
    *d = strtod(ds, &e);
    if (e == ds || !isfinite(*d) || *d <= 0) return -1;
  }
  return *e ? -1 : 0;
}

void ctl_defaults(ctl *c) {
  c->rate = 100;
  c->plant_rate = 1000;
  c->duration = 10;
  c->speed = 0.5;
  c->path = "lane";
  c->can_fd = -1;
  c->state_seq = -1;
  { /* a boot id: the wall clock's nanoseconds and the pid, so that every process has its own */
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    c->session = ((long long)now.tv_sec * 1000000000LL + now.tv_nsec) ^ ((long long)getpid() << 40);
  }
  c->nodes[0] = 0, c->nodes[1] = 1, c->nodes[2] = 2;
  c->dir[0] = -1, c->dir[1] = -1, c->dir[2] = 1; /* the rig's default --axis-dir */
  snprintf(c->prefix, sizeof c->prefix, "WMR_");
}

/* One option. -1 to go on, or the exit status (0 after --help, 2 for bad input). */
static int take_option(ctl *c, int o, const char *a, const char *v) {
  char *e = NULL, nw[16];
  switch (o) {
  case 'h':
    usage();
    return 0;
  case O_LCM:
    c->lcm_url = v;
    return -1;
  case O_PREFIX:
    snprintf(c->prefix, sizeof c->prefix, "%s", v);
    return -1;
  case O_CAN:
    c->can_iface = v;
    return -1;
  case O_NODES:
    if (wmr_cli_ints(v, NU, c->nodes) != 0) {
      fprintf(stderr, "wmr-demo-controller: option --nodes: '%s' is not %s comma-separated integers\n", v, wmr_cli_count_word(NU, nw));
      return 2;
    }
    return -1;
  case O_AXIS_DIR: {
    int ok = wmr_cli_ints(v, NU, c->dir) == 0;
    for (int k = 0; ok && k < NU; k++) ok = abs(c->dir[k]) == 1;
    if (!ok) {
      fprintf(stderr, "wmr-demo-controller: option --axis-dir: '%s' is not %s comma-separated values of 1 or -1\n", v,
              wmr_cli_count_word(NU, nw));
      return 2;
    }
    return -1;
  }
  case O_LOCKSTEP:
    c->lockstep = 1;
    return -1;
  case O_QUIET:
    c->quiet = 1;
    return -1;
  case O_PATH:
    if (strcmp(v, "lane") && strcmp(v, "weave") && strcmp(v, "straight")) {
      fprintf(stderr, "wmr-demo-controller: option --path: '%s' is not lane, weave or straight\n", v);
      return 2;
    }
    c->path = v;
    return -1;
  case O_FAULT:
    if (parse_fault(v, &c->fault, &c->fault_t, &c->fault_d)) {
      fprintf(stderr, "wmr-demo-controller: option --fault: '%s' is not KIND@T or KIND@T+D (KIND silent, nan, garbage, "
                      "overlimit or estop; T >= 0, D > 0 seconds)\n", v);
      return 2;
    }
    return -1;
  case O_RATE:
  case O_PLANT_RATE:
  case O_DURATION:
  case O_SPEED:
  case O_PACE: {
    double x = strtod(v, &e);
    if (e == v || *e || !isfinite(x) || x <= 0 || x > 1e6) {
      fprintf(stderr, "wmr-demo-controller: option %s: '%s' is not a positive number\n", a, v);
      return 2;
    }
    if (o == O_RATE) c->rate = x;
    else if (o == O_PLANT_RATE) c->plant_rate = x;
    else if (o == O_PACE) c->pace = x;
    else if (o == O_DURATION) c->duration = x;
    else c->speed = x;
    return -1;
  }
  default: /* a positional argument, an unknown option, one not spelled exactly or without its value */
    fprintf(stderr, "wmr-demo-controller: unexpected argument '%s'\n", a);
    usage();
    return 2;
  }
}

/* Returns -1 to go on, or the exit status; *sub: plant periods per control tick. */
int ctl_parse_options(int argc, char **argv, ctl *c, long long *sub) {
  int o, at;
  const char *v;
  while ((o = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    const int rc = take_option(c, o, argv[at], v);
    if (rc >= 0) return rc;
  }
  *sub = llround(c->plant_rate / c->rate);
  if (*sub < 1 || fabs((double)*sub * c->rate - c->plant_rate) > 1e-9 * c->plant_rate) {
    fprintf(stderr, "wmr-demo-controller: --plant-rate %g must be a whole multiple of --rate %g\n", c->plant_rate, c->rate);
    return 2;
  }
  return -1;
}
