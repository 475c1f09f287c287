#!/usr/bin/env bash
# Records wmr-rig runs with lcm-logger for tests/fit_test.sh, inside a private network namespace
# (loopback only, a multicast route on lo: the UDP multicast never touches a shared interface).
#   DIR/lockstep/  the rig in lockstep for DURATION s on rig/scenarios/rig_hills.toml with
#                  k_1 = 11, k_2 = 21, c_1 = 0.3, c_2 = 0.9, driven by wmr-demo-controller on the
#                  weave path: run.lcmlog (lcm-logger), trajectory.csv, commands.csv, summary.json
#   DIR/realtime/  the same rig in real time for 0.6 s with the default --state-rate (100 Hz at
#                  1000 Hz): a log of decimated states
# Exit 0 when both runs and both loggers ended cleanly and the lockstep log has every step's state.
# usage: tests/fit_rig_log.sh BUILD DIR DURATION
set -u
BUILD=$1
DIR=$2
DUR=$3
if [ -z "${WMR_IN_NETNS:-}" ]; then
  # root: a network namespace; otherwise a user namespace that maps us to root in it
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
ip link set lo up || { echo "fit_rig_log: cannot bring up lo in the namespace"; exit 1; }
ip route add 224.0.0.0/4 dev lo || { echo "fit_rig_log: cannot add the multicast route"; exit 1; }
# a 4 MB receive buffer (the kernel default is ~200 kB): lcm-logger must not drop a message
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
SCN=rig/scenarios/rig_hills.toml
SETS=(--set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9)
trap 'kill $(jobs -p) 2>/dev/null' EXIT
rc=0

# run NAME CLOCK DURATION: rig + demo controller (+ lcm-logger, /usr/bin's: the pip package's
# lcm-logger on PATH is a wrapper that ignores SIGINT)
run() {
  local d=$DIR/$1 clock=$2 dur=$3 ls=()
  mkdir -p "$d"
  # paced to 2000 steps per second: lcm-logger drops messages when it falls a few ms behind
  [ "$clock" = lockstep ] && ls=(--lockstep --pace 0.0005)
  # no periodic flush: its fsync can stall the logger on a busy disk long enough to lose states
  /usr/bin/lcm-logger --flush-interval=600000 -f "$d/run.lcmlog" >"$d/logger.out" 2>&1 &
  local lp=$!
  "$BUILD/wmr-rig" "$SCN" --clock "$clock" --duration "$dur" "${SETS[@]}" --out "$d" --no-rt --quiet 2>"$d/rig.err" &
  local rp=$!
  sleep 0.3
  "$BUILD/wmr-demo-controller" "${ls[@]}" --duration "$dur" --path weave --quiet >"$d/ctl.out" 2>&1 || rc=1
  wait $rp || { echo "fit_rig_log: $1: wmr-rig exit $?: $(cat "$d/rig.err")"; rc=1; }
  sleep 0.3
  kill -INT $lp
  wait $lp || { echo "fit_rig_log: $1: lcm-logger exit $?"; rc=1; }
}
# every step's state in the log? (UDP multicast: lcm-logger may miss a message on a busy machine;
# that is the transport, not the fitter, so such a recording is made again, up to 6 times)
complete() {
  PYTHONPATH="$BUILD/lcmgen/python${PYTHONPATH:+:$PYTHONPATH}" python3 - "$1" <<'PY'
import sys
import lcm
from wmr import state_t
steps = sorted({state_t.decode(e.data).step for e in lcm.EventLog(sys.argv[1], "r") if e.channel == "WMR_STATE"})
missing = len(range(steps[0], steps[-1] + 1)) - len(steps) if steps else -1
if missing:
    print("fit_rig_log: %s: %d states missing, recording again" % (sys.argv[1], missing))
sys.exit(1 if missing else 0)
PY
}
for attempt in 1 2 3 4 5 6; do
  rc=0
  rm -rf "$DIR/lockstep"
  run lockstep lockstep "$DUR"
  [ $rc = 0 ] && complete "$DIR/lockstep/run.lcmlog" && break
  rc=1
done
run realtime realtime 0.6
exit $rc
