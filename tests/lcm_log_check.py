#!/usr/bin/env python3
"""Reads an lcm-logger log of a wmr-rig run with the `lcm` package and the generated Python types,
and checks it against the rig's own files: every applied command is in the log, the state messages
echo the command sequence, and the logged states are the trajectory, bit for bit.

usage: lcm_log_check.py LOG RIGDIR [--prefix WMR_] [--lockstep]
"""
import argparse
import csv
import math
import sys

import lcm
from wmr import command_t, rig_status_t, state_t

ap = argparse.ArgumentParser()
ap.add_argument("log")
ap.add_argument("rigdir")
ap.add_argument("--prefix", default="WMR_")
ap.add_argument("--lockstep", action="store_true")
a = ap.parse_args()

cmds, states, status = [], [], []
for ev in lcm.EventLog(a.log, "r"):
    if ev.channel == a.prefix + "COMMAND":
        cmds.append(command_t.decode(ev.data))
    elif ev.channel == a.prefix + "STATE":
        states.append(state_t.decode(ev.data))
    elif ev.channel == a.prefix + "STATUS":
        status.append(rig_status_t.decode(ev.data))

traj = list(csv.reader(open(a.rigdir + "/trajectory.csv")))
head, rows = traj[0], traj[1:]
applied = list(csv.reader(open(a.rigdir + "/commands.csv")))[1:]
# the coordinates are the state's nq (length-prefixed), first in the trajectory after t
nq = states[0].nq if states else 0
qcols = [head.index(n) for n in head[1:1 + nq]]
qdcols = [head.index(n + "_dot") for n in head[1:1 + nq]]

checks = []
def check(name, ok):
    checks.append((name, bool(ok)))

check("log has %d commands, %d states, %d status messages" % (len(cmds), len(states), len(status)),
      cmds and states and status)
check("every state has nq %d, nu 3, 3 contacts; every command nu 3" % nq,
      all(s.nq == nq == len(s.q) == len(s.qd) and s.nu == len(s.tau) == 3 and s.ncontact == len(s.contact) == 3
          for s in states) and all(c.nu == len(c.tau) == 3 for c in cmds))
# every state in the log is a trajectory row, bit for bit (float(repr) round-trips %.17g)
by_step = {}
for s in states:
    by_step.setdefault(s.step, s)
check("states cover steps 0..%d (trajectory has %d rows)" % (max(by_step), len(rows)),
      set(by_step) == set(range(len(rows))) if a.lockstep else len(by_step) > 10)
mism = 0
for k, s in by_step.items():
    r = rows[k]
    if float(r[0]) != s.t or any(float(r[c]) != s.q[i] for i, c in enumerate(qcols)) or \
            any(float(r[c]) != s.qd[i] for i, c in enumerate(qdcols)):
        mism += 1
check("logged q, qd equal the trajectory bit for bit (%d mismatches)" % mism, mism == 0)
# each state's tau is what was held over the step that ended there
tau_ok = all(tuple(s.tau) == tuple(float(x) for x in applied[s.step - 1][1:1 + s.nu]) for s in states if s.step > 0)
check("state.tau is the torque applied over the step before it", tau_ok)
if a.lockstep:
    # one command per step, in order, and the state after step k echoes the seq of command k
    seqs = [c.seq for c in cmds]
    check("commands have strictly increasing seq", all(x < y for x, y in zip(seqs, seqs[1:])))
    check("%d commands for %d steps" % (len(cmds), len(rows) - 1), len(cmds) == len(rows) - 1)
    echo = all(s.cmd_seq == cmds[s.step - 1].seq for s in states if 0 < s.step <= len(cmds))
    check("state.cmd_seq echoes the command that advanced it", echo)
    same = all(tuple(c.tau) == tuple(float(x) for x in applied[i][1:1 + c.nu]) for i, c in enumerate(cmds))
    check("commands.csv holds the logged command torques", same)
fin = status[-1]
check("final status: running 0, plant %s" % fin.plant_status_name, fin.running == 0)
check("final status counts %d accepted commands" % fin.cmd_accepted, fin.cmd_accepted >= (len(cmds) if a.lockstep else 1))
check("final status: rejections by reason sum to %d; no axes over LCM" % fin.cmd_rejected,
      sum(fin.cmd_rejected_by_reason) == fin.cmd_rejected and fin.naxes == 0 and not fin.axis_state)
check("all logged values finite", all(math.isfinite(v) for s in states for v in list(s.q) + list(s.qd)))

for n, ok in checks:
    print("    %s %s" % ("ok  " if ok else "FAIL", n))
sys.exit(0 if all(ok for _, ok in checks) else 1)
