#!/usr/bin/env python3
"""Write the plant's ODrive "CAN Simple" DBC files from one table of frames.

usage: tools/make_dbc.py [--nodes 0,1,2] [--out DIR]     write DIR/odrive-0.5.dbc, odrive-0.6.dbc, wmr.dbc
                                                         and the frame table of docs/can.md
       tools/make_dbc.py --check [--header rig/odrive/odrive_defs.h]
       tools/make_dbc.py --print 0.5|0.6 [--nodes N,N,N]  one DBC to stdout

The table (FRAMES below) is rig/odrive/odrive_can.h's frame table, copied: the contract the plant
implements. odrive-0.5.dbc has the frames of firmware 0.5.x, odrive-0.6.dbc those of 0.6.x, and
wmr.dbc is the plant's default protocol: the same text as odrive-0.6.dbc.
Message names are ODrive's own (Axis<node>_Heartbeat, ...), one set per node of --nodes (default
0, 1, 2, the plant's default node ids; the k-th node is the plant's axis k). Requests (Get_*) are
messages sent by the ODrive node with the layout of its answer; the plant takes an RTR frame, or a
data frame with DLC 0, with that id as the request (attribute WMR_RtrRequest = 1). Command frames
are declared with DLC 8, payload first, as in ODrive's DBC; the plant accepts any DLC from the
attribute WMR_MinDLC up (tests/can_decode.py reads both attributes). Axis_Error and the other
error words are bit fields: their bits are in the comments, not in VAL_ tables.

The same table is the frame reference of docs/can.md: the part between its "frame table"
markers is written here, so a frame is described once (the header's wire constants are checked
against it, below).

--check (make test): the shipped rig/*.dbc and docs/can.md's frame table equal what this script
writes (for the default nodes),
each loads in cantools (strict) with every signal inside its message's DLC and the ids and names
of the table, and every constant that --header defines for the wire (WMR_ODRV_CMD_*, _SYNC_ID,
_STATE_*, _CONTROL_*, _INPUT_*, _PROC_*, the error bits) has the same value in the table; when the
header is the per-version contract (it defines WMR_ODRV_PROTO_05), also the other way round.
Exit status: 0 ok, 1 a check failed, 2 bad usage.
"""
import argparse
import os
import re
import sys
from collections import namedtuple

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
V5, V6 = "0.5", "0.6"
BOTH = (V5, V6)
DEFAULT_NODES = (0, 1, 2)
DEFAULT_PROTOCOL = V6  # the plant's default (wmr_odrv_config_default)

# kind: u = unsigned integer, s = signed integer, f = IEEE 754 float32 (size 32)
Sig = namedtuple("Sig", "name start size kind scale unit comment")


def S(name, start, size, kind="u", scale=1, unit="", comment=""):
    return Sig(name, start, size, kind, scale, unit, comment)


def F(name, start, unit, comment=""):
    return Sig(name, start, 32, "f", 1, unit, comment)


# direction: "rx" a command to the ODrive (sent by the host), "tx" sent by the ODrive on its own,
# "req" an answer to a request, "tx+req" both (cyclic and on request).
# min_dlc: the shortest data frame the plant accepts (commands), or 8 (what the plant sends).
Frame = namedtuple("Frame", "cmd versions name direction min_dlc signals comment")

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
        "whose id matches but not its serial becomes unaddressed (0x3F)."),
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
        S("Controller_Error", 0, 32, comment="0x1 OVERSPEED, 0x2 INVALID_INPUT_MODE, 0x8 INVALID_MIRROR_AXIS.")], ""),
    Frame(0x1D, (V6,), "Get_Powers", "req", 8, [
        F("Electrical_Power", 0, "W"), F("Mechanical_Power", 32, "W")], "Lossless: both torque x velocity."),
]

AXIS_ROLE = ["theta_1, drive of rear wheel 1", "theta_2, drive of rear wheel 2",
             "phi_3, steering of the front wheel"]

