/* The emulated ODrives' constants and one axis' data: the protocol versions, command ids, states,
 * modes and faults, the cyclic messages' table, an axis' configuration and its controller's state.
 * Shared by the codec (odrive_can.h, which documents them with the frames) and the controller
 * (odrive_ctrl.h), so that the controller does not depend on the codec. */
#ifndef WMR_RIG_ODRIVE_DEFS_H
#define WMR_RIG_ODRIVE_DEFS_H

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

/* cmd_id values (the low 5 bits of the identifier); names as in the DBC of the version(s) given */
#define WMR_ODRV_CMD_GET_VERSION 0x00 /* 0.6 */
#define WMR_ODRV_CMD_HEARTBEAT 0x01
#define WMR_ODRV_CMD_ESTOP 0x02
#define WMR_ODRV_CMD_GET_ERROR 0x03 /* 0.6 Get_Error; 0.5 Get_Motor_Error */
#define WMR_ODRV_CMD_GET_MOTOR_ERROR 0x03 /* 0.5 */
#define WMR_ODRV_CMD_GET_ENCODER_ERROR 0x04 /* 0.5 */
#define WMR_ODRV_CMD_RXSDO 0x04 /* 0.6 */
#define WMR_ODRV_CMD_GET_SENSORLESS_ERROR 0x05 /* 0.5 */
#define WMR_ODRV_CMD_TXSDO 0x05 /* 0.6 */
#define WMR_ODRV_CMD_SET_AXIS_NODE_ID 0x06 /* 0.5 */
#define WMR_ODRV_CMD_ADDRESS 0x06 /* 0.6 */
#define WMR_ODRV_CMD_SET_AXIS_STATE 0x07
#define WMR_ODRV_CMD_SET_AXIS_STARTUP_CONFIG 0x08 /* 0.5 */
#define WMR_ODRV_CMD_GET_ENCODER_ESTIMATES 0x09
#define WMR_ODRV_CMD_GET_ENCODER_COUNT 0x0A /* 0.5 */
#define WMR_ODRV_CMD_SET_CONTROLLER_MODE 0x0B
#define WMR_ODRV_CMD_SET_INPUT_POS 0x0C
#define WMR_ODRV_CMD_SET_INPUT_VEL 0x0D
#define WMR_ODRV_CMD_SET_INPUT_TORQUE 0x0E
#define WMR_ODRV_CMD_SET_LIMITS 0x0F
#define WMR_ODRV_CMD_SET_TRAJ_VEL_LIMIT 0x11
#define WMR_ODRV_CMD_SET_TRAJ_ACCEL_LIMITS 0x12
#define WMR_ODRV_CMD_SET_TRAJ_INERTIA 0x13
#define WMR_ODRV_CMD_GET_IQ 0x14
#define WMR_ODRV_CMD_GET_SENSORLESS_ESTIMATES 0x15 /* 0.5 */
#define WMR_ODRV_CMD_GET_TEMPERATURE 0x15 /* 0.6 */
#define WMR_ODRV_CMD_REBOOT 0x16
#define WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT 0x17
#define WMR_ODRV_CMD_CLEAR_ERRORS 0x18
#define WMR_ODRV_CMD_SET_LINEAR_COUNT 0x19 /* 0.5 */
#define WMR_ODRV_CMD_SET_ABSOLUTE_POSITION 0x19 /* 0.6 */
#define WMR_ODRV_CMD_SET_POS_GAIN 0x1A
#define WMR_ODRV_CMD_SET_VEL_GAINS 0x1B
#define WMR_ODRV_CMD_GET_ADC_VOLTAGE 0x1C /* 0.5 */
#define WMR_ODRV_CMD_GET_TORQUES 0x1C /* 0.6 */
#define WMR_ODRV_CMD_GET_CONTROLLER_ERROR 0x1D /* 0.5 */
#define WMR_ODRV_CMD_GET_POWERS 0x1D /* 0.6 */
#define WMR_ODRV_SYNC_ID 0x080 /* CANopen SYNC, standard id */
#define WMR_ODRV_BROADCAST_NODE 0x3F /* 0.6 Address: every node answers; an unaddressed node's id */

