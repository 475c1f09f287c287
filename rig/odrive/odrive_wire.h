/* The ODrive CAN Simple wire format, shared by the plant's side (odrive_can.c) and the host's
 * (odrive_client.c): 11-bit id = node << 5 | cmd, little-endian payloads, float32 byte-wise so
 * that the code does not depend on the host's byte order. Internal to rig/. */
#ifndef WMR_RIG_ODRIVE_WIRE_H
#define WMR_RIG_ODRIVE_WIRE_H

#include <linux/can.h>
#include <stdint.h>
#include <string.h>

#include "odrive_defs.h"

static inline void put_u32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)((v >> 8) & 0xFFu);
  p[2] = (uint8_t)((v >> 16) & 0xFFu);
  p[3] = (uint8_t)((v >> 24) & 0xFFu);
}

static inline uint32_t get_u32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static inline void put_i16(uint8_t *p, int16_t v) {
  uint16_t u = (uint16_t)v;
  p[0] = (uint8_t)(u & 0xFFu);
  p[1] = (uint8_t)(u >> 8);
}

static inline int16_t get_i16(const uint8_t *p) {
  uint16_t u = (uint16_t)(p[0] | p[1] << 8);
  return (int16_t)(u >= 0x8000u ? (int)u - 0x10000 : (int)u);
}

/* float32 <-> its IEEE 754 bit pattern (memcpy between same-size objects: no aliasing issue) */
static inline void put_f32(uint8_t *p, float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  put_u32(p, u);
}

static inline float get_f32(const uint8_t *p) {
  uint32_t u = get_u32(p);
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

_Static_assert(sizeof(float) == 4, "float must be IEEE 754 binary32");


static inline int node_ok(int node_id) { return node_id >= 0 && node_id <= WMR_ODRV_MAX_NODE; }
/* payload length of a received frame: classic CAN DLC 9..15 means 8 bytes */
static inline int frame_len(const struct can_frame *f) {
  return f->len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f->len;
}

static inline void frame_start(struct can_frame *out, canid_t id, int len) {
  memset(out, 0, sizeof *out);
  out->can_id = id;
  out->len = (uint8_t)len;
}

static inline canid_t odrv_id(int node_id, int cmd) {
  return (canid_t)((unsigned)node_id << 5 | (unsigned)cmd);
}

#endif
