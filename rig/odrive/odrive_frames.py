"""The ODrive "CAN Simple" frames the plant emulates (firmware 0.5.x and 0.6.x): one table.

Everything about a frame that is not the plant's behaviour is here once: its cmd_id, the firmware
versions that have it, its name, who sends it, the shortest data frame the plant accepts, its
signals and their notes. tools/make_dbc.py writes from it the DBC files (rig/*.dbc), the frame
table of docs/can.md and the C table rig/odrive/odrive_frames.h, from which the codec
(odrive_can.c) decides whether a frame exists in a protocol, whether it is a request, a command
or one only the ODrive sends, and whether it is long enough; tests/fuzz/make_seeds.py makes a
seed of every frame from it. A new frame: a row here, `make dbc`, and the plant's action on it in
odrive_can.c (docs/can.md, "Adding a frame").
"""
from collections import namedtuple

V5, V6 = "0.5", "0.6"
BOTH = (V5, V6)

# kind: u = unsigned integer, s = signed integer, f = IEEE 754 float32 (size 32)
Sig = namedtuple("Sig", "name start size kind scale unit comment")


def S(name, start, size, kind="u", scale=1, unit="", comment=""):
    return Sig(name, start, size, kind, scale, unit, comment)


def F(name, start, unit, comment=""):
    return Sig(name, start, 32, "f", 1, unit, comment)


# direction: "rx" a command to the ODrive (sent by the host), "tx" sent by the ODrive on its own,
# "req" an answer to a request, "tx+req" both (cyclic and on request).
# min_dlc: the shortest data frame the plant accepts (commands), or 8 (what the plant sends).
# answered: a command ("rx") that the ODrive answers (0.6 Address); data_request: a request that
# a data frame of any length asks too (0.5 Get_Controller_Error: the firmware answers whatever it
# gets), where another request's data frame is an impersonation of the ODrive's answer.
Frame = namedtuple("Frame", "cmd versions name direction min_dlc signals comment answered data_request",
                   defaults=(False, False))

ERR06 = {  # ODriveError bits the plant reports (0.6 Axis_Error, Active_Errors, Disarm_Reason)
    "MISSING_ESTIMATE": 0x00000008,
    "BAD_CONFIG": 0x00000010,
    "VELOCITY_LIMIT_VIOLATION": 0x00008000,
    "WATCHDOG_TIMER_EXPIRED": 0x01000000,
    "ESTOP_REQUESTED": 0x02000000,
}
ERR05_AXIS = {  # 0.5 AxisError bits the plant reports
    "INVALID_STATE": 0x00000001,
    "ENCODER_FAILED": 0x00000100,
    "CONTROLLER_FAILED": 0x00000200,
    "WATCHDOG_TIMER_EXPIRED": 0x00000800,
    "ESTOP_REQUESTED": 0x00004000,
}
ERR05_ENCODER = {"NO_RESPONSE": 0x00000004}  # 0.5 EncoderError bits the plant reports


def bits_comment(what, bits):
    flags = ", ".join(f"0x{v:08X} {k}" for k, v in sorted(bits.items(), key=lambda kv: kv[1]))
    return f"{what} bit field (bits combine; 0 = no error). The plant reports {flags}."


AXIS_STATE = {0: "UNDEFINED", 1: "IDLE", 2: "STARTUP_SEQUENCE", 3: "FULL_CALIBRATION_SEQUENCE", 4: "MOTOR_CALIBRATION",
              6: "ENCODER_INDEX_SEARCH", 7: "ENCODER_OFFSET_CALIBRATION", 8: "CLOSED_LOOP_CONTROL",
              10: "ENCODER_DIR_FIND"}
CONTROL_MODE = {0: "VOLTAGE_CONTROL", 1: "TORQUE_CONTROL", 2: "VELOCITY_CONTROL", 3: "POSITION_CONTROL"}
INPUT_MODE = {0: "INACTIVE", 1: "PASSTHROUGH", 2: "VEL_RAMP", 3: "POS_FILTER", 4: "MIX_CHANNELS",
              5: "TRAP_TRAJ", 6: "TORQUE_RAMP", 7: "MIRROR", 8: "TUNING"}
