#!/usr/bin/env python3
"""make soak's checks and report (tools/soak.sh): reads OUT/lcm and OUT/can (whichever ran) and
writes OUT/report.md; exit 1 if a check failed.

Checks, per part: the rig exited 0 with the plant ok; every controller segment but the killed ones
exited 0; every injected fault was counted by the rig as what it is, and the controller tracked its
path again after it; every restart was taken as one; (LCM) the rig's own log holds every command it
received, and dropped nothing. Figures: lateness percentiles of the rig's cycles beside those of
cyclictest run at the same time, priority and period; overruns and missed periods; the rig's RSS at
start and end and its slope per hour."""
import argparse
import glob
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cyclictest_pct import cyclictest  # noqa: E402

# after a fault, the tracking error of a recovered loop (rms over the segment's rest, from 2 s after
# the fault's end): a quarter of the 1 rad/s the wheels turn at, and a sixth of the weave's 0.3 rad
# steering swing. A loop that did not recover (zero torque, or a latched axis) errs by ~1 rad/s.
WHEEL_RMS_MAX = 0.25
STEER_RMS_MAX = 0.05
KINDS = ["silent", "nan", "garbage", "overlimit", "estop", "restart"]

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("out")
ap.add_argument("--segment", type=float, default=30)
a = ap.parse_args()

lines = []
failed = []


def say(s=""):
    lines.append(s)


def check(part, name, ok):
    say("- %s %s" % ("ok:" if ok else "**FAIL**:", name))
    if not ok:
        failed.append("%s: %s" % (part, name))


def read(path, default=None):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return default


def rss(path):
    """(start kB, end kB, slope kB/h) from the samples from 10 s on (after mlockall and set-up)"""
    pts = []
    for ln in (read(path, "") or "").splitlines():
        f = ln.split()
        if len(f) == 2 and f[1].isdigit() and int(f[0]) >= 10:
            pts.append((float(f[0]), float(f[1])))
    if len(pts) < 2:
        return None
    n = len(pts)
    mt = sum(t for t, _ in pts) / n
    mr = sum(r for _, r in pts) / n
    st = sum((t - mt) ** 2 for t, _ in pts)
    slope = sum((t - mt) * (r - mr) for t, r in pts) / st if st > 0 else 0.0
    return pts[0][1], pts[-1][1], slope * 3600.0, pts[-1][0]


def segments(d):
    segs = []
    for k in sorted(glob.glob(d + "/seg_*.kind"), key=lambda p: int(re.search(r"seg_(\d+)", p).group(1))):
        i = int(re.search(r"seg_(\d+)", k).group(1))
        out = read(d + "/seg_%d.out" % i, "")
        rc = (read(d + "/seg_%d.rc" % i, "") or "").strip()
        s = {"i": i, "kind": read(k).strip(), "rc": rc, "out": out, "sent": 0, "after": None}
        m = re.search(r"fault \w+ from t = [\d.]+ s for [\d.]+ s: (\d+) (ticks silent|frames|messages)", out)
        if m:
            s["sent"] = int(m.group(1))
        m = re.search(r"tracking error after it \(rms, from t = [\d.]+ s\): wheel 1 ([\d.]+) rad/s, wheel 2 ([\d.]+) rad/s, "
                      r"steering ([\d.]+) rad", out)
        if m:
            s["after"] = tuple(float(x) for x in m.groups())
        m = re.search(r"axes re-armed after a trip this controller did not cause: (\d+)", out)
        s["rearms"] = int(m.group(1)) if m else 0
        segs.append(s)
    return segs


def recovered(s):
    return s["after"] is not None and max(s["after"][:2]) <= WHEEL_RMS_MAX and s["after"][2] <= STEER_RMS_MAX


