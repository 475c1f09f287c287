/* The trajectory.csv reader of wmr-fit (fit_read_csv in tools/fit/fit_read.c).
 * Input: byte 0 picks the model (bit 0: robot / wheel) and the channels; the rest is the file.
 * Invariants: an accepted file has >= 2 rows of finite values (t, every coordinate and rate, the
 * torques, the channels), t increasing by whole steps of dt, channels equal to their columns;
 * writing the rows back as a CSV reads back bit for bit; a refused file gives a one-line message.
 * With WMR_FUZZ_EXPECT_UNIQUE_COLUMNS (issue 9 item 4): no accepted header names a column twice. */
#include "fit_readers.h"

static const double DT = 1e-3;

static void write_back(const problem *P, int robot, const int *chidx) {
  char *txt;
  size_t len;
  FILE *f = open_memstream(&txt, &len);
  FUZZ_CHECK(f != NULL);
  /* the columns the reader needs, in another order than wmr-sim writes them */
  for (int i = 2 * P->nq - 1; i >= 0; i--)
    fprintf(f, "%s%s,", wmr_coord_name(&P->m0, i % P->nq), i < P->nq ? "" : "_dot");
  for (int i = 0; i < P->nu; i++) fprintf(f, "tau_%d,", i + 1);
  fprintf(f, "t\r\n");
  for (int k = 0; k < P->nrows; k++) {
    for (int i = 2 * P->nq - 1; i >= 0; i--)
      fprintf(f, "%.17g,", i < P->nq ? P->q[(size_t)k * P->nq + i] : P->qd[(size_t)k * P->nq + i - P->nq]);
    for (int i = 0; i < P->nu; i++) fprintf(f, "%.17g,", P->u[(size_t)k * P->nu + i]);
    fprintf(f, "%.17g\n", P->t[k]);
  }
  FUZZ_CHECK(fclose(f) == 0);
  const char *path = fuzz_write("again.csv", txt, len);
  free(txt);
  static problem Q;
  fuzz_problem(&Q, robot, P->nch, chidx);
  char err[1024];
  FUZZ_CHECK(fit_read_csv(&Q, path, DT, err, sizeof err) == 0);
  FUZZ_CHECK(Q.nrows == P->nrows);
  const size_t n = (size_t)P->nrows;
  FUZZ_CHECK(fuzz_same_bits(Q.t, P->t, n) && fuzz_same_bits(Q.q, P->q, n * P->nq) &&
             fuzz_same_bits(Q.qd, P->qd, n * P->nq) && fuzz_same_bits(Q.u, P->u, n * P->nu) &&
             fuzz_same_bits(Q.obs, P->obs, n * P->nch));
  FUZZ_CHECK(memcmp(Q.nsteps, P->nsteps, sizeof(int) * (n - 1)) == 0);
  fuzz_problem_free(&Q);
}

#if WMR_FUZZ_EXPECT_UNIQUE_COLUMNS
static void check_unique_header(const char *txt, size_t n) {
  const char *nl = memchr(txt, '\n', n);
  size_t hl = nl ? (size_t)(nl - txt) : n;
  if (hl && txt[hl - 1] == '\r') hl--;
  char *h = strndup(txt, hl);
  FUZZ_CHECK(h != NULL);
  char *f[MAX_COLS + 1];
  int nf = fit_split_csv(h, f, MAX_COLS);
  for (int a = 0; a < nf && a < MAX_COLS; a++)
    for (int b = a + 1; b < nf && b < MAX_COLS; b++) FUZZ_CHECK(strcmp(f[a], f[b]) != 0);
  free(h);
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const int robot = data[0] & 1;
  static problem P;
  /* channels as wmr-fit's defaults use them: a coordinate, and with bit 1 also a rate */
  const int nq = robot ? 27 : 5;
  const int chidx[2] = {(data[0] >> 2) % nq, nq + (data[0] >> 5) % nq};
  const int nch = data[0] & 2 ? 2 : 1;
  fuzz_problem(&P, robot, nch, chidx);
  const char *path = fuzz_write("trajectory.csv", data + 1, size - 1);
  char err[1024];
  memset(err, 0, sizeof err);
  if (fit_read_csv(&P, path, DT, err, sizeof err) != 0) {
    fuzz_note("refused: %s", err);
    fuzz_check_message(err, sizeof err);
    fuzz_problem_free(&P);
    return 0;
  }
  fuzz_note("accepted: %d rows", P.nrows);
  fuzz_check_rows(&P, DT);
  const size_t n = (size_t)P.nrows;
  for (size_t k = 0; k < n * P.nq; k++) FUZZ_CHECK(isfinite(P.q[k]) && isfinite(P.qd[k]));
  for (size_t k = 0; k < n * P.nu; k++) FUZZ_CHECK(isfinite(P.u[k]));
#if WMR_FUZZ_EXPECT_UNIQUE_COLUMNS
  check_unique_header((const char *)data + 1, size - 1);
#endif
  write_back(&P, robot, chidx);
  fuzz_problem_free(&P);
  return 0;
}