PROCEDURE_RESULT = {0: "SUCCESS", 1: "BUSY", 2: "CANCELLED", 3: "DISARMED", 13: "INVALID_STATE"}
# signal name -> value table (any message that has the signal)
CHOICES = {"Axis_State": AXIS_STATE, "Axis_Requested_State": AXIS_STATE, "Control_Mode": CONTROL_MODE,
           "Input_Mode": INPUT_MODE, "Procedure_Result": PROCEDURE_RESULT}

SYNC_ID = 0x080

FRAMES = [
    Frame(0x00, (V6,), "Get_Version", "req", 8, [
        S("Protocol_Version", 0, 8), S("Hw_Version_Major", 8, 8), S("Hw_Version_Minor", 16, 8),
        S("Hw_Version_Variant", 24, 8), S("Fw_Version_Major", 32, 8), S("Fw_Version_Minor", 40, 8),
        S("Fw_Version_Revision", 48, 8), S("Fw_Version_Unreleased", 56, 8)],
        "Not for node 4: id 0x080 is always CANopen SYNC."),
    Frame(0x01, (V6,), "Heartbeat", "tx", 8, [
        S("Axis_Error", 0, 32, comment=bits_comment("ODriveError", ERR06)),
        S("Axis_State", 32, 8),
        S("Procedure_Result", 40, 8, comment="BUSY while a calibration runs, SUCCESS when it ended, "
          "CANCELLED when another Set_Axis_State ended it, INVALID_STATE after a state the axis cannot run."),
        S("Trajectory_Done_Flag", 48, 1)],
        "Axis_Error = Active_Errors | Disarm_Reason (0.6.10). Byte 6 bits 1-7 and byte 7 are 0."),
    Frame(0x01, (V5,), "Heartbeat", "tx", 8, [
        S("Axis_Error", 0, 32, comment=bits_comment("AxisError", ERR05_AXIS)),
        S("Axis_State", 32, 8),
        S("Motor_Error_Flag", 40, 1), S("Encoder_Error_Flag", 48, 1),
        S("Controller_Error_Flag", 56, 1), S("Trajectory_Done_Flag", 63, 1)],
        "Controller_Error_Flag: overspeed or an invalid input or mirror axis (Get_Controller_Error)."),
    Frame(0x02, BOTH, "Estop", "rx", 0, [],
          "Latches ESTOP_REQUESTED: the axis goes IDLE with its setpoints and integrator zeroed "
          "(its inputs kept); Clear_Errors then Set_Axis_State CLOSED_LOOP_CONTROL arm it again."),
    Frame(0x03, (V6,), "Get_Error", "req", 8, [
        S("Active_Errors", 0, 32, comment=bits_comment("ODriveError", ERR06)),
        S("Disarm_Reason", 32, 32, comment="The error bits that caused the last disarm. "
          + bits_comment("ODriveError", ERR06))], ""),
    Frame(0x03, (V5,), "Get_Motor_Error", "req", 8, [
        S("Motor_Error", 0, 32, comment="Always 0.")], ""),
    Frame(0x04, (V5,), "Get_Encoder_Error", "req", 8, [
        S("Encoder_Error", 0, 32, comment=bits_comment("EncoderError", ERR05_ENCODER))], ""),
    Frame(0x04, (V6,), "RxSdo", "rx", 4, [
        S("Opcode", 0, 8, comment="0 read (answered by TxSdo), 1 write (not answered, as 0.6.10)."),
        S("Endpoint_ID", 8, 16, comment="flat_endpoints.json id of firmware 0.6.10 (docs/can.md lists those served)."),
        S("Reserved", 24, 8), S("Value", 32, 32, comment="The value's bytes, little-endian, by the endpoint's type.")],
        "An endpoint the plant does not serve is not answered."),
    Frame(0x05, (V5,), "Get_Sensorless_Error", "req", 8, [
        S("Sensorless_Error", 0, 32, comment="Always 0.")], ""),
    Frame(0x05, (V6,), "TxSdo", "ans", 8, [
        S("Reserved0", 0, 8), S("Endpoint_ID", 8, 16), S("Reserved1", 24, 8), S("Value", 32, 32)],
        "The answer to an RxSdo read."),
    Frame(0x06, (V5,), "Set_Axis_Node_ID", "rx", 4, [S("Axis_Node_ID", 0, 32)],
          "At once; a node id above 63 or another axis' id is rejected."),
    Frame(0x06, (V6,), "Address", "rx", 0, [
        S("Node_ID", 0, 8), S("Serial_Number", 8, 48)],
        "RTR or DLC 0 to the node or to 0x3F (every axis): each answers with its node id and serial "
        "number. With a serial number that matches (0 matches any) the axis takes Node_ID; a node "
        "whose id matches but not its serial becomes unaddressed (0x3F).", answered=True),
    Frame(0x07, BOTH, "Set_Axis_State", "rx", 4, [S("Axis_Requested_State", 0, 32)],
          "The calibrations last calib_s each (FULL_CALIBRATION_SEQUENCE: MOTOR_CALIBRATION, then "
          "ENCODER_OFFSET_CALIBRATION, then IDLE); STARTUP_SEQUENCE goes IDLE; CLOSED_LOOP_CONTROL "
          "(re-)arms; any other state latches INVALID_STATE. With an error latched the axis stays IDLE."),
    Frame(0x08, (V5,), "Set_Axis_Startup_Config", "rx", 0, [],
          "Accepted and does nothing (not implemented in the firmware either)."),
    Frame(0x09, BOTH, "Get_Encoder_Estimates", "tx+req", 8, [
        F("Pos_Estimate", 0, "rev"), F("Vel_Estimate", 32, "rev/s")],
        "Motor position = dir * joint angle / (2 pi) and its rate; sent cyclically and on request. "
        "A data frame with DLC > 0 and this id from anyone else is rejected."),
    Frame(0x0A, (V5,), "Get_Encoder_Count", "req", 8, [
        S("Shadow_Count", 0, 32, "s"), S("Count_In_Cpr", 32, 32, "s")],
        "Counts of an 8192-count encoder (cpr 8192) at the position estimate."),
    Frame(0x0B, BOTH, "Set_Controller_Mode", "rx", 8, [
        S("Control_Mode", 0, 32), S("Input_Mode", 32, 32)],
        "VOLTAGE_CONTROL, MIX_CHANNELS and TUNING are rejected; another unknown input mode fails "
        "the controller when it runs (0.5 INVALID_INPUT_MODE, 0.6 BAD_CONFIG)."),
    Frame(0x0C, BOTH, "Set_Input_Pos", "rx", 4, [
        F("Input_Pos", 0, "rev"), S("Vel_FF", 32, 16, "s", 0.001, "rev/s"),
        S("Torque_FF", 48, 16, "s", 0.001, "Nm")],
        "DLC 4 is enough: the feed-forwards are 0 in a shorter frame."),
    Frame(0x0D, BOTH, "Set_Input_Vel", "rx", 4, [
        F("Input_Vel", 0, "rev/s"), F("Input_Torque_FF", 32, "Nm")],
        "DLC 4 is enough: the feed-forward is 0 in a shorter frame."),
    Frame(0x0E, BOTH, "Set_Input_Torque", "rx", 4, [F("Input_Torque", 0, "Nm")],
          "Any finite torque; the controller clamps it to the torque limit."),
    Frame(0x0F, BOTH, "Set_Limits", "rx", 8, [
        F("Velocity_Limit", 0, "rev/s"), F("Current_Limit", 32, "A")],
        "Torque limit = min(Kt * Current_Limit, the bus' torque limit)."),
    Frame(0x11, BOTH, "Set_Traj_Vel_Limit", "rx", 4, [F("Traj_Vel_Limit", 0, "rev/s")], "TRAP_TRAJ."),
    Frame(0x12, BOTH, "Set_Traj_Accel_Limits", "rx", 8, [
        F("Traj_Accel_Limit", 0, "rev/s^2"), F("Traj_Decel_Limit", 32, "rev/s^2")], "TRAP_TRAJ."),
    Frame(0x13, BOTH, "Set_Traj_Inertia", "rx", 4, [F("Traj_Inertia", 0, "Nm/(rev/s^2)")],
          "The acceleration feed-forward of VEL_RAMP, POS_FILTER and TRAP_TRAJ."),
    Frame(0x14, BOTH, "Get_Iq", "req", 8, [F("Iq_Setpoint", 0, "A"), F("Iq_Measured", 32, "A")],
          "Iq = torque / Kt."),
    Frame(0x15, (V5,), "Get_Sensorless_Estimates", "req", 8, [
        F("Sensorless_Pos_Estimate", 0, "rev"), F("Sensorless_Vel_Estimate", 32, "rev/s")],
        "0, 0: the sensorless estimator does not run (no sensorless mode)."),
    Frame(0x15, (V6,), "Get_Temperature", "req", 8, [
        F("FET_Temperature", 0, "degC"), F("Motor_Temperature", 32, "degC")], "The ambient (25 C)."),
    Frame(0x16, (V5,), "Reboot", "rx", 0, [], "The board (both axes of a v3.6) restarts from its saved configuration."),
    Frame(0x16, (V6,), "Reboot", "rx", 0, [
        S("Action", 0, 8, comment="0 reboot, 1 save_configuration (then reboot; only in IDLE), "
          "2 erase_configuration (then reboot), 3 enter DFU (not emulated).")], ""),
    Frame(0x17, BOTH, "Get_Bus_Voltage_Current", "req", 8, [
        F("Bus_Voltage", 0, "V"), F("Bus_Current", 32, "A")], ""),
    Frame(0x18, BOTH, "Clear_Errors", "rx", 0, [
        S("Identify", 0, 8, comment="Optional; ignored by the plant.")],
        "Clears the latched errors (not a plant fault): 0.5 of the whole board, 0.6 with "
        "Disarm_Reason; the axis stays IDLE until Set_Axis_State CLOSED_LOOP_CONTROL."),
    Frame(0x19, (V5,), "Set_Linear_Count", "rx", 4, [S("Linear_Count", 0, 32, "s")],
          "The position estimate becomes Linear_Count / 8192 rev here (setpoints move with it)."),
    Frame(0x19, (V6,), "Set_Absolute_Position", "rx", 4, [F("Position", 0, "rev")],
          "The position estimate becomes Position here (setpoints move with it)."),
    Frame(0x1A, BOTH, "Set_Pos_Gain", "rx", 4, [F("Pos_Gain", 0, "(rev/s)/rev")], ""),
    Frame(0x1B, BOTH, "Set_Vel_Gains", "rx", 8, [
        F("Vel_Gain", 0, "Nm/(rev/s)"), F("Vel_Integrator_Gain", 32, "Nm/rev")], ""),
    Frame(0x1C, (V5,), "Get_ADC_Voltage", "ans", 8, [F("ADC_Voltage", 0, "V")],
          "Asked by a data frame whose byte 0 is the gpio (0..16): 0 V, nothing is wired."),
    Frame(0x1C, (V6,), "Get_Torques", "req", 8, [
        F("Torque_Target", 0, "Nm"), F("Torque_Estimate", 32, "Nm")], ""),
    Frame(0x1D, (V5,), "Get_Controller_Error", "req", 8, [
        S("Controller_Error", 0, 32, comment="0x1 OVERSPEED, 0x2 INVALID_INPUT_MODE, 0x8 INVALID_MIRROR_AXIS.")], "",
        data_request=True),
    Frame(0x1D, (V6,), "Get_Powers", "req", 8, [
        F("Electrical_Power", 0, "W"), F("Mechanical_Power", 32, "W")], "Lossless: both torque x velocity."),
]


def frames_of(version):
    return [f for f in FRAMES if version in f.versions]
