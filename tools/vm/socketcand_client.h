/* wmr-socketcand's client session: one TCP client's buffers, its protocol, its bus socket. */
#ifndef WMR_TOOLS_VM_SOCKETCAND_CLIENT_H
#define WMR_TOOLS_VM_SOCKETCAND_CLIENT_H

#include <stddef.h>

#define PROG "wmr-socketcand"
#define OUT_CAP 65536 /* bytes queued for the client */
#define IN_CAP 4096   /* a command longer than this without its '>' ends the session */

/* counters for the exit summary */
typedef struct {
  long long clients, busy_refused, bus_to_tcp, dropped_slow, dropped_rtr, tcp_to_bus, bus_write_errors,
      malformed;
} scd_counters;
extern scd_counters scd_st;

extern int scd_quiet; /* --quiet: no per-session lines */
/* A line on stderr, "wmr-socketcand: " first; nothing when scd_quiet. */
void scd_say(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
double scd_now_mono(void); /* CLOCK_MONOTONIC [s] */

typedef struct {
  int fd;               /* -1: no client */
  int can_fd;           /* -1 until rawmode */
  int opened;           /* < open > done */
  double raw_since;     /* monotonic time of the rawmode answer */
  char in[IN_CAP];
  size_t in_len;
  char out[OUT_CAP];
  size_t out_len;
  char peer[64];
} scd_client;

void scd_client_reset(scd_client *c); /* no client */
/* Closes the client's sockets, says why its session ended, resets it. */
void scd_client_close(scd_client *c, const char *why);
/* Send what is queued without blocking. 0, or -1 when the client is gone (caller closes). */
int scd_flush_out(scd_client *c);
/* Queue s and send it (protocol answers: small, at once). 0, or -1 (caller closes). */
int scd_reply(scd_client *c, const char *s);
/* The commands in c->in (those complete; the rest stays). 0, or -1: end the session. */
int scd_handle_input(scd_client *c, const char *iface, long holdoff_ms);
/* Bus frames -> client, at most 64 a call (so that client input is served in between). */
void scd_forward_bus(scd_client *c);

#endif
