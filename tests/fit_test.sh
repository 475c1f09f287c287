#!/usr/bin/env bash
# Tests of wmr-fit: a noise-free synthetic log (wmr-sim with k_1 = 11, k_2 = 21, c_1 = 0.3,
# c_2 = 0.9 on the shipped hills, torques alternating sign every 0.5 s) is fitted from the default
# initial guess to 1e-6 relative; fit_channels.csv holds the log and the replay, plot_fit.py draws
# it; the same log with 1 mrad noise on delta_1, delta_2 is fitted to 2 % with honest standard
# errors; a log of the robot at rest reports the dampers poorly identified; reruns give a
# bit-identical fit.json; the fitted scenario runs; a 4 s log of wmr-rig in lockstep (its own --lcm-log)
# (recorded in a network namespace by tests/fit_rig_log.sh) is fitted to 1e-6 relative and gives
# the same fit as the rig's trajectory.csv bit for bit; bad input (CSV and LCM logs, options) exits
# 2 with a one-line message. Prints "N passed, M failed"; exit 0 when none failed.
# FIT_QUICK=1 (make asan): the short runs only (the fitted scenario with a [robot] table missing
# the fitted parameters, determinism, a 1 s rig log, every bad input), not the long fits.
# The checks are in tests/fit/fit_*_test.sh, sourced in order below (one shell, one count).
# usage: [FIT_QUICK=1] tests/fit_test.sh [BUILD]
set -u
BUILD=${1:-build}
QUICK=${FIT_QUICK:-0}
SIM="$BUILD/wmr-sim"
FIT="$BUILD/wmr-fit"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }
expect2() { # name, expected substring, args...
  local name=$1 want=$2
  shift 2
  "$FIT" "$@" --out "$tmp/bad" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -qF -- "$want" "$tmp/err"; then ok "$name"; else bad "$name (exit $rc): $(cat "$tmp/err")"; fi
}

# the parts, in order, in the same shell: one pass/fail count
PARTS="$(dirname "${BASH_SOURCE[0]}")/fit"
. "$PARTS/fit_synthetic_test.sh"
if [ "$QUICK" = 1 ]; then
  echo "fit: FIT_QUICK=1: the long fits (convergence, noise, identifiability) are skipped"
else
  . "$PARTS/fit_noise_test.sh"
  . "$PARTS/fit_ident_test.sh"
fi # QUICK
. "$PARTS/fit_lcm_test.sh"
. "$PARTS/fit_bad_test.sh"

echo "fit: $pass passed, $fail failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