/* AxisState (same values in 0.5 and 0.6) */
#define WMR_ODRV_STATE_UNDEFINED 0u
#define WMR_ODRV_STATE_IDLE 1u
#define WMR_ODRV_STATE_STARTUP_SEQUENCE 2u
#define WMR_ODRV_STATE_FULL_CALIBRATION_SEQUENCE 3u
#define WMR_ODRV_STATE_MOTOR_CALIBRATION 4u
#define WMR_ODRV_STATE_ENCODER_INDEX_SEARCH 6u
#define WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION 7u
#define WMR_ODRV_STATE_CLOSED_LOOP_CONTROL 8u
#define WMR_ODRV_STATE_ENCODER_DIR_FIND 10u

/* ControlMode and InputMode (same values in 0.5 and 0.6). VOLTAGE_CONTROL, MIX_CHANNELS and
   TUNING are not emulated: Set_Controller_Mode with them is rejected (WMR_ODRV_R_MODE); any other
   unknown input mode is taken, as the firmware takes it, and fails the controller when it runs
   (INVALID_INPUT_MODE). */
#define WMR_ODRV_CONTROL_VOLTAGE 0u
#define WMR_ODRV_CONTROL_TORQUE 1u
#define WMR_ODRV_CONTROL_VELOCITY 2u
#define WMR_ODRV_CONTROL_POSITION 3u
#define WMR_ODRV_INPUT_INACTIVE 0u
#define WMR_ODRV_INPUT_PASSTHROUGH 1u
#define WMR_ODRV_INPUT_VEL_RAMP 2u
#define WMR_ODRV_INPUT_POS_FILTER 3u
#define WMR_ODRV_INPUT_MIX_CHANNELS 4u
#define WMR_ODRV_INPUT_TRAP_TRAJ 5u
#define WMR_ODRV_INPUT_TORQUE_RAMP 6u
#define WMR_ODRV_INPUT_MIRROR 7u
#define WMR_ODRV_INPUT_TUNING 8u

/* 0.6 ProcedureResult values the plant reports in the heartbeat */
#define WMR_ODRV_PROC_SUCCESS 0u
#define WMR_ODRV_PROC_BUSY 1u
#define WMR_ODRV_PROC_CANCELLED 2u
#define WMR_ODRV_PROC_DISARMED 3u
#define WMR_ODRV_PROC_INVALID_STATE 13u

/* Fault causes, protocol-independent (wmr_odrv_axis.faults); wmr_odrv_axis_error() gives the
   protocol's code for them. */
#define WMR_ODRV_FAULT_WATCHDOG 0x1u
#define WMR_ODRV_FAULT_ESTOP 0x2u
#define WMR_ODRV_FAULT_PLANT 0x4u
#define WMR_ODRV_FAULT_INVALID_STATE 0x8u  /* 0.5 only: 0.6 says it in Procedure_Result */
#define WMR_ODRV_FAULT_OVERSPEED 0x10u     /* |vel| > vel_limit_tolerance * vel_limit */
#define WMR_ODRV_FAULT_INPUT_MODE 0x20u    /* the controller ran an input mode it does not know */
#define WMR_ODRV_FAULT_MIRROR_AXIS 0x40u   /* MIRROR with axis_to_mirror not an axis of the board */

/* The error bits on the wire, per protocol */
#define WMR_ODRV06_ERR_MISSING_ESTIMATE 0x00000008u
#define WMR_ODRV06_ERR_BAD_CONFIG 0x00000010u
#define WMR_ODRV06_ERR_VELOCITY_LIMIT_VIOLATION 0x00008000u
#define WMR_ODRV06_ERR_WATCHDOG_TIMER_EXPIRED 0x01000000u
#define WMR_ODRV06_ERR_ESTOP_REQUESTED 0x02000000u
#define WMR_ODRV05_AXIS_ERR_INVALID_STATE 0x00000001u
#define WMR_ODRV05_AXIS_ERR_ENCODER_FAILED 0x00000100u
#define WMR_ODRV05_AXIS_ERR_CONTROLLER_FAILED 0x00000200u
#define WMR_ODRV05_AXIS_ERR_WATCHDOG_TIMER_EXPIRED 0x00000800u
#define WMR_ODRV05_AXIS_ERR_ESTOP_REQUESTED 0x00004000u
#define WMR_ODRV05_ENCODER_ERR_NO_RESPONSE 0x00000004u
#define WMR_ODRV05_CONTROLLER_ERR_OVERSPEED 0x00000001u
#define WMR_ODRV05_CONTROLLER_ERR_INVALID_INPUT_MODE 0x00000002u
#define WMR_ODRV05_CONTROLLER_ERR_INVALID_MIRROR_AXIS 0x00000008u

