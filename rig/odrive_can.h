/* ODrive "CAN Simple" (firmware 0.6) codec for the plant's SocketCAN endpoint, plus the candump
 * text-log format. See rig/wmr.dbc for the same frames as a DBC file.
 *
 * Why this module exists: the real-time plant pretends to be three ODrive axes on one CAN bus, so
 * that a controller written for real motor drives runs unchanged against the simulation. This
 * file is the protocol only. It is pure: no sockets, no I/O, no allocation, no global state. The
 * rig owns the socket, reads a frame, calls wmr_odrv_handle, and then does what the returned
 * event says (advance the plant on SYNC, answer an encoder request). A controller under test uses
 * the wmr_odrv_cmd_* builders and wmr_odrv_parse_* parsers.
 *
 * Wire format: 11-bit standard identifier = node_id << 5 | cmd_id (node_id 0..63, cmd_id 0..31),
 * little-endian payloads, float32 in IEEE 754 binary32 (encoded byte-wise: endian-independent).
 *
 *   plant receives                          id         payload (bytes)
 *   Set_Input_Torque                         node|0x0E  0-3 float32 Input_Torque [N m]
 *   Set_Axis_State                           node|0x07  0-3 uint32 Axis_Requested_State (1 or 8)
 *   Estop                                    node|0x02  none
 *   Clear_Errors                             node|0x18  0 uint8 Identify (optional, ignored)
 *   Get_Encoder_Estimates request (RTR)      node|0x09  none (RTR frame, any DLC)
 *   CANopen SYNC                             0x080      any (not node-addressed)
 *   plant sends
 *   Heartbeat                                node|0x01  0-3 uint32 Axis_Error, 4 uint8 Axis_State,
 *                                                       5 uint8 Procedure_Result (always 0 =
 *                                                       SUCCESS: the plant runs no procedures),
 *                                                       6 uint8 bit 0 Trajectory_Done_Flag (always
 *                                                       1: there is no trajectory in torque mode),
 *                                                       7 reserved 0; DLC 8
 *   Get_Encoder_Estimates                    node|0x09  0-3 float32 Pos_Estimate [rev],
 *                                                       4-7 float32 Vel_Estimate [rev/s]; DLC 8
 *
 * Axes: axis 0 = theta_1 (rear wheel 1, platform +x_p side), axis 1 = theta_2 (rear wheel 2),
 * axis 2 = phi_3 (steering of the front wheel); default node ids 0, 1, 2.
 *
 * Lengths: ODrive's own DBC declares command frames with DLC 8 (payload first, zeros after) while
 * many scripts send only the payload bytes, so any DLC >= the payload size is accepted and the
 * bytes after the payload are not looked at. A DLC field above 8 (classic CAN DLC 9..15) means 8
 * data bytes. 0x080 (SYNC) is also node 4's cmd 0 (Get_Version), which the plant does not
 * implement: id 0x080 always means SYNC, and node 4 stays usable for everything else. */
#ifndef WMR_RIG_ODRIVE_CAN_H
#define WMR_RIG_ODRIVE_CAN_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_ODRV_NAXES 3
#define WMR_ODRV_MAX_NODE 63

/* cmd_id values (the low 5 bits of the identifier) */
#define WMR_ODRV_CMD_HEARTBEAT 0x01
#define WMR_ODRV_CMD_ESTOP 0x02
#define WMR_ODRV_CMD_SET_AXIS_STATE 0x07
#define WMR_ODRV_CMD_GET_ENCODER_ESTIMATES 0x09
#define WMR_ODRV_CMD_SET_INPUT_TORQUE 0x0E
#define WMR_ODRV_CMD_CLEAR_ERRORS 0x18
#define WMR_ODRV_SYNC_ID 0x080 /* CANopen SYNC, standard id */

/* ODrive 0.6 AxisState values the plant uses (the only two it accepts in Set_Axis_State) */
#define WMR_ODRV_STATE_IDLE 1u
#define WMR_ODRV_STATE_CLOSED_LOOP_CONTROL 8u

/* ODrive 0.6 ODriveError bits the plant may report in Heartbeat.Axis_Error */
#define WMR_ODRV_ERR_WATCHDOG_TIMER_EXPIRED 0x01000000u
#define WMR_ODRV_ERR_ESTOP_REQUESTED 0x02000000u

