/* The rig's trajectory and command rows off the real-time thread: see rowlog.h. */
#define _DEFAULT_SOURCE /* nanosleep */
#include "rowlog.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void nap_ms(long ms) {
  struct timespec ts = {0, ms * 1000000L};
  nanosleep(&ts, NULL);
}

static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static size_t slot_len(const wmr_rowlog *l) { return 1 + (size_t)l->width; }

static void row_done(wmr_rowlog *l, int rc) {
  if (rc != 0) atomic_store(&l->failed, 1);
}

/* "# gap: ..." in both files: the rows of steps from..to never reached the ring */
static void mark_gap(wmr_rowlog *l, long long from, long long to) {
  wmr_out *o[2] = {l->cmds, l->traj};
  for (int i = 0; i < 2; i++) {
    if (o[i]->fd < 0) continue;
    wmr_out_printf(o[i], "# gap: %lld rows dropped (steps %lld to %lld): the log writer fell behind the loop\n",
                   to - from + 1, from, to);
    row_done(l, wmr_out_row(o[i]));
  }
  l->gaps++;
}

static void write_row(wmr_rowlog *l, const double *s) {
  const long long step = (long long)s[0];
  if (l->next_step >= 0 && step > l->next_step) mark_gap(l, l->next_step, step - 1);
  l->next_step = step + 1;
  if (l->cmds->fd >= 0) row_done(l, wmr_cmds_row(l->cmds, step, l->nu, s + 1 + l->width - l->nu)); /* u: the row's last */
  if (l->traj->fd < 0) return;
  row_done(l, wmr_traj_row_packed(l->traj, s + 1, l->width));
  /* the commands first: when the disk fills on the trajectory, commands.csv still holds its steps
     (the trajectory's batch is unlimited: only this flush writes it) */
  if (l->traj->done < WMR_OUT_BATCH) return;
  if (l->cmds->fd >= 0) row_done(l, wmr_out_flush(l->cmds));
  row_done(l, wmr_out_flush(l->traj));
}

static void *writer_main(void *arg) {
  wmr_rowlog *l = arg;
  long long told = 0;
  double last_say = mono_s();
  for (;;) {
    size_t tail = atomic_load_explicit(&l->tail, memory_order_relaxed);
    size_t head = atomic_load_explicit(&l->head, memory_order_acquire);
    const long long dropped = atomic_load(&l->dropped);
    if (dropped != told && mono_s() - last_say >= 1.0) { /* once a second at most */
      fprintf(stderr, "wmr-rig: %lld trajectory rows dropped so far (%lld in the last %.1f s): the log writer "
                      "cannot keep up; the gaps are marked in trajectory.csv and commands.csv\n",
              dropped, dropped - told, mono_s() - last_say);
      told = dropped;
      last_say = mono_s();
    }
    if (atomic_load(&l->hold) && !atomic_load(&l->stop)) head = tail;
    if (tail == head) {
      /* stop is stored after the producer's last put: once it is seen, head is final */
      if (atomic_load(&l->stop)) {
        if (atomic_load_explicit(&l->head, memory_order_acquire) == tail) break;
        continue;
      }
      /* idle: the loop never signals (a system call on its side); the ring holds far more than
         the millisecond this waits */
      nap_ms(1);
      continue;
    }
    for (; tail != head; tail++) write_row(l, l->slots + (tail % l->cap) * slot_len(l));
    atomic_store_explicit(&l->tail, tail, memory_order_release);
  }
  return NULL;
}

int wmr_rowlog_open(wmr_rowlog *l, wmr_out *traj, wmr_out *cmds, const wmr_model *m, size_t rows, int wait, char *err,
                    size_t errlen) {
  memset(l, 0, sizeof *l);
  l->traj = traj;
  l->cmds = cmds;
  l->width = wmr_traj_width(m);
  l->nu = m->nu;
  l->wait = wait;
  l->next_step = -1;
  l->cap = rows < 1024 ? 1024 : rows;
  l->slots = malloc(l->cap * slot_len(l) * sizeof *l->slots); /* once, before the loop */
  if (!l->slots) {
    snprintf(err, errlen, "out of memory for a trajectory ring of %zu rows", l->cap);
    return -1;
  }
  int rc = pthread_create(&l->writer, NULL, writer_main, l);
  if (rc != 0) {
    snprintf(err, errlen, "no trajectory writer thread: %s", strerror(rc));
    free(l->slots);
    l->slots = NULL;
    return -1;
  }
  l->started = 1;
  return 0;
}

int wmr_rowlog_put(wmr_rowlog *l, const wmr_model *m, const wmr_data *d) {
  if (!l->started) return -1;
  const size_t head = atomic_load_explicit(&l->head, memory_order_relaxed);
  while (head - atomic_load_explicit(&l->tail, memory_order_acquire) == l->cap) {
    if (!l->wait) {
      atomic_fetch_add(&l->dropped, 1);
      return -1;
    }
    nap_ms(1); /* lockstep: the plant waits for its log */
  }
  double *s = l->slots + (head % l->cap) * slot_len(l);
  s[0] = (double)d->step; /* exact below 2^53 steps */
  wmr_traj_pack(m, d, s + 1);
  atomic_store_explicit(&l->head, head + 1, memory_order_release);
  return 0;
}

int wmr_rowlog_failed(wmr_rowlog *l) { return atomic_load_explicit(&l->failed, memory_order_relaxed); }

void wmr_rowlog_close(wmr_rowlog *l) {
  if (l->started) {
    atomic_store(&l->stop, 1);
    pthread_join(l->writer, NULL);
    l->started = 0;
  }
  free(l->slots);
  l->slots = NULL;
}
