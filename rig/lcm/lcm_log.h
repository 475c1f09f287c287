/* --lcm-log FILE: the rig's own LCM event log (the lcm_eventlog format lcm-logger writes and
 * lcm-logplayer, lcm.EventLog and wmr-fit --lcm-log read), lossless where a UDP listener is not.
 *
 * Why: lcm-logger is a separate process on UDP multicast; on a loaded machine it drops messages
 * the plant itself sent or accepted. The rig instead copies every message it publishes (state,
 * status) and every command it receives, whole, at the moment it does so, into a ring allocated
 * once at open, and a writer thread moves them to the file. The real-time thread never formats,
 * writes or allocates for the log: a put is one memcpy into the ring, or a counted drop when the
 * ring is full (the file cannot keep up: a full disk, a stalled device), never a wait.
 * One producer (the rig's loop) and one consumer (the writer thread); the ring's two indices are
 * C11 atomics, released by the side that writes them and acquired by the other. */
#ifndef WMR_RIG_LCM_LOG_H
#define WMR_RIG_LCM_LOG_H

#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_LCMLOG_CHANNELS 4      /* distinct channel names a log may hold */
#define WMR_LCMLOG_CHANNEL_LEN 96

typedef struct {
  void *ev;                        /* lcm_eventlog_t *, NULL when closed */
  uint8_t *ring;                   /* cap bytes */
  size_t cap;
  _Atomic size_t head, tail;       /* bytes put (producer) and taken (consumer), both monotonic */
  char channel[WMR_LCMLOG_CHANNELS][WMR_LCMLOG_CHANNEL_LEN];
  int nchannel;
  pthread_t writer;
  atomic_int stop;                 /* close asks the writer to drain and end */
  _Atomic long long written, dropped, write_errors;
  int started;
} wmr_lcmlog;

/* Opens FILE for writing with a ring of ring_bytes (>= 64 kB) and starts the writer thread. 0, or
   -1 with a one-line message ("--lcm-log FILE: ..."). */
int wmr_lcmlog_open(wmr_lcmlog *l, const char *path, size_t ring_bytes, char *err, size_t errlen);
/* The index of a channel name for wmr_lcmlog_put (at set-up, before the loop): 0.., or -1 if
   there are WMR_LCMLOG_CHANNELS already or the name is too long. */
int wmr_lcmlog_channel(wmr_lcmlog *l, const char *name);
/* Copies one message (data, len) of channel index ch, received or sent at utime [us since the
   epoch], into the ring. Real-time safe: no lock, no allocation, no system call. 0, or -1 when
   the ring has no room (counted in dropped) or the log is not open. */
int wmr_lcmlog_put(wmr_lcmlog *l, int ch, const void *data, size_t len, int64_t utime);
/* Drains the ring to the file, stops the writer and closes the file. written / dropped /
   write_errors keep their counts. Safe on a log that never opened, and twice. */
void wmr_lcmlog_close(wmr_lcmlog *l);

#ifdef __cplusplus
}
#endif
#endif
