/* wmr-socketcand: one SocketCAN interface on a TCP port, in socketcand's text protocol, for one
 * client at a time: what python-can's "socketcand" interface (4.x) speaks, so that host tools
 * reach the vcan0 of the test VM through a forwarded port (tools/vm/vcan_run.sh --forward).
 *
 *   wmr-socketcand [--iface vcan0] [--listen 127.0.0.1] [--port 29536] [--once]
 *                  [--accept-timeout S] [--holdoff MS] [--quiet]
 *
 * The subset of socketcand (linux-can/socketcand, doc/protocol.md) implemented, one command per
 * "< ... >", whitespace-separated tokens:
 *   server on connect            < hi >
 *   < open IFACE >               < ok > (IFACE must be --iface), else < error could not open bus >
 *   < rawmode >  (after open)    < ok >: from now on every frame on the bus is sent to the client
 *                                as "< frame ID SEC.USEC DATA >" (ID %03X standard, %08X extended,
 *                                DATA the bytes as %02X pairs, nothing for DLC 0), the time the
 *                                bridge read it (CLOCK_REALTIME)
 *   < send ID DLC B0 .. >        (rawmode) one data frame onto the bus: ID hex, 8 digits = extended,
 *                                else standard (<= 7FF); DLC hex 0..8; exactly DLC bytes, hex
 *   < echo >                     < echo > (socketcand's liveness check; any mode)
 * What socketcand also does and this bridge does not: BCM mode commands (add, update, delete,
 * filter, subscribe, ...), control and ISO-TP modes, CAN FD, the UDP discovery beacon. Before
 * rawmode an unsupported command is answered with < error ... > (as socketcand does); in rawmode
 * malformed or unsupported commands are only counted and reported on stderr, as socketcand does,
 * because python-can's client reads any "< error" as a frame and fails on it. Like socketcand's
 * raw mode, RTR frames from the bus are not forwarded (the text format has no RTR flag: the ODrive
 * accepts a data frame with DLC 0 as a request), error frames are not subscribed to, and the
 * client does not see its own frames (CAN_RAW_RECV_OWN_MSGS off).
 *
 * One client at a time: a second connection while one is served gets "< error busy: one client
 * at a time >" and is closed. --once: exit after the first client's session. --accept-timeout S:
 * exit with status 3 if no client has connected S seconds after the start (0 = wait forever).
 * --holdoff MS (default 100): bus frames are held back (left queued in the CAN socket) for MS after
 * the rawmode "< ok >", because python-can reads that answer with a single recv() and compares it
 * whole: a frame arriving in the same read would fail the handshake.
 *
 * The client is served non-blocking: when it reads too slowly for the bus, frames that do not fit
 * into a 64 KiB output buffer are dropped and counted (as candump drops, never stalling the bus).
 * Exit status: 0 after SIGINT / SIGTERM or --once; 1 on a system error; 2 on bad usage; 3 on
 * --accept-timeout. A summary line goes to stderr at exit. */
#define _GNU_SOURCE /* accept4 */

#include <arpa/inet.h>
#include <errno.h>
#include <net/if.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "cli.h" /* rig/runtime/cli.c, linked in: the executables' one command-line reader */
#include "socketcand_client.h"

static volatile sig_atomic_t running = 1;
static void on_signal(int sig) {
  (void)sig;
  running = 0;
}

