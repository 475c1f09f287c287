#!/usr/bin/env bash
# Full disks: wmr-sim, wmr-rig and wmr-fit write into a 128 kB tmpfs mounted in a user + mount
# (+ network, for the rig's LCM on a private loopback) namespace, so no root is needed. Each must
# exit 3 (an output could not be written), give the reason (strerror), stop at the failed write,
# keep whole rows only, say how many rows it kept and the last one's key, and keep summary.json
# (wmr-sim, wmr-rig) or whole files (wmr-fit). Where unshare is refused the test is SKIPPED (said
# so, exit 0), never passed. Prints "N passed, M failed".
# usage: tests/disk_full_test.sh [BUILD]
set -u
BUILD=${1:-build}
if [ -z "${WMR_IN_NS:-}" ]; then
  if ! why=$(unshare -rmn true 2>&1); then
    echo "disk_full_test: SKIPPED: cannot create a user + mount + network namespace (unshare -rmn: $why)"
    exit 0
  fi
  exec env WMR_IN_NS=1 unshare -rmn bash "$0" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo || { echo "disk_full_test: cannot set up loopback multicast in the namespace"; exit 1; }
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0"
tmp=$(mktemp -d)
trap 'umount "$tmp/disk" 2>/dev/null; rm -rf "$tmp"' EXIT
mkdir -p "$tmp/disk"
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }

# a fresh, empty 128 kB disk at $tmp/disk (FREE: leave only that many kB free)
fresh_disk() {
  umount "$tmp/disk" 2>/dev/null
  mount -t tmpfs -o size=128k tmpfs "$tmp/disk" || { echo "disk_full_test: cannot mount a tmpfs in the namespace"; exit 1; }
  if [ -n "${1:-}" ]; then
    cat /dev/zero >"$tmp/disk/fill" 2>/dev/null
    truncate -s "-${1}K" "$tmp/disk/fill"
  fi
}

# check_rows NAME FILE KEY STDERR: FILE holds only whole rows of the header's width, as many as the
# "kept N whole rows (the last at KEY = V)" statement in STDERR says, the last one starting with V
check_rows() {
  python3 - "$2" "$3" "$4" <<'PY'
import re, sys
path, key, errf = sys.argv[1:]
data = open(path, "rb").read()
err = open(errf).read()
m = re.search(re.escape(path) + r"': No space left on device; kept (\d+) whole rows? \(the last at " + re.escape(key) + r" = ([^)]*)\)", err)
if not m:
    print("    no 'kept N whole rows (the last at %s = ...)' statement for %s" % (key, path)); sys.exit(1)
n, last = int(m.group(1)), m.group(2)
lines = data.decode().split("\n")
whole = data.endswith(b"\n") and all(l.count(",") == lines[0].count(",") for l in lines[:-1])
rows = lines[1:-1]
ok = whole and len(rows) == n and n > 0 and rows[-1].split(",")[0] == last
print("    %s: %d bytes, %d whole rows%s, the last at %s = %s (stated: %d, %s)" % (path.split("/")[-1], len(data), len(rows),
      "" if whole else " AND A CUT ROW", key, rows[-1].split(",")[0] if rows else "-", n, last))
sys.exit(0 if ok else 1)
PY
}

echo "disk full: wmr-sim (the paper's wheel, ~700 kB of trajectory into 128 kB)"
fresh_disk
"$BUILD/wmr-sim" rig/scenarios/paper_wheel.toml --out "$tmp/disk/sim" --quiet >/dev/null 2>"$tmp/sim.err"
rc=$?
sed 's/^/    /' "$tmp/sim.err"
if [ $rc -eq 3 ]; then ok "exit 3 (I/O failure)"; else bad "exit $rc, want 3"; fi
if grep -q "wmr-sim: error writing '$tmp/disk/sim/trajectory.csv': No space left on device" "$tmp/sim.err"; then ok "the message names the file and the reason"; else bad "no strerror reason in the message"; fi
if check_rows sim "$tmp/disk/sim/trajectory.csv" t "$tmp/sim.err"; then ok "trajectory.csv: whole rows only, as many as stated"; else bad "trajectory.csv rows"; fi
if python3 - "$tmp/disk/sim/summary.json" "$tmp/disk/sim/trajectory.csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
rows = open(sys.argv[2]).read().count("\n") - 1
ok = "No space left on device" in s.get("io_error", "") and s["trajectory_rows"] == rows and 0 < s["steps"] < 10000
print("    summary.json: io_error %r, trajectory_rows %s, steps %s (stopped at the failed write, not at 10000)" % (s.get("io_error"), s["trajectory_rows"], s["steps"]))
sys.exit(0 if ok else 1)
PY
then ok "summary.json kept: io_error, the row count, the run stopped early"; else bad "summary.json"; fi

