#!/usr/bin/env python3
"""Write the plant's ODrive "CAN Simple" DBC files from one table of frames.

usage: tools/make_dbc.py [--nodes 0,1,2] [--out DIR]     write DIR/odrive-0.5.dbc, odrive-0.6.dbc, wmr.dbc,
                                                         the frame table of docs/can.md and the codec's
                                                         rig/odrive/odrive_frames.h
       tools/make_dbc.py --check [--header rig/odrive/odrive_defs.h]
       tools/make_dbc.py --print 0.5|0.6 [--nodes N,N,N]  one DBC to stdout

The table is rig/odrive/odrive_frames.py's FRAMES: the contract the plant implements. odrive-0.5.dbc has the frames of firmware 0.5.x, odrive-0.6.dbc those of 0.6.x, and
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

--check (make test): the shipped rig/*.dbc, docs/can.md's frame table and rig/odrive/odrive_frames.h
equal what this script writes (for the default nodes),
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

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "rig", "odrive"))
from odrive_frames import (AXIS_STATE, BOTH, CHOICES, CONTROL_MODE, ERR05_AXIS, ERR05_ENCODER, ERR06,  # noqa: E402
                           FRAMES, INPUT_MODE, PROCEDURE_RESULT, SYNC_ID, V5, V6, frames_of)

DEFAULT_NODES = (0, 1, 2)
DEFAULT_PROTOCOL = V6  # the plant's default (wmr_odrv_config_default)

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


# ------------------------------------------------------------------------ the codec's C table
HEADER_OUT = os.path.join(REPO, "rig", "odrive", "odrive_frames.h")
KIND_C = {"rx": "COMMAND", "tx": "CYCLIC", "req": "REQUEST", "ans": "ANSWER", "tx+req": "CYCLIC_REQUEST"}


def c_header():
    """rig/odrive/odrive_frames.h: the table's rows as the X-macro WMR_ODRV_FRAMES, for the codec."""
    rows = []
    for fr in sorted(FRAMES, key=lambda f: (f.cmd, f.versions)):
        ver = " | ".join("WMR_ODRV_IN_0%s" % v[-1] for v in fr.versions)
        rows.append(f'  X(0x{fr.cmd:02X}, {ver}, "{fr.name}", WMR_ODRV_KIND_{KIND_C[fr.direction]}, {fr.min_dlc}, '
                    f'{int(fr.answered)}, {int(fr.data_request)})')
    width = max(len(r) for r in rows) + 1
    body = " \\\n".join(r.ljust(width) for r in rows[:-1]) + " \\\n" + rows[-1]
    return f"""/* The ODrive frames the plant emulates, one row per frame and firmware set. Written by
 * tools/make_dbc.py from rig/odrive/odrive_frames.py (its FRAMES, where each column is explained):
 * do not edit. odrive_can.c decides from it which frames a protocol has, which are requests,
 * which only an ODrive sends, and how short a command may be.
 *
 * X(cmd_id, versions, name, kind, min_dlc, answered, data_request) */
#ifndef WMR_RIG_ODRIVE_FRAMES_H
#define WMR_RIG_ODRIVE_FRAMES_H

/* versions: the firmware sets that have the frame */
enum {{ WMR_ODRV_IN_05 = 1, WMR_ODRV_IN_06 = 2 }};
/* kind: COMMAND from the host; CYCLIC sent by the ODrive on its own; REQUEST answered with its own
   layout when asked by an RTR frame (or a data frame of DLC 0); CYCLIC_REQUEST both; ANSWER sent
   in answer to another frame */
enum {{
  WMR_ODRV_KIND_COMMAND,
  WMR_ODRV_KIND_CYCLIC,
  WMR_ODRV_KIND_REQUEST,
  WMR_ODRV_KIND_CYCLIC_REQUEST,
  WMR_ODRV_KIND_ANSWER
}};

#define WMR_ODRV_FRAMES(X) \\
{body}

#endif
"""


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


KEYS_BEGIN = "<!-- config key table: written by tools/make_dbc.py from rig/odrive/odrive_keys.c's kKeys, do not edit -->"
KEYS_END = "<!-- end of the config key table -->"
KEY_RE = re.compile(r'^\s*KEY\("([^"]*)",\s*(NULL|"[^"]*"),\s*(\w+),\s*(\w+),\s*(\d+)\)', re.M)
MSG_RE = re.compile(r'^\s*X\((\w+),\s*(\w+),\s*(\d+),\s*"([^"]*)",\s*"([^"]*)",\s*(\d+),\s*(\d+),\s*(\d+)\)', re.M)
FIELD_RE = re.compile(r'^\s*(?:float|int|uint32_t)\s+(\w+)(?:\[[^]]*\])?;\s*/\*(.*?)\*/', re.M | re.S)


def key_table():
    """The configuration keys of rig/odrive/odrive_keys.c (and the message rates of rig/odrive/odrive_defs.h's
    WMR_ODRV_MSGS) as the markdown table of docs/can.md."""
    src = open(os.path.join(REPO, "rig", "odrive", "odrive_keys.c")).read()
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
        with open(HEADER_OUT, "w", newline="\n") as fh:
            fh.write(c_header())
        print(f"make_dbc: wrote {HEADER_OUT}")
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
    try:
        same = open(HEADER_OUT).read() == c_header()
    except OSError as e:
        same, _ = False, bad.append(f"{HEADER_OUT}: {e.strerror}")
    if not same:
        bad.append(f"{HEADER_OUT}: differs from tools/make_dbc.py's (run make dbc)")
    else:
        print(f"make_dbc --check: rig/odrive/odrive_frames.h: the generator's ({len(FRAMES)} frames)")
    problems, n = check_header(a.header)
    bad += problems
    if not problems:
        print(f"make_dbc --check: {os.path.relpath(a.header, REPO)}: {n} wire constants agree with the table")
    for b in bad:
        print(f"make_dbc --check: FAIL {b}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
