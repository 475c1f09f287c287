/* Shared by the libFuzzer harnesses of tests/fuzz/ (built with clang by `make fuzz`) and by the
 * plain replay driver (replay.c, built with the normal toolchain by `make test` / `make asan`).
 *
 * Why the invariant macro traps instead of returning: libFuzzer records a crash (and the input
 * that caused it) only when the process dies; a harness that merely printed would pass. */
#ifndef WMR_FUZZ_H
#define WMR_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* Invariants that hold only once the fixes of issue 9 items 1-7 (another branch) are merged.
   Flip this to 1 after the merge; the per-item switches below follow it unless set explicitly. */
#ifndef WMR_FUZZ_ISSUE9_FIXED
#define WMR_FUZZ_ISSUE9_FIXED 1
#endif
/* item 2: solver.duration / solver.dt giving a step count that does not represent the duration */
#ifndef WMR_FUZZ_EXPECT_STEPS_EXACT
#define WMR_FUZZ_EXPECT_STEPS_EXACT WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 4: commands.csv read one row per physical line, no NUL, exact header, strict numbers */
#ifndef WMR_FUZZ_EXPECT_STRICT_CMDS
#define WMR_FUZZ_EXPECT_STRICT_CMDS WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 4: trajectory.csv with a column name given twice is refused */
#ifndef WMR_FUZZ_EXPECT_UNIQUE_COLUMNS
#define WMR_FUZZ_EXPECT_UNIQUE_COLUMNS WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 5: an LCM log is accepted only with finite q, qd and tau */
#ifndef WMR_FUZZ_EXPECT_FINITE_LCM
#define WMR_FUZZ_EXPECT_FINITE_LCM WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 7: error messages carry no control characters (input text is escaped) */
#ifndef WMR_FUZZ_EXPECT_CLEAN_MESSAGES
#define WMR_FUZZ_EXPECT_CLEAN_MESSAGES WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 7: a self-intersecting torus (tube_radius >= rim_radius) is refused */
#ifndef WMR_FUZZ_EXPECT_TORUS_CHECK
#define WMR_FUZZ_EXPECT_TORUS_CHECK WMR_FUZZ_ISSUE9_FIXED
#endif
/* item 7: the candump parser refuses what the formatter refuses (3-digit id > 0x7FF) */
#ifndef WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC
#define WMR_FUZZ_EXPECT_CANDUMP_SYMMETRIC WMR_FUZZ_ISSUE9_FIXED
#endif

#ifdef __cplusplus
extern "C" {
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifdef __cplusplus
}
#endif

#define FUZZ_CHECK(cond)                                                               \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #cond);   \
      fflush(stderr);                                                                  \
      __builtin_trap();                                                                \
    }                                                                                  \
  } while (0)

/* A scratch directory private to this process (created on first use, removed at exit). */
const char *fuzz_dir(void);
/* Writes data to fuzz_dir()/name (replacing it) and returns the full path (static buffer per
   name slot; valid until the next call with the same name). */
const char *fuzz_write(const char *name, const void *data, size_t size);

/* An error message as the readers document it: non-empty and one line (no '\n'); with
   WMR_FUZZ_EXPECT_CLEAN_MESSAGES also free of other control characters. */
void fuzz_check_message(const char *err, size_t errlen);

/* The same for messages that may quote input strings raw until issue 9 item 7 is fixed (scenario
   values, LCM channel names): until WMR_FUZZ_EXPECT_CLEAN_MESSAGES only non-empty is required. */
void fuzz_check_message_echo(const char *err, size_t errlen);

/* With WMR_FUZZ_VERBOSE=1 in the environment: what the reader made of an input (to see what a
   corpus exercises); silent otherwise, as fuzzing needs. */
void fuzz_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Bitwise equality of doubles (so NaN == NaN and -0 != +0: a round trip must keep the bits). */
int fuzz_same_bits(const double *a, const double *b, size_t n);

#endif
