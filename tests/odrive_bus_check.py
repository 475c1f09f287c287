#!/usr/bin/env python3
"""Checks one ODrive-emulation run of tests/rig_vcan_guest.sh (odrive_run) against the rules of
rig/odrive/odrive_can.h, decoding the capture with the protocol's own DBC.

usage: odrive_bus_check.py DIR --protocol 0.5|0.6 --dbc rig/odrive-0.6.dbc

DIR holds candump.log (everything on vcan0, both directions), commands.csv and summary.json of a
wmr-rig run at 25 Hz with --watchdog WATCHDOG (DIR/watchdog_ms: at least 3 s, more where a
cansend is slow) --calibration 0.5, default directions (-1, -1, 1), the
shipped rig/odrive/plant_tuned*.json and --torque-constant 2 (20 N m at 10 A). The
script sent: requests, a calibration of node 2, five bad frames, torque control and a closed-loop
arm of all nodes,
1.5 N m once on node 1, 0.5 N m on node 0 for 1 s longer than the watchdog, a re-arm of node 1, then forward on
both drive axes (15 N m) and the steering at 20 N m (--torque-limit 20) until the plant stopped. Prints one line per check; exit 0 if all hold.
"""
import argparse
import csv
import json
import re
import sys

import cantools

LINE = re.compile(r"\((\d+\.\d{6})\) \S+ ([0-9A-Fa-f]{3})#(R\d?|[0-9A-Fa-f]*)$")
HB_PERIOD = 3 / 25.0  # llround(25 Hz / 10 Hz) plant periods
DT = 1 / 25.0
SLACK = 0.15  # TCG scheduling of the rig and of cansend

a = argparse.ArgumentParser()
a.add_argument("dir")
a.add_argument("--protocol", required=True, choices=["0.5", "0.6"])
a.add_argument("--dbc", required=True)
args = a.parse_args()
# the axes' watchdog the guest chose from its cansend cost (at least 3 s)
try:
    WATCHDOG = int(open(args.dir + "/watchdog_ms").read()) / 1000.0
except OSError:
    WATCHDOG = 3.0
P = args.protocol
db = cantools.database.load_file(args.dbc)
ERR_WD, ERR_ESTOP, ERR_PLANT = (0x01000000, 0x02000000, 0x8) if P == "0.6" else (0x800, 0x4000, 0x100)

frames = []  # (t, node, cmd, rtr, data)
for ln in open(args.dir + "/candump.log"):
    m = LINE.match(ln.strip())
    if not m:
        continue
    cid = int(m.group(2), 16)
    rtr = m.group(3).startswith("R")
    data = b"" if rtr else bytes.fromhex(m.group(3))
    frames.append((float(m.group(1)), cid >> 5, cid & 0x1F, rtr, data))
s = json.load(open(args.dir + "/summary.json"))
cmds = list(csv.DictReader(open(args.dir + "/commands.csv")))
rc = open(args.dir + "/rig.rc").read().strip()

results = []


def check(name, ok):
    results.append(ok)
    print("    %s %s" % ("ok  " if ok else "FAIL", name))


def decode(node, cmd, data):
    return db.decode_message((node << 5) | cmd, data, decode_choices=False)


hbs = [(t, n, decode(n, 1, d)) for t, n, c, r, d in frames if c == 1 and not r and len(d) == 8]
check("%d heartbeats decode with %s" % (len(hbs), args.dbc), len(hbs) > 3 * 50)

# --- what host code sends first: every request of this version answered, the others rejected
answers = {0x000: "Get_Version", 0x003: "Get_Error", 0x014: "Get_Iq", 0x017: "Get_Bus_Voltage_Current",
           0x01C: "Get_Torques", 0x01D: "Get_Powers"} if P == "0.6" else {
               0x003: "Get_Motor_Error", 0x004: "Get_Encoder_Error", 0x014: "Get_Iq",
               0x017: "Get_Bus_Voltage_Current", 0x01C: "Get_ADC_Voltage", 0x01D: "Get_Controller_Error"}
got = {}
for t, n, c, r, d in frames:
    if n == 0 and c in answers and not r and len(d) == 8 and c not in got:
        got[c] = decode(0, c, d)
check("requests answered: %s" % ", ".join(answers[c] for c in sorted(got)), set(got) == set(answers))
bus = got.get(0x017, {})
check("bus voltage %.1f V (the default 24)" % bus.get("Bus_Voltage", -1), abs(bus.get("Bus_Voltage", -1) - 24) < 1e-6)
if P == "0.6":
    v = got.get(0x000, {})
    check("Get_Version says firmware 0.6 (%s.%s.%s)" % (v.get("Fw_Version_Major"), v.get("Fw_Version_Minor"),
          v.get("Fw_Version_Revision")), v.get("Fw_Version_Major") == 0 and v.get("Fw_Version_Minor") == 6)
