#!/usr/bin/env bash
# Integration test of wmr-rig over LCM, inside a private network namespace (loopback only, with a
# multicast route on lo), so that the UDP multicast never touches a shared interface.
#   1. lockstep closed loop, 10 s, with wmr-demo-controller; lcm-logger records it; the trajectory
#      equals the offline runner's fed the same commands, bit for bit; a Python test reads the log
#      with the lcm package and the generated types; a second run with the CPU loaded is identical.
#   2. fault injection in real time: a controller that goes silent (watchdog), sends NaN, sends
#      over-limit torques or undecodable bytes, restarts (a new session), is killed mid-run; a plant that leaves the
#      terrain; bad options.
# usage: tests/rig_lcm_test.sh [BUILD]
set -u
BUILD=${1:-build}
if [ -z "${WMR_IN_NETNS:-}" ]; then
  # root: a network namespace; otherwise a user namespace that maps us to root in it
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
ip link set lo up || { echo "rig_lcm_test: cannot bring up lo in the namespace"; exit 1; }
ip route add 224.0.0.0/4 dev lo || { echo "rig_lcm_test: cannot add the multicast route"; exit 1; }
# a 4 MB receive buffer (the kernel default is ~200 kB): lcm-logger must not drop a message
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
export PYTHONPATH="$BUILD/lcmgen/python${PYTHONPATH:+:$PYTHONPATH}"
RIG="$BUILD/wmr-rig"
CTL="$BUILD/wmr-demo-controller"
SCN=rig/scenarios/rig_hills.toml
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }
# rig_started FILE: wait (up to 60 s) for the start line the rig prints on stdout (without --quiet)
# just before its loop. The real-time cases below time their controllers from the rig's start: on
# a loaded machine (an ASan build, make -j beside it) building the terrain can take over a second,
# and a fixed sleep then starts the controller before the plant's clock (make asan failed so).
rig_started() {
  local i
  for i in $(seq 1200); do
    grep -q " clock at " "$1" 2>/dev/null && return 0
    sleep 0.05
  done
  echo "  (the rig did not start within 60 s: $(cat "$1" 2>/dev/null))"
  return 1
}
# json FILE KEY: a top-level number or string of a summary.json
json() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }

# lockstep closed loop: rig + controller (+ logger); DIR gets the rig's files and the log
closed_loop() {
  local dir=$1
  mkdir -p "$dir"
  /usr/bin/lcm-logger --flush-interval=600000 -f "$dir/run.lcmlog" >/dev/null 2>&1 &  # no fsync stalls mid-run
  local lp=$!
  "$RIG" "$SCN" --clock lockstep --duration 10 --out "$dir" --lcm-log "$dir/rig.lcmlog" --quiet 2>"$dir/rig.err" &
  local rp=$!
  sleep 0.3
  # paced to 2000 plant steps per second: lcm-logger drops messages when it falls a few ms behind
  "$CTL" --lockstep --pace 0.0005 --duration 10 --path lane >"$dir/ctl.out" 2>&1
  echo $? >"$dir/ctl.rc"
  wait $rp
  echo $? >"$dir/rig.rc"
  sleep 0.3
  kill -INT $lp
  wait $lp
}