NS = """NS_ :
\tNS_DESC_
\tCM_
\tBA_DEF_
\tBA_
\tVAL_
\tCAT_DEF_
\tCAT_
\tFILTER
\tBA_DEF_DEF_
\tEV_DATA_
\tENVVAR_DATA_
\tSGTYPE_
\tSGTYPE_VAL_
\tBA_DEF_SGTYPE_
\tBA_SGTYPE_
\tSIG_TYPE_REF_
\tVAL_TABLE_
\tSIG_GROUP_
\tSIG_VALTYPE_
\tSIGTYPE_VALTYPE_
\tBO_TX_BU_
\tBA_DEF_REL_
\tBA_REL_
\tBA_DEF_DEF_REL_
\tBU_SG_REL_
\tBU_EV_REL_
\tBU_BO_REL_
\tSG_MUL_VAL_
"""


def frames_of(version):
    return [f for f in FRAMES if version in f.versions]


def dlc_of(fr):
    return 8 if fr.signals else 0


def q(text):
    return text.replace('"', "'")


def fmt_num(x):
    return repr(x) if isinstance(x, float) else str(x)


def render(version, nodes=DEFAULT_NODES):
    """The DBC text for one protocol version and node ids."""
    nodes = list(nodes)
    node_name = {n: f"ODrive_Axis{n}" for n in nodes}
    out = [f'VERSION "wmr-odrive-cansimple-{version}"', "", "", NS, "BS_:", "",
           "BU_: Master " + " ".join(node_name[n] for n in nodes), "", ""]
    msgs = []  # (frame_id, name, frame or None, node)
    for n in nodes:
        for fr in frames_of(version):
            fid = n << 5 | fr.cmd
            if fid == SYNC_ID:
                continue  # node 4's cmd 0: id 0x080 is always SYNC
            msgs.append((fid, f"Axis{n}_{fr.name}", fr, n))
    msgs.append((SYNC_ID, "SYNC", None, None))
    msgs.sort(key=lambda m: m[0])

    cms, bas, vals, valtypes = [], [], [], []
    for fid, name, fr, n in msgs:
        if fr is None:
            out += [f"BO_ {fid} {name}: 0 Master", ""]
            cms.append(f'CM_ BO_ {fid} "CANopen SYNC, not node-addressed, any DLC: in lockstep mode the '
                       f'plant advances one period per SYNC. Id 0x080 is also node 4\'s cmd 0.";')
            bas.append(f'BA_ "WMR_MinDLC" BO_ {fid} 0;')
            continue
        from_odrive = fr.direction != "rx"
        sender = node_name[n] if from_odrive else "Master"
        receiver = "Master" if from_odrive else node_name[n]
        out.append(f"BO_ {fid} {name}: {dlc_of(fr)} {sender}")
        for s in fr.signals:
            sign = "-" if s.kind in "sf" else "+"
            out.append(f' SG_ {s.name} : {s.start}|{s.size}@1{sign} ({fmt_num(s.scale)},0) [0|0] '
                       f'"{s.unit}" {receiver}')
            if s.kind == "f":
                valtypes.append(f"SIG_VALTYPE_ {fid} {s.name} : 1;")
            if s.name in CHOICES:
                vals.append(f"VAL_ {fid} {s.name} " +
                            " ".join(f'{v} "{t}"' for v, t in sorted(CHOICES[s.name].items())) + " ;")
            if s.comment:
                cms.append(f'CM_ SG_ {fid} {s.name} "{q(s.comment)}";')
        out.append("")
        k = nodes.index(n)
        role = f"Node {n} = axis {k}" + (f" ({AXIS_ROLE[k]})" if k < len(AXIS_ROLE) else "")
        how = {"rx": (f"Command to the plant; accepted with DLC {fr.min_dlc} or more (bytes after the "
                      f"payload are not read)." if fr.min_dlc else "Command to the plant, any DLC."),
               "tx": "Sent by the plant cyclically, DLC 8.",
               "req": "Answer of the plant, DLC 8, to a request: an RTR frame, or a data frame with "
                      "DLC 0, with this id.",
               "ans": "Sent by the plant, DLC 8, in answer to the frame named in the notes.",
               "tx+req": "Sent by the plant, DLC 8, cyclically and in answer to a request: an RTR "
                         "frame, or a data frame with DLC 0, with this id."}[fr.direction]
        cms.append(f'CM_ BO_ {fid} "{q(" ".join(x for x in (role + ".", how, fr.comment) if x))}";')
        bas.append(f'BA_ "WMR_MinDLC" BO_ {fid} {fr.min_dlc};')
        if "req" in fr.direction:
            bas.append(f'BA_ "WMR_RtrRequest" BO_ {fid} 1;')

    out.append("")
    out.append(f'CM_ "ODrive CAN Simple, firmware {version}.x frames of the wmr plant (rig/odrive/odrive_can.h), '
               f'nodes {", ".join(map(str, nodes))}. Arbitration id = node_id * 32 + cmd_id, 11-bit, '
               f'little-endian payloads. Commands are declared with DLC 8 as in ODrive\'s DBC; the plant '
               f'accepts any DLC from WMR_MinDLC to 8. Requests (WMR_RtrRequest = 1) are listed with the '
               f'layout of their answer. Frames for other node ids are ignored; unknown commands to these '
               f'nodes are rejected. Written by tools/make_dbc.py: do not edit.";')
    out.append('CM_ BU_ Master "The host: the controller under test.";')
    for k, n in enumerate(nodes):
        role = f" ({AXIS_ROLE[k]})" if k < len(AXIS_ROLE) else ""
        out.append(f'CM_ BU_ {node_name[n]} "The plant\'s axis {k}{role} as ODrive node {n}.";')
    out += cms
    out += ['BA_DEF_ BO_ "WMR_MinDLC" INT 0 8;', 'BA_DEF_ BO_ "WMR_RtrRequest" INT 0 1;',
            'BA_DEF_ "BusType" STRING ;', 'BA_DEF_DEF_ "WMR_MinDLC" 8;', 'BA_DEF_DEF_ "WMR_RtrRequest" 0;',
            'BA_DEF_DEF_ "BusType" "CAN";', 'BA_ "BusType" "CAN";']
    out += bas + vals + valtypes
    return "\n".join(out) + "\n"


