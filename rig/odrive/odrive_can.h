/* Three emulated ODrive axes on one CAN bus ("CAN Simple" protocol, firmware 0.5.x or 0.6.x).
 * rig/odrive-0.5.dbc and rig/odrive-0.6.dbc describe the frames; docs/can.md is the reference
 * (every frame, every rule, and where the emulation differs from the firmware).
 *
 * Why this module exists: the real-time plant pretends to be three stock ODrive axes so that host
 * code written for real motor drives runs unchanged against the simulation: the same frames, the
 * same power-on configuration (the firmware's defaults, or a backup-config JSON), the same axis
 * state machine, watchdog and error latches, the same cyclic messages, and the ODrive's own
 * controller (input modes incl. the trapezoidal planner, position P -> velocity PI -> torque).
 * It is pure: no sockets, no I/O, no allocation, no global state; the caller supplies the clock.
 * The rig owns the socket: it hands every received frame to wmr_odrv_handle, answers what the
 * event asks for with wmr_odrv_reply, once per plant period calls wmr_odrv_update (the joint
 * estimates in, the torques out), then sends what wmr_odrv_cyclic says is due. A controller under
 * test uses the wmr_odrv_cmd_* builders and the wmr_odrv_parse_* parsers.
 *
 * Wire format: 11-bit standard identifier = node_id << 5 | cmd_id (node_id 0..63, cmd_id 0..31),
 * little-endian payloads, float32 in IEEE 754 binary32 (encoded byte-wise: endian-independent).
 * Request frames (Get_*) are RTR frames, or data frames with DLC 0, as the firmware accepts them.
 * Command frames may have any DLC from their payload size up (bytes after it are not read).
 *
 * Firmware facts the emulation follows (0.5.6 sources: Firmware/communication/can/can_simple.cpp,
 * MotorControl/axis.cpp, controller.cpp, trapTraj.cpp, main.cpp; 0.6.10: its CAN protocol
 * documentation, DBC, enums and flat_endpoints.json):
 *   - every frame addressed to an axis' node feeds its watchdog, whatever it is (can_simple.cpp
 *     feeds before it looks at the command); the watchdog is off by default (enable_watchdog =
 *     false) and, when on, checked in every state (main.cpp), so an idle axis latches it too;
 *   - the controller clamps an input torque to the torque limit (it is not refused);
 *   - Set_Axis_State loads a task chain: FULL_CALIBRATION_SEQUENCE runs MOTOR_CALIBRATION, then
 *     ENCODER_OFFSET_CALIBRATION (ENCODER_INDEX_SEARCH between them when use_index), then IDLE;
 *     any request, CLOSED_LOOP_CONTROL in CLOSED_LOOP_CONTROL too, ends the running state and
 *     starts the new one (a re-arm: setpoint at the estimate, integrator zero); an unsupported
 *     state latches INVALID_STATE (0.5 AxisError 0x1; 0.6 Procedure_Result INVALID_STATE);
 *   - a disarm zeroes the setpoints and the integrator (Controller::reset) and keeps input_vel and
 *     input_torque; arming sets input_pos and pos_setpoint to the estimate (position control);
 *   - 0.5 Clear_Errors clears every axis of the board; 0.6 also clears disarm_reason. */
#ifndef WMR_RIG_ODRIVE_CAN_H
#define WMR_RIG_ODRIVE_CAN_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>

#include "odrive_defs.h"
#include "odrive_frames.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A frame of the emulated protocol: a row of odrive_frames.h (written from the one frame table,
   rig/odrive/odrive_frames.py, where each field is explained). */
typedef struct {
  int cmd;          /* cmd_id 0..31 */
  int versions;     /* WMR_ODRV_IN_05 | WMR_ODRV_IN_06 */
  const char *name; /* ODrive's name, as in its DBC */
  int kind;         /* WMR_ODRV_KIND_*: who sends it */
  int min_dlc;      /* a command's shortest data frame the plant takes; 8 for the ODrive's own */
  int answered;     /* a command the ODrive answers (0.6 Address) */
  int data_request; /* a request that a data frame asks too (0.5 Get_Controller_Error) */
} wmr_odrv_frame;

