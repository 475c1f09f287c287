/* ODrive "CAN Simple" codec and candump log format: see odrive_can.h. */
#include "odrive_can.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------ byte-wise LE helpers */

static void put_u32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)((v >> 24) & 0xFFu);
}

static uint32_t get_u32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* float32 <-> its IEEE 754 bit pattern (memcpy between same-size objects: no aliasing issue) */
static void put_f32(uint8_t *p, float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  put_u32(p, u);
}

static float get_f32(const uint8_t *p) {
  uint32_t u = get_u32(p);
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

_Static_assert(sizeof(float) == 4, "float must be IEEE 754 binary32");

static int node_ok(int node_id) { return node_id >= 0 && node_id <= WMR_ODRV_MAX_NODE; }

/* payload length of a received frame: classic CAN DLC 9..15 means 8 bytes */
static int frame_len(const struct can_frame *f) {
  return f->len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f->len;
}

static void frame_start(struct can_frame *out, canid_t id, int len) {
  memset(out, 0, sizeof *out);
  out->can_id = id;
  out->len = (uint8_t)len;
}

static canid_t odrv_id(int node_id, int cmd) {
  return (canid_t)((unsigned)node_id << 5 | (unsigned)cmd);
}

/* ------------------------------------------------------------------ plant side */

int wmr_odrv_bus_init(wmr_odrv_bus *b, const int node_ids[WMR_ODRV_NAXES], double torque_limit) {
  static const int defaults[WMR_ODRV_NAXES] = {0, 1, 2};
  memset(b, 0, sizeof *b);
  if (!node_ids) node_ids = defaults;
  if (!isfinite(torque_limit) || !(torque_limit > 0)) return -1;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    if (!node_ok(node_ids[k])) return -1;
    for (int j = 0; j < k; j++)
      if (node_ids[j] == node_ids[k]) return -1;
  }
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    b->axis[k].node_id = node_ids[k];
    b->axis[k].axis_state = WMR_ODRV_STATE_IDLE;
  }
  b->torque_limit = torque_limit;
  return 0;
}

static void latch(wmr_odrv_axis *a, uint32_t error) {
  a->axis_error |= error;
  a->axis_state = WMR_ODRV_STATE_IDLE;
  a->torque_setpoint = 0.0f;
}

/* applies one frame for our axis a; returns WMR_ODRV_R_NONE if accepted, else the reason */
static int apply(const wmr_odrv_bus *b, wmr_odrv_axis *a, const struct can_frame *f, int cmd,
                 int *encoder_request) {
  int len = frame_len(f);
  if (f->can_id & CAN_RTR_FLAG) {
    if (cmd != WMR_ODRV_CMD_GET_ENCODER_ESTIMATES) return WMR_ODRV_R_UNKNOWN;
    *encoder_request = 1;
    return WMR_ODRV_R_NONE;
  }
  switch (cmd) {
  case WMR_ODRV_CMD_SET_INPUT_TORQUE: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    float tau = get_f32(f->data);
    if (!isfinite(tau)) return WMR_ODRV_R_NONFINITE;
    if (fabs((double)tau) > b->torque_limit) return WMR_ODRV_R_RANGE;
    a->torque_setpoint = tau;
    a->torque_updates++;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_SET_AXIS_STATE: {
    if (len < 4) return WMR_ODRV_R_SHORT;
    uint32_t s = get_u32(f->data);
    if (s == WMR_ODRV_STATE_IDLE)
      a->axis_state = WMR_ODRV_STATE_IDLE;
    else if (s == WMR_ODRV_STATE_CLOSED_LOOP_CONTROL) {
      if (a->axis_error == 0) a->axis_state = WMR_ODRV_STATE_CLOSED_LOOP_CONTROL;
    } else
      return WMR_ODRV_R_STATE;
    return WMR_ODRV_R_NONE;
  }
  case WMR_ODRV_CMD_ESTOP:
    latch(a, WMR_ODRV_ERR_ESTOP_REQUESTED);
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_CLEAR_ERRORS:
    a->axis_error = 0;
    return WMR_ODRV_R_NONE;
  case WMR_ODRV_CMD_HEARTBEAT:
  case WMR_ODRV_CMD_GET_ENCODER_ESTIMATES:
    return WMR_ODRV_R_IMPERSONATION;
  default:
    return WMR_ODRV_R_UNKNOWN;
  }
}

void wmr_odrv_handle(wmr_odrv_bus *b, const struct can_frame *f, wmr_odrv_event *ev) {
  wmr_odrv_event e = {WMR_ODRV_IGNORED, WMR_ODRV_R_NONE, -1, -1, 0, 0};
  b->rx++;
  canid_t id = f->can_id;
  if (!(id & (CAN_ERR_FLAG | CAN_EFF_FLAG))) {
    canid_t sid = id & CAN_SFF_MASK;
    if (sid == WMR_ODRV_SYNC_ID) {
      if (!(id & CAN_RTR_FLAG)) {
        e.result = WMR_ODRV_ACCEPTED;
        e.sync = 1;
      }
    } else {
      int node = (int)(sid >> 5), cmd = (int)(sid & 0x1Fu);
      e.cmd = cmd;
      for (int k = 0; k < WMR_ODRV_NAXES; k++)
        if (b->axis[k].node_id == node) e.axis = k;
      if (e.axis >= 0) {
        e.reason = apply(b, &b->axis[e.axis], f, cmd, &e.encoder_request);
        e.result = e.reason == WMR_ODRV_R_NONE ? WMR_ODRV_ACCEPTED : WMR_ODRV_REJECTED;
      }
    }
  }
  if (e.result == WMR_ODRV_ACCEPTED)
    b->accepted++;
  else if (e.result == WMR_ODRV_REJECTED) {
    b->rejected++;
    b->rej[e.reason]++;
  } else
    b->ignored++;
  if (ev) *ev = e;
}

