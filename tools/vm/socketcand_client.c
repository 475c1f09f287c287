/* wmr-socketcand's client session (see socketcand_client.h): socketcand's commands from the TCP
 * client onto the CAN bus, the bus frames back as text. */
#define _GNU_SOURCE /* struct ifreq */

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "socketcand_client.h"

#define FRAME_TXT 64  /* "< frame 1FFFFFFF 1700000000.123456 0011223344556677 >" fits */

scd_counters scd_st;

int scd_quiet = 0;

void scd_say(const char *fmt, ...) {
  if (scd_quiet) return;
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, PROG ": ");
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

double scd_now_mono(void) {
  struct timespec ts;
  if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0.0; /* cannot fail with this clock id */
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void scd_client_reset(scd_client *c) {
  c->fd = -1;
  c->can_fd = -1;
  c->opened = 0;
  c->raw_since = 0.0;
  c->in_len = 0;
  c->out_len = 0;
  c->peer[0] = '\0';
}

void scd_client_close(scd_client *c, const char *why) {
  if (c->can_fd >= 0 && close(c->can_fd) != 0) fprintf(stderr, PROG ": close(CAN socket): %s\n", strerror(errno));
  if (c->fd >= 0 && close(c->fd) != 0) fprintf(stderr, PROG ": close(client): %s\n", strerror(errno));
  scd_say("client %s: session ended (%s)", c->peer, why);
  scd_client_reset(c);
}

/* Queue text for the client; -1 if it does not fit (then nothing is queued). */
static int queue(scd_client *c, const char *s, size_t n) {
  if (n > OUT_CAP - c->out_len) return -1;
  memcpy(c->out + c->out_len, s, n);
  c->out_len += n;
  return 0;
}

/* Send what is queued without blocking. 0, or -1 when the client is gone (caller closes). */
int scd_flush_out(scd_client *c) {
  while (c->out_len > 0) {
    ssize_t w = send(c->fd, c->out, c->out_len, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      fprintf(stderr, PROG ": send to client %s: %s\n", c->peer, strerror(errno));
      return -1;
    }
    memmove(c->out, c->out + w, c->out_len - (size_t)w);
    c->out_len -= (size_t)w;
  }
  return 0;
}

/* Protocol answers are small and go out at once (each its own segment: TCP_NODELAY). */
int scd_reply(scd_client *c, const char *s) {
  if (queue(c, s, strlen(s)) != 0) return -1;
  return scd_flush_out(c);
}

static int open_raw(const char *iface, char *err, size_t errlen) {
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  if (strlen(iface) >= sizeof ifr.ifr_name) {
    snprintf(err, errlen, "interface name too long: %s", iface);
    return -1;
  }
  int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    snprintf(err, errlen, "socket(PF_CAN): %s", strerror(errno));
    return -1;
  }
  strcpy(ifr.ifr_name, iface);
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    snprintf(err, errlen, "%s: %s", iface, strerror(errno));
  } else {
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) == 0) return fd;
    snprintf(err, errlen, "bind %s: %s", iface, strerror(errno));
  }
  if (close(fd) != 0) fprintf(stderr, PROG ": close(CAN socket): %s\n", strerror(errno));
  return -1;
}

/* hex token -> value: 1..maxdigits hex digits, value <= max */
static int hex_tok(const char *t, size_t maxdigits, unsigned long max, unsigned long *v) {
  size_t n = strlen(t);
  if (n == 0 || n > maxdigits) return -1;
  unsigned long x = 0;
  for (size_t i = 0; i < n; i++) {
    int d;
    char ch = t[i];
    if (ch >= '0' && ch <= '9') d = ch - '0';
    else if (ch >= 'a' && ch <= 'f') d = ch - 'a' + 10;
    else if (ch >= 'A' && ch <= 'F') d = ch - 'A' + 10;
    else return -1;
    x = x * 16 + (unsigned long)d;
  }
  if (x > max) return -1;
  *v = x;
  return 0;
}

/* "< send ID DLC B0 .. >" tokens after "send" -> frame; 0 or -1 (malformed). */
static int parse_send(char **tok, int ntok, struct can_frame *f) {
  unsigned long id, dlc, b;
  memset(f, 0, sizeof *f);
  if (ntok < 2) return -1;
  if (strlen(tok[0]) == 8) {
    if (hex_tok(tok[0], 8, CAN_EFF_MASK, &id) != 0) return -1;
    f->can_id = (canid_t)id | CAN_EFF_FLAG;
  } else {
    if (hex_tok(tok[0], 3, CAN_SFF_MASK, &id) != 0) return -1;
    f->can_id = (canid_t)id;
  }
  if (hex_tok(tok[1], 1, CAN_MAX_DLEN, &dlc) != 0) return -1;
  if (ntok != 2 + (int)dlc) return -1;
  f->can_dlc = (unsigned char)dlc;
  for (unsigned long i = 0; i < dlc; i++) {
    if (hex_tok(tok[2 + i], 2, 0xFF, &b) != 0) return -1;
    f->data[i] = (unsigned char)b;
  }
  return 0;
}

static void malformed(scd_client *c, const char *cmd) {
  scd_st.malformed++;
  if (scd_st.malformed <= 20) fprintf(stderr, PROG ": client %s: ignored '< %s >'\n", c->peer, cmd);
  if (scd_st.malformed == 20) fprintf(stderr, PROG ": (further ignored commands are only counted)\n");
}

