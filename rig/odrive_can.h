/* Three emulated ODrive axes on one CAN bus ("CAN Simple" protocol, firmware 0.5.x or 0.6.x).
 * rig/odrive-0.5.dbc and rig/odrive-0.6.dbc describe the frames; rig/can_log.h has the candump log.
 *
 * Why this module exists: the real-time plant pretends to be three ODrive axes so that host code
 * written for real motor drives runs unchanged against the simulation: the same frames, the same
 * axis state machine (IDLE, calibration, CLOSED_LOOP_CONTROL), the same per-axis watchdog and error
 * latches, and the ODrive's own cascaded controller (position P -> velocity PI -> torque). It is
 * pure: no sockets, no I/O, no allocation, no global state; the caller supplies the clock. The rig
 * owns the socket: it hands every received frame to wmr_odrv_handle, answers what the event asks
 * for with wmr_odrv_reply, and once per plant period calls wmr_odrv_update, which turns the plant's
 * joint estimates into the torques to apply. A controller under test uses the wmr_odrv_cmd_* builders
 * and the wmr_odrv_parse_* parsers.
 *
 * Wire format: 11-bit standard identifier = node_id << 5 | cmd_id (node_id 0..63, cmd_id 0..31),
 * little-endian payloads, float32 in IEEE 754 binary32 (encoded byte-wise: endian-independent).
 * Request frames (Get_*) are RTR frames, or data frames with DLC 0, as the firmware accepts them.
 *
 *   cmd   name (0.6 / 0.5 where they differ)       dir   payload
 *   0x00  Get_Version (0.6 only)                    req   answer: 0 Protocol_Version, 1-3 Hw major,
 *                                                          minor, variant, 4-6 Fw major, minor,
 *                                                          revision, 7 Fw_Unreleased (uint8 each)
 *   0x01  Heartbeat                                 tx    0.6: 0-3 Axis_Error, 4 Axis_State,
 *                                                          5 Procedure_Result, 6 bit0 Trajectory_Done
 *                                                          0.5: 0-3 Axis_Error, 4 Axis_State,
 *                                                          5 bit0 Motor_Error_Flag, 6 bit0
 *                                                          Encoder_Error_Flag, 7 bit0
 *                                                          Controller_Error_Flag, 7 bit7 Traj_Done
 *   0x02  Estop                                     rx    none
 *   0x03  Get_Error / Get_Motor_Error               req   0.6: 0-3 Active_Errors, 4-7 Disarm_Reason
 *                                                          0.5: 0-3 Motor_Error (always 0)
 *   0x04  - / Get_Encoder_Error                     req   0.5: 0-3 Encoder_Error
 *   0x07  Set_Axis_State                            rx    0-3 uint32 Axis_Requested_State
 *   0x09  Get_Encoder_Estimates                     tx    0-3 Pos_Estimate [rev], 4-7 Vel_Estimate
 *                                                          [rev/s]; cyclic, and on request
 *   0x0B  Set_Controller_Mode                       rx    0-3 Control_Mode, 4-7 Input_Mode (uint32)
 *   0x0C  Set_Input_Pos                             rx    0-3 float Input_Pos [rev], 4-5 int16
 *                                                          Vel_FF [0.001 rev/s], 6-7 int16
 *                                                          Torque_FF [0.001 N m]
 *   0x0D  Set_Input_Vel                             rx    0-3 Input_Vel [rev/s], 4-7 Input_Torque_FF
 *   0x0E  Set_Input_Torque                          rx    0-3 Input_Torque [N m]
 *   0x0F  Set_Limits                                rx    0-3 Velocity_Limit [rev/s], 4-7
 *                                                          Current_Limit [A]
 *   0x14  Get_Iq                                    req   0-3 Iq_Setpoint [A], 4-7 Iq_Measured [A]
 *   0x17  Get_Bus_Voltage_Current                   req   0-3 Bus_Voltage [V], 4-7 Bus_Current [A]
 *   0x18  Clear_Errors                              rx    0 uint8 Identify (optional, ignored)
 *   0x1A  Set_Pos_Gain                              rx    0-3 Pos_Gain [(rev/s)/rev]
 *   0x1B  Set_Vel_Gains                             rx    0-3 Vel_Gain [N m/(rev/s)], 4-7
 *                                                          Vel_Integrator_Gain [N m/rev]
 *   0x1C  Get_Torques (0.6 only)                    req   0-3 Torque_Target, 4-7 Torque_Estimate
 *   0x1D  - / Get_Controller_Error (0.5 only)       req   0-3 Controller_Error (always 0)
 *   0x080 CANopen SYNC (not node-addressed)         rx    any: lockstep "advance one period"
 * Frames of the protocol the plant does not emulate (Get_Encoder_Count, the trajectory planner,
 * Reboot, ...) are rejected as unknown and counted. Every frame the plant sends has DLC 8.
 *
 * Axes: axis 0 = theta_1 (rear wheel 1), axis 1 = theta_2 (rear wheel 2), axis 2 = phi_3 (steering
 * of the front wheel); default node ids 0, 1, 2. Each axis has a direction dir = +1 or -1: motor
 * position [rev] = dir * joint angle [rad] / (2 pi), plant torque = dir * motor torque. The defaults
 * (WMR_ODRV_DIR_DEFAULT) make positive velocity on both drive axes drive the bundled robot forward.
 *
 * Lengths: ODrive's own DBC declares command frames with DLC 8 (payload first, zeros after) while
 * many scripts send only the payload bytes, so any DLC >= the payload size is accepted and the
 * bytes after the payload are not looked at (Set_Input_Pos and Set_Input_Vel need only their first
 * float: the feed-forward terms default to 0 when the frame is shorter). A DLC field above 8
 * (classic CAN DLC 9..15) means 8 data bytes. 0x080 (SYNC) is also node 4's cmd 0 (Get_Version):
 * id 0x080 always means SYNC; node 4 stays usable for everything else.
 *
 * Safety rules (what makes an axis drop its torque):
 *   - Estop: latches ESTOP_REQUESTED on that axis.
 *   - Watchdog (per axis, as axis.config.watchdog_timeout): an axis in CLOSED_LOOP_CONTROL that has
 *     received no accepted frame for longer than watchdog_s latches WATCHDOG_TIMER_EXPIRED. Any
 *     accepted frame addressed to the axis feeds it (as 0.5.x's CAN Simple does for every frame);
 *     rejected frames do not. Entering CLOSED_LOOP_CONTROL feeds it.
 *   - Plant fault (wmr_odrv_plant_fault): the plant stopped (no convergence, off the terrain);
 *     every axis latches it (0.6 MISSING_ESTIMATE, 0.5 ENCODER_FAILED with Encoder_Error
 *     NO_RESPONSE), it cannot be cleared, and the encoder frames keep the last position with zero
 *     velocity.
 *   - A latched error puts the axis in IDLE, and any exit from CLOSED_LOOP_CONTROL (error, Estop,
 *     Set_Axis_State IDLE, a calibration request) zeroes its inputs (torque, velocity), its
 *     setpoints and its velocity integrator: a setpoint never survives a disarm. Only Clear_Errors
 *     then Set_Axis_State CLOSED_LOOP_CONTROL arms it again, with the position setpoint at the
 *     current position (as the ODrive does, so that position mode does not jump).
 *   - Set_Axis_State CLOSED_LOOP_CONTROL with an error latched is accepted and does nothing: the
 *     axis stays IDLE and its heartbeat shows why (an ODrive refuses to arm the same way).
 * Calibration (states 3 FULL_CALIBRATION_SEQUENCE, 4 MOTOR_CALIBRATION, 6 ENCODER_INDEX_SEARCH,
 * 7 ENCODER_OFFSET_CALIBRATION): the axis reports the requested state for calib_s seconds with no
 * torque (0.6: Procedure_Result BUSY), then returns to IDLE with no error (SUCCESS), as a calibrated
 * ODrive does. Another Set_Axis_State during it cancels it (0.6: CANCELLED). Other states (0, 2, 5,
 * 9 and up) are rejected (WMR_ODRV_R_STATE) and change nothing.
 *
 * Details where the firmware leaves a choice (what this emulation does):
 *   - Requests: for each Get_* of the bus' protocol an RTR frame (any DLC) or a data frame with
 *     DLC 0 is a request (ev->reply = cmd); a data frame with DLC > 0 on such an id is an answer
 *     only the plant sends (impersonation). Heartbeat: a data frame (any DLC) is impersonation, an
 *     RTR frame is unknown. An RTR frame of any other cmd_id is unknown.
 *   - Set_Input_Torque / _Vel / _Pos are accepted in every state and stored (as the firmware does);
 *     they act only in CLOSED_LOOP_CONTROL. A torque received while IDLE therefore applies once
 *     the axis is armed; one received before a disarm never does (the disarm zeroes it). The
 *     Torque_FF of Set_Input_Vel and Set_Input_Pos is range-checked like Input_Torque; velocities
 *     and positions are not (the controller clamps velocities to vel_limit). Set_Input_Pos: Vel_FF
 *     is read when DLC >= 6, Torque_FF when DLC == 8; Set_Input_Vel: Input_Torque_FF when DLC == 8.
 *   - Arming (entering CLOSED_LOOP_CONTROL) sets input_pos and pos_setpoint to the position
 *     estimate, zeroes the velocity and torque setpoints and the integrator (a Set_Input_Pos sent
 *     while IDLE is replaced). Set_Axis_State CLOSED_LOOP_CONTROL while armed changes nothing (no
 *     re-arm, the integrator is kept). Set_Axis_State IDLE while IDLE changes nothing.
 *   - Set_Controller_Mode with Control_Mode POSITION sets input_pos and pos_setpoint to the
 *     position estimate (the firmware's control_mode_updated): switching to position control holds
 *     the axis where it is. Any combination of the emulated control and input modes is accepted.
 *   - A calibration request with an error latched is accepted and does nothing, like arming.
 *     A Set_Axis_State during a calibration cancels it (Procedure_Result CANCELLED, IDLE) and then
 *     enters the requested state (so CANCELLED stays visible when that is IDLE).
 *   - Procedure_Result (0.6; firmware <= 0.6.10 does not report closed loop as BUSY): SUCCESS
 *     after init, after arming and after a calibration that ran its calib_s; BUSY during a
 *     calibration; CANCELLED as above; DISARMED when a fault ends CLOSED_LOOP_CONTROL or a
 *     calibration. A requested IDLE leaves it as it was; a fault while IDLE does not change it.
 *   - disarm_reason: the faults latched when a fault ended CLOSED_LOOP_CONTROL or a calibration;
 *     0 after a requested exit from CLOSED_LOOP_CONTROL; Clear_Errors keeps it (it tells why the
 *     axis last disarmed). Clear_Errors clears WATCHDOG and ESTOP, never PLANT, and does not arm.
 *   - 0.5 heartbeat: Motor_Error_Flag and Controller_Error_Flag always 0, Encoder_Error_Flag 1 after
 *     a plant fault; Traj_Done (0.5) and Trajectory_Done (0.6) always 1 (no trajectory planner).
 *   - Answers: Get_Version: protocol 2, hardware 4.4.58 (ODrive Pro), firmware 0.6.10, released.
 *     Get_Error (0.6): Active_Errors = the heartbeat's Axis_Error, Disarm_Reason in the same
 *     bits. Get_Encoder_Error (0.5): NO_RESPONSE after a plant fault, else 0. Get_Iq: both
 *     torque / Kt (ideal current control). Get_Bus_Voltage_Current: bus_voltage and this axis'
 *     mechanical power / bus_voltage (lossless, negative when braking). Get_Torques: torque_target,
 *     torque. Floats the plant sends are finite: values beyond float32 are saturated.
 *   - Watchdog: an axis trips when now - last_feed > watchdog_s (also when that is NaN); checked in
 *     wmr_odrv_update, before the controller runs, so the trip zeroes that period's torque. A
 *     calibration ends in the first wmr_odrv_update with now - state_since >= calib_s. */
