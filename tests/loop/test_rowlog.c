/* Check suite for the rig's row writer (rig/loop/rowlog.c): the files it writes are byte for byte the
 * ones written directly (wmr_traj_row, wmr_cmds_row); a full ring in real time drops, counts, and
 * marks the gap in both files (a comment the CSV reader skips and the row count leaves out); in
 * lockstep a full ring waits and loses nothing. */
#define _DEFAULT_SOURCE /* nanosleep */
#include <check.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "csv.h"
#include "rowlog.h"
#include "trajlog.h"
#include "wmr.h"

typedef struct {
  wmr_terrain terrain;
  wmr_model m;
  wmr_data d;
} plant;

/* the robot's rows, with every field distinct per step, so that a row out of place shows */
static void setup(plant *p) {
  ck_assert_int_eq(wmr_terrain_plane(&p->terrain, 0, 0, 0), WMR_OK);
  ck_assert_int_eq(wmr_model_robot(&p->m, &p->terrain, NULL), WMR_OK);
  memset(&p->d, 0, sizeof p->d);
}

static void fake_step(plant *p, long long k) {
  wmr_data *d = &p->d;
  d->step = k;
  d->t = 1e-3 * (double)k;
  for (int i = 0; i < p->m.nq; i++) d->q[i] = (double)k + 1.0 / (i + 3), d->qd[i] = -(double)k / (i + 7);
  for (int c = 0; c < p->m.ncontact; c++)
    for (int j = 0; j < 3; j++) d->center[c][j] = k * 0.1 + c + j, d->contact[c][j] = k * 0.3 - j, d->slip[c][j] = 1e-17 * k;
  d->ke = k * 0.5, d->pe = 3.0 / (k + 1), d->energy = d->ke + d->pe, d->work = -k * 1e-9;
  d->residual_velocity = 1e-16, d->residual_holonomic = 2e-15;
  for (int i = 0; i < p->m.nu; i++) d->u[i] = 0.1 * i - 1e-3 * (double)k;
}

static void tmp_out(wmr_out *o, char *path) {
  int fd = mkstemp(path);
  ck_assert_int_ge(fd, 0);
  close(fd);
  ck_assert_int_eq(wmr_out_open(o, path, 1), 0);
}

/* a trajectory.csv and a commands.csv, each with its header */
static void open_pair(const plant *p, wmr_out *t, char *tp, wmr_out *c, char *cp) {
  tmp_out(t, tp), tmp_out(c, cp);
  ck_assert_int_eq(wmr_traj_header(t, &p->m), 0);
  ck_assert_int_eq(wmr_cmds_header(c, p->m.nu), 0);
}

static char *slurp(const char *path, size_t *n) {
  FILE *f = fopen(path, "rb");
  ck_assert_ptr_nonnull(f);
  static char buf[1 << 24];
  *n = fread(buf, 1, sizeof buf - 1, f);
  buf[*n] = '\0';
  fclose(f);
  return buf;
}

static void wait_drained(wmr_rowlog *l) {
  while (atomic_load(&l->tail) != atomic_load(&l->head)) {
    struct timespec ts = {0, 1000000};
    nanosleep(&ts, NULL);
  }
}

START_TEST(test_same_bytes_as_direct) {
  plant p;
  setup(&p);
  char tp[] = "/tmp/wmr_rowlog_tXXXXXX", cp[] = "/tmp/wmr_rowlog_cXXXXXX", dtp[] = "/tmp/wmr_rowlog_dtXXXXXX",
       dcp[] = "/tmp/wmr_rowlog_dcXXXXXX";
  wmr_out t, c, dt, dc;
  open_pair(&p, &t, tp, &c, cp);
  open_pair(&p, &dt, dtp, &dc, dcp);
  t.batch = SIZE_MAX; /* as wmr-rig sets it: only the writer's flush writes the trajectory */
  wmr_rowlog l;
  char err[256];
  ck_assert_msg(wmr_rowlog_open(&l, &t, &c, &p.m, 4096, 0, err, sizeof err) == 0, "%s", err);
  const int n = 3000; /* over one WMR_OUT_BATCH of trajectory: the writer's flush runs */
  for (int k = 0; k < n; k++) {
    fake_step(&p, k);
    while (wmr_rowlog_put(&l, &p.m, &p.d) != 0) ck_abort_msg("a ring of 4096 rows dropped row %d of %d", k, n);
    ck_assert_int_eq(wmr_traj_row(&dt, &p.m, &p.d), 0);
    ck_assert_int_eq(wmr_cmds_row(&dc, k, p.m.nu, p.d.u), 0);
  }
  wmr_rowlog_close(&l);
  ck_assert_int_eq(l.dropped, 0);
  ck_assert_int_eq(wmr_rowlog_failed(&l), 0);
  ck_assert_int_eq(wmr_out_close(&t), 0);
  ck_assert_int_eq(wmr_out_close(&c), 0);
  ck_assert_int_eq(wmr_out_close(&dt), 0);
  ck_assert_int_eq(wmr_out_close(&dc), 0);
  ck_assert_int_eq(wmr_out_data_rows(&t), n);
  const char *pairs[2][2] = {{tp, dtp}, {cp, dcp}};
  for (int i = 0; i < 2; i++) {
    size_t na, nb;
    char *a = slurp(pairs[i][0], &na);
    char *copy = malloc(na);
    memcpy(copy, a, na);
    char *b = slurp(pairs[i][1], &nb);
    ck_assert_msg(na == nb && memcmp(copy, b, na) == 0, "%s differs from the direct %s (%zu / %zu bytes)", pairs[i][0],
                  pairs[i][1], na, nb);
    free(copy);
  }
  unlink(tp), unlink(cp), unlink(dtp), unlink(dcp);
}
END_TEST