echo "rig (LCM): lockstep closed loop, 10 s, wmr-demo-controller on the lane-change path"
closed_loop "$tmp/a"
if [ "$(cat "$tmp/a/rig.rc")" = 0 ] && [ "$(cat "$tmp/a/ctl.rc")" = 0 ]; then ok "rig and controller exit 0"; else bad "rig rc $(cat "$tmp/a/rig.rc"), controller rc $(cat "$tmp/a/ctl.rc"): $(cat "$tmp/a/rig.err" "$tmp/a/ctl.out")"; fi
sed 's/^/    /' "$tmp/a/ctl.out"
"$BUILD/wmr-sim" "$SCN" --commands "$tmp/a/commands.csv" --out "$tmp/offline" --quiet
if cmp -s "$tmp/offline/trajectory.csv" "$tmp/a/trajectory.csv"; then ok "trajectory equals wmr-sim --commands bit for bit ($(($(wc -l <"$tmp/a/trajectory.csv") - 1)) steps)"; else bad "trajectory differs from the offline replay"; fi
if python3 - "$tmp/a" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/trajectory.csv")))
f = lambda r, k: float(r[k])
slip = max(max(abs(f(r, "slip_%s%d" % (c, i))) for c in "xyz" for i in (1, 2, 3)) for r in rows)
hol = max(f(r, "residual_holonomic") for r in rows)
dy = f(rows[-1], "y_c") - f(rows[0], "y_c")
dx = f(rows[-1], "x_c") - f(rows[0], "x_c")
tau = max(abs(f(r, "tau_%d" % i)) for r in rows for i in (1, 2, 3))
checks = [("%d rows" % len(rows), len(rows) == 10001),
          ("no slip: max %.2g m/s <= 1e-10" % slip, slip <= 1e-10),
          ("closure: max residual %.2g <= 1e-10" % hol, hol <= 1e-10),
          ("drove forward %.2f m (> 3 m at 0.5 m/s)" % dy, dy > 3.0),
          ("changed lane: x moved %.2f m (|dx| > 0.1 m)" % dx, abs(dx) > 0.1),
          ("torques within the controller's 4.5 N m (max %.3f)" % tau, tau <= 4.5)]
for n, c in checks:
    print("    %s %s" % ("ok  " if c else "FAIL", n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "closed-loop physics"; else bad "closed-loop physics"; fi
if python3 tests/lcm_log_check.py "$tmp/a/rig.lcmlog" "$tmp/a" --lockstep; then ok "the rig's own --lcm-log: complete, read with the lcm package and the generated Python types"; else bad "the rig's LCM log check"; fi
if python3 - "$tmp/a" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))["lcm_log"]
print("    %s --lcm-log: %d written, %d dropped, %d write errors" % ("ok  " if s["dropped"] == s["write_errors"] == 0 else "FAIL",
                                                              s["written"], s["dropped"], s["write_errors"]))
sys.exit(0 if s["dropped"] == s["write_errors"] == 0 and s["written"] > 20000 else 1)
PY
then ok "the rig's log: every message written, none dropped"; else bad "the rig's log dropped messages"; fi
# lcm-logger, a third party on UDP multicast: what it has is the run's; what it missed is counted
if python3 tests/lcm_log_check.py "$tmp/a/run.lcmlog" "$tmp/a" --lockstep --udp-listener; then ok "lcm-logger's log (a UDP listener): what it has is the run's, bit for bit"; else bad "lcm-logger's log"; fi

# the same closed loop on a loaded machine: two busy loops for the run's length
( end=$((SECONDS + 8)); while [ $SECONDS -lt $end ]; do :; done ) &
h1=$!
( end=$((SECONDS + 8)); while [ $SECONDS -lt $end ]; do :; done ) &
h2=$!
closed_loop "$tmp/b"
kill $h1 $h2 2>/dev/null
wait $h1 $h2 2>/dev/null
if cmp -s "$tmp/a/trajectory.csv" "$tmp/b/trajectory.csv" && cmp -s "$tmp/a/commands.csv" "$tmp/b/commands.csv"; then ok "lockstep: the run on a loaded CPU is bit-identical"; else bad "lockstep: the loaded run differs"; fi
if python3 tests/lcm_log_check.py "$tmp/b/rig.lcmlog" "$tmp/b" --lockstep >"$tmp/b/logcheck.out"; then ok "the rig's own log of the loaded run: complete"; else bad "the rig's own log of the loaded run: $(grep FAIL "$tmp/b/logcheck.out")"; fi

