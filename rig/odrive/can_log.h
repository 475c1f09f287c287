/* The candump -L text log of a CAN bus: one frame a line, so that a rig's can.log round-trips
 * through can-utils (canplayer, log2asc) and the project's own readers. Pure: no I/O, no
 * allocation. */
#ifndef WMR_RIG_CAN_LOG_H
#define WMR_RIG_CAN_LOG_H

#include <linux/can.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* candump -L text log, one frame a line, as can-utils' candump -L writes and canplayer /
   log2asc read: "(SEC.USEC) IFACE FRAME", e.g. "(1700000000.123456) vcan0 00E#0000803F".
   FRAME: 3 hex digits for a standard id, 8 for an extended id (CAN_EFF_FLAG) or an error frame
   (CAN_ERR_FLAG set in the 8 digits), '#', then the data bytes as hex pairs (none for DLC 0), or
   'R' for an RTR frame followed by its DLC digit when it is not 0 ("029#R", "029#R8"). len8_dlc
   and CAN FD ("##") are not supported. */

/* Writes one line without a newline; returns its length, or -1 (buf holds "" if n > 0) if it does
   not fit in n bytes, sec < 0, usec outside 0..999999, iface is empty, longer than 15 or has a
   byte <= ' ', or the frame is invalid (DLC > 8, a standard id > 0x7FF, RTR on an error frame). */
int wmr_can_log_format(char *buf, size_t n, long long sec, long usec, const char *iface,
                       const struct can_frame *f);

/* Parses one line (a trailing "\n" or "\r\n" is allowed): 0, or -1 if malformed (then the outputs
   are unspecified). Strict: "(" digits "." exactly 6 digits ")" one space, iface (1..15 bytes,
   must fit in ifn with its NUL), one space, FRAME as above with optional '.' between data bytes,
   nothing after. Format then parse gives the same frame, time and iface back. */
int wmr_can_log_parse(const char *line, long long *sec, long *usec, char *iface, size_t ifn,
                      struct can_frame *f);

#ifdef __cplusplus
}
#endif

#endif
