#!/usr/bin/env bash
# make demo: wmr-rig and wmr-demo-controller over LCM, real time at 1 kHz for 10 s, in a private
# network namespace (loopback only), then the controller's and the rig's summaries and the rig's
# watchdog trips (0 on a clean run: the controller ends with MODE_IDLE, rig/loop/gate.h).
#   tools/demo.sh [BUILD] [--path lane|weave|straight]
set -u
BUILD=${1:-build}
PATH_KIND=${3:-lane}
[ "${2:-}" = --path ] || PATH_KIND=lane
if [ -z "${WMR_IN_NETNS:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo || { echo "demo: cannot set up loopback multicast in the namespace" >&2; exit 1; }
# a 4 MB receive buffer (the kernel default is ~200 kB): lcm-logger must not drop a message
export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
out=out/demo
mkdir -p "$out" && rm -f "$out/summary.json" "$out/rig.txt" "$out/controller.txt"
# each one's stdout (its start line and exit summary) to a file, printed in order at the end;
# stderr (warnings, errors) as it comes
echo "demo: wmr-rig (10 s) and wmr-demo-controller (9.5 s, path $PATH_KIND) over LCM in real time ..."
"$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --duration 10 --out "$out" >"$out/rig.txt" &
rp=$!
sleep 0.3
"$BUILD/wmr-demo-controller" --duration 9.5 --path "$PATH_KIND" >"$out/controller.txt"
crc=$?
wait $rp
rrc=$?
echo "--- controller (exit $crc)"
cat "$out/controller.txt"
echo "--- rig (exit $rrc)"
cat "$out/rig.txt"
echo "---"
# the figures a clean run must show, from the rig's summary.json
fig() { sed -n 's/^ *"'"$1"'": *\([^,]*\),*$/\1/p' "$out/summary.json" 2>/dev/null | tr -d '"' | head -1; }
echo "demo: watchdog trips $(fig watchdog_trips); commands accepted $(fig cmd_accepted), rejected $(fig cmd_rejected), late $(fig cmd_late); plant $(fig plant_status)"
echo "demo: rig exit $rrc, controller exit $crc; the run is in $out/ (trajectory.csv, commands.csv, summary.json, rig.txt, controller.txt)"
[ $rrc = 0 ] && [ $crc = 0 ]