/* The cyclic messages of both versions, one row each:
   X(slot, cmd, versions, 0.5 rate key, 0.6 rate key, 0.5 default [ms], 0.6 default [ms], 0.6.10
   endpoint id of the rate).
   versions: 5 = 0.5 only, 6 = 0.6 only, 56 = both. The rate keys are those of
   axisN.config.can in the firmware (0.5: *_rate_ms; 0.6: *_msg_rate_ms; "" = none); 0 ms = not
   sent. */
#define WMR_ODRV_MSGS(X)                                                                              \
  X(ENCODER, WMR_ODRV_CMD_GET_ENCODER_ESTIMATES, 56, "encoder_rate_ms", "encoder_msg_rate_ms", 10, 10, 232) \
  X(HEARTBEAT, WMR_ODRV_CMD_HEARTBEAT, 56, "heartbeat_rate_ms", "heartbeat_msg_rate_ms", 100, 100, 231)    \
  X(IQ, WMR_ODRV_CMD_GET_IQ, 56, "iq_rate_ms", "iq_msg_rate_ms", 0, 0, 233)                                \
  X(BUS, WMR_ODRV_CMD_GET_BUS_VOLTAGE_CURRENT, 56, "bus_vi_rate_ms", "bus_voltage_msg_rate_ms", 0, 0, 236) \
  X(ERROR, WMR_ODRV_CMD_GET_ERROR, 56, "motor_error_rate_ms", "error_msg_rate_ms", 0, 0, 234)               \
  X(ENCODER_ERROR, WMR_ODRV_CMD_GET_ENCODER_ERROR, 5, "encoder_error_rate_ms", "", 0, 0, 0)            \
  X(CONTROLLER_ERROR, WMR_ODRV_CMD_GET_CONTROLLER_ERROR, 5, "controller_error_rate_ms", "", 0, 0, 0)   \
  X(SENSORLESS_ERROR, WMR_ODRV_CMD_GET_SENSORLESS_ERROR, 5, "sensorless_error_rate_ms", "", 0, 0, 0)   \
  X(ENCODER_COUNT, WMR_ODRV_CMD_GET_ENCODER_COUNT, 5, "encoder_count_rate_ms", "", 0, 0, 0)            \
  X(SENSORLESS, WMR_ODRV_CMD_GET_SENSORLESS_ESTIMATES, 5, "sensorless_rate_ms", "", 0, 0, 0)           \
  X(VERSION, WMR_ODRV_CMD_GET_VERSION, 6, "", "version_msg_rate_ms", 0, 0, 230)                          \
  X(TORQUES, WMR_ODRV_CMD_GET_TORQUES, 6, "", "torques_msg_rate_ms", 0, 0, 237)                          \
  X(TEMPERATURE, WMR_ODRV_CMD_GET_TEMPERATURE, 6, "", "temperature_msg_rate_ms", 0, 0, 235)              \
  X(POWERS, WMR_ODRV_CMD_GET_POWERS, 6, "", "powers_msg_rate_ms", 0, 0, 238)

enum {
#define WMR_ODRV_MSG_ENUM(slot, cmd, ver, k5, k6, d5, d6, sdo) WMR_ODRV_MSG_##slot,
  WMR_ODRV_MSGS(WMR_ODRV_MSG_ENUM)
#undef WMR_ODRV_MSG_ENUM
  WMR_ODRV_MSG_COUNT
};

/* One axis' ODrive configuration: the firmware's config fields the emulation uses, named and in
   the units of the firmware (rev, rev/s, N m, A, s). This is what a backup-config JSON holds and
   what Reboot returns an axis to (docs/can.md lists the keys). wmr_odrv_axis_config_stock gives
   the firmware's defaults. */