/* wmr_odrv_event.result */
enum { WMR_ODRV_ACCEPTED = 0, WMR_ODRV_IGNORED = 1, WMR_ODRV_REJECTED = 2 };

/* wmr_odrv_event.reason: why a frame was rejected (WMR_ODRV_R_NONE if accepted or ignored) */
enum {
  WMR_ODRV_R_NONE = 0,
  WMR_ODRV_R_SHORT,         /* DLC shorter than the command's payload */
  WMR_ODRV_R_UNKNOWN,       /* cmd_id (or RTR of a cmd_id) the plant does not implement */
  WMR_ODRV_R_NONFINITE,     /* NaN or +-inf float payload */
  WMR_ODRV_R_RANGE,         /* |Input_Torque| > the bus' torque limit (never clamped) */
  WMR_ODRV_R_STATE,         /* Axis_Requested_State other than IDLE (1) or CLOSED_LOOP (8) */
  WMR_ODRV_R_IMPERSONATION, /* a data frame with an id only the plant may send (our node's
                               Heartbeat or Get_Encoder_Estimates): another sender on the bus */
  WMR_ODRV_R_COUNT
};

/* One simulated ODrive axis. Why public: the rig reads it to fill its status channel. Writing it
   directly is allowed but wmr_odrv_disarm is the intended way to latch a fault. */
typedef struct {
  int node_id;             /* 0..63 */
  uint32_t axis_state;     /* WMR_ODRV_STATE_IDLE (after init) or ..._CLOSED_LOOP_CONTROL */
  uint32_t axis_error;     /* latched WMR_ODRV_ERR_* bits; != 0 => IDLE, no torque, and
                              Set_Axis_State 8 is refused until Clear_Errors */
  float torque_setpoint;   /* last accepted Input_Torque [N m], finite, |.| <= limit */
  long long torque_updates; /* number of accepted Set_Input_Torque frames (a watchdog's input) */
} wmr_odrv_axis;

/* The plant's side of one CAN bus: three axes and the frame counters. The counters always satisfy
   rx == accepted + rejected + ignored and rejected == sum of rej[1..WMR_ODRV_R_COUNT-1]. */
typedef struct {
  wmr_odrv_axis axis[WMR_ODRV_NAXES];
  double torque_limit; /* N m, finite > 0, applies to every axis */
  long long rx, accepted, rejected, ignored;
  long long rej[WMR_ODRV_R_COUNT]; /* per reason, indexed by WMR_ODRV_R_*; rej[0] stays 0 */
} wmr_odrv_bus;

/* What wmr_odrv_handle found, and what the caller must do about it. */
typedef struct {
  int result;          /* WMR_ODRV_ACCEPTED / _IGNORED / _REJECTED */
  int reason;          /* WMR_ODRV_R_*; WMR_ODRV_R_NONE unless rejected */
  int axis;            /* index 0..2 of the addressed axis; -1 for SYNC and ignored frames */
  int cmd;             /* cmd_id of a node-addressed frame (ours or not), -1 otherwise */
  int sync;            /* 1: CANopen SYNC, advance the plant one period (lockstep mode) */
  int encoder_request; /* 1: send wmr_odrv_encoder(b->axis[axis].node_id, ...) now */
} wmr_odrv_event;

/* Sets up a bus: node_ids[k] is axis k's node id (NULL: the defaults 0, 1, 2), all axes IDLE, no
   error, zero setpoints and counters. Returns 0; -1 (and *b zeroed) if an id is outside 0..63,
   two ids are equal, or torque_limit is not finite > 0. */
int wmr_odrv_bus_init(wmr_odrv_bus *b, const int node_ids[WMR_ODRV_NAXES], double torque_limit);

/* Classifies one received frame, applies it to the axes and counts it. ev may be NULL. Rules, in
   this order: error frames (CAN_ERR_FLAG) and extended ids (CAN_EFF_FLAG) are ignored; id 0x080
   is SYNC (any DLC; accepted, ev->sync = 1) unless it is an RTR frame (ignored); frames for node
   ids not on this bus are ignored; for our nodes:
   - Set_Input_Torque: needs DLC >= 4, a finite value, |tau| <= torque_limit; stores the setpoint
     in any state (ODrive does; it only acts in closed loop).
   - Set_Axis_State: needs DLC >= 4 and state 1 or 8. 1 -> IDLE. 8 -> CLOSED_LOOP_CONTROL unless
     an error is latched, in which case the frame is accepted but the axis stays IDLE (as an ODrive
     refuses to arm with an error; the heartbeat shows why).
   - Estop: any DLC; latches ESTOP_REQUESTED, goes IDLE, zeroes the setpoint (so a stale torque
     cannot come back after recovery).
   - Clear_Errors: any DLC (byte 0, Identify, is ignored); clears axis_error; the axis stays IDLE
     until a Set_Axis_State 8.
   - RTR of Get_Encoder_Estimates (any DLC): accepted, ev->encoder_request = 1. Any other RTR
     frame: rejected as unknown.
   - Heartbeat or Get_Encoder_Estimates data frames: rejected as impersonation.
   - any other cmd_id: rejected as unknown. */
