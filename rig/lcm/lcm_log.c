/* The rig's own LCM event log: see lcm_log.h. A record in the ring is a header (channel index,
 * length, timestamp) then the bytes, padded to 8; a record never wraps: when the rest of the ring
 * is too short, the producer writes a pad header and starts again at 0. */
#define _DEFAULT_SOURCE /* nanosleep */
#include "lcm_log.h"

#include <errno.h>
#include <lcm/eventlog.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
  int32_t ch;    /* channel index, or -1 for a pad to the ring's end */
  uint32_t len;  /* payload bytes */
  int64_t utime;
} rec;

static size_t pad8(size_t n) { return (n + 7u) & ~(size_t)7u; }

static void *writer_main(void *arg) {
  wmr_lcmlog *l = arg;
  for (;;) {
    size_t tail = atomic_load_explicit(&l->tail, memory_order_relaxed);
    size_t head = atomic_load_explicit(&l->head, memory_order_acquire);
    if (tail == head) {
      /* stop is stored after the producer's last put: once it is seen, head is final */
      if (atomic_load(&l->stop)) {
        if (atomic_load_explicit(&l->head, memory_order_acquire) == tail) break;
        continue;
      }
      /* idle: the loop never signals (that would be a system call on its side), the writer looks
         again 1 ms later; the ring holds far more than a millisecond of messages */
      struct timespec ts = {0, 1000000};
      nanosleep(&ts, NULL);
      continue;
    }
    while (tail != head) {
      size_t off = tail % l->cap;
      if (l->cap - off < sizeof(rec)) { /* too short for a header: the producer skipped it */
        tail += l->cap - off;
        continue;
      }
      rec h;
      memcpy(&h, l->ring + off, sizeof h);
      if (h.ch < 0) { /* pad: the record starts at 0 */
        tail += l->cap - off;
        continue;
      }
      lcm_eventlog_event_t e = {0};
      e.timestamp = h.utime;
      e.channellen = (int32_t)strlen(l->channel[h.ch]);
      e.channel = l->channel[h.ch];
      e.datalen = (int32_t)h.len;
      e.data = l->ring + off + sizeof h;
      if (lcm_eventlog_write_event((lcm_eventlog_t *)l->ev, &e) == 0)
        atomic_fetch_add(&l->written, 1);
      else
        atomic_fetch_add(&l->write_errors, 1);
      tail += sizeof h + pad8(h.len);
    }
    atomic_store_explicit(&l->tail, tail, memory_order_release);
  }
  return NULL;
}

int wmr_lcmlog_open(wmr_lcmlog *l, const char *path, size_t ring_bytes, char *err, size_t errlen) {
  memset(l, 0, sizeof *l);
  if (ring_bytes < 65536) ring_bytes = 65536;
  l->cap = pad8(ring_bytes);
  l->ring = malloc(l->cap); /* once, before the loop */
  if (!l->ring) {
    snprintf(err, errlen, "--lcm-log %s: out of memory for a %zu-byte ring", path, l->cap);
    return -1;
  }
  errno = 0;
  l->ev = lcm_eventlog_create(path, "w");
  if (!l->ev) {
    snprintf(err, errlen, "--lcm-log %s: %s", path, errno ? strerror(errno) : "cannot be created");
    free(l->ring);
    l->ring = NULL;
    return -1;
  }
  int rc = pthread_create(&l->writer, NULL, writer_main, l);
  if (rc != 0) {
    snprintf(err, errlen, "--lcm-log %s: no writer thread: %s", path, strerror(rc));
    lcm_eventlog_destroy((lcm_eventlog_t *)l->ev);
    l->ev = NULL;
    free(l->ring);
    l->ring = NULL;
    return -1;
  }
  l->started = 1;
  return 0;
}

int wmr_lcmlog_channel(wmr_lcmlog *l, const char *name) {
  for (int i = 0; i < l->nchannel; i++)
    if (strcmp(l->channel[i], name) == 0) return i;
  if (l->nchannel == WMR_LCMLOG_CHANNELS || strlen(name) >= WMR_LCMLOG_CHANNEL_LEN) return -1;
  snprintf(l->channel[l->nchannel], WMR_LCMLOG_CHANNEL_LEN, "%s", name);
  return l->nchannel++;
}

int wmr_lcmlog_put(wmr_lcmlog *l, int ch, const void *data, size_t len, int64_t utime) {
  if (!l->ev || ch < 0 || ch >= l->nchannel) return -1;
  const size_t need = sizeof(rec) + pad8(len);
  size_t head = atomic_load_explicit(&l->head, memory_order_relaxed);
  const size_t tail = atomic_load_explicit(&l->tail, memory_order_acquire);
  size_t off = head % l->cap, pad = 0;
  if (l->cap - off < need) pad = l->cap - off; /* no wrap inside a record */
  if (need > l->cap / 2 || l->cap - (head - tail) < pad + need) {
    atomic_fetch_add(&l->dropped, 1);
    return -1;
  }
  if (pad) {
    rec p = {-1, 0, 0};
    if (pad >= sizeof p) memcpy(l->ring + off, &p, sizeof p);
    head += pad;
    off = 0;
  }
  rec h = {ch, (uint32_t)len, utime};
  memcpy(l->ring + off, &h, sizeof h);
  memcpy(l->ring + off + sizeof h, data, len);
  atomic_store_explicit(&l->head, head + need, memory_order_release);
  return 0;
}

void wmr_lcmlog_close(wmr_lcmlog *l) {
  if (l->started) {
    atomic_store(&l->stop, 1);
    pthread_join(l->writer, NULL);
    l->started = 0;
  }
  if (l->ev) lcm_eventlog_destroy((lcm_eventlog_t *)l->ev);
  l->ev = NULL;
  free(l->ring);
  l->ring = NULL;
}
