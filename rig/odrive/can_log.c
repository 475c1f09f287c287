/* candump -L log lines: see can_log.h. */
#include "can_log.h"

#include <stdint.h>
#include <string.h>

/* ------------------------------------------------------------------ candump -L log lines */

#define IFACE_MAX 15 /* IFNAMSIZ - 1 */

static const char hexdig[] = "0123456789ABCDEF";

static int iface_ok(const char *s, size_t len) {
  if (len == 0 || len > IFACE_MAX) return 0;
  for (size_t i = 0; i < len; i++)
    if ((unsigned char)s[i] <= ' ' || (unsigned char)s[i] == 0x7F) return 0;
  return 1;
}

/* appends to buf[*pos], keeping room for the NUL; 0 if it does not fit */
static int put_ch(char *buf, size_t n, size_t *pos, char c) {
  if (*pos + 1 >= n) return 0;
  buf[(*pos)++] = c;
  return 1;
}

static int put_hex(char *buf, size_t n, size_t *pos, unsigned long long v, int digits) {
  for (int i = digits - 1; i >= 0; i--)
    if (!put_ch(buf, n, pos, hexdig[(v >> (4 * i)) & 0xFu])) return 0;
  return 1;
}

/* decimal, at least min digits (zero padded) */
static int put_dec(char *buf, size_t n, size_t *pos, unsigned long long v, int min) {
  char tmp[24];
  int k = 0;
  do {
    tmp[k++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  while (k < min) tmp[k++] = '0';
  while (k > 0)
    if (!put_ch(buf, n, pos, tmp[--k])) return 0;
  return 1;
}

int wmr_can_log_format(char *buf, size_t n, long long sec, long usec, const char *iface,
                       const struct can_frame *f) {
  if (!buf || n == 0) return -1;
  buf[0] = '\0';
  if (!iface || !f || sec < 0 || usec < 0 || usec > 999999) return -1;
  size_t ilen = strlen(iface);
  if (!iface_ok(iface, ilen) || f->len > CAN_MAX_DLEN) return -1;
  canid_t id = f->can_id;
  int rtr = (id & CAN_RTR_FLAG) != 0;
  size_t pos = 0;
  int ok = put_ch(buf, n, &pos, '(') && put_dec(buf, n, &pos, (unsigned long long)sec, 10) &&
           put_ch(buf, n, &pos, '.') && put_dec(buf, n, &pos, (unsigned long long)usec, 6) &&
           put_ch(buf, n, &pos, ')') && put_ch(buf, n, &pos, ' ');
  for (size_t i = 0; ok && i < ilen; i++) ok = put_ch(buf, n, &pos, iface[i]);
  ok = ok && put_ch(buf, n, &pos, ' ');
  if (id & CAN_ERR_FLAG) {
    if (rtr || (id & CAN_EFF_FLAG)) ok = 0;
    ok = ok && put_hex(buf, n, &pos, id & (CAN_ERR_MASK | CAN_ERR_FLAG), 8);
  } else if (id & CAN_EFF_FLAG) {
    ok = ok && put_hex(buf, n, &pos, id & CAN_EFF_MASK, 8);
  } else {
    if ((id & ~CAN_RTR_FLAG) > CAN_SFF_MASK) ok = 0;
    ok = ok && put_hex(buf, n, &pos, id & CAN_SFF_MASK, 3);
  }
  ok = ok && put_ch(buf, n, &pos, '#');
  if (rtr) {
    ok = ok && put_ch(buf, n, &pos, 'R');
    if (f->len) ok = ok && put_ch(buf, n, &pos, (char)('0' + f->len));
  } else {
    for (int i = 0; ok && i < f->len; i++) ok = put_hex(buf, n, &pos, f->data[i], 2);
  }
  if (!ok) {
    buf[0] = '\0';
    return -1;
  }
  buf[pos] = '\0';
  return (int)pos;
}

static int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

int wmr_can_log_parse(const char *line, long long *sec, long *usec, char *iface, size_t ifn,
                      struct can_frame *f) {
  if (!line || !sec || !usec || !iface || !f) return -1;
  const char *p = line;
  /* (SEC.USEC) */
  if (*p++ != '(') return -1;
  long long s = 0;
  int nd = 0;
  while (is_digit(*p)) {
    if (++nd > 18) return -1; /* keeps s below LLONG_MAX */
    s = s * 10 + (*p++ - '0');
  }
  if (nd == 0 || *p++ != '.') return -1;
  long u = 0;
  for (int i = 0; i < 6; i++) {
    if (!is_digit(*p)) return -1;
    u = u * 10 + (*p++ - '0');
  }
  if (*p++ != ')' || *p++ != ' ') return -1;
  /* IFACE */
  const char *is = p;
  while (*p && *p != ' ') p++;
  size_t ilen = (size_t)(p - is);
  if (!iface_ok(is, ilen) || ilen + 1 > ifn || *p++ != ' ') return -1;
  /* FRAME */
  struct can_frame fr;
  memset(&fr, 0, sizeof fr);
  int idd = 0;
  unsigned long v = 0;
  while (hexval(p[idd]) >= 0 && idd < 9) v = v << 4 | (unsigned long)hexval(p[idd++]);
  if (p[idd] != '#') return -1;
  if (idd == 3) {
    if (v > CAN_SFF_MASK) return -1; /* 3 hex digits reach 0xFFF; a standard id has 11 bits */
    fr.can_id = (canid_t)v;
  } else if (idd == 8) {
    if (v & (CAN_EFF_FLAG | CAN_RTR_FLAG)) return -1;
    fr.can_id = (canid_t)v;
    if (!(v & CAN_ERR_FLAG)) fr.can_id |= CAN_EFF_FLAG;
  } else {
    return -1;
  }
  p += idd + 1;
  if (*p == 'R' || *p == 'r') {
    if (fr.can_id & CAN_ERR_FLAG) return -1;
    fr.can_id |= CAN_RTR_FLAG;
    p++;
    if (*p >= '0' && *p <= '8') fr.len = (uint8_t)(*p++ - '0');
  } else {
    int len = 0;
    while (hexval(p[0]) >= 0) {
      if (len == CAN_MAX_DLEN || hexval(p[1]) < 0) return -1;
      fr.data[len++] = (uint8_t)(hexval(p[0]) << 4 | hexval(p[1]));
      p += 2;
      if (*p == '.' && hexval(p[1]) >= 0) p++;
    }
    fr.len = (uint8_t)len;
  }
  if (*p == '\r') p++;
  if (*p == '\n') p++;
  if (*p != '\0') return -1;
  *sec = s;
  *usec = u;
  memcpy(iface, is, ilen);
  iface[ilen] = '\0';
  *f = fr;
  return 0;
}
