/* wmr-fit's command line: its options (usage), parsed into args, checked together. */
#ifndef WMR_TOOLS_FIT_ARGS_H
#define WMR_TOOLS_FIT_ARGS_H

#include "fit_drive.h"
#include "fit_problem.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const char *scenario, *logpath, *lcmpath, *prefix, *outdir;
  char *sets[256], *pspec[MAX_FIT], *cspec[MAX_CH];
  int nsets, npspec, ncspec;
  int threads;       /* --threads; 0: the online processors */
  char *nspec[MAX_CH + 1];
  int nnspec;
  int hold; /* wmr_input_hold of the replay */
  int first_mode;    /* --first-state: FIRST_STRICT, FIRST_PROJECT, FIRST_FIT */
  fit_opts o;
} args;

enum { FIRST_STRICT, FIRST_PROJECT, FIRST_FIT };

/* The command line into A (with wmr-fit's defaults). -1 to go on, or the exit status (0 after
   --help, 2 for bad input, the message out). */
int parse_args(int argc, char **argv, args *A);

#ifdef __cplusplus
}
#endif
#endif
