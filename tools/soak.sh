#!/usr/bin/env bash
# make soak: wmr-rig in real time for a long run, as a HIL bench uses it, with a controller that
# restarts and injects every fault kind in turn. Figures and checks, not part of make test.
#
#   tools/soak.sh [BUILD] [LCM_SECONDS] [CAN_SECONDS]      (defaults: build 3600 600; 0 skips a part)
#
# LCM part (this machine, a private network namespace, udpm on lo): wmr-rig at 1 kHz on
# rig/scenarios/soak_sines.toml (rolling terrain without an edge) for LCM_SECONDS, its own LCM log
# on, and cyclictest beside it at the same priority and period for the same time (the machine's
# own lateness, the reference for the rig's). wmr-demo-controller runs in segments of
# $SOAK_SEGMENT s (default 30), each a new process (a restart: a new session), each with one fault
# in turn: silent, nan, garbage, overlimit, estop (from a third of the segment for 3 s, then
# it recovers), and a restart mid-stream (the process killed with SIGKILL at half the segment, the next one started at once).
# The rig's RSS is sampled every 10 s.
# CAN part (the qemu VM of the CAN tests, vcan0; tools/soak_can_guest.sh): the same over ODrive
# CAN Simple for CAN_SECONDS (default 600 s: TCG emulation is slow) at 200 Hz, the controller at
# 100 Hz (re-arming an axis whose heartbeat shows a trip it did not cause), cyclictest in the guest.
# tools/soak_report.py checks and reports both: every fault counted and recovered from, the log
# complete, lateness percentiles beside cyclictest's, overruns, RSS at start and end (slope per
# hour), the plant's status. Results in out/soak/ (report.md there).
set -u
BUILD=${1:-build}
LCM_S=${2:-3600}
CAN_S=${3:-600}
SEG=${SOAK_SEGMENT:-30}
cd "$(dirname "$0")/.."
OUT=${SOAK_OUT:-out/soak}
if [ -z "${WMR_IN_NETNS:-}" ]; then
  rm -rf "$OUT"
  mkdir -p "$OUT"
  # the VM's kernel comes from the package mirror, out of reach in the namespace: fetch it first
  if [ "$CAN_S" != 0 ]; then tools/vm/vcan_run.sh --cache build/vm --fetch-only || exit 1; fi
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo || exit 1
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
SCN=rig/scenarios/soak_sines.toml
. tools/soak_rss.sh
command -v cyclictest >/dev/null || { echo "soak: cyclictest not found (Debian package rt-tests: make deps)" >&2; exit 2; }
# cyclictest as the rig runs: SCHED_FIFO 80 + mlockall where permitted (root), else neither
RT=(-m -p 80) NORT=
# the controller stands for firmware on its own MCU: SCHED_FIFO just below the rig, so that the
# machine's other load (a loaded bench) does not starve it into watchdog trips of its own
CTL=(chrt -f 70)
if [ "$(id -u)" -ne 0 ]; then RT=() NORT=--no-rt CTL=(); fi
{
  echo "Machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, kernel $(uname -r);"
  echo "load average at the start $(cut -d' ' -f1-3 /proc/loadavg); build: ${WMR_FLAGS:-unknown}; $(date -u '+%Y-%m-%d %H:%M UTC')."
  echo "Segments of $SEG s: the fault from $((SEG / 3)) s for 3 s, the restart's kill at $((SEG / 2)) s."
} | tee "$OUT/env.txt"
fail=0

# one segment's controller: fault kind by index (restart: killed mid-stream)
KINDS=(silent nan garbage overlimit estop restart)
segment() { # DIR INDEX [controller options...]
  local dir=$1 i=$2
  shift 2
  local kind=${KINDS[$((i % ${#KINDS[@]}))]}
  echo "$kind" >"$dir/seg_$i.kind"
  if [ "$kind" = restart ]; then
    timeout --foreground -s KILL $((SEG / 2)) ${CTL[@]+"${CTL[@]}"} "$BUILD/wmr-demo-controller" "$@" --duration "$SEG" --path weave --speed 0.3 >"$dir/seg_$i.out" 2>&1
  else
    ${CTL[@]+"${CTL[@]}"} "$BUILD/wmr-demo-controller" "$@" --duration "$SEG" --path weave --speed 0.3 --fault "$kind@$((SEG / 3))+3" >"$dir/seg_$i.out" 2>&1
  fi
  echo $? >"$dir/seg_$i.rc"
}

if [ "$LCM_S" -gt 0 ]; then
  D=$OUT/lcm
  mkdir -p "$D"
  echo "soak (LCM): wmr-rig at 1000 Hz for $LCM_S s, controller segments of $SEG s, cyclictest beside it"
  cyclictest -q "${RT[@]}" -i 1000 -t1 -D "$LCM_S" -h 100000 >"$D/cyclictest.txt" 2>&1 &
  cp=$!
  "$BUILD/wmr-rig" $SCN --rate 1000 --duration "$LCM_S" --watchdog 100 $NORT --summary "$D/summary.json" \
    --lcm-log "$D/rig.lcmlog" --quiet 2>"$D/rig.err" &
  rp=$!
  t0=$SECONDS
  soak_rss $rp >"$D/rss.txt" &
  sp=$!
  sleep 0.5
  i=0
  # a segment needs its whole length before the rig's end
  while [ $((SECONDS - t0 + SEG + 2)) -le "$LCM_S" ] && kill -0 $rp 2>/dev/null; do
    segment "$D" $i
    i=$((i + 1))
    [ $((i % 20)) -eq 0 ] && echo "  $i segments, $((SECONDS - t0)) s"
  done
  wait $rp
  echo $? >"$D/rig.rc"
  wait $cp
  kill $sp 2>/dev/null
  wait $sp 2>/dev/null
fi

if [ "$CAN_S" -gt 0 ]; then
  D=$OUT/can
  mkdir -p "$D"
  echo "soak (CAN): wmr-rig at 200 Hz on vcan0 in the qemu VM for $CAN_S s, cyclictest in the guest"
  tmp=$(mktemp -d)
  mkdir -p "$tmp/files/build" "$tmp/files/rig/scenarios" "$tmp/files/rig/odrive" "$tmp/files/tools"
  strip -o "$tmp/files/build/wmr-rig" "$BUILD/wmr-rig"
  strip -o "$tmp/files/build/wmr-demo-controller" "$BUILD/wmr-demo-controller"
  cp "$(command -v cyclictest)" "$tmp/files/build/"
  cp $SCN "$tmp/files/rig/scenarios/"
  cp rig/odrive/plant_tuned.json "$tmp/files/rig/odrive/"
  cp tools/soak_can_guest.sh tools/soak_rss.sh "$tmp/files/tools/"
  printf 'SOAK_S=%s\nSOAK_SEGMENT=%s\n' "$CAN_S" "$SEG" >"$tmp/files/tools/soak.env"
  here=$PWD
  (cd "$tmp/files" && "$here/tools/vm/vcan_run.sh" --cache "$here/build/vm" \
    --timeout $((CAN_S + 600)) --out "$tmp/out" --script tools/soak_can_guest.sh build rig tools) >"$D/vm.log" 2>&1
  echo $? >"$D/vm.rc"
  cp -r "$tmp/out/." "$D/" 2>/dev/null
  rm -rf "$tmp"
fi

python3 tools/soak_report.py "$OUT" --segment "$SEG" || fail=1
exit $fail