static void usage(void) {
  fprintf(stderr,
          "usage: " PROG " [--iface IFACE] [--listen ADDR] [--port PORT] [--once]\n"
          "       [--accept-timeout S] [--holdoff MS] [--quiet]\n"
          "  Serves SocketCAN interface IFACE on TCP ADDR:PORT in socketcand's text protocol\n"
          "  (the subset python-can's socketcand interface uses: < hi >, < open IFACE >, < rawmode >,\n"
          "  < send ... >, < frame ... >, < echo >), one client at a time.\n"
          "  --iface IFACE       the bus a client may open (default vcan0)\n"
          "  --listen ADDR       IPv4 address to listen on (default 127.0.0.1; 0.0.0.0 in a VM)\n"
          "  --port PORT         TCP port (default 29536, socketcand's)\n"
          "  --once              exit after the first client's session ends\n"
          "  --accept-timeout S  exit 3 if no client has connected within S s (default 0 = never)\n"
          "  --holdoff MS        hold bus frames back for MS after the rawmode answer (default 100)\n"
          "  --quiet             no per-session lines on stderr (the exit summary stays)\n"
          "Exit status: 0 after SIGINT/SIGTERM or --once, 1 system error, 2 bad usage, 3 accept timeout.\n");
}

static int parse_long(const char *opt, const char *s, long lo, long hi, long *out) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
    fprintf(stderr, PROG ": option %s: '%s' is not an integer in %ld..%ld\n", opt, s, lo, hi);
    return -1;
  }
  *out = v;
  return 0;
}

/* The server: its options, the listening socket, the one client. */
typedef struct {
  const char *iface, *listen_addr;
  long port, accept_timeout, holdoff_ms;
  int once;
  int lfd;
  int status, served;
  double t_start;
} server;

/* Returns -1 to go on, or the exit status (0 after --help, 2 for bad input). */
static int parse_options(int argc, char **argv, server *S) {
  enum { O_IFACE = 256, O_LISTEN, O_PORT, O_ONCE, O_QUIET, O_ACCEPT_TIMEOUT, O_HOLDOFF };
  static const struct option kOptions[] = {
      {"help", no_argument, NULL, 'h'},
      {"iface", required_argument, NULL, O_IFACE},
      {"listen", required_argument, NULL, O_LISTEN},
      {"port", required_argument, NULL, O_PORT},
      {"once", no_argument, NULL, O_ONCE},
      {"quiet", no_argument, NULL, O_QUIET},
      {"accept-timeout", required_argument, NULL, O_ACCEPT_TIMEOUT},
      {"holdoff", required_argument, NULL, O_HOLDOFF},
      {NULL, 0, NULL, 0},
  };
  int o, at;
  const char *v;
  while ((o = wmr_cli_next(argc, argv, kOptions, &at, &v)) != WMR_CLI_END) {
    const char *a = argv[at];
    switch (o) {
    case 'h': usage(); return 0;
    case O_ONCE: S->once = 1; break;
    case O_QUIET: scd_quiet = 1; break;
    case O_IFACE:
      if (strlen(v) == 0 || strlen(v) >= IFNAMSIZ) { fprintf(stderr, PROG ": option --iface: bad name '%s'\n", v); return 2; }
      S->iface = v;
      break;
    case O_LISTEN: S->listen_addr = v; break;
    case O_PORT:
      if (parse_long(a, v, 1, 65535, &S->port) != 0) return 2;
      break;
    case O_ACCEPT_TIMEOUT:
      if (parse_long(a, v, 0, 86400 * 365L, &S->accept_timeout) != 0) return 2;
      break;
    case O_HOLDOFF:
      if (parse_long(a, v, 0, 60000, &S->holdoff_ms) != 0) return 2;
      break;
    case WMR_CLI_NOVAL:
      fprintf(stderr, PROG ": option %s needs a value\n", a);
      usage();
      return 2;
    default: /* a positional argument, an unknown option or one not spelled exactly */
      fprintf(stderr, PROG ": unknown argument: %s\n", a);
      usage();
      return 2;
    }
  }
  return -1;
}