START_TEST(test_full_ring_drops_and_marks) {
  plant p;
  setup(&p);
  char tp[] = "/tmp/wmr_rowlog_tXXXXXX", cp[] = "/tmp/wmr_rowlog_cXXXXXX";
  wmr_out t, c;
  open_pair(&p, &t, tp, &c, cp);
  wmr_rowlog l;
  char err[256];
  ck_assert_msg(wmr_rowlog_open(&l, &t, &c, &p.m, 1024, 0, err, sizeof err) == 0, "%s", err);
  atomic_store(&l.hold, 1); /* a stalled disk: the writer takes nothing */
  long long k = 0;
  for (; k < 1024; k++) {
    fake_step(&p, k);
    ck_assert_int_eq(wmr_rowlog_put(&l, &p.m, &p.d), 0);
  }
  for (; k < 1524; k++) { /* 500 rows into a full ring: each refused at once and counted */
    fake_step(&p, k);
    ck_assert_int_eq(wmr_rowlog_put(&l, &p.m, &p.d), -1);
  }
  ck_assert_int_eq(l.dropped, 500);
  atomic_store(&l.hold, 0);
  wait_drained(&l);
  for (; k < 1624; k++) {
    fake_step(&p, k);
    ck_assert_int_eq(wmr_rowlog_put(&l, &p.m, &p.d), 0);
  }
  wmr_rowlog_close(&l);
  ck_assert_int_eq(l.gaps, 1);
  ck_assert_int_eq(wmr_out_close(&t), 0);
  ck_assert_int_eq(wmr_out_close(&c), 0);
  ck_assert_int_eq(wmr_out_data_rows(&t), 1124); /* the mark is not a row */
  ck_assert_int_eq(wmr_out_data_rows(&c), 1124);
  ck_assert_str_eq(t.last, "1.623");            /* the last row's t, not the mark */
  const char *mark = "# gap: 500 rows dropped (steps 1024 to 1523): the log writer fell behind the loop";
  const char *paths[2] = {tp, cp};
  for (int f = 0; f < 2; f++) {
    /* the reader skips the mark; the rows around it are the steps before and after the gap */
    wmr_csv r;
    ck_assert_int_eq(wmr_csv_open(&r, paths[f]), 0);
    ck_assert_int_eq(wmr_csv_next(&r), 1); /* header */
    long long want = 0, rows = 0;
    while (wmr_csv_next(&r)) {
      char *fld[128];
      int nf = wmr_csv_split(r.line, fld, 128);
      ck_assert_int_ge(nf, 2);
      double v;
      ck_assert_msg(wmr_csv_num(fld[0], &v) == 0, "%s line %lld: '%s' is not a number", paths[f], r.lineno, fld[0]);
      const long long step = f == 0 ? llround(v * 1e3) : (long long)v;
      if (want == 1024) ck_assert_int_eq(r.lineno, 1024 + 3); /* header, 1024 rows, the mark */
      ck_assert_int_eq(step, want);
      want = step == 1023 ? 1524 : step + 1;
      rows++;
    }
    wmr_csv_close(&r);
    ck_assert_int_eq(rows, 1124);
    size_t n;
    const char *text = slurp(paths[f], &n);
    ck_assert_msg(strstr(text, mark) != NULL, "%s has no '%s'", paths[f], mark);
  }
  unlink(tp), unlink(cp);
}
END_TEST

static void *release_later(void *arg) {
  struct timespec ts = {0, 50000000};
  nanosleep(&ts, NULL);
  atomic_store(&((wmr_rowlog *)arg)->hold, 0);
  return NULL;
}

START_TEST(test_lockstep_waits) {
  plant p;
  setup(&p);
  char tp[] = "/tmp/wmr_rowlog_tXXXXXX", cp[] = "/tmp/wmr_rowlog_cXXXXXX";
  wmr_out t, c;
  open_pair(&p, &t, tp, &c, cp);
  wmr_rowlog l;
  char err[256];
  ck_assert_msg(wmr_rowlog_open(&l, &t, &c, &p.m, 1024, 1, err, sizeof err) == 0, "%s", err);
  atomic_store(&l.hold, 1);
  pthread_t th;
  ck_assert_int_eq(pthread_create(&th, NULL, release_later, &l), 0);
  for (long long k = 0; k < 3000; k++) { /* past the ring: the puts wait for the writer */
    fake_step(&p, k);
    ck_assert_int_eq(wmr_rowlog_put(&l, &p.m, &p.d), 0);
  }
  pthread_join(th, NULL);
  wmr_rowlog_close(&l);
  ck_assert_int_eq(l.dropped, 0);
  ck_assert_int_eq(l.gaps, 0);
  ck_assert_int_eq(wmr_out_close(&t), 0);
  ck_assert_int_eq(wmr_out_close(&c), 0);
  ck_assert_int_eq(wmr_out_data_rows(&t), 3000);
  ck_assert_int_eq(wmr_out_data_rows(&c), 3000);
  unlink(tp), unlink(cp);
}
END_TEST

Suite *rowlog_suite(void) {
  Suite *s = suite_create("rowlog");
  TCase *tc = tcase_create("rowlog");
  tcase_set_timeout(tc, 30);
  tcase_add_test(tc, test_same_bytes_as_direct);
  tcase_add_test(tc, test_full_ring_drops_and_marks);
  tcase_add_test(tc, test_lockstep_waits);
  suite_add_tcase(s, tc);
  return s;
}