rej = s.get("can_rejected_by_reason", {})
# 0.6 has no request 0x04 (RxSdo: its RTR is unknown), 0.5 none at 0x00 (CANopen NMT)
check("the other version's request rejected as unknown (%d)" % rej.get("unknown command", 0),
      rej.get("unknown command", 0) >= 1)
mode_rej = sum(v for k, v in rej.items() if "mode" in k)
check("bad frames rejected and counted: short %d, non-finite %d, range %d, mode %d" %
      (rej.get("too short", 0), rej.get("non-finite", 0), rej.get("out of range", 0), mode_rej),
      min(rej.get("too short", 0), rej.get("non-finite", 0), rej.get("out of range", 0), mode_rej) >= 1)

# --- the full calibration sequence of node 2: MOTOR_CALIBRATION (4) then ENCODER_OFFSET_CALIBRATION
# (7), calib_s each, then IDLE with no error; the heartbeat never shows 3 (the firmware's task chain)
n2 = [(t, m) for t, n, m in hbs if n == 2]
cal = [(t, m["Axis_State"]) for t, m in n2 if m["Axis_State"] in (3, 4, 7)]
order = [s for i, (t, s) in enumerate(cal) if i == 0 or cal[i - 1][1] != s]
after = [(t, m) for t, m in n2 if cal and t > cal[-1][0]]
dur = (after[0][0] - cal[0][0]) if cal and after else -1
check("calibration: states %s for %.2f s (2 x 0.5 s), then IDLE with no error" % (order, dur),
      order == [4, 7] and bool(after) and 1.0 - HB_PERIOD - SLACK <= dur <= 1.0 + 2 * HB_PERIOD + SLACK and
      after[0][1]["Axis_State"] == 1 and after[0][1]["Axis_Error"] == 0)
if P == "0.6":
    check("calibration: Procedure_Result BUSY during it, SUCCESS after",
          all(m["Procedure_Result"] == 1 for t, m in n2 if m["Axis_State"] in (4, 7)) and bool(after) and after[0][1]["Procedure_Result"] == 0)

# --- the stale torque: node 1's 1.5 N m lives until its watchdog trips; the tripped axis applies
# nothing; after Clear_Errors + CLOSED_LOOP_CONTROL the firmware applies the kept input_torque
# again (a disarm zeroes the setpoints, not the inputs) until the final drive's 15 N m
tau2 = [float(r["tau_2"]) for r in cmds]
tau1 = [float(r["tau_1"]) for r in cmds]
runs = []  # (value, first index, length)
for i, x in enumerate(tau2):
    if runs and runs[-1][0] == x:
        runs[-1] = (x, runs[-1][1], runs[-1][2] + 1)
    else:
        runs.append((x, i, 1))
vals = [v for v, _, _ in runs]
first = next((k for k, v in enumerate(vals) if v == -1.5), None)
block = list(range(runs[first][1], runs[first][1] + runs[first][2])) if first is not None else []
check("node 1's 1.5 N m applied for %d periods (watchdog %g s = %d), as one block" % (len(block), WATCHDOG, WATCHDOG / DT),
      bool(block) and int((WATCHDOG - SLACK) / DT) - 2 <= len(block) <= int((WATCHDOG + SLACK) / DT) + 2)
rest = vals[first + 1:] if first is not None else []
check("then nothing while tripped (%d periods), then after the re-arm its kept input again, then -15: %s" %
      (runs[first + 1][2] if len(rest) > 1 else 0, rest[:4]),
      rest[:3] == [0.0, -1.5, -15.0] and all(v in (0.0, -15.0) for v in rest[3:]))
alone = [i for i in range(block[-1] + 1 if block else 0, len(cmds)) if tau1[i] == -0.5 and tau2[i] == 0.0]
check("frames for node 0 alone keep it live (%d periods of tau = (-0.5, 0, 0))" % len(alone), len(alone) >= 10)
tau3 = [float(r["tau_3"]) for r in cmds]
steer = [i for i, x in enumerate(tau3) if x != 0.0]
drive = [i for i, x in enumerate(tau1) if x == -15.0]
check("the steering gets torque only in the final drive, its 20 N m (%d periods)" % len(steer),
      bool(steer) and bool(drive) and steer[0] >= drive[0] and all(tau3[i] == 20.0 for i in steer))