def outputs(nodes=DEFAULT_NODES):
    """file name -> text of every shipped DBC."""
    return {"odrive-0.5.dbc": render(V5, nodes), "odrive-0.6.dbc": render(V6, nodes),
            "wmr.dbc": render(DEFAULT_PROTOCOL, nodes)}


# ------------------------------------------------------------------------------------ checks
def sig_bits(s):
    """The bit positions a little-endian signal covers."""
    return set(range(s.start, s.start + s.length))


def check_loaded(path, version, nodes):
    """Load with cantools and check the layout against the table; a list of problems."""
    import cantools
    bad = []
    try:
        db = cantools.database.load_file(path, strict=True)
    except Exception as e:  # cantools raises several types
        return [f"{path}: does not load in cantools: {e}"], 0
    want = {}
    for n in nodes:
        for fr in frames_of(version):
            if n << 5 | fr.cmd != SYNC_ID:
                want[n << 5 | fr.cmd] = (f"Axis{n}_{fr.name}", fr)
    want[SYNC_ID] = ("SYNC", None)
    got = {m.frame_id: m for m in db.messages}
    if set(got) != set(want):
        bad.append(f"{path}: ids {sorted(set(got) ^ set(want))} differ from the table")
    for fid, m in got.items():
        if fid not in want:
            continue
        name, fr = want[fid]
        if m.name != name or m.is_extended_frame:
            bad.append(f"{path}: id 0x{fid:03X} is {m.name} (extended {m.is_extended_frame}), not {name}")
        used = set()
        for s in m.signals:
            if s.byte_order != "little_endian":
                bad.append(f"{path}: {m.name}.{s.name} is not little-endian")
            b = sig_bits(s)
            if max(b, default=-1) >= 8 * m.length:
                bad.append(f"{path}: {m.name}.{s.name} (bits {s.start}..{s.start + s.length - 1}) is outside DLC {m.length}")
            if b & used:
                bad.append(f"{path}: {m.name}.{s.name} overlaps another signal")
            used |= b
        sigs = fr.signals if fr else []
        if [(s.name, s.start, s.length, s.is_float, s.is_signed, s.scale, s.unit or "") for s in m.signals] != \
           [(s.name, s.start, s.size, s.kind == "f", s.kind in "sf", s.scale, s.unit) for s in sigs]:
            bad.append(f"{path}: {m.name}: signals differ from the table")
        attrs = m.dbc.attributes if m.dbc is not None else {}
        min_dlc = attrs["WMR_MinDLC"].value if "WMR_MinDLC" in attrs else None
        rtr = attrs["WMR_RtrRequest"].value if "WMR_RtrRequest" in attrs else 0
        if min_dlc != (fr.min_dlc if fr else 0) or min_dlc > m.length:
            bad.append(f"{path}: {m.name}: WMR_MinDLC {min_dlc} (DLC {m.length}) is not the table's")
        if rtr != (1 if fr and "req" in fr.direction else 0):
            bad.append(f"{path}: {m.name}: WMR_RtrRequest {rtr} is not the table's")
        # every value table entry encodes and decodes back
        for s in m.signals:
            for v in (s.choices or {}):
                data = m.encode({x.name: (v if x is s else 0) for x in m.signals})
                if m.decode(data, decode_choices=False)[s.name] != v:
                    bad.append(f"{path}: {m.name}.{s.name} value {v} does not round-trip")
    return bad, len(got)