typedef struct {
  int node_id;                  /* config.can.node_id, 0..63 [the axis' index] */
  uint32_t control_mode;        /* controller.config.control_mode [POSITION_CONTROL] */
  uint32_t input_mode;          /* controller.config.input_mode [PASSTHROUGH] */
  float pos_gain;               /* [(rev/s)/rev] [20] */
  float vel_gain;               /* [N m/(rev/s)] [1/6] */
  float vel_integrator_gain;    /* [N m/rev] [1/3] */
  float vel_integrator_limit;   /* [N m] [inf] */
  float vel_limit;              /* [rev/s] > 0 [0.5: 2, 0.6: 10] */
  float vel_limit_tolerance;    /* overspeed error above this x vel_limit [1.2] */
  int enable_vel_limit;         /* [1] */
  int enable_overspeed_error;   /* [1] */
  int enable_torque_mode_vel_limit; /* [1] */
  float vel_ramp_rate;          /* [rev/s^2] [1] */
  float torque_ramp_rate;       /* [N m/s] [0.01] */
  float inertia;                /* [N m/(rev/s^2)] feed-forward of VEL_RAMP, POS_FILTER, TRAP_TRAJ [0] */
  float input_filter_bandwidth; /* [1/s] POS_FILTER [2] */
  int axis_to_mirror;           /* MIRROR: the rig's axis index [-1 = none: 0.5's uint8 255] */
  float mirror_ratio;           /* [1] */
  float torque_mirror_ratio;    /* [0] */
  float current_lim;            /* [A] 0.5 motor.config.current_lim, 0.6
                                   config.motor.current_soft_max [10] */
  float traj_vel_limit;         /* trap_traj.config.vel_limit [rev/s] [2] */
  float traj_accel_limit;       /* [rev/s^2] [0.5] */
  float traj_decel_limit;       /* [rev/s^2] [0.5] */
  float watchdog_timeout;       /* config.watchdog_timeout [s] [0] */
  int enable_watchdog;          /* config.enable_watchdog [0] */
  uint32_t msg_rate_ms[WMR_ODRV_MSG_COUNT]; /* the cyclic messages, WMR_ODRV_MSGS' defaults */
} wmr_odrv_axis_config;

/* Bus configuration. wmr_odrv_config_default fills the defaults given in brackets. */
typedef struct {
  int protocol;                  /* WMR_ODRV_PROTO_05 or _06 [_06] */
  int dir[WMR_ODRV_NAXES];       /* +1 or -1 [WMR_ODRV_DIR_DEFAULT] */
  double torque_limit;           /* [N m] > 0: the plant's hard cap of every axis [5] */
  double calib_s;                /* [s] >= 0: how long each emulated calibration state lasts [1] */
  double torque_constant;        /* Kt [N m/A] > 0: Iq = torque / Kt [0.5] */
  double bus_voltage;            /* [V] > 0 [24] */
  double ambient_c;              /* [deg C]: what Get_Temperature reports (FET and motor) [25] */
  wmr_odrv_axis_config axis[WMR_ODRV_NAXES]; /* the saved configuration of each axis [stock] */
} wmr_odrv_config;

/* directions of theta_1, theta_2, phi_3: positive theta_i rolls the robot backward, so the drive
   axes are mirrored (-1); positive phi_3 is positive steering (+1) */
#define WMR_ODRV_DIR_DEFAULT {-1, -1, 1}

/* The longest plant period wmr_odrv_update takes [s] */
#define WMR_ODRV_MAX_DT 1.0

/* 0.5 boards are two-axis ODrive v3.6: the rig's axes 0 and 1 (the drive wheels) are axis0 and
   axis1 of board 0, axis 2 (the steering) axis0 of board 1. 0.6 boards (Pro, S1, Micro) have one
   axis each. What is board-wide (Clear_Errors in 0.5, MIRROR's axis_to_mirror) follows this. */
int wmr_odrv_board_of(int protocol, int axis);

/* The trapezoidal planner of one axis (firmware trapTraj.cpp, TrapezoidalTrajectory), in rev. */
typedef struct {
  double Xi, Xf, Vi, Ar, Dr, Vr, Ta, Tv, Td, Tf, yAccel;
  double t; /* time into the trajectory [s] */
} wmr_odrv_traj;

/* The controller's state on one axis, in motor units (rev, rev/s, N m): every wmr_odrv_update of
   an axis in CLOSED_LOOP_CONTROL runs firmware 0.5.6's Controller::update once with dt on the
   axis' live configuration (rig/odrive/odrive_ctrl.c lists the steps and what is not emulated). */
typedef struct {
  float input_pos, input_vel, input_torque; /* last accepted inputs (Set_Input_*) */
  int input_pos_updated;        /* a Set_Input_Pos since the last TRAP_TRAJ plan */
  int trajectory_done;          /* the heartbeat's Trajectory_Done flag [1] */
  wmr_odrv_traj traj;
  double pos_setpoint, vel_setpoint, torque_setpoint; /* after the input mode */
  double vel_integrator_torque; /* [N m] */
  double torque_target;         /* the controller's output before the torque limit [N m] */
  double torque;                /* applied motor torque after the limits [N m] */
  double mech_power;            /* torque * vel * 2 pi of the last update [W] */
} wmr_odrv_ctrl;

#ifdef __cplusplus
}
#endif
#endif
