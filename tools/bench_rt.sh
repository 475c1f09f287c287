#!/usr/bin/env bash
# make bench-rt: the real-time loop's figures, not a test. wmr-rig with wmr-demo-controller (LCM)
# in the loop, in a private network namespace, for SECONDS each: the plant at 1 kHz with the
# controller at 100 Hz, then the plant at 10 kHz with the controller at 1 kHz; prints the lateness
# percentiles and overruns the rig measured (per-cycle wake-up after its absolute deadline), with
# SCHED_FIFO + mlockall (when permitted) and without, each with cyclictest beside it for the same
# time at the same period (and priority): the machine's own lateness, against which the rig's is
# read on a shared machine. Then 10 s in lockstep at 10 kHz, replayed by wmr-sim --commands: the
# two trajectories must be the same bytes.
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
echo "bench-rt: build: ${WMR_FLAGS:-unknown}"
command -v cyclictest >/dev/null || { echo "bench-rt: cyclictest not found (Debian package rt-tests: make deps)" >&2; exit 2; }
fail=0
for cfg in 1000:100 10000:1000; do
  prate=${cfg%%:*} crate=${cfg##*:}
  echo "bench-rt: wmr-rig at $prate Hz for $DUR s, controller at $crate Hz over LCM (udpm on lo)"
  for mode in rt no-rt; do
    out=out/bench_rt_${prate}_$mode
    mkdir -p "$out"
    flag=""
    [ $mode = no-rt ] && flag=--no-rt
    ct=(-m -p 80)
    [ $mode = no-rt ] || [ "$(id -u)" -ne 0 ] && ct=()
    cyclictest -q "${ct[@]}" -i $((1000000 / prate)) -t1 -D "$DUR" -h 100000 >"$out/cyclictest.txt" 2>&1 &
    cyp=$!
    "$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --rate "$prate" --duration "$DUR" $flag --out "$out" --quiet --set initial.y_c=-4.0 2>"$out/rig.err" &
    rp=$!
    sleep 0.3
    # the weave stays on the map for a minute at 0.1 m/s
    "$BUILD/wmr-demo-controller" --rate "$crate" --plant-rate "$prate" --duration "$DUR" --path weave --speed 0.1 --quiet
    wait $rp || fail=1
    wait $cyp
    echo "  [$mode] $(grep -h warning "$out/rig.err" | head -2 | tr '\n' ' ')"
    python3 - "$out/summary.json" "$mode" "$out/cyclictest.txt" <<'PY'
import json, sys
sys.path.insert(0, "tools")
from cyclictest_pct import cyclictest
s = json.load(open(sys.argv[1]))
l = s.get("late_us", {})
print("  [%s] %d cycles, plant %s; lateness [us]: min %.1f  p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f; overruns %d (%.3f %%); longest step %.1f us"
      % (sys.argv[2], s["cycles"], s["plant_status"], l.get("min", 0), l.get("p50", 0), l.get("p99", 0), l.get("p999", 0), l.get("max", 0),
         s.get("overruns", 0), 100.0 * s.get("overruns", 0) / max(1, s["cycles"]), s["step_max_us"]))
c = cyclictest(sys.argv[3])
if c:
    print("  [%s] cyclictest, same time and period, %d loops: min %d  p50 %d  p99 %d  p99.9 %d  max %d; the rig's p99 / cyclictest's: %.1f"
          % (sys.argv[2], c["n"], c["min"], c["p50"], c["p99"], c["p999"], c["max"], l.get("p99", 0) / max(c["p99"], 1)))
PY
  done
done
echo "bench-rt: lockstep at 10 kHz for 10 s (controller at 1 kHz), replayed by wmr-sim --commands"
out=out/bench_rt_lockstep
rm -rf "$out" "$out.replay"
mkdir -p "$out"
"$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --rate 10000 --clock lockstep --duration 10 --out "$out" --quiet 2>"$out/rig.err" &
rp=$!
sleep 0.3
t0=$(date +%s.%N)
"$BUILD/wmr-demo-controller" --lockstep --rate 1000 --plant-rate 10000 --duration 10 --path weave --quiet
wait $rp || fail=1
t1=$(date +%s.%N)
"$BUILD/wmr-sim" rig/scenarios/rig_hills.toml --set solver.dt=0.0001 --commands "$out/commands.csv" --out "$out.replay" --quiet || fail=1
if cmp -s "$out/trajectory.csv" "$out.replay/trajectory.csv"; then
  echo "  ok   $(($(wc -l <"$out/trajectory.csv") - 1)) rows bit-identical; wall time $(python3 -c "print('%.1f' % ($t1 - $t0))") s for 10 s of plant"
else
  echo "  FAIL the lockstep trajectory and its replay differ"
  fail=1
fi
exit $fail