/* The address, the interface, the signals, the listening socket. 0, or the exit status. */
static int open_server(server *S) {
  struct sockaddr_in sa;
  memset(&sa, 0, sizeof sa);
  sa.sin_family = AF_INET;
  sa.sin_port = htons((uint16_t)S->port);
  if (inet_pton(AF_INET, S->listen_addr, &sa.sin_addr) != 1) {
    fprintf(stderr, PROG ": option --listen: '%s' is not an IPv4 address\n", S->listen_addr);
    return 2;
  }
  if (if_nametoindex(S->iface) == 0) {
    fprintf(stderr, PROG ": no interface %s: %s\n", S->iface, strerror(errno));
    return 1;
  }
  struct sigaction act;
  memset(&act, 0, sizeof act);
  act.sa_handler = on_signal; /* no SA_RESTART: poll() returns EINTR and the loop sees running */
  if (sigemptyset(&act.sa_mask) != 0 || sigaction(SIGINT, &act, NULL) != 0 || sigaction(SIGTERM, &act, NULL) != 0) {
    fprintf(stderr, PROG ": sigaction: %s\n", strerror(errno));
    return 1;
  }
  act.sa_handler = SIG_IGN; /* a client gone mid-send is an error return, not a signal */
  if (sigaction(SIGPIPE, &act, NULL) != 0) {
    fprintf(stderr, PROG ": sigaction(SIGPIPE): %s\n", strerror(errno));
    return 1;
  }
  S->lfd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (S->lfd < 0) {
    fprintf(stderr, PROG ": socket: %s\n", strerror(errno));
    return 1;
  }
  int one = 1;
  if (setsockopt(S->lfd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
      bind(S->lfd, (struct sockaddr *)&sa, sizeof sa) != 0 || listen(S->lfd, 4) != 0) {
    fprintf(stderr, PROG ": listen on %s:%ld: %s\n", S->listen_addr, S->port, strerror(errno));
    if (close(S->lfd) != 0) fprintf(stderr, PROG ": close: %s\n", strerror(errno));
    return 1;
  }
  scd_say("serving %s on %s:%ld", S->iface, S->listen_addr, S->port);
  return 0;
}

/* What the client sent, the bus frames due to it, what waits to be sent. 1: it is gone and
   --once ends the server. */
static int serve_client(server *S, scd_client *c, short re, int can_ready) {
  const char *gone = NULL;
  if (re & POLLIN) {
    ssize_t r = recv(c->fd, c->in + c->in_len, IN_CAP - c->in_len, MSG_DONTWAIT);
    if (r == 0) gone = "client closed the connection";
    else if (r < 0 && errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) gone = strerror(errno);
    else if (r > 0) {
      c->in_len += (size_t)r;
      if (scd_handle_input(c, S->iface, S->holdoff_ms) != 0) gone = "protocol error";
    }
  } else if (re & (POLLERR | POLLHUP | POLLNVAL)) {
    gone = "connection error";
  }
  if (!gone && can_ready && c->can_fd >= 0) scd_forward_bus(c);
  if (!gone && c->out_len && scd_flush_out(c) != 0) gone = "send failed";
  if (!gone) return 0;
  scd_client_close(c, gone);
  return S->once;
}

/* A connection on the listening socket: the client, or refused while one is served. -1: accept failed. */
static int accept_client(server *S, scd_client *c) {
  struct sockaddr_in peer;
  socklen_t pl = sizeof peer;
  int fd = accept4(S->lfd, (struct sockaddr *)&peer, &pl, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) {
    if (errno == EINTR || errno == EAGAIN || errno == ECONNABORTED) return 0;
    fprintf(stderr, PROG ": accept: %s\n", strerror(errno));
    return -1;
  }
  if (c->fd >= 0) {
    static const char busy[] = "< error busy: one client at a time >";
    scd_st.busy_refused++;
    if (send(fd, busy, sizeof busy - 1, MSG_NOSIGNAL | MSG_DONTWAIT) < 0)
      fprintf(stderr, PROG ": send to a refused client: %s\n", strerror(errno));
    if (close(fd) != 0) fprintf(stderr, PROG ": close: %s\n", strerror(errno));
    return 0;
  }
  c->fd = fd;
  char ip[INET_ADDRSTRLEN];
  if (!inet_ntop(AF_INET, &peer.sin_addr, ip, sizeof ip)) snprintf(ip, sizeof ip, "?");
  snprintf(c->peer, sizeof c->peer, "%s:%u", ip, (unsigned)ntohs(peer.sin_port));
  int one = 1;
  if (setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) != 0)
    fprintf(stderr, PROG ": TCP_NODELAY: %s (going on)\n", strerror(errno));
  scd_st.clients++;
  S->served = 1;
  scd_say("client %s connected", c->peer);
  if (scd_reply(c, "< hi >") != 0) scd_client_close(c, "send failed");
  return 0;
}