double wmr_odrv_effective_torque(const wmr_odrv_bus *b, int axis) {
  if (axis < 0 || axis >= WMR_ODRV_NAXES) return 0.0;
  const wmr_odrv_axis *a = &b->axis[axis];
  if (a->axis_state != WMR_ODRV_STATE_CLOSED_LOOP_CONTROL || a->axis_error != 0) return 0.0;
  return (double)a->torque_setpoint;
}

int wmr_odrv_disarm(wmr_odrv_bus *b, int axis, uint32_t error) {
  if (axis < 0 || axis >= WMR_ODRV_NAXES || error == 0) return -1;
  latch(&b->axis[axis], error);
  return 0;
}

int wmr_odrv_heartbeat(const wmr_odrv_bus *b, int axis, struct can_frame *out) {
  if (axis < 0 || axis >= WMR_ODRV_NAXES) return -1;
  const wmr_odrv_axis *a = &b->axis[axis];
  if (!node_ok(a->node_id)) return -1;
  frame_start(out, odrv_id(a->node_id, WMR_ODRV_CMD_HEARTBEAT), 8);
  put_u32(out->data, a->axis_error);
  out->data[4] = (uint8_t)a->axis_state;
  out->data[5] = 0; /* Procedure_Result SUCCESS */
  out->data[6] = 1; /* Trajectory_Done_Flag */
  out->data[7] = 0;
  return 0;
}

static int f32_ok(double x) { return isfinite(x) && fabs(x) <= (double)FLT_MAX; }

int wmr_odrv_encoder(int node_id, double pos_rev, double vel_rev_s, struct can_frame *out) {
  if (!node_ok(node_id) || !f32_ok(pos_rev) || !f32_ok(vel_rev_s)) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES), 8);
  put_f32(out->data, (float)pos_rev);
  put_f32(out->data + 4, (float)vel_rev_s);
  return 0;
}

/* ------------------------------------------------------------------ client side */

int wmr_odrv_cmd_torque(int node_id, float tau, int dlc, struct can_frame *out) {
  if (!node_ok(node_id) || dlc < 4 || dlc > CAN_MAX_DLEN) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_INPUT_TORQUE), dlc);
  put_f32(out->data, tau);
  return 0;
}

int wmr_odrv_cmd_axis_state(int node_id, uint32_t state, struct can_frame *out) {
  if (!node_ok(node_id)) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_SET_AXIS_STATE), 4);
  put_u32(out->data, state);
  return 0;
}

int wmr_odrv_cmd_estop(int node_id, struct can_frame *out) {
  if (!node_ok(node_id)) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_ESTOP), 0);
  return 0;
}

int wmr_odrv_cmd_clear_errors(int node_id, struct can_frame *out) {
  if (!node_ok(node_id)) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_CLEAR_ERRORS), 1);
  return 0;
}

int wmr_odrv_cmd_sync(struct can_frame *out) {
  frame_start(out, WMR_ODRV_SYNC_ID, 0);
  return 0;
}

int wmr_odrv_encoder_request(int node_id, struct can_frame *out) {
  if (!node_ok(node_id)) return -1;
  frame_start(out, odrv_id(node_id, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES) | CAN_RTR_FLAG, 0);
  return 0;
}

/* a standard-id data frame with this cmd_id and DLC 8; *node gets its node id */
static int is_data8(const struct can_frame *f, int cmd, int *node) {
  if (f->can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG | CAN_RTR_FLAG)) return 0;
  if (f->len != 8 || (int)(f->can_id & 0x1Fu) != cmd) return 0;
  if (node) *node = (int)((f->can_id & CAN_SFF_MASK) >> 5);
  return 1;
}

int wmr_odrv_parse_heartbeat(const struct can_frame *f, int *node, uint32_t *axis_error,
                             uint8_t *axis_state) {
  if (!is_data8(f, WMR_ODRV_CMD_HEARTBEAT, node)) return -1;
  if (axis_error) *axis_error = get_u32(f->data);
  if (axis_state) *axis_state = f->data[4];
  return 0;
}

int wmr_odrv_parse_encoder(const struct can_frame *f, int *node, float *pos_rev,
                           float *vel_rev_s) {
  if (!is_data8(f, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES, node)) return -1;
  if (pos_rev) *pos_rev = get_f32(f->data);
  if (vel_rev_s) *vel_rev_s = get_f32(f->data + 4);
  return 0;
}

const char *wmr_odrv_reason_str(int reason) {
  switch (reason) {
  case WMR_ODRV_R_NONE: return "none";
  case WMR_ODRV_R_SHORT: return "too short";
  case WMR_ODRV_R_UNKNOWN: return "unknown command";
  case WMR_ODRV_R_NONFINITE: return "non-finite";
  case WMR_ODRV_R_RANGE: return "out of range";
  case WMR_ODRV_R_STATE: return "unsupported state";
  case WMR_ODRV_R_IMPERSONATION: return "impersonation";
  default: return "?";
  }
}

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
