# Shared by the guest halves of the CAN tests (rig_vcan_guest.sh, rig_pyhost_guest.sh): plain sh,
# sourced from the guest's cwd. The kernel's receiver list tells when a process listens on vcan0.
receivers() { n=$(grep -c '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all 2>/dev/null) || true; echo "${n:-0}"; }
# wait (up to 10 s) until vcan0 has more receivers than $1
wait_receivers() {
  i=0
  while [ "$(receivers)" -le "$1" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
}
# start candump and wait until the kernel lists it as a receiver, so no frame is missed
start_dump() {
  before=$(receivers)
  candump -L vcan0 >"$1" &
  DUMP=$!
  wait_receivers "$before"
}
stop_dump() { sleep 0.3; kill "$DUMP" 2>/dev/null; wait "$DUMP" 2>/dev/null; }