/* The frame with this cmd_id in a protocol version (WMR_ODRV_PROTO_*), NULL if it has none. */
const wmr_odrv_frame *wmr_odrv_frame_of(int protocol, int cmd);
/* Row i of the table (0, 1, ...), NULL after the last. */
const wmr_odrv_frame *wmr_odrv_frame_at(int i);

/* wmr_odrv_event.result */
enum { WMR_ODRV_ACCEPTED = 0, WMR_ODRV_IGNORED = 1, WMR_ODRV_REJECTED = 2 };

/* wmr_odrv_event.reason: why a frame was rejected (WMR_ODRV_R_NONE if accepted or ignored), one
   row each: X(id, wmr_odrv_reason_str's text, meaning). The firmware rejects nothing but unknown
   commands (it reads whatever bytes are there); the others are the plant's own guards, each
   documented in docs/can.md as a difference. */
#define WMR_ODRV_REASONS(X)                                                                          \
  X(NONE, "none", "accepted or ignored")                                                             \
  X(SHORT, "too short", "DLC shorter than the command's payload (its min_dlc)")                      \
  X(UNKNOWN, "unknown command", "cmd_id (or RTR of a cmd_id) this protocol version does not have, "  \
    "or the plant does not emulate (0.5 Start_Anticogging, DFU)")                                    \
  X(NONFINITE, "non-finite", "NaN or +-inf float payload: never fed to the plant")                  \
  X(RANGE, "out of range", "a negative gain, current limit or trajectory limit, vel_limit <= 0, "   \
    "a node id above 63, an ADC gpio that does not exist")                                           \
  X(STATE, "not idle", "Reboot while not IDLE (0.6: \"requires the axis to be in IDLE\")")          \
  X(IMPERSONATION, "impersonation", "a data frame with an id only the plant may send (our node's "  \
    "Heartbeat, or a Get_* of the protocol such as Get_Encoder_Estimates with DLC > 0)")            \
  X(MODE, "unsupported mode", "Control_Mode VOLTAGE, Input_Mode MIX_CHANNELS or TUNING")
enum {
#define WMR_ODRV_REASON_ENUM(id, text, meaning) WMR_ODRV_R_##id,
  WMR_ODRV_REASONS(WMR_ODRV_REASON_ENUM)
#undef WMR_ODRV_REASON_ENUM
  WMR_ODRV_R_COUNT
};


/* One emulated ODrive axis. Public so that the rig can report it; change it only through the
   functions below. */
typedef struct {
  int node_id;               /* 0..63; 0.6: 63 = WMR_ODRV_BROADCAST_NODE is also the id of an
                                unaddressed axis (it still sends and answers as node 63) */
  int dir;                   /* +1 / -1 */
  uint64_t serial;           /* 48-bit serial number (0.6 Address; stable per axis) */
  uint32_t axis_state;       /* WMR_ODRV_STATE_* shown in the heartbeat */
  uint32_t chain[4];         /* states still to run after axis_state (a calibration sequence),
                                WMR_ODRV_STATE_UNDEFINED-terminated */
  uint32_t faults;           /* latched WMR_ODRV_FAULT_* (!= 0 => not CLOSED_LOOP_CONTROL) */
  uint32_t disarm_reason;    /* WMR_ODRV_FAULT_* that caused the last disarm (0.6 Get_Error) */
  uint32_t procedure_result; /* WMR_ODRV_PROC_* (0.6 heartbeat) */
  double state_since;        /* clock when axis_state was entered [s] */
  double last_feed;          /* clock of the last frame addressed to the axis (or of arming) [s] */
  double pos_rev, vel_rev_s; /* last estimates from wmr_odrv_update, motor frame, with offset */
  double pos_offset;         /* [rev] Set_Linear_Count / Set_Absolute_Position: estimate - plant */
  int sdo_id;                /* endpoint of the last RxSdo read (0.6): what TxSdo answers */
  wmr_odrv_axis_config conf; /* the live configuration (frames change it; Reboot reloads it) */
  wmr_odrv_ctrl ctrl;
  long long watchdog_trips;  /* times this axis' watchdog expired */
  long long torque_updates;  /* accepted Set_Input_Torque / _Vel / _Pos frames */
  long long reboots;         /* Reboot frames obeyed */
} wmr_odrv_axis;

