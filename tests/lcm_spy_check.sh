#!/usr/bin/env bash
# make lcm-spy-check: smoke test of `make lcm-spy`'s command (passed as the arguments after BUILD)
# under Xvfb, in a private network namespace (loopback only) while wmr-rig publishes on LCM.
# Passes when the JVM starts (no option Java refuses, no class missing), lcm-spy finds the types of
# build/wmr_lcmtypes.jar, maps its window "LCM Spy" and is still up when stopped by timeout.
# Needs xvfb and x11-utils (xwininfo); takes ~10 s. Not part of make test.
#   tests/lcm_spy_check.sh BUILD JAVA-COMMAND...
set -u
BUILD=${1:?usage: tests/lcm_spy_check.sh BUILD JAVA-COMMAND...}
shift
[ $# -gt 0 ] || { echo "usage: tests/lcm_spy_check.sh BUILD JAVA-COMMAND..." >&2; exit 2; }
if [ -z "${WMR_IN_NETNS:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then exec env WMR_IN_NETNS=1 unshare -n bash "$0" "$BUILD" "$@"; fi
  exec env WMR_IN_NETNS=1 unshare -rn bash "$0" "$BUILD" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo || { echo "lcm_spy_check: cannot set up loopback multicast in the namespace" >&2; exit 1; }
URL="udpm://239.255.76.67:7667?ttl=0"
SPY_S=6 # lcm-spy runs this long, then timeout stops it (exit 124 = it was still up)
tmp=$(mktemp -d)
xp='' rp=''
cleanup() {
  [ -z "$rp" ] || kill "$rp" 2>/dev/null
  [ -z "$xp" ] || kill "$xp" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "lcm_spy_check: FAIL $*"; [ -s "$tmp/spy.log" ] && sed 's/^/  | /' "$tmp/spy.log"; exit 1; }

# a free display: Xvfb picks the number and writes it on fd 3
Xvfb -displayfd 3 -nolisten tcp -screen 0 1024x768x24 3>"$tmp/display" >"$tmp/xvfb.log" 2>&1 &
xp=$!
for _ in $(seq 50); do [ -s "$tmp/display" ] && break; sleep 0.1; done
[ -s "$tmp/display" ] || { cat "$tmp/xvfb.log"; fail "Xvfb did not start"; }
export DISPLAY=:$(head -n 1 "$tmp/display")

"$BUILD/wmr-rig" rig/scenarios/rig_hills.toml --duration $((SPY_S + 4)) --lcm "$URL" --no-rt --quiet 2>"$tmp/rig.err" &
rp=$!
timeout "$SPY_S" "$@" --lcm-url="$URL" >"$tmp/spy.log" 2>&1 &
sp=$!
sleep $((SPY_S - 2))
win=$(xwininfo -root -tree 2>/dev/null | grep -c '"LCM Spy"')
wait $sp
src=$?

ntypes=$(ls lcmtypes/*.lcm | wc -l)
[ "$src" -eq 124 ] || fail "lcm-spy exited with $src before the timeout of $SPY_S s"
! grep -E -q 'Exception|Error|Unrecognized|Could not create the Java' "$tmp/spy.log" || fail "errors in lcm-spy's output"
grep -q "^Found $ntypes LCM types" "$tmp/spy.log" || fail "lcm-spy did not find the $ntypes types of $BUILD/wmr_lcmtypes.jar"
[ "$win" -ge 1 ] || fail "no window \"LCM Spy\" on $DISPLAY"
echo "lcm_spy_check: ok: lcm-spy up for $SPY_S s on Xvfb $DISPLAY with $ntypes LCM types and its window, wmr-rig publishing on $URL"