# --- node 1's heartbeat shows the trip within one heartbeat period, until its Clear_Errors
feed = [t for t, n, c, r, d in frames if n == 1 and c == 0x0E and not r and len(d) >= 4]
clear1 = [t for t, n, c, r, d in frames if n == 1 and c == 0x18]
n1 = [(t, m) for t, n, m in hbs if n == 1]
trip = [(t, m) for t, m in n1 if m["Axis_Error"] & ERR_WD]
t_feed = feed[0] if feed else 0
delay = trip[0][0] - (t_feed + WATCHDOG) if trip else 99
check("node 1's trip in its heartbeat %.3f s after the watchdog ran out (heartbeat period %.2f s)" % (delay, HB_PERIOD),
      bool(trip) and -DT <= delay <= HB_PERIOD + DT + SLACK and trip[0][1]["Axis_State"] == 1)
rearm = clear1[1] if len(clear1) > 1 else 0
between = [m for t, m in n1 if trip and trip[0][0] <= t < rearm]
check("every heartbeat until the Clear_Errors shows it (%d)" % len(between),
      bool(between) and all(m["Axis_Error"] & ERR_WD and m["Axis_State"] == 1 for m in between))
back = [m for t, m in n1 if rearm and t > rearm + 2 * HB_PERIOD and m["Axis_State"] == 8 and m["Axis_Error"] == 0]
check("Clear_Errors + CLOSED_LOOP_CONTROL re-arms it (%d heartbeats in state 8 after)" % len(back), len(back) >= 1)
arms = [t for t, n, c, r, d in frames if c == 0x07 and not r and d[:4] == bytes([8, 0, 0, 0])]
# the first axis armed trips no sooner than WATCHDOG after it
clean = [m for t, n, m in hbs if arms and t < arms[0] + WATCHDOG - SLACK]
if P == "0.5":
    flags = ["Motor_Error_Flag", "Encoder_Error_Flag", "Controller_Error_Flag"]
    check("before any fault no heartbeat shows an error or a flag (%d)" % len(clean),
          bool(clean) and all(m["Axis_Error"] == 0 and all(m[f] == 0 for f in flags) and m["Trajectory_Done_Flag"] == 1 for m in clean))
else:
    check("before any fault no heartbeat shows an error (%d)" % len(clean),
          bool(clean) and all(m["Axis_Error"] == 0 and m["Procedure_Result"] in (0, 1) for m in clean))

# --- plant fault: the rig stopped the plant; every axis shows it, encoders stop moving
check("rig exit 1 (plant stopped: %s)" % s.get("plant_status"), rc == "1" and s.get("plant_status") != "ok")
# the steering's spin-up stopped it: 1.0-1.7 s replayed offline from 100 states the earlier phases
# leave, 1.0-3.0 s in 14 VM runs; 6 s is twice the longest seen and well short of the drive alone
# (1 s to over 60 s) or of a steering held by the default velocity limit (11 s and 23 s, no stop)
spun = (len(cmds) - steer[0]) * DT if steer else 99
check("the plant stopped %.2f s into the steering's 20 N m (within 6 s)" % spun, spun <= 6.0)
pf = [(t, n, m) for t, n, m in hbs if m["Axis_Error"] & ERR_PLANT]
t_pf = pf[0][0] if pf else 1e30
check("plant fault in the heartbeats of nodes %s" % sorted({n for t, n, m in pf}), {n for t, n, m in pf} == {0, 1, 2})
tail = [m for t, n, m in hbs if t > t_pf + HB_PERIOD + SLACK]
check("every later heartbeat keeps it, IDLE (%d)" % len(tail),
      bool(tail) and all(m["Axis_Error"] & ERR_PLANT and m["Axis_State"] == 1 for m in tail))
if P == "0.5":
    check("0.5: Encoder_Error_Flag set with it", bool(tail) and all(m["Encoder_Error_Flag"] == 1 for m in tail))
enc = [(t, n, decode(n, 9, d)) for t, n, c, r, d in frames if c == 9 and not r and len(d) == 8]
moving = [t for t, n, m in enc if m["Vel_Estimate"] != 0]
gap = t_pf - moving[-1] if moving else 99
check("plant fault in the heartbeat %.3f s after the last moving encoder frame" % gap, 0 <= gap <= HB_PERIOD + 2 * DT + SLACK)
frozen = [(n, m) for t, n, m in enc if t > t_pf]
pos = {}
ok = bool(frozen)
for n, m in frozen:
    ok = ok and m["Vel_Estimate"] == 0.0 and pos.setdefault(n, m["Pos_Estimate"]) == m["Pos_Estimate"]
check("after it the encoder frames (%d) hold their position with zero velocity" % len(frozen), ok)

sys.exit(0 if all(results) else 1)