/* The plant's side of one CAN bus: three axes and the frame counters. The counters always satisfy
   rx == accepted + rejected + ignored and rejected == sum of rej[1..WMR_ODRV_R_COUNT-1]. */
typedef struct {
  wmr_odrv_config cfg;
  wmr_odrv_axis axis[WMR_ODRV_NAXES];
  int plant_failed;          /* wmr_odrv_plant_fault was called */
  long long rx, accepted, rejected, ignored;
  long long rej[WMR_ODRV_R_COUNT]; /* per reason, indexed by WMR_ODRV_R_*; rej[0] stays 0 */
} wmr_odrv_bus;

/* What wmr_odrv_handle found, and what the caller must do about it. */
typedef struct {
  int result;   /* WMR_ODRV_ACCEPTED / _IGNORED / _REJECTED */
  int reason;   /* WMR_ODRV_R_*; WMR_ODRV_R_NONE unless rejected */
  int axis;     /* index 0..2 of the addressed axis; -1 for SYNC and ignored frames */
  int cmd;      /* cmd_id of a node-addressed frame (ours or not), -1 otherwise */
  int sync;     /* 1: CANopen SYNC, advance the plant one period (lockstep mode) */
  int reply;    /* -1, or the cmd_id to answer now: wmr_odrv_reply(b, axis, reply, &frame); for
                   a 0.6 Address broadcast, every axis answers (replies = bit mask of axes) */
  int replies;  /* bit k: axis k answers ev.reply (1 << axis, or several for a broadcast) */
} wmr_odrv_event;

/* The configuration keys of one axis: what a backup-config JSON names (after "axisN."), in each
   version's spelling, with the 0.6.10 endpoint id that RxSdo / TxSdo use (0: none). One table
   (odrive_keys.c) serves the config file, the endpoint access and docs/can.md. */
enum { WMR_ODRV_KEY_FLOAT = 1, WMR_ODRV_KEY_UINT, WMR_ODRV_KEY_U8, WMR_ODRV_KEY_BOOL, WMR_ODRV_KEY_AXIS };
typedef struct {
  const char *key05, *key06; /* read them with wmr_odrv_key_name */
  int type;                  /* WMR_ODRV_KEY_*, as flat_endpoints.json types the endpoint: UINT a
                                uint32, U8 a uint8 (both held as uint32_t), AXIS a uint8 axis index
                                (255 = none); U8, BOOL and AXIS are one byte over SDO */
  size_t offset;             /* of the field in wmr_odrv_axis_config */
  int sdo_id;                /* 0.6.10 flat_endpoints.json id of axis0.<key06>; 0 if none */
} wmr_odrv_key;
/* The i-th key (0..), NULL past the end. */
const wmr_odrv_key *wmr_odrv_key_at(int i);
/* Its name in `protocol`'s spelling; NULL if that version does not have it. */
const char *wmr_odrv_key_name(const wmr_odrv_key *k, int protocol);
/* The key named `key` (after "axisN.") in `protocol`'s spelling; NULL if there is none. */
const wmr_odrv_key *wmr_odrv_key_find(int protocol, const char *key);
/* Sets a key of *a to v, checked as the bus checks a frame: 0, or a WMR_ODRV_R_* reason (a value
   that is not finite, out of range, not a whole number for UINT / AXIS, not 0 or 1 for BOOL). */
int wmr_odrv_key_set(wmr_odrv_axis_config *a, const wmr_odrv_key *k, double v);
double wmr_odrv_key_get(const wmr_odrv_axis_config *a, const wmr_odrv_key *k);

