#!/usr/bin/env python3
"""Show a candump -L log decoded with a DBC: one line a frame, then the count of each message.

usage: tools/can_show.py LOG [--dbc rig/wmr.dbc] [-n N]

Each line: time since the first frame [s], the arbitration id (hex), the DBC message's name and
its signals (SIGNAL=value[unit], with the value's name where the DBC has a value table), e.g.
  0.010000  001  Axis0_Heartbeat  Axis_Error=0 Axis_State=8 Procedure_Result=0 Trajectory_Done_Flag=1
Generic: any message of the DBC is decoded, nothing about this plant is assumed. A remote (RTR)
frame shows as "remote request"; a frame whose id is not in the DBC (or that does not decode, or an
error or CAN FD frame) is shown as raw hex with "unknown" and why. Bytes after a message's length
are not decoded (the plant does not read them); a frame shorter than its message decodes the
signals it holds.

Prints the first N frames (default 16, 0: all), then the first frame of each message that was not
among them, then one line with the frame count of each message. Exit status: 0 (also with unknown frames); 2 bad command line, unreadable log or DBC.
This is a viewer; tests/can_decode.py is the strict checker the tests use.
"""
import argparse
import collections
import re
import sys

LINE_RE = re.compile(r"\((\d+(?:\.\d+)?)\)\s+(\S+)\s+([0-9A-Fa-f]+)(##?)(\S*)")
CAN_EFF_MASK, CAN_ERR_FLAG = 0x1FFFFFFF, 0x20000000


def die(msg):
    print(f"can_show: {msg}", file=sys.stderr)
    sys.exit(2)


def load_db(path):
    try:
        import cantools
    except ImportError:
        die("needs the cantools package (pip install cantools; make deps)")
    try:
        # strict=False: a DBC being extended may have overlapping or odd signals; show what decodes
        return cantools.database.load_file(path, strict=False)
    except Exception as e:  # cantools raises several types for unreadable or malformed files
        die(f"cannot load the DBC '{path}': {e}")


def fmt_value(sig, v):
    if isinstance(v, float):
        s = f"{v:.6g}"
    else:
        s = str(v)
    if sig is not None:
        if sig.unit:
            s += sig.unit.replace(" ", "")  # 1.25rev, 0.5Nm: one token per signal
        choices = sig.choices or {}
        if not isinstance(v, float) and v in choices:
            s += f"({choices[v]})"
    return s


class Shower:
    def __init__(self, db):
        self.db = db
        # standard and extended ids are different frames: key by (id, extended)
        self.by_id = {(m.frame_id, bool(m.is_extended_frame)): m for m in db.messages}

    def describe(self, ident, extended, fd, payload):
        """(name, text) of one frame; name is what the count at the end groups by."""
        raw = payload if payload else "(no data)"
        if fd:
            return "unknown", f"unknown  CAN FD frame: {raw}"
        if extended and ident & CAN_ERR_FLAG:
            return "unknown", f"unknown  error frame: {raw}"
        key = (ident & CAN_EFF_MASK if extended else ident, extended)
        msg = self.by_id.get(key)
        if payload[:1] in ("R", "r"):
            if msg is None:
                return "unknown", f"unknown  remote request {payload}"
            return msg.name, f"{msg.name}  remote request"
        hexdata = payload.replace(".", "")
        try:
            data = bytes.fromhex(hexdata)
        except ValueError:
            return "unknown", f"unknown  malformed data '{payload}'"
        spaced = " ".join(f"{b:02X}" for b in data) or "(no data)"
        if msg is None:
            return "unknown", f"unknown  {spaced}"
        try:
            values = msg.decode(data[: msg.length], decode_choices=False, allow_truncated=True)
        except Exception as e:
            return msg.name, f"{msg.name}  {spaced}  (does not decode: {e})"
        sigs = {s.name: s for s in msg.signals}
        parts = [f"{k}={fmt_value(sigs.get(k), v)}" for k, v in values.items()]
        if len(data) < msg.length:  # what is there decodes; say what is not
            parts.append(f"[{len(data)} of {msg.length} bytes: {spaced}]")
        return msg.name, "  ".join([msg.name, " ".join(parts)]).rstrip()


def main():
    ap = argparse.ArgumentParser(description="Show a candump -L log decoded with a DBC.")
    ap.add_argument("log", help="candump -L log: (SEC.USEC) IFACE ID#DATA per line")
    ap.add_argument("--dbc", default="rig/wmr.dbc")
    ap.add_argument("-n", type=int, default=16, help="frames to show (0: all); default 16")
    a = ap.parse_args()
    if a.n < 0:
        die("-n must be >= 0")
    shower = Shower(load_db(a.dbc))
    try:
        f = open(a.log, errors="replace")
    except OSError as e:
        die(f"cannot read '{a.log}': {e.strerror}")
    counts = collections.Counter()
    t0 = None
    shown = total = 0
    shown_names, firsts = set(), {}  # the first frame of each message, for those not shown
    with f:
        for lineno, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            m = LINE_RE.fullmatch(line)
            total += 1
            if not m:
                counts["unknown"] += 1
                if a.n == 0 or shown < a.n:
                    print(f"{'?':>9}  {'?':>3}  unknown  line {lineno} is not candump -L: {line[:60]}")
                    shown += 1
                continue
            t, _iface, ident_hex, sep, payload = m.groups()
            t = float(t)
            t0 = t if t0 is None else t0
            extended = len(ident_hex) > 3
            name, text = shower.describe(int(ident_hex, 16), extended, sep == "##", payload)
            counts[name] += 1
            out = f"{t - t0:9.6f}  {ident_hex:>3}  {text}"
            if a.n == 0 or shown < a.n:
                print(out)
                shown += 1
                shown_names.add(name)
            elif name not in firsts and name != "unknown":
                firsts[name] = out
    if total > shown:
        rest = [firsts[name] for name in firsts if name not in shown_names]
        print(f"  ... {total - shown} more" + ("; the first frame of each message not shown above:" if rest else ""))
        for out in rest:
            print(out)
    summary = ", ".join(f"{n} {k}" for k, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
    print(f"{total} frames: {summary}" if total else "no frames in the log")


if __name__ == "__main__":
    main()
