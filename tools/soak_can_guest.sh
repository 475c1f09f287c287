# Guest half of make soak's CAN part (tools/soak.sh): plain sh on the VM's vcan0. wmr-rig over
# ODrive CAN Simple (the shipped configuration, axis watchdogs at 100 ms, as in the LCM part; the
# VM's one vCPU runs the SCHED_FIFO plant and the controller, so a plant that falls behind under
# TCG starves the controller past it, and the report shows those trips) for SOAK_S seconds at
# 200 Hz (what the CAN tests run at: under TCG a 1 kHz plant falls behind), cyclictest beside it at
# the same period and priority, wmr-demo-controller in segments of SOAK_SEGMENT s with one fault each in
# turn (the LCM part's order); everything to $OUT for tools/soak_report.py.
set -u
B=build
. tools/soak.env
. tools/soak_rss.sh
SCN=rig/scenarios/soak_sines.toml
D=$OUT
"$B/cyclictest" -q -m -p 80 -i 5000 -t1 -D "$SOAK_S" -h 100000 >"$D/cyclictest.txt" 2>&1 &
CP=$!
"$B/wmr-rig" $SCN --lcm memq:// --can vcan0 --odrive-config rig/odrive/plant_tuned.json --rate 200 \
  --duration "$SOAK_S" --watchdog 100 --summary "$D/summary.json" --quiet 2>"$D/rig.err" &
RP=$!
t0=$(date +%s)
soak_rss $RP >"$D/rss.txt" &
SP=$!
sleep 1
i=0
while [ $(($(date +%s) - t0 + SOAK_SEGMENT + 2)) -le "$SOAK_S" ] && kill -0 $RP 2>/dev/null; do
  case $((i % 6)) in
    0) kind=silent ;; 1) kind=nan ;; 2) kind=garbage ;; 3) kind=overlimit ;; 4) kind=estop ;; *) kind=restart ;;
  esac
  echo $kind >"$D/seg_$i.kind"
  if [ $kind = restart ]; then
    timeout -s KILL $((SOAK_SEGMENT / 2)) "$B/wmr-demo-controller" --lcm memq:// --can vcan0 --rate 100 --duration "$SOAK_SEGMENT" --path weave --speed 0.3 >"$D/seg_$i.out" 2>&1
  else
    # An over-limit torque is clamped, not refused, by an ODrive: a full-torque push, which for
    # 3 s takes the drive axes and the steering to their velocity limit (the steering round some
    # 30 turns) and the plant behind real time in the VM; half a second shows the same rule.
    d=3
    [ $kind = overlimit ] && d=0.5
    "$B/wmr-demo-controller" --lcm memq:// --can vcan0 --rate 100 --duration "$SOAK_SEGMENT" --path weave --speed 0.3 --fault "$kind@$((SOAK_SEGMENT / 3))+$d" >"$D/seg_$i.out" 2>&1
  fi
  echo $? >"$D/seg_$i.rc"
  i=$((i + 1))
done
wait $RP
echo $? >"$D/rig.rc"
wait $CP
kill $SP 2>/dev/null
wait $SP 2>/dev/null
touch "$OUT/finished"