void wmr_odrv_handle(wmr_odrv_bus *b, const struct can_frame *f, wmr_odrv_event *ev);

/* The torque the plant must apply to axis k [N m]: the setpoint in CLOSED_LOOP_CONTROL with no
   latched error, 0 otherwise (and 0 for k outside 0..2). Why: the one place that decides whether
   a command reaches the solver. */
double wmr_odrv_effective_torque(const wmr_odrv_bus *b, int axis);

/* Latches error bits on axis k (e.g. WMR_ODRV_ERR_WATCHDOG_TIMER_EXPIRED from the rig's watchdog),
   goes IDLE and zeroes the setpoint, exactly like Estop does with ESTOP_REQUESTED. Why: a fault
   found outside the bus must show in the heartbeat and need the same Clear_Errors recovery.
   Returns 0; -1 if k is outside 0..2 or error is 0. */
int wmr_odrv_disarm(wmr_odrv_bus *b, int axis, uint32_t error);

/* ---- frames the plant sends. Builders return 0, or -1 on a bad argument (then *out is not
   modified); unused data bytes are zero. */

/* Heartbeat of axis k (DLC 8, layout above). -1 if k is outside 0..2. */
int wmr_odrv_heartbeat(const wmr_odrv_bus *b, int axis, struct can_frame *out);

/* Get_Encoder_Estimates answer/cyclic frame (DLC 8): position [rev] and velocity [rev/s], rounded
   to float32. -1 if node_id is outside 0..63 or a value is not finite or overflows float32 (the
   plant must never put inf/NaN on the bus). Joint angle [rad] / (2 pi) = rev. */
int wmr_odrv_encoder(int node_id, double pos_rev, double vel_rev_s, struct can_frame *out);

/* ---- client side, for a controller under test. No value checks on purpose: tests craft NaN, out
   of range torques and unsupported states with them. -1 only for node_id outside 0..63 (and a
   torque dlc outside 4..8). */

/* Set_Input_Torque with DLC dlc (4 = payload only, 8 = ODrive DBC style; 4..8 allowed). */
int wmr_odrv_cmd_torque(int node_id, float tau, int dlc, struct can_frame *out);
/* Set_Axis_State, DLC 4. */
int wmr_odrv_cmd_axis_state(int node_id, uint32_t state, struct can_frame *out);
/* Estop, DLC 0. */
int wmr_odrv_cmd_estop(int node_id, struct can_frame *out);
/* Clear_Errors, DLC 1, Identify = 0. */
int wmr_odrv_cmd_clear_errors(int node_id, struct can_frame *out);
/* CANopen SYNC (id 0x080, DLC 0): the lockstep "advance one period". Always 0. */
int wmr_odrv_cmd_sync(struct can_frame *out);
/* RTR request of Get_Encoder_Estimates, DLC 0. */
int wmr_odrv_encoder_request(int node_id, struct can_frame *out);

/* Parse a Heartbeat: 0 if f is a standard-id data frame with cmd_id 0x01 and DLC 8, else -1.
   Any output pointer may be NULL. */
int wmr_odrv_parse_heartbeat(const struct can_frame *f, int *node, uint32_t *axis_error,
                             uint8_t *axis_state);
/* Parse a Get_Encoder_Estimates data frame (DLC 8): 0 or -1 as above; outputs may be NULL. */
int wmr_odrv_parse_encoder(const struct can_frame *f, int *node, float *pos_rev,
                           float *vel_rev_s);

/* Short fixed text for a WMR_ODRV_R_* value ("too short", ...), "?" for anything else. */
const char *wmr_odrv_reason_str(int reason);

/* ---- candump -L text log, one frame a line, as can-utils' candump -L writes and canplayer /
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
