#!/usr/bin/env python3
"""Decode a candump -L log of the plant's CAN bus with the DBC, optionally check it against a trajectory.

usage: can_decode.py LOG [--dbc rig/wmr.dbc]
                         [--trajectory trajectory.csv --nodes 0,1,2 --coords theta_1,theta_2,phi_3
                          --dir -1,-1,1]

LOG is a candump -L text log, one frame a line: "(SEC.USEC) IFACE ID#DATA", ID 3 hex digits
(standard) or 8 (extended / error frame), DATA hex byte pairs (optionally '.'-separated), or
"R" / "R<dlc>" for a remote (RTR) frame. Every frame must be a message of the DBC and decode with
cantools: a data frame needs DLC >= the message's WMR_MinDLC attribute (bytes after the declared
length are ignored, as the plant does); a request, an RTR frame or a data frame with DLC 0, is
allowed only for messages with WMR_RtrRequest = 1 (the Get_* frames). Extended ids and error frames are not in the DBC and
fail. Prints one summary line with the count of every message.

With --trajectory (a CSV written by wmr-sim: header row with t, the coordinates and their rates
<coord>_dot), every Get_Encoder_Estimates data frame of node --nodes[k] must match some row of
the trajectory: Pos_Estimate == dir[k] coords[k] / (2 pi) and Vel_Estimate == dir[k] coords[k]_dot / (2 pi) in
the same row, each to relative 1e-6 or absolute 1e-6 (rev, rev/s). Reports the worst errors; fails
if any frame matches no row or no encoder frame was checked.

Exit status: 0 all decoded (and matched); 1 a frame failed; 2 bad command line or unreadable input.
"""
import argparse
import bisect
import csv
import math
import os
import re
import sys

TOL = 1e-6
LINE_RE = re.compile(r"\((\d+)\.(\d{6})\) (\S{1,15}) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(.*)")
RTR_RE = re.compile(r"[Rr]([0-8]?)")
DATA_RE = re.compile(r"(?:[0-9A-Fa-f]{2}(?:\.(?=[0-9A-Fa-f]))?){0,8}")
CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG = 0x80000000, 0x40000000, 0x20000000
MAX_REPORT = 20


def die(msg):
    print(f"can_decode: {msg}", file=sys.stderr)
    sys.exit(2)


def parse_line(line):
    """(can_id with flags, rtr, dlc, data bytes) or a string saying what is wrong."""
    m = LINE_RE.fullmatch(line)
    if not m:
        return "not a candump -L line '(SEC.USEC) IFACE ID#DATA'"
    ids, rest = m.group(4), m.group(5)
    can_id = int(ids, 16)
    if len(ids) == 8:
        if can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG):
            return "flag bits in the 8-digit id"
        if not can_id & CAN_ERR_FLAG:
            can_id |= CAN_EFF_FLAG
    r = RTR_RE.fullmatch(rest)
    if r:
        if can_id & CAN_ERR_FLAG:
            return "RTR error frame"
        return can_id, True, int(r.group(1) or 0), b""
    if not DATA_RE.fullmatch(rest):
        return f"bad data field '{rest}' (hex byte pairs, at most 8, or R[dlc]; CAN FD is not supported)"
    data = bytes.fromhex(rest.replace(".", ""))
    return can_id, False, len(data), data


def msg_attr(db, msg, name, fallback):
    attrs = msg.dbc.attributes if msg.dbc is not None else {}
    if name in attrs:
        return int(attrs[name].value)
    defs = db.dbc.attribute_definitions if db.dbc is not None else {}
    if name in defs and defs[name].default_value is not None:
        return int(defs[name].default_value)
    return fallback


def load_trajectory(path, coords, dirs):
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        die(f"{path}: {e.strerror}")
    if not rows:
        die(f"{path}: empty file")
    head = [h.strip() for h in rows[0]]
    need = ["t"] + [c for c in coords] + [c + "_dot" for c in coords]
    for n in need:
        if n not in head:
            die(f"{path}: no column '{n}' in the header")
    col = {n: head.index(n) for n in need}
    table = {c: ([], []) for c in coords}  # coord -> (positions [rev], velocities [rev/s])
    for ln, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            for c, s in zip(coords, dirs):
                table[c][0].append(s * float(row[col[c]]) / (2 * math.pi))
                table[c][1].append(s * float(row[col[c + "_dot"]]) / (2 * math.pi))
        except (ValueError, IndexError):
            die(f"{path}:{ln}: not a row of numbers")
    if not table[coords[0]][0]:
        die(f"{path}: no data rows")
    return table


def close(ref, x):
    d = abs(x - ref)
    return d <= TOL or d <= TOL * abs(ref)


