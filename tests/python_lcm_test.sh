#!/usr/bin/env bash
# python/examples/lcm_controller.py drives wmr-rig over LCM in lockstep (wmr.lcm's generated types,
# the lcm package), inside a private network namespace (loopback only, a multicast route on lo,
# as tests/rig_lcm_test.sh): both exit 0, the run has every step, the controller's torques were
# applied, and the rig's trajectory equals wmr-sim --commands on its commands.csv byte for byte.
#   tests/python_lcm_test.sh BUILD PYPATH   (make python-test runs it; PYPATH holds the installed wmr;
#   PYTHON=VENV/bin/python with PYPATH "" runs it from a venv)
set -u
BUILD=${1:-build}
PYPATH=${2-build/python}  # "" for none (a venv with the wheel)
if [ -z "${WMR_IN_NETNS:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
cd "$(dirname "$0")/.."
ip link set lo up || { echo "python_lcm_test: cannot bring up lo in the namespace"; exit 1; }
ip route add 224.0.0.0/4 dev lo || { echo "python_lcm_test: cannot add the multicast route"; exit 1; }
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
PY=${PYTHON:-python3}
SCN=rig/scenarios/rig_hills.toml
DUR=2
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
ok() { echo "  ok   $1"; }
bad() { fail=1; echo "  FAIL $1"; }

echo "python (LCM): lcm_controller.py against wmr-rig in lockstep, $DUR s"
"$BUILD/wmr-rig" "$SCN" --clock lockstep --duration $DUR --out "$tmp/rig" --quiet 2>"$tmp/rig.err" &
rp=$!
PYTHONPATH="$PYPATH" "$PY" python/examples/lcm_controller.py --duration $DUR >"$tmp/ctl.out" 2>&1
crc=$?
wait $rp
rrc=$?
sed 's/^/    /' "$tmp/ctl.out"
if [ $rrc = 0 ] && [ $crc = 0 ]; then ok "rig and controller exit 0"; else bad "rig rc $rrc, controller rc $crc: $(cat "$tmp/rig.err")"; fi
if "$PY" - "$tmp/rig" $DUR <<'PY'
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/trajectory.csv")))
cmds = list(csv.DictReader(open(sys.argv[1] + "/commands.csv")))
n = round(float(sys.argv[2]) * 1000)
summary = json.load(open(sys.argv[1] + "/summary.json"))
taus = [abs(float(r[k])) for r in rows for k in ("tau_1", "tau_2")]
moved = math.hypot(*(float(rows[-1][k]) - float(rows[0][k]) for k in ("x_c", "y_c")))
checks = [("%d rows, %d commands" % (len(rows), len(cmds)), len(rows) == n + 1 and len(cmds) >= n),
          ("the drive torques applied (max %.3f N m, > 0.5)" % max(taus), max(taus) > 0.5 and max(taus) <= 2.0),
          ("the platform drove %.2f m (> 0.5 m)" % moved, moved > 0.5),
          ("plant status %s, %d commands rejected" % (summary["plant_status"], summary["cmd_rejected"]),
           summary["plant_status"] == "ok" and summary["cmd_rejected"] == 0)]
for name, c in checks:
    print("    %s %s" % ("ok  " if c else "FAIL", name))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "the run"; else bad "the run"; fi
"$BUILD/wmr-sim" "$SCN" --commands "$tmp/rig/commands.csv" --out "$tmp/offline" --quiet
if cmp -s "$tmp/offline/trajectory.csv" "$tmp/rig/trajectory.csv"; then
  ok "trajectory equals wmr-sim --commands bit for bit ($(($(wc -l <"$tmp/rig/trajectory.csv") - 1)) steps)"
else bad "trajectory differs from the offline replay"; fi
exit $fail
