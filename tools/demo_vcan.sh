#!/usr/bin/env bash
# make demo-vcan: wmr-rig and wmr-demo-controller over SocketCAN (ODrive CAN Simple frames) on a
# real vcan0 in a qemu VM (lockstep: TCG emulation is too slow for 1 kHz real time), then the
# summaries and the first frames of the capture.  tools/demo_vcan.sh [BUILD] [--native]
set -eu
BUILD=${1:-build}
MODE=${2:-}
here=$PWD
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/files/build" "$tmp/files/rig/scenarios" "$tmp/files/rig/terrains"
strip -o "$tmp/files/build/wmr-rig" "$BUILD/wmr-rig"
strip -o "$tmp/files/build/wmr-demo-controller" "$BUILD/wmr-demo-controller"
cp rig/scenarios/rig_hills.toml "$tmp/files/rig/scenarios/"
cp rig/terrains/hills.asc "$tmp/files/rig/terrains/"
cat >"$tmp/files/guest.sh" <<'G'
candump -L vcan0 >"$OUT/candump.log" &
D=$!
sleep 0.5
build/wmr-rig rig/scenarios/rig_hills.toml --lcm memq:// --can vcan0 --clock lockstep --duration 10 --out "$OUT" &
R=$!
sleep 0.5
build/wmr-demo-controller --lcm memq:// --can vcan0 --lockstep --duration 10
wait $R
rc=$?
sleep 0.3
kill $D
exit $rc
G
(cd "$tmp/files" && "$here/tools/vm/vcan_run.sh" $MODE --cache "$here/build/vm" --timeout 900 --out "$tmp/out" --script guest.sh build rig) || rc=$?
grep -E '^(wmr-|  )' "$tmp/out/console.log" 2>/dev/null || true
mkdir -p out/demo_vcan && cp -r "$tmp/out/." out/demo_vcan/
echo "demo-vcan: first frames of the capture (out/demo_vcan/candump.log):"
head -12 out/demo_vcan/candump.log
exit "${rc:-0}"