class Matcher:
    """Finds a trajectory row whose (position, velocity) both match a frame's (float32) values."""

    def __init__(self, pos, vel):
        self.pos, self.vel = pos, vel
        self.by_pos = sorted(range(len(pos)), key=pos.__getitem__)
        self.by_vel = sorted(range(len(vel)), key=vel.__getitem__)
        self.spos = [pos[i] for i in self.by_pos]
        self.svel = [vel[i] for i in self.by_vel]
        self.hint = 0  # last matched row: logs are in time order, so the next row is near

    def _window(self, sorted_vals, x):
        t = max(TOL, 2 * TOL * abs(x)) * 1.01  # superset of every ref with close(ref, x)
        return bisect.bisect_left(sorted_vals, x - t), bisect.bisect_right(sorted_vals, x + t)

    def _err(self, i, p, v):
        return abs(p - self.pos[i]), abs(v - self.vel[i])

    def match(self, p, v):
        """(row, pos error, vel error) of a matching row, or None."""
        n = len(self.pos)
        best = None
        for i in range(max(0, self.hint - 2), min(n, self.hint + 4)):
            if close(self.pos[i], p) and close(self.vel[i], v):
                e = self._err(i, p, v)
                if best is None or max(e) < max(best[1:]):
                    best = (i,) + e
        if best is None:
            lo_p, hi_p = self._window(self.spos, p)
            lo_v, hi_v = self._window(self.svel, v)
            cand = (self.by_pos[lo_p:hi_p] if hi_p - lo_p <= hi_v - lo_v
                    else self.by_vel[lo_v:hi_v])
            for i in cand:
                if close(self.pos[i], p) and close(self.vel[i], v):
                    best = (i,) + self._err(i, p, v)
                    break
        if best is not None:
            self.hint = best[0]
        return best

    def nearest(self, p):
        k = bisect.bisect_left(self.spos, p)
        ks = [j for j in (k - 1, k) if 0 <= j < len(self.spos)]
        return min((self.by_pos[j] for j in ks), key=lambda i: abs(self.pos[i] - p))


def parse_args():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log", metavar="LOG", help="candump -L log")
    ap.add_argument("--dbc", default=os.path.join(here, "..", "rig", "wmr.dbc"),
                    help="DBC file (default: rig/wmr.dbc next to this script)")
    ap.add_argument("--trajectory", help="trajectory.csv to check encoder frames against")
    ap.add_argument("--nodes", default="0,1,2", help="node ids, comma separated (default 0,1,2)")
    ap.add_argument("--dir", default="-1,-1,1", help="the rig's --axis-dir (default -1,-1,1)")
    ap.add_argument("--coords", default="theta_1,theta_2,phi_3",
                    help="trajectory coordinate of each node (default theta_1,theta_2,phi_3)")
    return ap.parse_args()


def load_dbc(path):
    try:
        import cantools
    except ImportError:
        die("python module cantools is missing (pip install cantools)")
    try:
        return cantools.database.load_file(path)
    except Exception as e:  # cantools raises several types on a bad file
        die(f"{path}: {e}")


def trajectory_checkers(a):
    """node -> (coordinate, Matcher of its trajectory column), from --trajectory, --nodes, --coords, --dir."""
    try:
        nodes = [int(x) for x in a.nodes.split(",")]
    except ValueError:
        die(f"--nodes '{a.nodes}': not a list of integers")
    coords = [c.strip() for c in a.coords.split(",")]
    if len(nodes) != len(coords) or len(set(nodes)) != len(nodes) or not coords:
        die("--nodes and --coords need the same number of distinct entries")
    if any(n < 0 or n > 63 for n in nodes):
        die("--nodes: node ids are 0..63")
    try:
        dirs = [int(x) for x in a.dir.split(",")]
    except ValueError:
        dirs = []
    if len(dirs) != len(coords) or any(d not in (1, -1) for d in dirs):
        die(f"--dir '{a.dir}': one of 1 or -1 per coordinate")
    table = load_trajectory(a.trajectory, coords, dirs)
    return {n: (c, Matcher(*table[c])) for n, c in zip(nodes, coords)}


class Tally:
    """What the log held: the count of every message (in the order of their ids), the failures,
    and the encoder frames checked against the trajectory."""

    def __init__(self):
        self.counts = {}
        self.order = {}
        self.failures = []
        self.nframes = 0
        self.checked = self.matched = 0
        self.worst_p = self.worst_v = 0.0


