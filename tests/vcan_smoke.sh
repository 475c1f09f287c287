#!/usr/bin/env bash
# Smoke test of tools/vm/vcan_run.sh: a candump/cansend round trip on a real vcan0.
#   tests/vcan_smoke.sh [--auto|--vm|--native]
# --auto (default): natively where the host has (or can create) vcan0, else in the qemu VM.
# Prints 'vcan_smoke: 1 passed, 0 failed' (or '0 passed, 1 failed' and exits 1).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=${1:---auto}
case $mode in
  --auto|--vm|--native) ;;
  *) echo "usage: tests/vcan_smoke.sh [--auto|--vm|--native]" >&2; exit 2 ;;
esac

tmp=$(mktemp -d "${TMPDIR:-/tmp}/vcan_smoke.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# The guest script: plain sh (busybox in the VM), the same natively.
cat > "$tmp/guest.sh" <<'EOF'
set -eu
# Raw receivers on vcan0, from the kernel's own list: tells when candump is bound, so the
# frame is not sent before anyone listens (no sleep guesswork).
receivers() { n=$(grep -c '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all 2>/dev/null) || true; echo "${n:-0}"; }
before=$(receivers)
candump -L vcan0 > "$OUT/dump.log" &
pid=$!
if [ -r /proc/net/can/rcvlist_all ]; then
  i=0
  while [ "$(receivers)" -le "$before" ]; do
    i=$((i + 1)); [ $i -le 100 ] || { echo "candump did not bind within 10 s"; exit 1; }
    sleep 0.1
  done
else
  sleep 1   # no receive list to watch (CONFIG_PROC_FS off): give candump time to bind
fi
cansend vcan0 123#DEADBEEF
# candump flushes each frame: wait for it, then a little longer to catch any extra frame.
i=0
while [ ! -s "$OUT/dump.log" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.3
kill "$pid" 2>/dev/null || true
wait "$pid" || true
echo "dump.log:"; cat "$OUT/dump.log"
EOF

run() { tools/vm/vcan_run.sh "$@" --timeout 300 --out "$tmp/out" --script "$tmp/guest.sh"; }
rc=0
case $mode in
  --vm) run || rc=$? ;;
  --native) run --native || rc=$? ;;
  --auto)
    run --native 2>"$tmp/native.err" || rc=$?
    if [ "$rc" -eq 3 ]; then   # 3: this host has no vcan
      echo "vcan_smoke: $(cat "$tmp/native.err"); using the VM"
      rc=0; rm -rf "$tmp/out"
      run || rc=$?
    else
      cat "$tmp/native.err" >&2
    fi ;;
esac

ok=1
if [ "$rc" -ne 0 ]; then
  echo "vcan_smoke: FAIL: harness exited $rc" >&2; ok=0
elif [ ! -f "$tmp/out/dump.log" ]; then
  echo "vcan_smoke: FAIL: no dump.log came back" >&2; ok=0
else
  # Exactly one line, and it is our frame: candump -L prints '(SECONDS.USEC) vcan0 123#DEADBEEF'.
  lines=$(wc -l < "$tmp/out/dump.log")
  if [ "$lines" -ne 1 ] || ! grep -Eq '^\([0-9]+\.[0-9]+\) vcan0 123#DEADBEEF$' "$tmp/out/dump.log"; then
    echo "vcan_smoke: FAIL: dump.log is not exactly the one frame 123#DEADBEEF:" >&2
    sed 's/^/  | /' "$tmp/out/dump.log" >&2
    ok=0
  fi
fi
if [ "$ok" -eq 1 ]; then
  echo "vcan_smoke: $(cat "$tmp/out/dump.log")"
  echo "vcan_smoke: 1 passed, 0 failed"
else
  [ ! -f "$tmp/out/console.log" ] || { echo "console:" >&2; tr -d '\r' < "$tmp/out/console.log" | tail -n 30 >&2; }
  echo "vcan_smoke: 0 passed, 1 failed"
  exit 1
fi