echo "disk full: wmr-rig (real time, no controller, --duration 2: ~2 kB of logs per step)"
fresh_disk
"$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --duration 2 --no-rt --quiet --out "$tmp/disk/rig" >/dev/null 2>"$tmp/rig.err"
rc=$?
sed 's/^/    /' "$tmp/rig.err"
if [ $rc -eq 3 ]; then ok "exit 3 (I/O failure)"; else bad "exit $rc, want 3"; fi
if grep -q "wmr-rig: error writing '$tmp/disk/rig/trajectory.csv': No space left on device" "$tmp/rig.err"; then ok "the message names the file and the reason"; else bad "no strerror reason in the message"; fi
if check_rows rig "$tmp/disk/rig/trajectory.csv" t "$tmp/rig.err"; then ok "trajectory.csv: whole rows only, as many as stated"; else bad "trajectory.csv rows"; fi
if python3 - "$tmp/disk/rig" <<'PY'
import json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
traj = open(d + "/trajectory.csv").read()
cmds = open(d + "/commands.csv").read()
cl = cmds.split("\n")
whole = cmds.endswith("\n") and all(l.count(",") == 3 for l in cl[:-1])
nt, nc = traj.count("\n") - 1, len(cl) - 2
ok = whole and nc >= nt > 0 and s["trajectory_rows"] == nt and s["command_rows"] == nc and s["steps"] < 2000
ok = ok and "No space left on device" in s.get("io_error", "")
print("    commands.csv: %d whole rows (trajectory %d); summary.json: io_error %r, steps %d (of 2000)" % (nc, nt, s.get("io_error"), s["steps"]))
sys.exit(0 if ok else 1)
PY
then ok "commands.csv whole rows covering the trajectory's steps; summary.json kept with io_error; stopped early"; else bad "commands.csv / summary.json"; fi

echo "disk full: wmr-fit (a 1 s synthetic log; outputs into 16 kB, then into 0 kB: fit.json takes about 7 kB)"
cat >"$tmp/sc.toml" <<EOF
model = "robot"
[terrain]
kind = "dem"
file = "$PWD/rig/terrains/hills.asc"
[initial]
x_c = 4.5
y_c = 1.83
gamma = 0.0066
[inputs.tau_1]
constant = 0.5
[solver]
dt = 0.002
duration = 1.0
EOF
"$BUILD/wmr-sim" "$tmp/sc.toml" --out "$tmp/log" --quiet --set robot.k_1=11 || bad "wmr-sim for the fit's log"
fresh_disk 16
"$BUILD/wmr-fit" "$tmp/sc.toml" "$tmp/log/trajectory.csv" --maxeval 4 --out "$tmp/disk/fit" >"$tmp/fit.out" 2>"$tmp/fit.err"
rc=$?
sed 's/^/    /' "$tmp/fit.err"
if [ $rc -eq 3 ] && grep -q "wmr-fit: error writing '$tmp/disk/fit/fit_channels.csv': No space left on device" "$tmp/fit.err"; then
  ok "exit 3, the message names fit_channels.csv and the reason"
else bad "exit $rc (want 3): $(cat "$tmp/fit.err")"; fi
if check_rows fit "$tmp/disk/fit/fit_channels.csv" t "$tmp/fit.err"; then ok "fit_channels.csv: whole rows only, as many as stated"; else bad "fit_channels.csv rows"; fi
if python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$tmp/disk/fit/fit.json" && [ ! -e "$tmp/disk/fit/scenario_fitted.toml" ] &&
   grep -q "k_1" "$tmp/fit.out"; then
  ok "fit.json whole (valid JSON), scenario_fitted.toml not started, the fit printed on stdout"
else bad "fit.json / scenario_fitted.toml after the failure"; fi
fresh_disk 0
"$BUILD/wmr-fit" "$tmp/sc.toml" "$tmp/log/trajectory.csv" --maxeval 4 --out "$tmp/disk/fit0" >/dev/null 2>"$tmp/fit0.err"
rc=$?
sed 's/^/    /' "$tmp/fit0.err"
if [ $rc -eq 3 ] && grep -q "fit.json': No space left on device; kept nothing of it" "$tmp/fit0.err" && [ ! -s "$tmp/disk/fit0/fit.json" ]; then
  ok "no space at all: exit 3, fit.json not left half written, the message says nothing was kept"
else bad "no space at all: exit $rc: $(cat "$tmp/fit0.err")"; fi

echo "disk_full_test: $pass passed, $fail failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
