#!/usr/bin/env bash
# Instructions per plant step, counted by callgrind (a figure a noisy shared machine does not blur):
# wmr-sim over 2 s minus wmr-sim over 1 s of the same scenario, divided by the extra steps, so
# start-up (parsing, the DEM spline) cancels. output.every is set past the run's end, so the
# first figure is the plant's step (RK4, projections, observables) without the CSV formatting;
# the second is the same with the scenario's own output (its output.every: paper_wmr writes a
# trajectory row every 10 steps), the plant plus its share of the rows.
#   tools/bench_count.sh BUILD [SCENARIO...]   (default: the paper's robot and wheel)
set -euo pipefail
BUILD=${1:-build}
shift || true
if ! command -v valgrind >/dev/null; then
  if [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends valgrind >/dev/null
  else
    echo "bench-count: needs valgrind (sudo apt-get install valgrind)" >&2
    exit 1
  fi
fi
[ "$#" -gt 0 ] || set -- rig/scenarios/paper_wmr.toml rig/scenarios/paper_wheel.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {  # scenario, duration [--set ...] -> instructions of the whole run
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$BUILD/wmr-sim" "$1" --out "$tmp/run" \
    --set solver.duration="$2" "${@:3}" --quiet 2>"$tmp/vg.log" ||
    { echo "bench-count: wmr-sim failed under valgrind: $(tail -1 "$tmp/vg.log")" >&2; exit 1; }
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/vg.log"
}
echo "bench-count: $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'); build flags: ${WMR_FLAGS:-unknown}"
for sc in "$@"; do
  dt=$(sed -n 's/^dt *= *\([0-9.e-]*\).*/\1/p' "$sc" | head -1)
  every=$(sed -n 's/^every *= *\([0-9]*\).*/\1/p' "$sc" | head -1)
  for out in plant own; do
    if [ $out = plant ]; then set_out=(--set output.every=100000000) what="plant only"; else
      set_out=() what="with its output (a row every ${every:-1} steps)"; fi
    a=$(count "$sc" 1 "${set_out[@]}")
    b=$(count "$sc" 2 "${set_out[@]}")
    python3 -c "import sys; a,b,dt=int(sys.argv[1]),int(sys.argv[2]),float(sys.argv[3]); n=round(1/dt); print('bench-count: %-18s %9.0f instructions per step, %s (dt = %g s; %d steps counted)' % (sys.argv[4], (b-a)/n, sys.argv[5], dt, n))" "$a" "$b" "$dt" "$(basename "$sc")" "$what"
  done
done
