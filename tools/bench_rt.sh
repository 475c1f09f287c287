#!/usr/bin/env bash
# make bench-rt: the real-time loop's figures, not a test. wmr-rig at 1 kHz for 60 s with
# wmr-demo-controller (100 Hz, LCM) in the loop, in a private network namespace; prints the
# lateness percentiles and overruns the rig measured (per-cycle wake-up after its absolute
# deadline), once with SCHED_FIFO + mlockall (when permitted) and once without.
#   tools/bench_rt.sh [BUILD] [SECONDS]
set -u
BUILD=${1:-build}
DUR=${2:-60}
if [ -z "${WMR_IN_NETNS:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo || exit 1
# a 4 MB receive buffer (the kernel default is ~200 kB): lcm-logger must not drop a message
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
echo "bench-rt: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, kernel $(uname -r)"
echo "bench-rt: wmr-rig at 1000 Hz for $DUR s, controller at 100 Hz over LCM (udpm on lo); build: gcc -O2"
for mode in rt no-rt; do
  out=out/bench_rt_$mode
  mkdir -p "$out"
  flag=""
  [ $mode = no-rt ] && flag=--no-rt
  "$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --duration "$DUR" $flag --out "$out" --quiet --set initial.y_c=-4.0 2>"$out/rig.err" &
  rp=$!
  sleep 0.3
  # the weave stays on the map for a minute at 0.1 m/s
  "$BUILD/wmr-demo-controller" --duration "$DUR" --path weave --speed 0.1 --quiet
  wait $rp
  echo "  [$mode] $(grep -h warning "$out/rig.err" | head -2 | tr '\n' ' ')"
  python3 - "$out/summary.json" "$mode" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
l = s.get("late_us", {})
print("  [%s] %d cycles, plant %s; lateness [us]: min %.1f  p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f; overruns %d; longest step %.1f us"
      % (sys.argv[2], s["cycles"], s["plant_status"], l.get("min", 0), l.get("p50", 0), l.get("p99", 0), l.get("p999", 0), l.get("max", 0), s.get("overruns", 0), s["step_max_us"]))
PY
done