/* One command (the text between '<' and '>'). 0, or -1: end the session. */
static int command(scd_client *c, char *cmd, const char *iface, long holdoff_ms) {
  char copy[IN_CAP]; /* for messages: the command without its outer blanks */
  while (*cmd == ' ' || *cmd == '\t' || *cmd == '\r' || *cmd == '\n') cmd++;
  snprintf(copy, sizeof copy, "%s", cmd);
  for (size_t k = strlen(copy); k > 0 && strchr(" \t\r\n", copy[k - 1]); k--) copy[k - 1] = '\0';
  char *tok[2 + 3 + CAN_MAX_DLEN + 1];
  int ntok = 0;
  for (char *save = NULL, *t = strtok_r(cmd, " \t\r\n", &save); t; t = strtok_r(NULL, " \t\r\n", &save)) {
    if (ntok == (int)(sizeof tok / sizeof tok[0])) { ntok++; break; } /* too many: malformed */
    tok[ntok++] = t;
  }
  if (ntok > (int)(sizeof tok / sizeof tok[0])) ntok = -1;
  int raw = c->can_fd >= 0;
  if (ntok == 1 && strcmp(tok[0], "echo") == 0) return scd_reply(c, "< echo >");
  if (raw) {
    struct can_frame f;
    if (ntok >= 1 && strcmp(tok[0], "send") == 0 && parse_send(tok + 1, ntok - 1, &f) == 0) {
      for (;;) {
        ssize_t w = write(c->can_fd, &f, CAN_MTU);
        if (w == (ssize_t)CAN_MTU) { scd_st.tcp_to_bus++; break; }
        if (w < 0 && errno == EINTR) continue;
        scd_st.bus_write_errors++;
        if (scd_st.bus_write_errors <= 20)
          fprintf(stderr, PROG ": write to %s: %s\n", iface, w < 0 ? strerror(errno) : "short write");
        break;
      }
      return 0;
    }
    malformed(c, copy);
    return 0;
  }
  if (ntok == 2 && strcmp(tok[0], "open") == 0) {
    if (c->opened) return scd_reply(c, "< error bus already open >");
    if (strcmp(tok[1], iface) != 0 || if_nametoindex(iface) == 0) {
      scd_say("client %s: refused '< %s >' (serving %s only)", c->peer, copy, iface);
      return scd_reply(c, "< error could not open bus >");
    }
    c->opened = 1;
    return scd_reply(c, "< ok >");
  }
  if (ntok == 1 && strcmp(tok[0], "rawmode") == 0) {
    if (!c->opened) return scd_reply(c, "< error no bus opened >");
    char err[160];
    c->can_fd = open_raw(iface, err, sizeof err);
    if (c->can_fd < 0) {
      fprintf(stderr, PROG ": client %s: rawmode: %s\n", c->peer, err);
      return scd_reply(c, "< error could not open bus >");
    }
    c->raw_since = scd_now_mono();
    scd_say("client %s: %s in raw mode (bus frames from %ld ms on)", c->peer, iface, holdoff_ms);
    return scd_reply(c, "< ok >");
  }
  scd_say("client %s: unsupported '< %s >'", c->peer, copy);
  return scd_reply(c, "< error command not supported >");
}

/* Split the input buffer into commands. 0, or -1: end the session. */
int scd_handle_input(scd_client *c, const char *iface, long holdoff_ms) {
  size_t pos = 0;
  for (;;) {
    char *lt = memchr(c->in + pos, '<', c->in_len - pos);
    if (!lt) { pos = c->in_len; break; }          /* junk outside "< >": dropped */
    size_t start = (size_t)(lt - c->in);
    char *gt = memchr(c->in + start, '>', c->in_len - start);
    if (!gt) { pos = start; break; }              /* incomplete: wait for more */
    size_t end = (size_t)(gt - c->in);
    c->in[end] = '\0';
    if (command(c, c->in + start + 1, iface, holdoff_ms) != 0) return -1;
    pos = end + 1;
  }
  memmove(c->in, c->in + pos, c->in_len - pos);
  c->in_len -= pos;
  if (c->in_len == IN_CAP) {
    fprintf(stderr, PROG ": client %s: %d bytes without a complete command\n", c->peer, IN_CAP);
    return -1;
  }
  return 0;
}

/* Bus frames -> client, at most 64 a call (so that client input is served in between). */
void scd_forward_bus(scd_client *c) {
  for (int n = 0; n < 64; n++) {
    struct can_frame f;
    ssize_t r = read(c->can_fd, &f, sizeof f);
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) fprintf(stderr, PROG ": read from CAN socket: %s\n", strerror(errno));
      return;
    }
    if (r != (ssize_t)CAN_MTU) {
      fprintf(stderr, PROG ": read from CAN socket: %zd bytes, not a CAN frame\n", r);
      continue;
    }
    if (f.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) { scd_st.dropped_rtr++; continue; }
    struct timespec ts;
    if (clock_gettime(CLOCK_REALTIME, &ts) != 0) { ts.tv_sec = 0; ts.tv_nsec = 0; }
    char buf[FRAME_TXT];
    int len;
    if (f.can_id & CAN_EFF_FLAG)
      len = snprintf(buf, sizeof buf, "< frame %08X %lld.%06ld ", (unsigned)(f.can_id & CAN_EFF_MASK), (long long)ts.tv_sec, ts.tv_nsec / 1000);
    else
      len = snprintf(buf, sizeof buf, "< frame %03X %lld.%06ld ", (unsigned)(f.can_id & CAN_SFF_MASK), (long long)ts.tv_sec, ts.tv_nsec / 1000);
    unsigned dlc = f.can_dlc > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.can_dlc;
    for (unsigned i = 0; i < dlc; i++) len += snprintf(buf + len, sizeof buf - (size_t)len, "%02X", f.data[i]);
    len += snprintf(buf + len, sizeof buf - (size_t)len, " >");
    if (queue(c, buf, (size_t)len) != 0) scd_st.dropped_slow++;
    else scd_st.bus_to_tcp++;
  }
}