echo "rig (LCM): fault injection, real time"
# realtime run of DUR s with a controller fault; result in $tmp/NAME
fault_run() {
  local name=$1 fault=$2 dur=$3
  mkdir -p "$tmp/$name"
  "$RIG" "$SCN" --duration "$dur" --watchdog 50 --out "$tmp/$name" --no-rt >"$tmp/$name/rig.out" 2>"$tmp/$name/rig.err" &
  local rp=$!
  rig_started "$tmp/$name/rig.out"
  "$CTL" --duration "$dur" --fault "$fault" --quiet >/dev/null 2>&1
  wait $rp
  echo $? >"$tmp/$name/rig.rc"
}
fault_run silent silent@1 3
fault_run nan nan@1 3
fault_run overlimit overlimit@1 3
fault_run garbage garbage@1 3
for n in silent nan overlimit garbage; do
  if python3 - "$tmp/$n" "$n" <<'PY'
import csv, json, math, sys
d, kind = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/commands.csv")))
traj = list(csv.reader(open(d + "/trajectory.csv")))
late = [r for r in rows if int(r["step"]) > 2000]  # the fault is at 1 s of the controller (started 0.3 s after the rig); watchdog 50 ms
zero = all(float(r["tau_%d" % i]) == 0.0 for r in late for i in (1, 2, 3))
drove = any(float(r["tau_1"]) != 0.0 for r in rows[:1000])
finite = all(math.isfinite(float(x)) for r in traj[1:] for x in r)
checks = [("rig exit 0", open(d + "/rig.rc").read().strip() == "0"),
          ("plant ok", s["plant_status"] == "ok"),
          ("torques applied before the fault", drove),
          ("zero torque after the fault + watchdog", zero),
          ("watchdog tripped (%d)" % s["watchdog_trips"], s["watchdog_trips"] >= 1),
          ("log complete: %d trajectory rows for %d steps" % (len(traj) - 1, s["steps"]), len(traj) - 1 == s["steps"] + 1),
          ("every logged value finite", finite)]
# every message of the fault rejected for its reason (the controller sends 100 a second for 2 s)
why = {"nan": "torque", "overlimit": "torque", "garbage": "decode"}.get(kind)
if why:
    rej = s["cmd_rejected_by_reason"]
    checks.append(("rejected commands counted as '%s' (%d of %d)" % (why, rej[why], s["cmd_rejected"]),
                   rej[why] > 50 and rej[why] == s["cmd_rejected"]))