/* The firmware's defaults of one axis (index k: node id k) for a protocol version. */
void wmr_odrv_axis_config_stock(wmr_odrv_axis_config *a, int protocol, int k);

/* The bus defaults (above) with every axis stock for protocol 0.6. */
void wmr_odrv_config_default(wmr_odrv_config *c);

/* The bus defaults with every axis stock for `protocol` (WMR_ODRV_PROTO_05 or _06). */
void wmr_odrv_config_stock(wmr_odrv_config *c, int protocol);

/* Sets up a bus at clock `now` [s] ("power-on"): all axes IDLE, no error, Procedure_Result
   SUCCESS, each axis' live configuration = its saved one (c->axis[k]), zero counters.
   c NULL: wmr_odrv_config_default. Returns 0; -1 (and *b zeroed) if the configuration breaks a
   rule stated in wmr_odrv_config or wmr_odrv_axis_config (node ids distinct, torque_limit fits a
   float32, finite non-negative gains and limits, vel_limit > 0) or now is not finite. */
int wmr_odrv_bus_init(wmr_odrv_bus *b, const wmr_odrv_config *c, double now);

/* Classifies one frame received at clock `now`, applies it and counts it. ev may be NULL. Error
   frames (CAN_ERR_FLAG) and extended ids are ignored; id 0x080 is SYNC (any DLC; accepted,
   ev->sync = 1) unless it is RTR (ignored); frames for node ids not on this bus are ignored; for
   our nodes the rules above apply. A rejected frame changes nothing but the counters. */
void wmr_odrv_handle(wmr_odrv_bus *b, double now, const struct can_frame *f, wmr_odrv_event *ev);

/* One plant period at clock `now`, dt [s] > 0 after the last one: takes the joint estimates of the
   three axes in plant units (q [rad], qd [rad/s]; ignored after a plant fault), runs the watchdogs
   and the calibration timers, then each axis' controller, and writes the plant torques [N m] to
   apply over the next step to tau (0 for an axis that is not in CLOSED_LOOP_CONTROL). Non-finite
   estimates (or ones beyond float32 in motor units) latch the plant fault (the plant never feeds
   NaN to its controllers). Returns the number of axes whose watchdog expired in this call; -1, with
   tau zeroed and nothing else changed, for a NULL pointer, a non-finite now or dt outside
   (0, WMR_ODRV_MAX_DT]. */
int wmr_odrv_update(wmr_odrv_bus *b, double now, double dt, const double q[WMR_ODRV_NAXES],
                    const double qd[WMR_ODRV_NAXES], double tau[WMR_ODRV_NAXES]);

/* The plant stopped: latch WMR_ODRV_FAULT_PLANT on every axis, for good (the axes disarm as for
   any fault; the encoder frames keep the last position with zero velocity). */
void wmr_odrv_plant_fault(wmr_odrv_bus *b);

/* The protocol's Axis_Error code of axis k (0.6 ODriveError / 0.5 AxisError bits); 0 for a bad k. */
uint32_t wmr_odrv_axis_error(const wmr_odrv_bus *b, int axis);

/* Cyclic message `slot` (WMR_ODRV_MSG_*) of axis k is due after plant cycle `cycle` of a plant at
   `rate` Hz: its msg_rate_ms is non-zero, the slot exists in the bus' protocol, and cycle is a
   multiple of max(1, round(msg_rate_ms * rate / 1000)) cycles. 0 or 1. */
int wmr_odrv_cyclic_due(const wmr_odrv_bus *b, int axis, int slot, long long cycle, double rate);
/* The frame of cyclic message `slot` for axis k (what the matching request answers). 0 or -1. */
int wmr_odrv_cyclic_frame(const wmr_odrv_bus *b, int axis, int slot, struct can_frame *out);

/* ---- frames the plant sends. Builders return 0, or -1 on a bad argument (then *out is not
   modified); unused data bytes are zero. */

