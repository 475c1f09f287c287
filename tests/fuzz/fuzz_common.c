#include "fuzz.h"

#include <stdarg.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256];
enum { NSLOT = 8 };
static char names[NSLOT][64], paths[NSLOT][512];

static void cleanup(void) {
  for (int i = 0; i < NSLOT; i++)
    if (paths[i][0]) unlink(paths[i]);
  /* the harnesses may add subdirectories (scenario/terrain layout): remove them best-effort */
  char sub[512];
  snprintf(sub, sizeof sub, "%s/scenarios", dir);
  rmdir(sub);
  snprintf(sub, sizeof sub, "%s/terrains", dir);
  rmdir(sub);
  rmdir(dir);
}

const char *fuzz_dir(void) {
  if (!dir[0]) {
    const char *t = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/wmr-fuzz-XXXXXX", t && *t ? t : "/tmp");
    if (!mkdtemp(dir)) {
      perror("fuzz: mkdtemp");
      abort();
    }
    atexit(cleanup);
  }
  return dir;
}

const char *fuzz_write(const char *name, const void *data, size_t size) {
  int k;
  for (k = 0; k < NSLOT && names[k][0] && strcmp(names[k], name) != 0; k++) {
  }
  if (k == NSLOT) abort();
  if (!names[k][0]) {
    snprintf(names[k], sizeof names[k], "%s", name);
    snprintf(paths[k], sizeof paths[k], "%s/%s", fuzz_dir(), name);
  }
  FILE *f = fopen(paths[k], "wb");
  if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
    perror("fuzz: write scratch file");
    abort();
  }
  return paths[k];
}

void fuzz_check_message(const char *err, size_t errlen) {
  size_t n = strnlen(err, errlen);
  FUZZ_CHECK(n > 0 && n < errlen);
  FUZZ_CHECK(memchr(err, '\n', n) == NULL);
#if WMR_FUZZ_EXPECT_CLEAN_MESSAGES
  for (size_t i = 0; i < n; i++) FUZZ_CHECK((unsigned char)err[i] >= 0x20 && err[i] != 0x7f);
#endif
}

void fuzz_check_message_echo(const char *err, size_t errlen) {
#if WMR_FUZZ_EXPECT_CLEAN_MESSAGES
  fuzz_check_message(err, errlen);
#else
  size_t n = strnlen(err, errlen);
  FUZZ_CHECK(n > 0 && n < errlen);
#endif
}

void fuzz_note(const char *fmt, ...) {
  static int verbose = -1;
  if (verbose < 0) verbose = getenv("WMR_FUZZ_VERBOSE") != NULL;
  if (!verbose) return;
  va_list ap;
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
}

int fuzz_same_bits(const double *a, const double *b, size_t n) { return n == 0 || memcmp(a, b, n * sizeof *a) == 0; }