DEFINE_RE = re.compile(r"^\s*#\s*define\s+WMR_ODRV(05|06)?_(\w+)\s+(0x[0-9A-Fa-f]+|[0-9]+)[uU]?\b", re.M)


def check_header(path):
    """The header's wire constants against the table; (problems, number of constants compared)."""
    try:
        text = open(path).read()
    except OSError as e:
        return [f"{path}: {e.strerror}"], 0
    defs = [(ver, name, int(val, 0)) for ver, name, val in DEFINE_RE.findall(text)]
    names = {(ver, name) for ver, name, _ in defs}
    contract = ("", "PROTO_05") in names  # the per-version contract (branch odrive-api on)
    norm = lambda s: s.upper()
    cmds = {}
    for fr in FRAMES:
        cmds.setdefault(fr.cmd, set()).add(norm(fr.name))
    tables = {"STATE_": AXIS_STATE, "CONTROL_": CONTROL_MODE, "INPUT_": INPUT_MODE, "PROC_": PROCEDURE_RESULT}
    bad, n = [], 0
    seen = {k: set() for k in ("cmd", "STATE_", "CONTROL_", "INPUT_", "PROC_", "err06", "err05a", "err05e")}
    for ver, name, val in defs:
        if ver == "" and name == "SYNC_ID":
            n += 1
            if val != SYNC_ID:
                bad.append(f"{path}: WMR_ODRV_SYNC_ID = 0x{val:X}, the table has 0x{SYNC_ID:X}")
            continue
        if ver == "" and name.startswith("CMD_"):
            n += 1
            seen["cmd"].add(val)
            if norm(name[4:]) not in cmds.get(val, set()):
                bad.append(f"{path}: WMR_ODRV_{name} = 0x{val:02X}: the table has {sorted(cmds.get(val, ['nothing']))} there")
            continue
        for pre, table in tables.items():
            if ver == "" and name.startswith(pre):
                n += 1
                seen[pre].add(val)
                want = name[len(pre):] + ("_CONTROL" if pre == "CONTROL_" else "")
                if table.get(val) != want:
                    bad.append(f"{path}: WMR_ODRV_{name} = {val}: the table's value {val} is {table.get(val)}")
        bits = None
        if (ver == "06" and name.startswith("ERR_")) or (ver == "" and name.startswith("ERR_")):
            bits, key, bare = ERR06, "err06", name[4:]
        elif ver == "05" and name.startswith("AXIS_ERR_"):
            bits, key, bare = ERR05_AXIS, "err05a", name[9:]
        elif ver == "05" and name.startswith("ENCODER_ERR_"):
            bits, key, bare = ERR05_ENCODER, "err05e", name[12:]
        if bits is not None:
            n += 1
            seen[key].add(val)
            if bits.get(bare) != val:
                bad.append(f"{path}: WMR_ODRV{ver}_{name} = 0x{val:08X}, the table has {bits.get(bare)}")
    if contract:  # and the other way round: nothing in the table that the contract lacks
        every = {"cmd": {f.cmd for f in FRAMES}, "STATE_": set(AXIS_STATE), "CONTROL_": set(CONTROL_MODE),
                 "INPUT_": set(INPUT_MODE), "PROC_": set(PROCEDURE_RESULT), "err06": set(ERR06.values()),
                 "err05a": set(ERR05_AXIS.values()), "err05e": set(ERR05_ENCODER.values())}
        for k, vals in every.items():
            if vals - seen[k]:
                bad.append(f"{path}: the table has {k} values {sorted(vals - seen[k])} that the header does not define")
    return bad, n


