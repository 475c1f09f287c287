/* The commands.csv reader (wmr_cmds_read, rig/runtime/trajlog.c) that wmr-sim --commands replays.
 * Input: byte 0 picks nu (1..3), the rest is the file.
 * Invariants: an accepted file gives n >= 1 rows of nu finite values, and writing them back with
 * wmr_cmds_header / wmr_cmds_row reads back bit for bit; a refused file gives *u == NULL, *n == 0
 * and a one-line message naming the file. With WMR_FUZZ_EXPECT_STRICT_CMDS (issue 9 item 4): an
 * accepted file has no NUL byte, the exact header, one row per non-empty line, and no hex or
 * space-led numbers. */
#include <math.h>
#include <stdlib.h>

#include "fuzz.h"
#include "trajlog.h"

#if WMR_FUZZ_EXPECT_STRICT_CMDS
static void check_strict(const char *txt, size_t size, int nu, long long n) {
  FUZZ_CHECK(memchr(txt, '\0', size) == NULL);
  char hdr[64];
  int hl = snprintf(hdr, sizeof hdr, "step");
  for (int i = 0; i < nu; i++) hl += snprintf(hdr + hl, sizeof hdr - (size_t)hl, ",tau_%d", i + 1);
  FUZZ_CHECK(size >= (size_t)hl && memcmp(txt, hdr, (size_t)hl) == 0);
  FUZZ_CHECK(size == (size_t)hl || txt[hl] == '\n' || txt[hl] == '\r');
  long long lines = 0;
  for (size_t i = 0; i < size;) {
    const char *nl = memchr(txt + i, '\n', size - i);
    size_t e = nl ? (size_t)(nl - txt) : size;
    if (i > 0 && e > i && !(e == i + 1 && txt[i] == '\r')) lines++;
    for (size_t k = i; k < e; k++) FUZZ_CHECK(txt[k] != 'x' && txt[k] != 'X' && !(txt[k] == ' ' || txt[k] == '\t'));
    i = e + 1;
  }
  FUZZ_CHECK(lines == n);
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const int nu = 1 + data[0] % 3;
  const char *txt = (const char *)data + 1;
  const size_t tn = size - 1;
  const char *path = fuzz_write("commands.csv", txt, tn);
  double *u = (double *)&u; /* must be overwritten */
  long long n = -7;
  char err[512];
  memset(err, 0, sizeof err);
  if (wmr_cmds_read(path, nu, &u, &n, err, sizeof err) != 0) {
    fuzz_note("refused: %s", err);
    FUZZ_CHECK(u == NULL && n == 0);
    fuzz_check_message(err, sizeof err);
    FUZZ_CHECK(strncmp(err, path, strlen(path)) == 0);
    return 0;
  }
  FUZZ_CHECK(u != NULL && n >= 1);
  fuzz_note("accepted: %lld rows of %d", n, nu);
  for (long long k = 0; k < n * nu; k++) FUZZ_CHECK(isfinite(u[k]));
#if WMR_FUZZ_EXPECT_STRICT_CMDS
  check_strict(txt, tn, nu, n);
#endif
  /* format -> parse gives the same values */
  const char *p2 = fuzz_write("again.csv", "", 0);  /* the path, in the harness's directory */
  wmr_out o;
  FUZZ_CHECK(wmr_out_open(&o, p2, 1) == 0);
  FUZZ_CHECK(wmr_cmds_header(&o, nu) == 0);
  for (long long k = 0; k < n; k++) FUZZ_CHECK(wmr_cmds_row(&o, k, nu, u + k * nu) == 0);
  FUZZ_CHECK(wmr_out_close(&o) == 0);
  double *u2 = NULL;
  long long n2 = 0;
  FUZZ_CHECK(wmr_cmds_read(p2, nu, &u2, &n2, err, sizeof err) == 0);
  FUZZ_CHECK(n2 == n && fuzz_same_bits(u, u2, (size_t)(n * nu)));
  free(u2);
  free(u);
  return 0;
}
