/* wmr-demo-controller's command line: the defaults and the options. */
#ifndef WMR_RIG_CONTROLLER_ARGS_H
#define WMR_RIG_CONTROLLER_ARGS_H

#include "controller.h"

void ctl_defaults(ctl *c);
/* Returns -1 to go on, or the exit status; *sub: plant periods per control tick. */
int ctl_parse_options(int argc, char **argv, ctl *c, long long *sub);

#endif