def decode_frame(db, line, fail):
    """(message, count key, can_id, rtr, signals or None for a request) of one log line, or None
    after fail() said why it is not a frame of the DBC."""
    r = parse_line(line)
    if isinstance(r, str):
        fail(r)
        return None
    can_id, rtr, dlc, data = r
    if can_id & CAN_ERR_FLAG:
        fail("error frame (not in the DBC)")
        return None
    if can_id & CAN_EFF_FLAG:
        fail("extended id (the DBC has standard ids only)")
        return None
    try:
        msg = db.get_message_by_frame_id(can_id)
    except KeyError:
        fail(f"id 0x{can_id:03X} is not in the DBC")
        return None
    if msg.is_extended_frame:
        fail(f"id 0x{can_id:03X} is an extended id in the DBC")
        return None
    if rtr or (dlc == 0 and msg_attr(db, msg, "WMR_RtrRequest", 0) == 1 and msg.length > 0):
        if msg_attr(db, msg, "WMR_RtrRequest", 0) != 1:
            fail(f"{msg.name} cannot be requested by RTR")
            return None
        return msg, msg.name + ("(RTR)" if rtr else "(request)"), can_id, rtr, None
    min_dlc = msg_attr(db, msg, "WMR_MinDLC", msg.length)
    if dlc < min_dlc:
        fail(f"{msg.name} with DLC {dlc} < {min_dlc}")
        return None
    try:
        sig = msg.decode(data, decode_choices=False, allow_truncated=dlc < msg.length)
    except Exception as e:  # cantools.database.errors.DecodeError and friends
        fail(f"{msg.name} does not decode: {e}")
        return None
    return msg, msg.name, can_id, rtr, sig


def check_encoder(checkers, can_id, msg, sig, tally, fail):
    """A Get_Encoder_Estimates frame of a checked node against its trajectory column."""
    node = can_id >> 5
    if not (node in checkers and (can_id & 0x1F) == 0x09 and "Pos_Estimate" in sig
            and "Vel_Estimate" in sig):
        return
    coord, m = checkers[node]
    p, v = float(sig["Pos_Estimate"]), float(sig["Vel_Estimate"])
    tally.checked += 1
    hit = m.match(p, v) if math.isfinite(p) and math.isfinite(v) else None
    if hit is None:
        if math.isfinite(p):
            i = m.nearest(p)
            fail(f"{msg.name} ({coord}) pos {p!r} rev vel {v!r} rev/s matches no"
                 f" trajectory row (nearest position: row {i + 2} of the CSV,"
                 f" {m.pos[i]!r} rev, {m.vel[i]!r} rev/s)")
        else:
            fail(f"{msg.name} ({coord}) non-finite pos {p!r} / vel {v!r}")
    else:
        tally.matched += 1
        tally.worst_p, tally.worst_v = max(tally.worst_p, hit[1]), max(tally.worst_v, hit[2])


def report(a, tally):
    """The failures (at most MAX_REPORT) on stderr, the summary line on stdout; exit 1 on a failure."""
    failures, counts = tally.failures, tally.counts
    for f in failures[:MAX_REPORT]:
        print(f, file=sys.stderr)
    if len(failures) > MAX_REPORT:
        print(f"... and {len(failures) - MAX_REPORT} more", file=sys.stderr)
    parts = " ".join(f"{k}={counts[k]}" for k in sorted(counts, key=tally.order.__getitem__))
    status = "all decoded" if not failures else f"{len(failures)} FAILED"
    msg = f"can_decode: {a.log}: {tally.nframes} frames, {status}: {parts}"
    if a.trajectory:
        msg += f"; trajectory: {tally.checked} encoder frames checked, {tally.matched} matched"
        if tally.matched:
            msg += f", worst |pos err| {tally.worst_p:.3g} rev, worst |vel err| {tally.worst_v:.3g} rev/s"
        if tally.checked == 0:
            msg += " (no encoder frame of --nodes: FAILED)"
    print(msg)
    if failures or (a.trajectory and tally.checked == 0):
        sys.exit(1)


def main():
    a = parse_args()
    db = load_dbc(a.dbc)
    checkers = trajectory_checkers(a) if a.trajectory else {}
    try:
        fh = open(a.log, newline="")
    except OSError as e:
        die(f"{a.log}: {e.strerror}")
    tally = Tally()
    with fh:
        for ln, raw in enumerate(fh, start=1):
            line = raw.rstrip("\r\n")
            if not line.strip():
                continue
            tally.nframes += 1

            def fail(msg):
                tally.failures.append(f"{a.log}:{ln}: {msg}: {line}")

            r = decode_frame(db, line, fail)
            if r is None:
                continue
            msg, key, can_id, rtr, sig = r
            if sig is not None:
                check_encoder(checkers, can_id, msg, sig, tally, fail)
            tally.counts[key] = tally.counts.get(key, 0) + 1
            tally.order.setdefault(key, (msg.frame_id, rtr))
    report(a, tally)


if __name__ == "__main__":
    main()