DOC = os.path.join(REPO, "docs", "can.md")
DOC_BEGIN = "<!-- frame table: written by tools/make_dbc.py from its FRAMES, do not edit -->"
DOC_END = "<!-- end of the frame table -->"
DOC_DIR = {"rx": "to plant", "tx": "from plant, cyclic", "req": "answer to a request", "ans": "answer",
           "tx+req": "from plant, cyclic and on request"}


def doc_signal(sg):
    kind = {"u": "uint", "s": "int", "f": "float"}[sg.kind] + str(sg.size)
    if sg.size == 1:
        kind = "bit"
    unit = (f"{fmt_num(sg.scale)} {sg.unit}" if sg.scale != 1 else sg.unit).strip()
    at = f"bit {sg.start}" if sg.size == 1 or sg.start % 8 else f"byte {sg.start // 8}"
    return f"{kind} {sg.name}" + (f" [{unit}]" if unit else "") + f" ({at})"


def doc_table():
    """The markdown frame reference: one row per frame and protocol set, in cmd order."""
    rows = ["| cmd | frame | firmware | direction | min DLC | payload (little-endian) | notes |",
            "|---|---|---|---|---|---|---|"]
    for fr in sorted(FRAMES, key=lambda f: (f.cmd, f.versions)):
        payload = ", ".join(doc_signal(sg) for sg in fr.signals) or "none"
        notes = [fr.comment] if fr.comment else []
        notes += [f"{sg.name}: {sg.comment}" for sg in fr.signals if sg.comment]
        choice = [n for n in (sg.name for sg in fr.signals) if n in CHOICES]
        notes += [f"{n}: " + ", ".join(f"{k} {v}" for k, v in sorted(CHOICES[n].items())) for n in choice]
        dlc = "8" if fr.direction != "rx" else str(fr.min_dlc)
        notes = [n if n.endswith(".") else n + "." for n in notes]
        cell, pcell = (" ".join(notes).replace("|", "\\|"), payload.replace("|", "\\|"))
        rows.append(f"| 0x{fr.cmd:02X} | {fr.name} | {', '.join(fr.versions)} | {DOC_DIR[fr.direction]} | {dlc} "
                    f"| {pcell} | {cell} |")
    rows.append(f"| id 0x{SYNC_ID:03X} | CANopen SYNC | {', '.join(BOTH)} | to plant | any | any | lockstep: "
                "advance one period (so id 0x080 is never node 4's Get_Version) |")
    return "\n".join(rows) + "\n"


KEYS_BEGIN = "<!-- config key table: written by tools/make_dbc.py from rig/odrive/odrive_can.c's kKeys, do not edit -->"
KEYS_END = "<!-- end of the config key table -->"
KEY_RE = re.compile(r'^\s*KEY\("([^"]*)",\s*(NULL|"[^"]*"),\s*(\w+),\s*(\w+),\s*(\d+)\)', re.M)
MSG_RE = re.compile(r'^\s*X\((\w+),\s*(\w+),\s*(\d+),\s*"([^"]*)",\s*"([^"]*)",\s*(\d+),\s*(\d+),\s*(\d+)\)', re.M)
FIELD_RE = re.compile(r'^\s*(?:float|int|uint32_t)\s+(\w+)(?:\[[^]]*\])?;\s*/\*(.*?)\*/', re.M | re.S)


def key_table():
    """The configuration keys of rig/odrive/odrive_can.c (and the message rates of rig/odrive/odrive_defs.h's
    WMR_ODRV_MSGS) as the markdown table of docs/can.md."""
    src = open(os.path.join(REPO, "rig", "odrive", "odrive_can.c")).read()
    hdr = open(os.path.join(REPO, "rig", "odrive", "odrive_defs.h")).read()
    body = hdr[hdr.index("typedef struct {\n  int node_id;"):]
    body = body[:body.index("} wmr_odrv_axis_config;")]
    what = {f: " ".join(c.split()) for f, c in FIELD_RE.findall(body)}
    rows = ["| key after `axisN.` (0.5) | key (0.6) | type | 0.6.10 endpoint | meaning [units] [stock default] |",
            "|---|---|---|---|---|"]
    for k5, k6, typ, field, sdo in KEY_RE.findall(src):
        k6 = k6.strip('"') if k6 != "NULL" else ""
        rows.append(f"| `{k5}` | {'`' + k6 + '`' if k6 else '-'} | {typ.lower()} | {sdo if sdo != '0' else '-'} | "
                    f"{what.get(field, '')} |")
    for slot, cmd, ver, k5, k6, d5, d6, sdo in MSG_RE.findall(hdr):
        rows.append(f"| {'`config.can.' + k5 + '`' if k5 else '-'} | {'`config.can.' + k6 + '`' if k6 else '-'} | uint "
                    f"| {sdo if k6 else '-'} | cyclic {slot.replace('_', ' ').lower()} [ms] "
                    f"[{d5 if k5 else '-'} / {d6 if k6 else '-'}] |")
    return "\n".join(rows) + "\n"


