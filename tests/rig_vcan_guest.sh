# Guest half of tests/rig_vcan_test.sh: runs on a real vcan0 (in the VM, or natively), plain sh.
# Writes everything to $OUT; the host checks it. The LCM side is in-process (memq://): over CAN
# the rig's LCM state is not needed and the VM has no network.
set -u
B=${WMR_BUILD:-build}
SCN=rig/scenarios/rig_hills.toml
. tests/vcan_guest_lib.sh

# 1. lockstep closed loop over CAN, 10 s
mkdir -p "$OUT/ls"
start_dump "$OUT/ls/candump.log"
"$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --odrive-config rig/odrive/plant_tuned.json --clock lockstep --duration 10 --out "$OUT/ls" --quiet 2>"$OUT/ls/rig.err" &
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
"$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --odrive-config rig/odrive/plant_tuned.json --duration 3 --watchdog 50 --no-rt --out "$OUT/rt" --quiet 2>"$OUT/rt/rig.err" &
RP=$!
sleep 0.3
"$B/wmr-demo-controller" --lcm memq:// --can vcan0 --duration 30 --fault garbage@1 --quiet >/dev/null 2>&1 &
CP=$!
sleep 1.2
cansend vcan0 00E#0000C07F     # Set_Input_Torque node 0: NaN
cansend vcan0 02E#0000807F     # node 1: +inf
cansend vcan0 00E#00           # too short
cansend vcan0 01E#00           # unknown command 0x1E
cansend vcan0 7EE#0000803F     # node 63: not ours (ignored)
sleep 0.8
kill -9 $CP
wait $CP 2>/dev/null
wait $RP
echo $? >"$OUT/rt/rig.rc"
# 3. the ODrive emulation, per protocol version, in real time at 25 Hz (watchdog 3 s or more, heartbeat
#    every 3 periods): what host code sends first, a calibration, bad frames of each kind, a torque
#    that must not come back after its axis' watchdog trip, the re-arm, and a plant fault (from the
#    valley at y = 0: 15 N m forward on both drive axes and 20 N m on the steering until the plant
#    stops). The steering joint turns almost freely: with its velocity limit raised (Set_Limits),
#    20 N m spins it up until a step of 1/25 s no longer converges: 1.0-1.7 s of plant time offline
#    (replayed from 100 states the earlier phases leave), 1.0-3.0 s in 14 runs in the VM. Under the
#    default 10 rev/s the limiter holds the steering there and the plant runs on; the drive
#    torque alone is no such fault either: the free caster swings the platform round and the stop
#    came anywhere from 1 s to over 60 s later, so a slow guest could run out of drive before it.
#    tests/odrive_bus_check.py reads the result.
odrive_run() {
  P=$1
  D="$OUT/od$P"
  mkdir -p "$D"
  CFG=rig/odrive/plant_tuned.json
  [ "$P" = 0.5 ] && CFG=rig/odrive/plant_tuned-0.5.json
  # The axes' watchdog, from what a cansend costs here (TCG, and the machine's load): an enabled
  # ODrive watchdog runs from power-on, and before nodes 1 and 2 get their Clear_Errors this host
  # sends ~20 frames (one cansend each) and sleeps 1.4 s; twice that, at least 3 s (a quiet
  # machine). The node-0 stream below outlasts it, the run is long enough for the phases after.
  read -r u0 _ </proc/uptime
  i=0
  while [ $i -lt 10 ]; do cansend vcan0 7FF#00; i=$((i + 1)); done
  read -r u1 _ </proc/uptime
  WD_MS=$(awk -v a="$u0" -v b="$u1" 'BEGIN { w = 2 * (20 * (b - a) / 10 + 1.4); if (w < 3) w = 3; printf "%d", int(2 * w + 0.999) * 500 }')
  echo "$WD_MS" >"$D/watchdog_ms"
  start_dump "$D/candump.log"
  before=$(receivers)
  "$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --odrive-config $CFG --rate 25 --watchdog "$WD_MS" --calibration 0.5 --odrive-protocol "$P" \
    --set initial.y_c=0 --torque-limit 20 --torque-constant 2 --duration $((40 + 3 * WD_MS / 1000)) --no-rt --out "$D" --quiet 2>"$D/rig.err" &
  RP=$!
  # the rig listens once the kernel lists its socket (TCG: its start takes a while)
  wait_receivers "$before"
  sleep 0.2
  # requests of both versions, node 0 (an RTR frame each): version, errors, Iq, bus, torques
  for c in 000 003 004 014 017 01C 01D; do cansend vcan0 "$c#R"; done
  cansend vcan0 047#03000000     # node 2: FULL_CALIBRATION_SEQUENCE
  sleep 1.2
  cansend vcan0 00B#0000000001000000   # voltage control: not emulated
  cansend vcan0 00D#0000C07F00000000   # Set_Input_Vel NaN
  cansend vcan0 00F#0000               # Set_Limits too short
  cansend vcan0 01B#000080BF00000000   # Set_Vel_Gains -1
  cansend vcan0 007#02000000           # STARTUP_SEQUENCE: not emulated
  for n in 018 038 058; do cansend vcan0 "$n#00"; done          # Clear_Errors
  for n in 00B 02B 04B; do cansend vcan0 "$n#0100000001000000"; done   # TORQUE_CONTROL, PASSTHROUGH
  for n in 007 027 047; do cansend vcan0 "$n#08000000"; done    # CLOSED_LOOP_CONTROL
  cansend vcan0 02E#0000C03F           # node 1: 1.5 N m, once
  i=0
  while [ $i -lt $((WD_MS / 100 + 10)) ]; do cansend vcan0 00E#0000003F; sleep 0.1; i=$((i + 1)); done   # node 0: 0.5 N m
  echo "rearm $(date +%s)" >"$D/marks"
  cansend vcan0 038#00
  cansend vcan0 027#08000000           # node 1 back in closed loop: with zero torque
  i=0
  while [ $i -lt 10 ]; do cansend vcan0 00E#0000003F; cansend vcan0 029#R; sleep 0.1; i=$((i + 1)); done
  cansend vcan0 058#00
  cansend vcan0 047#08000000
  cansend vcan0 04F#00007a440000c842   # node 2: Set_Limits 1000 rev/s, 100 A (20 N m applies in full)
  # forward at 15 N m on both drive axes, the steering at 20 N m, until the plant stops (or the
  # rig's 40 s run ends), then 1 s more
  i=0
  while [ $i -lt 400 ] && kill -0 $RP 2>/dev/null; do
    cansend vcan0 00E#00007041; cansend vcan0 02E#00007041; cansend vcan0 04E#0000A041; cansend vcan0 049#R
    sleep 0.1
    i=$((i + 1))
    grep -q "plant stopped" "$D/rig.err" 2>/dev/null && break
  done
  i=0
  while [ $i -lt 10 ]; do cansend vcan0 009#R; cansend vcan0 029#R; sleep 0.1; i=$((i + 1)); done
  kill -INT $RP 2>/dev/null
  wait $RP
  echo $? >"$D/rig.rc"
  stop_dump
}
odrive_run 0.6
odrive_run 0.5
echo done >"$OUT/finished"