/* Poll the listening socket, the client and (after the holdoff) the bus until a signal, --once's
   client leaving, --accept-timeout or an error (S->status). */
static void serve(server *S, scd_client *c) {
  while (running) {
    struct pollfd p[3];
    int np = 0, i_l, i_c = -1, i_can = -1;
    int timeout_ms = -1;
    i_l = np;
    p[np++] = (struct pollfd){.fd = S->lfd, .events = POLLIN};
    if (c->fd >= 0) {
      i_c = np;
      p[np++] = (struct pollfd){.fd = c->fd, .events = (short)(POLLIN | (c->out_len ? POLLOUT : 0))};
      if (c->can_fd >= 0) {
        double wait = c->raw_since + 1e-3 * (double)S->holdoff_ms - scd_now_mono();
        if (wait > 0) timeout_ms = (int)(wait * 1e3) + 1;
        else { i_can = np; p[np++] = (struct pollfd){.fd = c->can_fd, .events = POLLIN}; }
      }
    } else if (S->accept_timeout > 0 && !S->served) {
      double left = S->t_start + (double)S->accept_timeout - scd_now_mono();
      if (left <= 0) {
        fprintf(stderr, PROG ": no client within %ld s\n", S->accept_timeout);
        S->status = 3;
        return;
      }
      timeout_ms = (int)(left * 1e3) + 1;
    }
    int n = poll(p, (nfds_t)np, timeout_ms);
    if (n < 0) {
      if (errno == EINTR) continue;
      fprintf(stderr, PROG ": poll: %s\n", strerror(errno));
      S->status = 1;
      return;
    }
    /* the client first: a client that closed and reconnects at once must find the place free */
    if (i_c >= 0 && c->fd >= 0 && serve_client(S, c, p[i_c].revents, i_can >= 0 && (p[i_can].revents & POLLIN))) return;
    if ((p[i_l].revents & POLLIN) && accept_client(S, c) != 0) {
      S->status = 1;
      return;
    }
  }
}

int main(int argc, char **argv) {
  server S = {.iface = "vcan0", .listen_addr = "127.0.0.1", .port = 29536, .holdoff_ms = 100, .lfd = -1};
  int rc = parse_options(argc, argv, &S);
  if (rc >= 0) return rc;
  if ((rc = open_server(&S)) != 0) return rc;
  static scd_client c;
  scd_client_reset(&c);
  S.t_start = scd_now_mono();
  serve(&S, &c);
  if (c.fd >= 0) scd_client_close(&c, running ? "exiting" : "signal");
  if (close(S.lfd) != 0) fprintf(stderr, PROG ": close: %s\n", strerror(errno));
  fprintf(stderr,
          PROG ": %lld client(s) (%lld refused busy); bus -> client %lld frames (%lld dropped: client too slow, "
          "%lld RTR/error not forwarded); client -> bus %lld frames (%lld write errors, %lld commands ignored)\n",
          scd_st.clients, scd_st.busy_refused, scd_st.bus_to_tcp, scd_st.dropped_slow, scd_st.dropped_rtr, scd_st.tcp_to_bus,
          scd_st.bus_write_errors, scd_st.malformed);
  return S.status;
}