def fault_table(s, segs, by, can):
    """The rows of the fault table: per kind its segments, what was injected, what the rig counted,
    how many recovered."""
    trips = s["watchdog_trips"]
    if not can:
        rej = s.get("cmd_rejected_by_reason", {})
        counted = {"silent": "%d watchdog trips (all kinds)" % trips,
                   "nan": "%d rejected (torque), with overlimit" % rej.get("torque", -1),
                   "garbage": "%d rejected (decode)" % rej.get("decode", -1),
                   "overlimit": "(in torque above)",
                   "estop": "%d estop latches" % s.get("estops", -1),
                   "restart": "%d restarts (all segments)" % s["cmd_restarts"]}
    else:
        rr = s.get("can_rejected_by_reason", {})
        counted = {"silent": "%d axis watchdog trips (all kinds)" % trips,
                   "nan": "%d frames rejected (non-finite), with garbage's infinite ones" % rr.get("non-finite", -1),
                   "garbage": "%d too short, %d unknown command" % (rr.get("too short", -1), rr.get("unknown command", -1)),
                   "overlimit": "clamped to the axis' limit, as the firmware does (no counter)",
                   "estop": "(axis errors, cleared by the recovery)",
                   "restart": "the next segment re-arms the axes"}
    unit = "frames" if can else "messages"
    for k in KINDS:
        segk = by[k]
        if k == "restart":
            # a killed controller recovers through the next process: its segment tracks after its own fault
            nxt = [x for x in segs if any(x["i"] == r["i"] + 1 for r in segk)]
            rec = "%d / %d (the next segment)" % (sum(recovered(x) for x in nxt), len(nxt))
            inj = "killed at %g s" % (a.segment // 2)
        else:
            rec = "%d / %d" % (sum(recovered(x) for x in segk), len(segk))
            inj = "%d %s" % (sum(x["sent"] for x in segk), "ticks silent" if k == "silent" else unit)
        say("| %s | %d | %s | %s | %s |" % (k, len(segk), inj, counted[k], rec))


def timing(d, s):
    """The rig's lateness beside cyclictest's, overruns and dropped periods, RSS; returns (cyclictest, rss)."""
    cy = cyclictest(d + "/cyclictest.txt")
    l = s.get("late_us", {})
    say("| lateness [us] | min | p50 | p99 | p99.9 | max |")
    say("|---|---|---|---|---|---|")
    say("| wmr-rig (%d cycles) | %.1f | %.1f | %.1f | %.1f | %.1f |" % (s["cycles"], l.get("min", 0), l.get("p50", 0), l.get("p99", 0),
                                                                   l.get("p999", 0), l.get("max", 0)))
    if cy:
        say("| cyclictest, same time, priority and period (%d loops) | %d | %d | %d | %d | %d |" %
            (cy["n"], cy["min"], cy["p50"], cy["p99"], cy["p999"], cy["max"]))
        say("| ratio rig / cyclictest | | %.1f | %.1f | %.1f | %.1f |" %
            tuple(l.get(k, 0) / max(cy[k], 1) for k in ("p50", "p99", "p999", "max")))
    say()
    say("Overruns (a cycle woke after the next one's deadline): %d of %d cycles (%.3f %%); control periods dropped "
        "(more than 10 behind): %d; longest plant step %.1f us." %
        (s.get("overruns", 0), s["cycles"], 100.0 * s.get("overruns", 0) / max(s["cycles"], 1), s.get("iterations_missed", 0),
         s["step_max_us"]))
    r = rss(d + "/rss.txt")
    if r:
        say("RSS of wmr-rig: %.0f kB at 10 s, %.0f kB at %.0f s; slope %+.0f kB per hour (least squares over the samples)." %
            (r[0], r[1], r[3], r[2]))
    return cy, r


def common_checks(name, d, s, segs, by, can):
    """The checks of either part: exit statuses, the segments, restarts, recovery, watchdog trips."""
    trips = s["watchdog_trips"]
    rc = (read(d + "/rig.rc", "") or "").strip()
    check(name, "wmr-rig exit %s, plant %s" % (rc, s["plant_status"]), rc == "0" and s["plant_status"] == "ok")
    check(name, "%.0f s of plant time ran (%d cycles)" % (s["t"], s["cycles"]), s["cycles"] > 0 and len(segs) >= len(KINDS))
    bad = [x["i"] for x in segs if x["kind"] != "restart" and x["rc"] != "0"]
    check(name, "every controller segment exited 0 but the killed ones%s" % (" (not: %s)" % bad if bad else ""), not bad)
    if not can:  # over CAN a restart is a host that re-arms the axes: the next segment's recovery
        check(name, "every segment after the first taken as a restart (%d of %d)" % (s["cmd_restarts"], len(segs) - 1),
              s["cmd_restarts"] == len(segs) - 1)
    notrec = [x["i"] for x in segs if x["kind"] != "restart" and not recovered(x)]
    check(name, "every fault recovered from: tracking after it within %.2f rad/s and %.2f rad rms%s" %
          (WHEEL_RMS_MAX, STEER_RMS_MAX, " (not: segments %s)" % notrec if notrec else ""), not notrec)
    # LCM: silent, nan, garbage, overlimit leave the torque without a valid command for 3 s, one
    # trip each; a killed controller's gap may trip too. CAN: every frame feeds an axis' watchdog,
    # so silence trips it (each axis), and so may the gap between two segments and the time
    # before the first, since an enabled ODrive watchdog runs in IDLE too; an estop leaves the axes
    # IDLE and unfed until the recovery, so it trips them as well. Over CAN a trip inside a
    # segment that the controller did not cause (the plant or the controller fell behind past the
    # watchdog) is answered by a re-arm, which the controller counts: each such trip is one re-arm.
    per = 3 if can else 1
    guarded = ["silent", "estop"] if can else ["silent", "nan", "garbage", "overlimit"]
    rearms = sum(x["rearms"] for x in segs)
    lo = per * sum(len(by[k]) for k in guarded)
    hi = lo + per * (len(segs) + 1 if can else len(by["restart"])) + rearms
    check(name, "watchdog trips %d within [%d, %d] (%s)" % (trips, lo, hi, ", ".join(guarded) + " segments; + " +
          ("the gaps; + %d re-arms by the controller" % rearms if can else "killed ones")), lo <= trips <= hi)


def lcm_checks(name, d, s, by):
    """LCM: every rejected command counted by its reason, every estop latched, the rig's log complete."""
    rej = s.get("cmd_rejected_by_reason", {})
    nt = sum(x["sent"] for x in by["nan"] + by["overlimit"])
    ng = sum(x["sent"] for x in by["garbage"])
    check(name, "NaN and over-limit commands rejected, each counted: %d of %d" % (rej.get("torque", -1), nt), rej.get("torque") == nt)
    check(name, "garbage rejected as undecodable, each counted: %d of %d" % (rej.get("decode", -1), ng), rej.get("decode") == ng)
    check(name, "no other rejection (mode %d, nu %d), no late command (%d)" % (rej.get("mode", -1), rej.get("nu", -1), s["cmd_late"]),
          rej.get("mode") == 0 and rej.get("nu") == 0 and s["cmd_late"] == 0)
    check(name, "every estop latched once: %d of %d" % (s.get("estops", -1), len(by["estop"])), s.get("estops") == len(by["estop"]))
    lg = s.get("lcm_log", {})
    check(name, "the rig's LCM log: %d messages written, %d dropped, %d write errors" %
          (lg.get("written", -1), lg.get("dropped", -1), lg.get("write_errors", -1)),
          lg.get("dropped") == 0 and lg.get("write_errors") == 0 and lg.get("written", 0) > 0)
    log = d + "/rig.lcmlog"
    if os.path.exists(log):
        import lcm
        n = {}
        for ev in lcm.EventLog(log, "r"):
            n[ev.channel] = n.get(ev.channel, 0) + 1
        got = n.get("WMR_COMMAND", 0)
        want = s["cmd_accepted"] + s["cmd_rejected"] + s["cmd_late"]
        check(name, "the log holds every command received: %d of %d (accepted + rejected + late); %d states, %d status" %
              (got, want, n.get("WMR_STATE", 0), n.get("WMR_STATUS", 0)), got == want)


def can_checks(name, s, by):
    """CAN: the rejected frames counted by their reason; the axes' states at the end."""
    rr = s.get("can_rejected_by_reason", {})
    nn = sum(x["sent"] for x in by["nan"])
    ng = sum(x["sent"] for x in by["garbage"])
    check(name, "NaN and garbage frames rejected, each counted: %d of %d" % (s["can_rejected"], nn + ng), s["can_rejected"] == nn + ng)
    check(name, "garbage's three kinds each counted: %d short, %d unknown, of %d each" %
          (rr.get("too short", -1), rr.get("unknown command", -1), ng // 3),
          rr.get("too short") == ng // 3 and rr.get("unknown command") == ng // 3)
    say("- the axes at the end (a watchdog left enabled trips in IDLE too, as on an ODrive): %s" %
        ", ".join("node %d state %d error 0x%x" % (x["node"], x["axis_state"], x["axis_error"]) for x in s.get("axes", [])))


def part(name, d, can):
    say("## %s" % ("CAN (ODrive CAN Simple on vcan0, in the qemu VM)" if can else "LCM (udpm on lo)"))
    say()
    summ = read(d + "/summary.json")
    if summ is None:
        check(name, "the rig's summary.json exists", False)
        say("```\n%s\n```" % ((read(d + "/rig.err", "") or "") + (read(d + "/vm.log", "") or ""))[-2000:])
        return
    s = json.loads(summ)
    segs = segments(d)
    by = {k: [x for x in segs if x["kind"] == k] for k in KINDS}
    hours = s["t"] / 3600.0
    say("%.0f s of plant time (%d cycles at %g Hz), %d controller segments of %g s (%d restarts taken)." %
        (s["t"], s["cycles"], s["rate_hz"], len(segs), a.segment, s["cmd_restarts"]))
    say()
    # the fault table
    say("| fault | segments | injected | counted by the rig | recovered |")
    say("|---|---|---|---|---|")
    fault_table(s, segs, by, can)
    say()
    # lateness beside cyclictest
    cy, r = timing(d, s)
    say()
    common_checks(name, d, s, segs, by, can)
    if not can:
        lcm_checks(name, d, s, by)
    else:
        can_checks(name, s, by)
    say()
    return s, cy, r


say("# make soak")
say()
env = read(os.path.join(a.out, "env.txt"))
if env:
    say(env.strip())
    say()
for name, can in (("lcm", False), ("can", True)):
    d = os.path.join(a.out, name)
    if os.path.isdir(d):
        part(name, d, can)
text = "\n".join(lines) + "\n"
with open(os.path.join(a.out, "report.md"), "w") as f:
    f.write(text)
print(text)
if failed:
    print("soak: %d checks failed: %s" % (len(failed), "; ".join(failed)))
sys.exit(1 if failed else 0)