#ifndef WMR_RIG_ODRIVE_CAN_H
#define WMR_RIG_ODRIVE_CAN_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>

#include "wmr_robot_meta.h"

#ifdef __cplusplus
extern "C" {
#endif

/* one emulated axis per robot input (tau_1 on theta_1, ...: wmr_input_coord) */
#define WMR_ODRV_NAXES WMR_GEN_ROBOT_NU
#define WMR_ODRV_MAX_NODE 63

/* protocol versions (wmr_odrv_config.protocol) */
#define WMR_ODRV_PROTO_05 5 /* firmware 0.5.x (0.5.1 .. 0.5.6): ODrive v3.x boards, odrive-cansimple.dbc */
#define WMR_ODRV_PROTO_06 6 /* firmware 0.6.x (0.6.0 .. 0.6.10): ODrive Pro / S1 / Micro */

/* cmd_id values (the low 5 bits of the identifier) */
#define WMR_ODRV_CMD_GET_VERSION 0x00 /* 0.6 */
#define WMR_ODRV_CMD_HEARTBEAT 0x01
#define WMR_ODRV_CMD_ESTOP 0x02
#define WMR_ODRV_CMD_GET_ERROR 0x03 /* 0.6 Get_Error; 0.5 Get_Motor_Error */
#define WMR_ODRV_CMD_GET_ENCODER_ERROR 0x04 /* 0.5 */
#define WMR_ODRV_CMD_SET_AXIS_STATE 0x07
#define WMR_ODRV_CMD_GET_ENCODER_ESTIMATES 0x09
#define WMR_ODRV_CMD_SET_CONTROLLER_MODE 0x0B
#define WMR_ODRV_CMD_SET_INPUT_POS 0x0C
#define WMR_ODRV_CMD_SET_INPUT_VEL 0x0D
#define WMR_ODRV_CMD_SET_INPUT_TORQUE 0x0E
#define WMR_ODRV_CMD_SET_LIMITS 0x0F
#define WMR_ODRV_CMD_GET_IQ 0x14
#define WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT 0x17
#define WMR_ODRV_CMD_CLEAR_ERRORS 0x18
#define WMR_ODRV_CMD_SET_POS_GAIN 0x1A
#define WMR_ODRV_CMD_SET_VEL_GAINS 0x1B
#define WMR_ODRV_CMD_GET_TORQUES 0x1C /* 0.6 */
#define WMR_ODRV_CMD_GET_CONTROLLER_ERROR 0x1D /* 0.5 */
#define WMR_ODRV_SYNC_ID 0x080 /* CANopen SYNC, standard id */

/* AxisState (same values in 0.5 and 0.6) */
#define WMR_ODRV_STATE_UNDEFINED 0u
#define WMR_ODRV_STATE_IDLE 1u
#define WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE 3u
#define WMR_ODRV_STATE_MOTOR_CALIBRATION 4u
#define WMR_ODRV_STATE_ENCODER_INDEX_SEARCH 6u
#define WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION 7u
#define WMR_ODRV_STATE_CLOSED_LOOP_CONTROL 8u

/* ControlMode and InputMode (same values in 0.5 and 0.6). Emulated: TORQUE, VELOCITY and POSITION
   control; PASSTHROUGH, VEL_RAMP and TORQUE_RAMP input. Others are rejected (WMR_ODRV_R_MODE). */
#define WMR_ODRV_CONTROL_VOLTAGE 0u
#define WMR_ODRV_CONTROL_TORQUE 1u
#define WMR_ODRV_CONTROL_VELOCITY 2u
#define WMR_ODRV_CONTROL_POSITION 3u
#define WMR_ODRV_INPUT_INACTIVE 0u
#define WMR_ODRV_INPUT_PASSTHROUGH 1u
#define WMR_ODRV_INPUT_VEL_RAMP 2u
#define WMR_ODRV_INPUT_TORQUE_RAMP 6u

/* 0.6 ProcedureResult values the plant reports in the heartbeat */
#define WMR_ODRV_PROC_SUCCESS 0u
#define WMR_ODRV_PROC_BUSY 1u
#define WMR_ODRV_PROC_CANCELLED 2u
#define WMR_ODRV_PROC_DISARMED 3u

/* Fault causes, protocol-independent (wmr_odrv_axis.faults); wmr_odrv_axis_error() gives the
   protocol's code for them. */
#define WMR_ODRV_FAULT_WATCHDOG 0x1u
#define WMR_ODRV_FAULT_ESTOP 0x2u
#define WMR_ODRV_FAULT_PLANT 0x4u

/* The error bits on the wire, per protocol */
#define WMR_ODRV06_ERR_MISSING_ESTIMATE 0x00000008u
#define WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED 0x01000000u
#define WMR_ODRV06_ERR_ESTOP_REQUESTED 0x02000000u
#define WMR_ODRV05_AXIS_ERR_ENCODER_FAILED 0x00000100u
#define WMR_ODRV05_AXIS_ERR_WATCHDOG_TIMER_EXPIRED 0x00000800u
#define WMR_ODRV05_AXIS_ERR_ESTOP_REQUESTED 0x00004000u
#define WMR_ODRV05_ENCODER_ERR_NO_RESPONSE 0x00000004u

/* wmr_odrv_event.result */
enum { WMR_ODRV_ACCEPTED = 0, WMR_ODRV_IGNORED = 1, WMR_ODRV_REJECTED = 2 };

/* wmr_odrv_event.reason: why a frame was rejected (WMR_ODRV_R_NONE if accepted or ignored) */
enum {
  WMR_ODRV_R_NONE = 0,
  WMR_ODRV_R_SHORT,         /* DLC shorter than the command's payload */
  WMR_ODRV_R_UNKNOWN,       /* cmd_id (or RTR of a cmd_id) the plant does not emulate in this
                               protocol version */
  WMR_ODRV_R_NONFINITE,     /* NaN or +-inf float payload */
  WMR_ODRV_R_RANGE,         /* |Input_Torque| (or a Torque_FF) > the bus' torque limit (never
                               clamped), a negative gain or current limit, a vel_limit <= 0 */
  WMR_ODRV_R_STATE,         /* Axis_Requested_State not emulated */
  WMR_ODRV_R_IMPERSONATION, /* a data frame with an id only the plant may send (our node's
                               Heartbeat, or a Get_* of the protocol such as
                               Get_Encoder_Estimates with DLC > 0): another sender */
  WMR_ODRV_R_MODE,          /* Control_Mode or Input_Mode not emulated */
  WMR_ODRV_R_COUNT
};

/* Bus configuration. wmr_odrv_config_default fills the defaults given in brackets. */
typedef struct {
  int protocol;                  /* WMR_ODRV_PROTO_05 or _06 [_06] */
  int node_ids[WMR_ODRV_NAXES];  /* distinct, 0..63 [0, 1, 2] */
  int dir[WMR_ODRV_NAXES];       /* +1 or -1 [WMR_ODRV_DIR_DEFAULT] */
  double torque_limit;           /* [N m] > 0: the hard cap of every axis [5] */
  double watchdog_s;             /* [s] >= 0, 0 = off [0.1] */
  double calib_s;                /* [s] >= 0: how long an emulated calibration state lasts [1] */
  double torque_constant;        /* Kt [N m/A] > 0: Iq = torque / Kt [0.5] */
  double bus_voltage;            /* [V] > 0 [24] */
} wmr_odrv_config;

/* directions of theta_1, theta_2, phi_3: positive theta_i rolls the robot backward, so the drive
   axes are mirrored (-1); positive phi_3 is positive steering (+1) */
#define WMR_ODRV_DIR_DEFAULT {-1, -1, 1}

/* The defaults every axis starts with, for this plant (rig/scenarios/rig_hills.toml: 10 kg platform,
   0.3 m wheels). Effective inertias measured at the joints (wmr_forward at the start): drive wheels
   0.87 kg m^2 each when both push (1.15 rad/s^2 per N m), 2.7 kg m^2 in opposition (yaw), i.e.
   5.5 .. 17 N m/(rev/s^2) in motor units; steering 0.24 kg m^2 = 1.5 N m/(rev/s^2). The hills load
   a drive wheel with -2 .. +3 N m, changing at ~1 N m/s as the robot drives. One set for all three
   axes (a real ODrive does not know where it is mounted):
   vel_gain 80 N m/(rev/s) (12.7 N m/(rad/s)): drive velocity poles -7.3 +-9.6i /s (both wheels
     pushing, damping 0.6) and -2.4 +-6.5i /s (in opposition, 0.35); steering with pos_gain 10:
     -23 +-14i and -7.3 /s (0.86); vel_gain * dt / J <= 0.054 at 1 kHz (stable down to ~30 Hz).
   vel_integrator_gain 800 N m/rev (127 N m/rad) = 10 * vel_gain, the firmware's tuning rule
     (0.5 * bandwidth * vel_gain, bandwidth ~20/s): a load changing at 1 N m/s leaves 1/800 rev/s
     (0.5 % of 0.265 rev/s = 0.5 m/s); on the hills both wheels stay within 1 % of 0.265 rev/s
     from 0.9 s on (tests/test_odrive_plant.c). The demo controller's gains (25, 50) leave 7.7 %.
   pos_gain 10 (rev/s)/rev: the steering's outer loop inside its velocity loop (poles above);
     it holds the steering within 6.4e-4 rad on the hills.
   vel_limit 10 rev/s (63 rad/s, 19 m/s): the robot reaches at most 2.6 rev/s in the bundled
     scenario (full torque downhill until it leaves the map), so the torque-mode velocity limit
     (vel_limit - |vel|) * vel_gain >= 5 N m up to 9.9 rev/s never bites: in torque control the
     applied torque is exactly the input for |tau| <= torque_limit.
   current_limit torque_limit / torque_constant (10 A at the defaults), rounded up to a float: the
     bus' torque_limit is the only torque limit until Set_Limits lowers it.
   vel_ramp_rate 0.5 rev/s^2 (0.94 m/s^2): what both wheels reach at ~2 N m each, within the limit
     with room for the slopes (full torque gives ~1.2 rev/s^2 on the flat).
   torque_ramp_rate 10 N m/s: 0 to the default 5 N m cap in 0.5 s.
   Torque control with vel_gain 0 gives zero torque (the torque-mode velocity limit collapses to 0),
   as on the firmware. */
#define WMR_ODRV_DEFAULT_VEL_GAIN 80.0f
#define WMR_ODRV_DEFAULT_VEL_INTEGRATOR_GAIN 800.0f
#define WMR_ODRV_DEFAULT_POS_GAIN 10.0f
#define WMR_ODRV_DEFAULT_VEL_LIMIT 10.0f
#define WMR_ODRV_DEFAULT_VEL_RAMP_RATE 0.5f
#define WMR_ODRV_DEFAULT_TORQUE_RAMP_RATE 10.0f

/* The longest plant period wmr_odrv_update takes [s] */
#define WMR_ODRV_MAX_DT 1.0

/* The ODrive's controller on one axis, in motor units (rev, rev/s, N m): every wmr_odrv_update of
   an axis in CLOSED_LOOP_CONTROL runs firmware 0.5.x's Controller::update once with dt (the steps,
   and what is not emulated, are listed in rig/odrive_ctrl.c). The setpoints are clamped to
   +-vel_limit and +-the torque limit after the input mode, as 0.5.x does. */
typedef struct {
  uint32_t control_mode;        /* WMR_ODRV_CONTROL_* [TORQUE] */
  uint32_t input_mode;          /* WMR_ODRV_INPUT_* [PASSTHROUGH] */
  float pos_gain;               /* [(rev/s)/rev] */
  float vel_gain;               /* [N m/(rev/s)] */
  float vel_integrator_gain;    /* [N m/rev] */
  float vel_limit;              /* [rev/s] > 0: clamps the velocity command; in torque mode the
                                   torque is limited to (+-vel_limit - vel) * vel_gain (ODrive's
                                   enable_torque_mode_vel_limit) */
  float current_limit;          /* [A] >= 0: torque limit = min(Kt * current_limit, torque_limit) */
  float vel_ramp_rate;          /* [rev/s^2] > 0, VEL_RAMP input (torque_setpoint 0 there: the
                                   emulated inertia is 0, so Input_Torque_FF is not used) */
  float torque_ramp_rate;       /* [N m/s] > 0, TORQUE_RAMP input */
  float input_pos, input_vel, input_torque; /* last accepted inputs (Set_Input_*) */
  double pos_setpoint, vel_setpoint, torque_setpoint; /* after the input mode */
  double vel_integrator_torque; /* [N m] */
  double torque_target;         /* the controller's output before the torque limit (after the
                                   torque-mode velocity limit) [N m] */
  double torque;                /* applied motor torque after the limits [N m] */
} wmr_odrv_ctrl;

/* One emulated ODrive axis. Public so that the rig can report it; change it only through the
   functions below. */
typedef struct {
  int node_id;               /* 0..63 */
  int dir;                   /* +1 / -1 */
  uint32_t axis_state;       /* WMR_ODRV_STATE_* */
  uint32_t faults;           /* latched WMR_ODRV_FAULT_* (!= 0 => not CLOSED_LOOP_CONTROL) */
  uint32_t disarm_reason;    /* WMR_ODRV_FAULT_* that caused the last disarm (0.6 Get_Error) */
  uint32_t procedure_result; /* WMR_ODRV_PROC_* (0.6 heartbeat) */
  double state_since;        /* clock when axis_state was entered [s] */
  double last_feed;          /* clock of the last accepted frame for this axis [s] */
  double pos_rev, vel_rev_s; /* last estimates from wmr_odrv_update, motor frame */
  wmr_odrv_ctrl ctrl;
  long long watchdog_trips;  /* times this axis' watchdog expired */
  long long torque_updates;  /* accepted Set_Input_Torque / _Vel / _Pos frames */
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
  int reply;    /* -1, or the cmd_id to answer now: wmr_odrv_reply(b, axis, reply, &frame) */
} wmr_odrv_event;

void wmr_odrv_config_default(wmr_odrv_config *c);

/* Sets up a bus at clock `now` [s]: all axes IDLE, no error, Procedure_Result SUCCESS, the default
   controller (torque control, passthrough, the WMR_ODRV_DEFAULT_* gains and limits above), zero
   counters. c NULL: wmr_odrv_config_default. Returns 0; -1 (and *b zeroed) if the configuration
   breaks a rule stated in wmr_odrv_config (torque_limit must also fit a float32, and so must
   torque_limit / torque_constant) or now is not finite. */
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
