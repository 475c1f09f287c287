# Guest half of tests/rig_vcan_test.sh: runs on a real vcan0 (in the VM, or natively), plain sh.
# Writes everything to $OUT; the host checks it. The LCM side is in-process (memq://): over CAN
# the rig's LCM state is not needed and the VM has no network.
set -u
B=${WMR_BUILD:-build}
SCN=rig/scenarios/rig_hills.toml
receivers() { n=$(grep -c '^ *vcan0 .* raw$' /proc/net/can/rcvlist_all 2>/dev/null) || true; echo "${n:-0}"; }
# start candump and wait until the kernel lists it as a receiver, so no frame is missed
start_dump() {
  before=$(receivers)
  candump -L vcan0 >"$1" &
  DUMP=$!
  i=0
  while [ "$(receivers)" -le "$before" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
}
stop_dump() { sleep 0.3; kill "$DUMP" 2>/dev/null; wait "$DUMP" 2>/dev/null; }

# 1. lockstep closed loop over CAN, 10 s
mkdir -p "$OUT/ls"
start_dump "$OUT/ls/candump.log"
"$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --clock lockstep --duration 10 --out "$OUT/ls" --quiet 2>"$OUT/ls/rig.err" &
RP=$!
sleep 0.5
"$B/wmr-demo-controller" --lcm memq:// --can vcan0 --lockstep --duration 10 --path lane >"$OUT/ls/ctl.out" 2>&1
echo $? >"$OUT/ls/ctl.rc"
wait $RP
echo $? >"$OUT/ls/rig.rc"
stop_dump
# the offline runner fed the same commands, on the same (virtual) CPU: libm picks its code by CPU
# features, so a bit-for-bit comparison holds per machine
"$B/wmr-sim" $SCN --commands "$OUT/ls/commands.csv" --out "$OUT/offline" --quiet 2>"$OUT/offline.err"

# 2. faults in real time: garbage frames from 1 s, NaN and foreign frames by cansend, the
#    controller killed at 2 s (then silence: the watchdog), the rig runs on to 3 s
mkdir -p "$OUT/rt"
"$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --duration 3 --watchdog 50 --no-rt --out "$OUT/rt" --quiet 2>"$OUT/rt/rig.err" &
RP=$!
sleep 0.3
"$B/wmr-demo-controller" --lcm memq:// --can vcan0 --duration 30 --fault garbage@1 --quiet >/dev/null 2>&1 &
CP=$!
sleep 1.2
cansend vcan0 00E#0000C07F     # Set_Input_Torque node 0: NaN
cansend vcan0 02E#0000807F     # node 1: +inf
cansend vcan0 00E#00           # too short
cansend vcan0 01C#00           # unknown command 0x1C
cansend vcan0 7EE#0000803F     # node 63: not ours (ignored)
sleep 0.8
kill -9 $CP
wait $CP 2>/dev/null
wait $RP
echo $? >"$OUT/rt/rig.rc"
echo done >"$OUT/finished"