for n, c in checks:
    print("    %s %s: %s" % ("ok  " if c else "FAIL", kind, n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
  then ok "fault '$n': the rig stays up, zero torque, counted"; else bad "fault '$n'"; fi
done

# a restarted controller (a new process: a new session, its seq from 0 again) is taken at once,
# counted and said once on stderr; the first one's commands were not late, nor are the second's
mkdir -p "$tmp/restart"
"$RIG" "$SCN" --duration 4 --watchdog 50 --out "$tmp/restart" --no-rt >"$tmp/restart/rig.out" 2>"$tmp/restart/rig.err" &
rp=$!
rig_started "$tmp/restart/rig.out"
"$CTL" --duration 1 --quiet >/dev/null 2>&1
sleep 0.3
"$CTL" --duration 1.5 --quiet >/dev/null 2>&1
wait $rp
echo $? >"$tmp/restart/rig.rc"
if python3 - "$tmp/restart" <<'PY'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/commands.csv")))
err = open(d + "/rig.err").read()
said = [ln for ln in err.splitlines() if "controller restart" in ln]
# the second controller's torques: non-zero rows after the gap (the first ran ~1 s from 0.3 s)
gap = [i for i in range(1, len(rows)) if float(rows[i - 1]["tau_1"]) == 0.0 and float(rows[i]["tau_1"]) != 0.0]
second = [r for r in rows[gap[-1]:] if float(r["tau_1"]) != 0.0] if gap else []
checks = [("rig exit 0, plant ok", open(d + "/rig.rc").read().strip() == "0" and s["plant_status"] == "ok"),
          ("one restart counted (%d), said once on stderr (%d)" % (s["cmd_restarts"], len(said)),
           s["cmd_restarts"] == 1 and len(said) == 1),
          ("no command late (%d), accepted %d" % (s["cmd_late"], s["cmd_accepted"]), s["cmd_late"] == 0 and s["cmd_accepted"] > 200),
          ("the second controller's torques applied (%d periods after the gap)" % len(second), len(second) > 300),
          ("zero torque between them (the first ended with MODE_IDLE): %d periods" % len(gap and [r for r in rows if int(r["step"]) < gap[-1] and float(r["tau_1"]) == 0.0 and int(r["step"]) > 1400]),
           bool(gap) and len(gap) >= 2)]
for n, c in checks:
    print("    %s restart: %s" % ("ok  " if c else "FAIL", n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "controller restart: a new session taken at once, counted, said once"; else bad "controller restart"; fi

# messages on the command channel that do not decode as wmr.command_t: counted, never applied
mkdir -p "$tmp/malformed"
"$RIG" "$SCN" --duration 2 --out "$tmp/malformed" --no-rt >"$tmp/malformed/rig.out" 2>"$tmp/malformed/rig.err" &
rp=$!
rig_started "$tmp/malformed/rig.out"
"$CTL" --duration 2 --quiet >/dev/null 2>&1 &
cp=$!
sleep 0.5
python3 - <<'PY'
import random, time
import lcm
from wmr import command_t
lc = lcm.LCM()
good = command_t()
good.seq, good.nu, good.tau, good.mode = 10**9, 3, [0.1, 0.1, 0.1], 1
enc = good.encode()
two = command_t()
two.seq, two.nu, two.tau, two.mode = 10**9 + 1, 2, [0.1, 0.1], 1  # a whole command, of another model
rnd = random.Random(7)
bad = [bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 64))) for _ in range(10)]  # noise
bad += [enc[:n] for n in (1, 8, 20, len(enc) - 1)]  # truncated
bad += [bytes(8) + enc[8:]]                          # wrong type fingerprint
bad += [b"x"] * 5                                    # too short for anything
bad += [two.encode()]                                # nu 2: not the robot's 3 torques
bad += [enc[:32] + b"\x7f\xff\xff\xff" + enc[36:]]  # nu 2^31 - 1 (after utime, seq, session): refused before any allocation
for b in bad:
    lc.publish("WMR_COMMAND", b)
    time.sleep(0.005)
print("    published %d malformed messages" % len(bad))
PY
wait $cp
wait $rp
rrc=$?
if [ $rrc = 0 ] && python3 - "$tmp/malformed" <<'PY'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
cmds = list(csv.DictReader(open(d + "/commands.csv")))
big = max(abs(float(r["tau_%d" % i])) for r in cmds for i in (1, 2, 3))
checks = [("22 malformed messages rejected (%d)" % s["cmd_rejected"], s["cmd_rejected"] == 22),
          ("the controller's commands still accepted (%d)" % s["cmd_accepted"], s["cmd_accepted"] > 100),
          ("plant ok, torques within 4.5 N m (max %.3f)" % big, s["plant_status"] == "ok" and big <= 4.5)]
for n, c in checks:
    print("    %s malformed: %s" % ("ok  " if c else "FAIL", n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "malformed LCM messages: rejected and counted"; else bad "malformed LCM messages (rig rc $rrc)"; fi

# a controller killed mid-run, then the rig stopped by SIGTERM before its duration
mkdir -p "$tmp/kill"
/usr/bin/lcm-logger -f "$tmp/kill/run.lcmlog" >/dev/null 2>&1 &
lp=$!
"$RIG" "$SCN" --duration 30 --watchdog 50 --out "$tmp/kill" --no-rt >"$tmp/kill/rig.out" 2>"$tmp/kill/rig.err" &
rp=$!
rig_started "$tmp/kill/rig.out"
"$CTL" --duration 30 --quiet >/dev/null 2>&1 &
cp=$!
sleep 1.5
kill -9 $cp
{ wait $cp; } 2>/dev/null
sleep 1.0
kill -TERM $rp
wait $rp
rrc=$?
sleep 0.3
kill -INT $lp
wait $lp
if [ $rrc = 0 ] && python3 - "$tmp/kill" <<'PY'
import csv, json, sys
sys.path.insert(0, "")
import lcm
from wmr import rig_status_t
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
traj = list(csv.reader(open(d + "/trajectory.csv")))
st = [rig_status_t.decode(e.data) for e in lcm.EventLog(d + "/run.lcmlog", "r") if e.channel == "WMR_STATUS"]
# the rig ran on after the kill (its clock, not the host's: a loaded machine lags it): rows of zero
# torque after the controller's last one, at least the watchdog's 50 ms of them
cmds = list(csv.DictReader(open(d + "/commands.csv")))
last = max((int(r["step"]) for r in cmds if float(r["tau_1"]) != 0.0), default=-1)
after = s["steps"] - last
checks = [("stopped early by SIGTERM at t = %.2f s, %d steps after the controller's last torque" % (s["t"], after),
           last > 0 and after >= 50 and s["t"] < 29),
          ("watchdog tripped after the kill", s["watchdog_trips"] >= 1),
          ("trajectory complete: %d rows, %d steps" % (len(traj) - 1, s["steps"]), len(traj) - 1 == s["steps"] + 1 and len(traj[-1]) == len(traj[0])),
          ("final status published with running = 0", st and st[-1].running == 0 and st[-1].watchdog == 2)]
for n, c in checks:
    print("    %s killed controller: %s" % ("ok  " if c else "FAIL", n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "killed controller: the rig stays up; SIGTERM exits 0 with a final status and a complete log"; else bad "killed controller (rig rc $rrc)"; fi

# the plant leaves the terrain: published, the rig keeps answering, exits 1
mkdir -p "$tmp/off"
"$RIG" "$SCN" --clock lockstep --duration 10 --set initial.y_c=3.0 --out "$tmp/off" --quiet 2>"$tmp/off/rig.err" &
rp=$!
sleep 0.3
"$CTL" --lockstep --duration 10 --quiet >/dev/null 2>&1
crc=$?
wait $rp
rrc=$?
if [ $rrc = 1 ] && [ $crc = 0 ] && [ "$(json "$tmp/off/summary.json" plant_status)" = off_terrain ] &&
  [ "$(json "$tmp/off/summary.json" cycles)" = 10000 ] && grep -q "off_terrain" "$tmp/off/rig.err"; then
  ok "off the terrain: status off_terrain, every command answered, exit 1 ($(head -1 "$tmp/off/rig.err"))"
else bad "off the terrain: rig rc $rrc, controller rc $crc"; fi

echo "rig: bad input gives one line and exit 2"
bad_opt() {
  local want=$1
  shift
  local out rc
  out=$("$RIG" "$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc = 2 ] && [ "$(printf '%s\n' "$out" | wc -l)" = 1 ] && printf '%s' "$out" | grep -q -- "$want"; then ok "$want -> $out"; else bad "'$*': rc $rc, '$out'"; fi
}
bad_opt "option --rate" "$SCN" --rate abc
bad_opt "option --clock" "$SCN" --clock sometimes
bad_opt "option --nodes" "$SCN" --nodes 1,2
bad_opt "node ids" "$SCN" --nodes 1,1,2
bad_opt "option --encoder-rate" "$SCN" --encoder-rate 2000
bad_opt "option --can\|--can nosuchcan0" "$SCN" --can nosuchcan0 --duration 0.01
bad_opt "the rig runs the robot" rig/scenarios/paper_wheel.toml
bad_opt "robot.k_1" "$SCN" --set robot.k_1=-3
# the plant period is the rig's 1/--rate: --set solver.dt once ran the plant 10x faster than the clock
bad_opt "key 'solver.dt': the rig's step is 1/--rate (0.001 s at 1000 Hz); give --rate instead" "$SCN" --duration 0.05 --set solver.dt=0.01

echo "rig_lcm_test: $pass passed, $fail failed"
[ $fail -eq 0 ]