/* Heartbeat of axis k in the bus' protocol. */
int wmr_odrv_heartbeat(const wmr_odrv_bus *b, int axis, struct can_frame *out);
/* Get_Encoder_Estimates of axis k: its last estimates (zero velocity after a plant fault). */
int wmr_odrv_encoder(const wmr_odrv_bus *b, int axis, struct can_frame *out);
/* The answer to request cmd (an ev->reply) for axis k; -1 if cmd is not a request of the bus'
   protocol. */
int wmr_odrv_reply(const wmr_odrv_bus *b, int axis, int cmd, struct can_frame *out);

/* ---- client side, for a controller under test. No value checks on purpose: tests craft NaN, out
   of range torques and unsupported states with them. -1 only for node_id outside 0..63 (and a
   dlc outside the frame's payload size..8). */

/* Set_Input_Torque with DLC dlc (4 = payload only, 8 = ODrive DBC style; 4..8 allowed). */
int wmr_odrv_cmd_torque(int node_id, float tau, int dlc, struct can_frame *out);
/* Set_Input_Vel, DLC 8. */
int wmr_odrv_cmd_input_vel(int node_id, float vel, float torque_ff, struct can_frame *out);
/* Set_Input_Pos, DLC 8; the feed-forwards are rounded to the wire's 0.001 steps and saturated to
   int16 (NaN -> 0). */
int wmr_odrv_cmd_input_pos(int node_id, float pos, float vel_ff, float torque_ff, struct can_frame *out);
/* Set_Controller_Mode, DLC 8. */
int wmr_odrv_cmd_controller_mode(int node_id, uint32_t control_mode, uint32_t input_mode, struct can_frame *out);
/* Set_Limits, DLC 8. */
int wmr_odrv_cmd_limits(int node_id, float vel_limit, float current_limit, struct can_frame *out);
/* Set_Pos_Gain (DLC 4) and Set_Vel_Gains (DLC 8). */
int wmr_odrv_cmd_pos_gain(int node_id, float pos_gain, struct can_frame *out);
int wmr_odrv_cmd_vel_gains(int node_id, float vel_gain, float vel_integrator_gain, struct can_frame *out);
/* Set_Axis_State, DLC 4. */
int wmr_odrv_cmd_axis_state(int node_id, uint32_t state, struct can_frame *out);
/* Estop, DLC 0. */
int wmr_odrv_cmd_estop(int node_id, struct can_frame *out);
/* Clear_Errors, DLC 1, Identify = 0. */
int wmr_odrv_cmd_clear_errors(int node_id, struct can_frame *out);
/* CANopen SYNC (id 0x080, DLC 0): the lockstep "advance one period". Always 0. */
int wmr_odrv_cmd_sync(struct can_frame *out);
/* RTR request of cmd (DLC 0), e.g. WMR_ODRV_CMD_GET_ENCODER_ESTIMATES; -1 also for cmd > 31. */
int wmr_odrv_request(int node_id, int cmd, struct can_frame *out);
/* RTR request of Get_Encoder_Estimates, DLC 0. */
int wmr_odrv_encoder_request(int node_id, struct can_frame *out);

/* Parse a Heartbeat in either layout: 0 if f is a standard-id data frame with cmd_id 0x01 and
   DLC 8, else -1. Any output pointer may be NULL. */
int wmr_odrv_parse_heartbeat(const struct can_frame *f, int *node, uint32_t *axis_error,
                             uint8_t *axis_state);
/* Parse a Get_Encoder_Estimates data frame (DLC 8): 0 or -1 as above; outputs may be NULL. */
int wmr_odrv_parse_encoder(const struct can_frame *f, int *node, float *pos_rev,
                           float *vel_rev_s);
/* Parse any 8-byte answer carrying two float32 (Get_Iq, Get_Bus_Voltage_Current, Get_Torques):
   0 if f is a standard-id data frame with this cmd_id and DLC 8, else -1. */
int wmr_odrv_parse_f32x2(const struct can_frame *f, int cmd, int *node, float *a, float *b);

/* Short fixed text for a WMR_ODRV_R_* value ("too short", ...), "?" for anything else. */
const char *wmr_odrv_reason_str(int reason);

#ifdef __cplusplus
}
#endif

#endif