def doc_with_table(text):
    """text (docs/can.md) with its frame and key tables rewritten; None when markers are missing."""
    a, b = text.find(DOC_BEGIN), text.find(DOC_END)
    if a < 0 or b < a:
        return None
    text = text[:a] + DOC_BEGIN + "\n\n" + doc_table() + "\n" + text[b:]
    a, b = text.find(KEYS_BEGIN), text.find(KEYS_END)
    if a < 0 or b < a:
        return None
    return text[:a] + KEYS_BEGIN + "\n\n" + key_table() + "\n" + text[b:]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nodes", default=",".join(map(str, DEFAULT_NODES)), help="node ids (default 0,1,2)")
    ap.add_argument("--out", default=os.path.join(REPO, "rig"), help="directory to write to (default rig/)")
    ap.add_argument("--check", action="store_true", help="check the shipped files instead of writing")
    ap.add_argument("--header", default=os.path.join(REPO, "rig", "odrive", "odrive_defs.h"),
                    help="the contract header for --check (default rig/odrive/odrive_defs.h, the wire constants)")
    ap.add_argument("--print", dest="print_version", choices=BOTH, help="write one DBC to stdout")
    a = ap.parse_args()
    try:
        nodes = [int(x) for x in a.nodes.split(",")]
    except ValueError:
        ap.error(f"--nodes '{a.nodes}': not a comma-separated list of integers")
    if not nodes or len(set(nodes)) != len(nodes) or any(not 0 <= n <= 63 for n in nodes):
        ap.error("--nodes: distinct node ids 0..63")

    if a.print_version:
        sys.stdout.write(render(a.print_version, nodes))
        return 0
    if not a.check:
        os.makedirs(a.out, exist_ok=True)
        for name, text in outputs(nodes).items():
            with open(os.path.join(a.out, name), "w", newline="\n") as fh:
                fh.write(text)
            print(f"make_dbc: wrote {os.path.join(a.out, name)}")
        doc = doc_with_table(open(DOC).read())
        if doc is None:
            print(f"make_dbc: {DOC}: the frame table markers are missing", file=sys.stderr)
            return 1
        with open(DOC, "w", newline="\n") as fh:
            fh.write(doc)
        print(f"make_dbc: wrote the frame table of {DOC}")
        return 0

    if nodes != list(DEFAULT_NODES):
        ap.error("--check compares the shipped files, made for the default nodes")
    bad = []
    for name, text in outputs().items():
        path = os.path.join(REPO, "rig", name)
        try:
            shipped = open(path, newline="").read()
        except OSError as e:
            bad.append(f"{path}: {e.strerror}")
            continue
        same = shipped == text
        if not same:
            bad.append(f"{path}: differs from tools/make_dbc.py's output (run tools/make_dbc.py)")
        version = V5 if name == "odrive-0.5.dbc" else V6
        problems, count = check_loaded(path, version, nodes)
        bad += problems
        if same and not problems:
            print(f"make_dbc --check: rig/{name}: the generator's output; loads in cantools, {count} messages "
                  f"(firmware {version}), every signal inside its DLC")
    shipped = open(DOC).read()
    doc = doc_with_table(shipped)
    if doc is None:
        bad.append(f"{DOC}: the frame table markers are missing")
    elif doc != shipped:
        bad.append(f"{DOC}: the frame table differs from tools/make_dbc.py's (run make dbc)")
    else:
        print(f"make_dbc --check: docs/can.md: the frame table is the generator's ({len(FRAMES) + 1} rows)")
    problems, n = check_header(a.header)
    bad += problems
    if not problems:
        print(f"make_dbc --check: {os.path.relpath(a.header, REPO)}: {n} wire constants agree with the table")
    for b in bad:
        print(f"make_dbc --check: FAIL {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
