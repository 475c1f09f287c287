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

# Torques constant between output rows (they switch between the steps at 0.498 and 0.5 s, ...) and
# held over each step (inputs.hold = "zero"), so the fitter's zero-order hold of the logged rows
# replays the log exactly.
T="[0, 0.4985, 0.4995, 0.9985, 0.9995, 1.4985, 1.4995, 1.9985, 1.9995, 2.4985, 2.4995]"
cat >"$tmp/sc.toml" <<EOF
model = "robot"
[inputs]
hold = "zero"
[terrain]
kind = "dem"
file = "$PWD/rig/terrains/hills.asc"
[robot]
platform_mass = 10.0
wheel_mass = 1.0
[initial]
x_c = 4.5
y_c = 1.83
gamma = 0.0066
[inputs.tau_1]
table_t = $T
table_v = [0.6, 0.6, -0.6, -0.6, 0.6, 0.6, -0.6, -0.6, 0.6, 0.6, -0.6]
[inputs.tau_2]
table_t = $T
table_v = [-0.4, -0.4, 0.8, 0.8, -0.4, -0.4, 0.8, 0.8, -0.4, -0.4, 0.8]
[solver]
dt = 0.002
duration = 3.0
[output]
every = 5
EOF
# the fit's scenario names the terrain by a relative path, to exercise its rewrite in the copy
mkdir -p "$tmp/scen" && ln -s "$PWD/rig/terrains" "$tmp/terrains"
sed -e "s#file = .*#file = \"../terrains/hills.asc\"#" "$tmp/sc.toml" >"$tmp/scen/sc.toml"
SC="$tmp/scen/sc.toml"

echo "fit: synthetic log (k_1 = 11, k_2 = 21, c_1 = 0.3, c_2 = 0.9), fit from the default guess"
"$SIM" "$tmp/sc.toml" --out "$tmp/log" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9 ||
  bad "wmr-sim for the synthetic log"
# The [robot] table defines none of the fitted parameters: scenario_fitted.toml takes the second
# pass of write_fitted (insert after the header), which once reused a freed getline buffer. glibc
# without its tcache aborts on that double free; ASan (make asan) reports it in any case.
GLIBC_TUNABLES=glibc.malloc.tcache_count=0 "$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/wf" --maxeval 6 >"$tmp/wf.txt" 2>&1
rc=$?
if [ $rc -eq 0 ] && python3 - "$tmp/wf/scenario_fitted.toml" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
sec, got = None, {}
for l in lines:
    s = l.split("#")[0].strip()
    if s.startswith("["):
        sec = s.strip("[] ")
    elif "=" in s and sec == "robot":
        k, v = (x.strip() for x in s.split("=", 1))
        got[k] = v
ok = all(k in got for k in ("k_1", "k_2", "c_1", "c_2", "platform_mass", "wheel_mass"))
ok = ok and sum(1 for l in lines if l.strip().startswith("[robot]")) == 1
sys.exit(0 if ok else 1)
PY
then ok "scenario_fitted.toml: the four fitted parameters inserted once under the one [robot] table (glibc tcache off: no heap corruption)"
else bad "write_fitted with a [robot] table missing the fitted parameters: exit $rc: $(tail -c 300 "$tmp/wf.txt")"; fi
if "$SIM" "$tmp/wf/scenario_fitted.toml" --out "$tmp/wfrun" --quiet --set solver.duration=0.1; then ok "that scenario_fitted.toml runs in wmr-sim"; else bad "scenario_fitted.toml of the short fit does not run"; fi
echo "fit: a wmr-sim log of the same torques under the first-order hold (inputs.hold = \"linear\"), every step"
# wmr-sim ramps each switch over its step; --hold linear replays that exactly, --hold zero does not
sed -e '/^hold = "zero"/d' -e 's/^every = 5/every = 1/' -e 's/^duration = 3.0/duration = 1.0/' "$tmp/sc.toml" >"$tmp/lin.toml"
"$SIM" "$tmp/lin.toml" --out "$tmp/loglin" --quiet --set robot.k_1=11 || bad "wmr-sim for the linear-hold log"
for h in linear zero; do
  "$FIT" "$tmp/lin.toml" "$tmp/loglin/trajectory.csv" --param k_1=1:100 --hold $h --xtol 1e-12 --out "$tmp/flin_$h" >"$tmp/flin_$h.txt" 2>&1 ||
    bad "wmr-fit --hold $h exit $?: $(tail -c 300 "$tmp/flin_$h.txt")"
done
if python3 - "$tmp/flin_linear/fit.json" "$tmp/flin_zero/fit.json" "$tmp/loglin/summary.json" <<'PY'
import json, sys
lin, zero, summ = (json.load(open(p)) for p in sys.argv[1:4])
err = [abs(f["parameters"][0]["fitted"] - 11.0) / 11.0 for f in (lin, zero)]
print("    k_1 relative error: %.2e replayed with the log's hold, %.2e held" % tuple(err))
ok = summ["input_hold"] == "linear" and lin["input"]["input_hold"] == "linear" and zero["input"]["input_hold"] == "zero"
sys.exit(0 if ok and err[0] <= 1e-8 and err[1] > 100 * err[0] else 1)
PY
then ok "--hold linear recovers k_1 from a linear-hold log to 1e-8; --hold zero is 100 x further off"; else bad "--hold linear vs zero"; fi
expect2 "--hold: unknown value" "--hold 'ramp': expected zero or linear" "$SC" "$tmp/log/trajectory.csv" --hold ramp
expect2 "--hold linear with an LCM log" "--hold linear: an LCM log of wmr-rig holds each command" "$SC" --lcm-log "$tmp/none.lcmlog" --hold linear
echo "fit: a first row off the constraints (delta_1 + 1 mrad, as a measured tilt would be)"
python3 - "$tmp/log/trajectory.csv" "$tmp/off.csv" <<'PY'
import sys
rows = open(sys.argv[1]).read().splitlines()
i = rows[0].split(",").index("delta_1")
f = rows[1].split(",")
f[i] = "%.17g" % (float(f[i]) + 1e-3)
rows[1] = ",".join(f)
open(sys.argv[2], "w").write("\n".join(rows) + "\n")
PY
expect2 "refused by default (--first-state strict)" "off.csv:2: the first row is not a consistent state of the scenario's model" "$SC" "$tmp/off.csv"
expect2 "--noise: not a number" "--noise 'delta_1=x': expected SIGMA or CHANNEL=SIGMA" "$SC" "$tmp/off.csv" --noise delta_1=x
expect2 "--noise: not a channel" "--noise 'alpha=1e-3': 'alpha' is not a fitted channel" "$SC" "$tmp/off.csv" --noise alpha=1e-3
expect2 "--threads 0" "--threads '0': expected an integer in [1, 256]" "$SC" "$tmp/off.csv" --threads 0
expect2 "--starts 65" "--starts '65': expected an integer in [1, 64]" "$SC" "$tmp/off.csv" --starts 65
expect2 "--starts with ISRES" "--starts with --algo isres+bobyqa: ISRES is a global search of its own" "$SC" "$tmp/off.csv" --starts 2 --algo isres+bobyqa
expect2 "init. of a coordinate the closure solves" "--param 'init.alpha': alpha is solved from the closure" "$SC" "$tmp/off.csv" --first-state project --param init.alpha=-1:1
expect2 "init. of a rate the driven rates determine" "--param 'init.delta_1_dot': delta_1_dot is solved from the driven rates" "$SC" "$tmp/off.csv" --first-state project --param init.delta_1_dot=-1:1
expect2 "init. of no coordinate" "--param 'init.nope=-1:1': 'nope' is not a coordinate or a rate" "$SC" "$tmp/off.csv" --param init.nope=-1:1
expect2 "--first-state: unknown value" "--first-state 'x': expected strict, project or fit" "$SC" "$tmp/off.csv" --first-state x
if "$FIT" "$SC" "$tmp/off.csv" --first-state project --out "$tmp/off" --maxeval 6 >"$tmp/off.txt" 2>&1 && grep -q "the first state was off the constraints" "$tmp/off.txt" &&
  python3 - "$tmp/off/fit.json" "$tmp/flin_zero/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))["first_state"]
g = json.load(open(sys.argv[2]))["first_state"]
print("    holonomic residual %.3g; largest corrections %.3g (%s), of a rate %.3g (%s)" % (
    f["holonomic_residual"], f["max_correction"], f.get("max_correction_of"), f["max_rate_correction"], f.get("max_rate_correction_of", "none")))
# the measured joints, pose and driven rates are kept; only the unmeasured coordinates move, by about the offset
kept = ("delta_1", "delta_2", "theta_1", "theta_2", "theta_3", "phi_3", "x_c", "y_c", "gamma")
ok = f["projected"] and 1e-4 < f["holonomic_residual"] < 1e-2 and 1e-5 < f["max_correction"] < 1e-2 and f["max_correction_of"] not in kept
ok = ok and f["max_rate_correction"] == 0.0 and "max_rate_correction_of" not in f  # the log starts at rest: rates stay 0
ok = ok and not g["projected"] and "max_correction" not in g  # a consistent first row is taken as logged
sys.exit(0 if ok else 1)
PY
then ok "--first-state project: the first row is projected onto the constraints, the correction reported (a consistent one is kept)"; else bad "first-row projection: $(tail -c 300 "$tmp/off.txt")"; fi
if [ "$QUICK" = 1 ]; then
  echo "fit: FIT_QUICK=1: the long fits (convergence, noise, identifiability) are skipped"
else
# --xtol 1e-7 (default 1e-10) keeps the run short; the error is still ~1e-12 relative
if "$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/fit" --xtol 1e-7 >"$tmp/fit.txt" 2>&1; then ok "wmr-fit exit 0"; else bad "wmr-fit exit $?: $(cat "$tmp/fit.txt")"; fi
sed 's/^/    /' "$tmp/fit.txt"
if python3 - "$tmp/fit/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
ok = set(got) == set(want) and f["nlopt_result"] != "NLOPT_FAILURE"
for n, v in want.items():
    rel = abs(got[n]["fitted"] - v) / v
    ok = ok and rel <= 1e-6 and got[n]["identified"] and got[n]["at_bound"] == "none"
    print("    %s fitted %.15g (relative error %.2e), std error %s" % (n, got[n]["fitted"], rel, got[n]["std_error"]))
q = f["quality"]
ok = ok and q["assessed"] and q["warnings"] == [] and all(c["at_roundoff"] for c in q["channels"])
sys.exit(0 if ok else 1)
PY
then ok "every parameter within 1e-6 relative, identified, not at a bound; the residual at round-off, no warnings"; else bad "fitted values"; fi
if "$SIM" "$tmp/fit/scenario_fitted.toml" --out "$tmp/refit" --quiet && grep -q "fitted by wmr-fit" "$tmp/fit/scenario_fitted.toml"; then
  ok "scenario_fitted.toml runs in wmr-sim"
else bad "scenario_fitted.toml does not run"; fi

if python3 - "$tmp/fit/fit_channels.csv" "$tmp/log/trajectory.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
log = list(csv.DictReader(open(sys.argv[2])))
ok = rows[0] == ["t", "delta_1_measured", "delta_1_fitted", "delta_2_measured", "delta_2_fitted"] and len(rows) == len(log) + 1
worst = max(abs(float(r[2]) - float(r[1])) for r in rows[1:]) if ok else float("nan")
ok = ok and all(float(r[1]) == float(l["delta_1"]) and float(r[3]) == float(l["delta_2"]) for r, l in zip(rows[1:], log))
print("    fit_channels.csv: %d rows, max |delta_1 fitted - measured| %.3g rad" % (len(rows) - 1, worst))
sys.exit(0 if ok and worst < 1e-8 else 1)
PY
then ok "fit_channels.csv: t + measured/fitted per channel, measured = the log, fitted reproduces it"; else bad "fit_channels.csv"; fi
if python3 tools/plot_fit.py "$tmp/fit" >"$tmp/plot.txt" 2>&1 && [ -s "$tmp/fit/fit_channels.png" ]; then
  ok "plot_fit.py writes fit_channels.png"
else bad "plot_fit.py: $(cat "$tmp/plot.txt")"; fi
mkdir -p "$tmp/pbad" && cut -d, -f1-2 "$tmp/fit/fit_channels.csv" >"$tmp/pbad/fit_channels.csv"
python3 tools/plot_fit.py "$tmp/nowhere" >/dev/null 2>"$tmp/perr1"; rc1=$?
python3 tools/plot_fit.py "$tmp/pbad" >/dev/null 2>"$tmp/perr2"; rc2=$?
if [ "$rc1" -eq 2 ] && [ "$(wc -l <"$tmp/perr1")" -eq 1 ] && grep -q "cannot read" "$tmp/perr1" &&
   [ "$rc2" -eq 2 ] && [ "$(wc -l <"$tmp/perr2")" -eq 1 ] && grep -q "missing column 'delta_1_fitted'" "$tmp/perr2"; then
  ok "plot_fit.py: missing file / column exit 2 with a one-line message"
else bad "plot_fit.py bad input: $rc1 $(cat "$tmp/perr1") / $rc2 $(cat "$tmp/perr2")"; fi

echo "fit: the same log with 1 mrad Gaussian noise on delta_1, delta_2 (seed 20240605)"
python3 - "$tmp/log/trajectory.csv" "$tmp/noisy.csv" <<'PY'
import random, sys
rng = random.Random(20240605)
lines = open(sys.argv[1]).read().splitlines()
hdr = lines[0].split(",")
cols = [hdr.index("delta_1"), hdr.index("delta_2")]
out = [lines[0]]
for line in lines[1:]:
    f = line.split(",")
    for c in cols:
        f[c] = "%.17g" % (float(f[c]) + rng.gauss(0.0, 0.001))
    out.append(",".join(f))
open(sys.argv[2], "w").write("\n".join(out) + "\n")
PY
# the first row is the replay's initial state: noise on its delta_1, delta_2 moves it off the
# constraints, so that row keeps its logged values here (the whole noisy log, first row too, is
# fitted below: its first state is projected)
cp "$tmp/noisy.csv" "$tmp/noisy_first.csv"
python3 - "$tmp/log/trajectory.csv" "$tmp/noisy.csv" <<'PY'
import sys
a = open(sys.argv[1]).read().splitlines(); b = open(sys.argv[2]).read().splitlines()
b[1] = a[1]
open(sys.argv[2], "w").write("\n".join(b) + "\n")
PY
if "$FIT" "$SC" "$tmp/noisy.csv" --out "$tmp/nfit" --xtol 1e-7 >"$tmp/nfit.txt" 2>&1; then ok "wmr-fit on the noisy log exit 0"; else bad "wmr-fit noisy exit $?: $(cat "$tmp/nfit.txt")"; fi
sed 's/^/    /' "$tmp/nfit.txt"
if python3 - "$tmp/nfit/fit.json" <<'PY'
import json, math, sys
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
ok = set(got) == set(want)
print("    %-4s %8s %14s %9s %11s %8s" % ("name", "true", "fitted", "rel.err", "std_error", "z"))
for n, v in want.items():
    p = got[n]
    se = p["std_error"]
    rel = abs(p["fitted"] - v) / v
    z = abs(p["fitted"] - v) / se if se else float("inf")
    ok = ok and rel <= 0.02 and p["identified"] and se is not None and math.isfinite(se) and 0 < se and z <= 5
    print("    %-4s %8g %14.8g %8.3f%% %11.3e %8.2f" % (n, v, p["fitted"], 100 * rel, se if se else float("nan"), z))
print("    sigma %.3e rad (noise 1e-3)" % math.sqrt(f["sigma2"]))
ok = ok and 0.9e-3 < math.sqrt(f["sigma2"]) < 1.1e-3
# the model is right: the residual is the noise and white; the noise level estimated from the log
# within 20 % (a median of 300 third differences scatters by ~8 %)
q = f["quality"]
for c in q["channels"]:
    print("    %s: residual RMS %.3e, noise estimated %.3e, Ljung-Box p %.3g" % (c["name"], c["residual_rms"], c["noise"], c["ljung_box_p"]))
    ok = ok and 0.8e-3 < c["noise"] < 1.2e-3 and c["residual_rms"] < 1.5 * c["noise"] and c["ljung_box_p"] > 0.01
ok = ok and q["warnings"] == []
sys.exit(0 if ok else 1)
PY
then ok "noisy: every parameter within 2 %, true value within 5 standard errors, sigma ~ 1 mrad; noise estimated, residual white, no warnings"; else bad "noisy fit"; fi

echo "fit: the same noisy log with its noisy first row, --first-state project"
# The projection keeps the measured tilts, noise and all, as the replay's initial tilts: the
# stiffnesses still come back within 2 %, the dampers do not (measured: c_1 +51 %, c_2 -17 %, with
# standard errors that do not cover it). Fitting the initial tilts as nuisance parameters is the fix.
if "$FIT" "$SC" "$tmp/noisy_first.csv" --first-state project --out "$tmp/nffit" --xtol 1e-7 >"$tmp/nffit.txt" 2>&1; then ok "wmr-fit on the noisy first row exit 0"; else bad "wmr-fit noisy first row exit $?: $(cat "$tmp/nffit.txt")"; fi
sed 's/^/    /' "$tmp/nffit.txt"
if python3 - "$tmp/nffit/fit.json" <<'PY'
import json, math, sys
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
fs = f["first_state"]
ok = set(got) == set(want) and fs["projected"] and fs["max_correction"] > 1e-5
for n, v in want.items():
    rel = abs(got[n]["fitted"] - v) / v
    ok = ok and (rel <= 0.02 or n.startswith("c_"))
    print("    %-4s fitted %.8g, relative error %.3f %%" % (n, got[n]["fitted"], 100 * rel))
print("    sigma %.3e rad; first state corrected by up to %.3g (%s)" % (math.sqrt(f["sigma2"]), fs["max_correction"], fs.get("max_correction_of")))
sys.exit(0 if ok else 1)
PY
then ok "noisy first row: projected, the correction reported, k_1 and k_2 within 2 %"; else bad "noisy first row fit"; fi

echo "fit: the same noisy first row, its initial tilts fitted as nuisance parameters (--param init.delta_1, init.delta_2)"
# the log's own driven rates and steering are exact here: only the tilts are noisy, so only they
# are fitted (--first-state fit would add the steering and the driven rates, which 3 s cannot
# separate from the dampers: c_1's standard error grows from 0.03 to 0.13)
if "$FIT" "$SC" "$tmp/noisy_first.csv" --first-state project --param k_1=1:100 --param k_2=1:100 --param c_1=0.01:10 --param c_2=0.01:10 \
  --param init.delta_1=-0.05:0.05 --param init.delta_2=-0.05:0.05 --out "$tmp/fsfit" --xtol 1e-7 >"$tmp/fsfit.txt" 2>&1; then
  ok "wmr-fit with init.delta_1, init.delta_2 exit 0"; else bad "wmr-fit init.delta exit $?: $(cat "$tmp/fsfit.txt")"; fi
sed 's/^/    /' "$tmp/fsfit.txt"
if python3 - "$tmp/fsfit/fit.json" "$tmp/fsfit/scenario_fitted.toml" <<'PY'
import json, sys
sys.path.insert(0, "tests")
from fit_truth import near
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
nuis = sorted(n for n, p in got.items() if p["kind"] == "initial_state")
ok = nuis == ["init.delta_1", "init.delta_2"] and f["first_state"]["projected"] and f["first_state"]["initial_state_parameters"] == 2
# the dampers: within 10 % and 3 standard errors (1 mrad of noise over 3 s leaves them ~8 % uncertain)
ok = near(f, want, lambda n: 0.02 if n.startswith("k_") else 0.10) and ok
# the initial tilts the fit found are near the true ones (0: the run starts from the placement)
for n in ("init.delta_1", "init.delta_2"):
    ok = ok and abs(got[n]["fitted"]) < 5e-4
text = open(sys.argv[2]).read()
ok = ok and "init." not in text  # the log's initial state is not the scenario's
sys.exit(0 if ok else 1)
PY
then ok "initial tilts fitted: k within 2 %, c within 10 % and 3 standard errors (projected only: c_1 +51 %), the tilts recovered, not written into the scenario"; else bad "init.delta fit"; fi

echo "fit: model mismatch (the platform 5 % heavier than the scenario says), 6 s, 1 mrad noise on every row"
# The issue's case: fitting the couplings alone is confident and wrong; the fit must say so, name
# the platform's mass as what explains the rest, and recover everything once it is fitted too.
python3 - "$tmp/sc.toml" "$tmp/sc6.toml" <<'PY'
import re, sys
src = open(sys.argv[1]).read()
t, v1, v2 = [0.0], [0.6], [-0.4]
for k in range(1, 12):  # the torques switch every 0.5 s, as in the 3 s log, for 6 s
    s1, s2 = v1[-1], v2[-1]
    t += [0.5 * k - 0.0015, 0.5 * k - 0.0005]
    v1 += [s1, -s1]
    v2 += [s2, 0.8 if s2 < 0 else -0.4]
src = re.sub(r"table_t = .*", "table_t = %s" % t, src)
parts = src.split("table_v = ")
parts[1] = "%s\n" % v1 + parts[1].split("\n", 1)[1]
parts[2] = "%s\n" % v2 + parts[2].split("\n", 1)[1]
open(sys.argv[2], "w").write("table_v = ".join(parts).replace("duration = 3.0", "duration = 6.0"))
PY
"$SIM" "$tmp/sc6.toml" --out "$tmp/log6" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9 &&
  "$SIM" "$tmp/sc6.toml" --out "$tmp/log6m" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9 \
    --set robot.platform_mass=10.5 || bad "wmr-sim for the 6 s logs"
# noise: 1 mrad on the tilts of every row, first row too (mismatch); for the partial log 0.2 mrad
# on every angle (a 14-bit encoder's quantization is 0.11 mrad) and 2 mrad/s on every rate of the
# encoders (theta_1, theta_2, phi_3, delta_1, delta_2) and the IMU (alpha, beta, gamma), and no
# other column. At 1 mrad the dampers' standard errors are ~3 %: within 2 % is then luck, not a test
python3 - "$tmp/log6m/trajectory.csv" "$tmp/mism.csv" "$tmp/log6/trajectory.csv" "$tmp/partial.csv" <<'PY'
import random, sys
def noisy(src, dst, sd, keep, seed):
    rng = random.Random(seed)
    lines = open(src).read().splitlines()
    hdr = lines[0].split(",")
    names = keep or hdr
    ix = [hdr.index(n) for n in names]
    out = [",".join(names)]
    for line in lines[1:]:
        f = line.split(",")
        out.append(",".join("%.17g" % (float(f[i]) + rng.gauss(0.0, sd[n])) if n in sd else f[i] for n, i in zip(names, ix)))
    open(dst, "w").write("\n".join(out) + "\n")
noisy(sys.argv[1], sys.argv[2], {"delta_1": 1e-3, "delta_2": 1e-3}, None, 20240606)
joints = ["theta_1", "theta_2", "phi_3", "delta_1", "delta_2", "alpha", "beta", "gamma"]
sd = dict([(j, 2e-4) for j in joints] + [(j + "_dot", 2e-3) for j in joints])
noisy(sys.argv[3], sys.argv[4], sd, ["t", "tau_1", "tau_2", "tau_3"] + joints + [j + "_dot" for j in joints], 20240607)
PY
if "$FIT" "$SC" "$tmp/mism.csv" --first-state fit --out "$tmp/mfit" >"$tmp/mfit.txt" 2>&1; then ok "wmr-fit on the mismatched log exit 0"; else bad "mismatch exit $?: $(cat "$tmp/mfit.txt")"; fi
sed 's/^/    /' "$tmp/mfit.txt"
if python3 - "$tmp/mfit/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
q = f["quality"]
w = " | ".join(q["warnings"])
top = q["candidates"][0]
print("    top candidate %s: %.1f %% of the cost, Gauss-Newton to %.6g (truth 10.5)" % (top["name"], 100 * top["cost_share"], top["gauss_newton_value"]))
ok = "does not explain the log" in w and "structured in time" in w and "refit with --param platform_mass=" in w
ok = ok and top["name"] == "platform_mass" and top["cost_share"] > 0.5 and abs(top["gauss_newton_value"] - 10.5) < 0.05 * 10.5
ok = ok and all(c["residual_rms"] > 2 * c["noise"] for c in q["channels"])
sys.exit(0 if ok else 1)
PY
then ok "mismatch flagged: residual above the noise and structured, platform_mass ranked first with its value"; else bad "mismatch not flagged"; fi
if "$FIT" "$SC" "$tmp/mism.csv" --first-state fit --param k_1=1:100 --param k_2=1:100 --param c_1=0.01:10 --param c_2=0.01:10 \
  --param platform_mass=5:20:10 --out "$tmp/mfit2" >"$tmp/mfit2.txt" 2>&1; then ok "refit with platform_mass exit 0"; else bad "refit exit $?: $(cat "$tmp/mfit2.txt")"; fi
sed 's/^/    /' "$tmp/mfit2.txt"
if python3 - "$tmp/mfit2/fit.json" <<'PY'
import json, sys
sys.path.insert(0, "tests")
from fit_truth import near
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9, "platform_mass": 10.5}
ok = f["quality"]["warnings"] == []
# k and the mass within 1 %; the dampers' standard errors are ~3 % at this noise: within 2 %
ok = near(f, want, lambda n: 0.02 if n.startswith("c_") else 0.01) and ok
sys.exit(0 if ok else 1)
PY
then ok "refit: k and the mass within 1 %, c within 2 %, all within 3 standard errors, no warnings"; else bad "refit with platform_mass"; fi

echo "fit: a partial log (encoders and an IMU, noisy), --first-state fit"
if "$FIT" "$SC" "$tmp/partial.csv" --first-state fit --out "$tmp/pfit6" >"$tmp/pfit6.txt" 2>&1; then ok "wmr-fit on the partial log exit 0"; else bad "partial exit $?: $(cat "$tmp/pfit6.txt")"; fi
sed 's/^/    /' "$tmp/pfit6.txt"
if python3 - "$tmp/pfit6/fit.json" <<'PY'
import json, sys
sys.path.insert(0, "tests")
from fit_truth import near
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
nuis = sorted(n for n, p in got.items() if p["kind"] == "initial_state")
ok = nuis == ["init.delta_1", "init.delta_2", "init.phi_3", "init.phi_3_dot", "init.theta_1_dot", "init.theta_2_dot"]
ok = ok and f["first_state"]["not_logged"] == 54 - 16 and f["quality"]["warnings"] == []
ok = near(f, want, lambda n: 0.02) and ok
sys.exit(0 if ok else 1)
PY
then ok "partial log: the first state placed from encoders and attitude, k and c within 2 % and 3 standard errors, no warnings"; else bad "partial log fit"; fi
expect2 "partial log without --first-state" "partial.csv:1: a partial log (no column 'u_1' and others)" "$SC" "$tmp/partial.csv"
if "$FIT" "$SC" "$tmp/noisy.csv" --threads 1 --maxeval 30 --out "$tmp/th1" >/dev/null 2>&1 && "$FIT" "$SC" "$tmp/noisy.csv" --threads 2 --maxeval 30 --out "$tmp/th2" >/dev/null 2>&1 &&
  cmp -s "$tmp/th1/fit.json" "$tmp/th2/fit.json" && cmp -s "$tmp/th1/fit_channels.csv" "$tmp/th2/fit_channels.csv"; then
  ok "--threads 1 and 2: the same fit bit for bit"; else bad "--threads changes the fit"; fi
if "$FIT" "$SC" "$tmp/noisy.csv" --starts 3 --threads 1 --maxeval 30 --out "$tmp/st1" >"$tmp/st1.txt" 2>&1 &&
  "$FIT" "$SC" "$tmp/noisy.csv" --starts 3 --threads 2 --maxeval 30 --out "$tmp/st2" >/dev/null 2>&1 && cmp -s "$tmp/st1/fit.json" "$tmp/st2/fit.json" &&
  python3 - "$tmp/st1/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
st = f["starts"]
ok = len(st) == 3 and [p["initial"] for p in f["parameters"]] == st[0]["initial"]  # start 0 is the guess
ok = ok and st[1]["initial"] != st[0]["initial"] and st[2]["initial"] != st[1]["initial"]
fitted = [p["fitted"] for p in f["parameters"]]
done = [s for s in st if not s["plant_failed"]]
best = min(done, key=lambda s: s["cost"])  # the one reported: the lowest over the whole log
ok = ok and best["fitted"] == fitted and f["simulations"] >= sum(s["evaluations"] for s in st)
sys.exit(0 if ok else 1)
PY
then ok "--starts 3 on 1 and 2 threads: the same fit bit for bit, start 0 the guess, the lowest reported"; else bad "--starts: $(tail -c 300 "$tmp/st1.txt")"; fi

echo "fit: a log that does not excite the couplings (robot at rest on level ground, zero torques)"
# On the hills the unpowered robot rolls into a valley and keeps rocking (rolling is undamped), so
# it never settles; on a level plane it settles (here: stays) at delta = 0 for any k, c. 8 s from
# the placement, then the final 27 coordinates and rates as a full [initial], 2 s logged.
sed -e 's/^kind = "dem"/kind = "plane"/' -e '/^file = /d' -e '/^table_/d' -e 's/^\[inputs.tau_\([12]\)\]/[inputs.tau_\1]\nconstant = 0.0/' \
  -e 's/^duration = .*/duration = 8.0/' "$tmp/sc.toml" >"$tmp/settle.toml"
"$SIM" "$tmp/settle.toml" --out "$tmp/settle" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9 ||
  bad "wmr-sim settle run"
python3 - "$tmp/settle/summary.json" "$tmp/settle.toml" "$tmp/rest.toml" <<'PY'
import json, sys
fs = json.load(open(sys.argv[1]))["final_state"]
src = open(sys.argv[2]).read()
head, rest = src.split("[initial]")
rest = rest[rest.index("[inputs.tau_1]"):]
init = "".join("%s = %.17g\n" % (k, v) for k, v in fs.items())
open(sys.argv[3], "w").write(head + "[initial]\n" + init + "\n" + rest.replace("duration = 8.0", "duration = 2.0"))
PY
"$SIM" "$tmp/rest.toml" --out "$tmp/rest" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9 ||
  bad "wmr-sim rest log"
# --maxeval 40: the cost is flat at round-off, so more evaluations only wander
"$FIT" "$tmp/rest.toml" "$tmp/rest/trajectory.csv" --out "$tmp/pfit" --maxeval 40 >"$tmp/pfit.txt" 2>&1 || bad "wmr-fit rest exit $?: $(cat "$tmp/pfit.txt")"
sed 's/^/    /' "$tmp/pfit.txt"
if python3 - "$tmp/pfit/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
got = {p["name"]: p for p in f["parameters"]}
for n, p in got.items():
    print("    %s identified %s, std_error %s, sensitivity %.3g" % (n, p["identified"], p["std_error"], p["sensitivity"]))
ok = f["poorly_identified"] and all(not got[n]["identified"] and got[n]["std_error"] is None for n in ("c_1", "c_2"))
sys.exit(0 if ok else 1)
PY
then ok "rest: c_1, c_2 (at least) reported poorly identified, no standard error"; else bad "rest: dampers reported as identified"; fi

fi # QUICK

echo "fit: determinism (short runs)"
"$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/d1" --maxeval 8 >/dev/null 2>&1
"$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/d2" --maxeval 8 >/dev/null 2>&1
if [ -s "$tmp/d1/fit.json" ] && cmp -s "$tmp/d1/fit.json" "$tmp/d2/fit.json"; then ok "bobyqa: bit-identical fit.json"; else bad "bobyqa reruns differ"; fi
"$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/i1" --algo isres+bobyqa --maxeval 6 --seed 7 >/dev/null 2>&1
"$FIT" "$SC" "$tmp/log/trajectory.csv" --out "$tmp/i2" --algo isres+bobyqa --maxeval 6 --seed 7 >/dev/null 2>&1
if [ -s "$tmp/i1/fit.json" ] && cmp -s "$tmp/i1/fit.json" "$tmp/i2/fit.json"; then ok "isres+bobyqa with a seed: bit-identical fit.json"; else bad "isres+bobyqa reruns differ"; fi

RIGDUR=4
[ "$QUICK" = 1 ] && RIGDUR=1
echo "fit: an LCM log of the rig (lockstep, $RIGDUR s, k_1 = 11, k_2 = 21, c_1 = 0.3, c_2 = 0.9; recorded in a network namespace)"
# tests/fit_rig_log.sh runs wmr-rig (with --lcm-log) + wmr-demo-controller (weave path) under
# unshare -n; the fits run out here. The fit's scenario is the one the rig ran, without its --set.
RIGSC=rig/scenarios/rig_hills.toml
R="$tmp/rig"
if bash tests/fit_rig_log.sh "$BUILD" "$R" $RIGDUR >"$tmp/riglog.txt" 2>&1 && [ -s "$R/lockstep/run.lcmlog" ]; then
  ok "rig log recorded ($(stat -c %s "$R/lockstep/run.lcmlog") bytes, $(($(wc -l <"$R/lockstep/trajectory.csv") - 1)) trajectory rows)"
else bad "recording the rig log: $(cat "$tmp/riglog.txt")"; fi
if [ "$QUICK" = 1 ]; then
  if "$FIT" "$RIGSC" --lcm-log "$R/lockstep/run.lcmlog" --out "$tmp/lfit" --maxeval 6 >"$tmp/lfit.txt" 2>&1 && [ -s "$tmp/lfit/fit.json" ]; then
    ok "wmr-fit --lcm-log (6 evaluations) exit 0"
  else bad "wmr-fit --lcm-log exit $?: $(cat "$tmp/lfit.txt")"; fi
else
if "$FIT" "$RIGSC" --lcm-log "$R/lockstep/run.lcmlog" --out "$tmp/lfit" --xtol 1e-7 >"$tmp/lfit.txt" 2>&1; then ok "wmr-fit --lcm-log exit 0"; else bad "wmr-fit --lcm-log exit $?: $(cat "$tmp/lfit.txt")"; fi
sed 's/^/    /' "$tmp/lfit.txt"
if python3 - "$tmp/lfit/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
got = {p["name"]: p for p in f["parameters"]}
ok = set(got) == set(want) and f["input"]["format"] == "lcm" and f["input"]["channel"] == "WMR_STATE" and f["input"]["first_step"] == 0
for n, v in want.items():
    rel = abs(got[n]["fitted"] - v) / v
    ok = ok and rel <= 1e-6 and got[n]["identified"] and got[n]["at_bound"] == "none"
    print("    %s fitted %.15g (relative error %.2e)" % (n, got[n]["fitted"], rel))
sys.exit(0 if ok else 1)
PY
then ok "LCM log: every parameter within 1e-6 relative, identified"; else bad "LCM log: fitted values"; fi
if python3 - "$tmp/lfit/fit.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
st = f["schedule"]["stages"]
fit = [s for s in st if s["role"] == "fit"]
full = f["rows"] - 1  # plant steps of a replay of the whole log (dt = 1 ms, a row per step)
# every replay is accounted for: the stages' (probes included), the cost at the guess, the
# recomputed cost at the optimum, the standard errors' Jacobian and the candidates (Fit quality),
# each of the whole log
after = f["jacobian_evaluations"] + f["candidate_evaluations"]
steps = sum(s["plant_steps"] for s in st) + (2 + after) * full
evals = 1 + sum(s["evaluations"] for s in st)
print("    schedule: %s; %d simulations, %d plant steps" % (", ".join("%s %g s %d evaluations" % (s["role"], s["window_s"], s["evaluations"]) for s in st), f["simulations"], f["plant_steps"]))
ok = fit and fit[-1]["rows"] == f["rows"] and all(a["window_s"] < b["window_s"] for a, b in zip(st, st[1:]))
ok = ok and steps == f["plant_steps"] and evals == f["evaluations"] and f["simulations"] == evals + after + 1
ok = ok and f["candidate_evaluations"] == 27 - len(f["parameters"]) and f["quality"]["candidates_failed"] == 0
ok = ok and f["simulated_seconds"] == f["plant_steps"] * 0.001 and f["schedule"]["precondition"] == "gn"
sys.exit(0 if ok else 1)
PY
then ok "fit.json schedule: growing windows ending at the whole log; evaluations and plant steps add up"; else bad "fit.json schedule"; fi
"$FIT" "$RIGSC" "$R/lockstep/trajectory.csv" --out "$tmp/cfit" --xtol 1e-7 >"$tmp/cfit.txt" 2>&1 || bad "wmr-fit on the rig's trajectory.csv exit $?: $(cat "$tmp/cfit.txt")"
# fit.json differs in its "input" line only; the replay and the outputs are the same bit for bit
if [ -s "$tmp/lfit/fit.json" ] && [ -s "$tmp/cfit/fit.json" ] &&
   cmp -s <(grep -v '^  "input": ' "$tmp/lfit/fit.json") <(grep -v '^  "input": ' "$tmp/cfit/fit.json") &&
   cmp -s "$tmp/lfit/fit_channels.csv" "$tmp/cfit/fit_channels.csv" && cmp -s "$tmp/lfit/scenario_fitted.toml" "$tmp/cfit/scenario_fitted.toml"; then
  ok "LCM log and the rig's trajectory.csv: the same fit bit for bit (fit.json but its input line, fit_channels.csv, scenario_fitted.toml)"
else bad "LCM log vs trajectory.csv: $(diff <(grep -v '^  "input": ' "$tmp/lfit/fit.json") <(grep -v '^  "input": ' "$tmp/cfit/fit.json") | head -5)"; fi
fi # QUICK

echo "fit: a log recorded before wmr.state_t version 2 (tests/fixtures/rig_state_v1.lcmlog, docs/rig.md)"
# The fixture is the first 120 steps' states of a lockstep run of tests/fit_rig_log.sh, recorded by
# the rig before energy was added to the type. The same run recorded now (version 2) gives the
# same states, and the two logs the same fit.
V1=tests/fixtures/rig_state_v1.lcmlog
if bash tests/fit_rig_log.sh "$BUILD" "$tmp/v2rig" 0.3 >"$tmp/v2rig.txt" 2>&1 &&
   PYTHONPATH="$BUILD/lcmgen/python${PYTHONPATH:+:$PYTHONPATH}" python3 - "$V1" "$tmp/v2rig/lockstep/run.lcmlog" "$tmp/v2.lcmlog" <<'PY'
import math, sys
import lcm
from wmr import state_t, state_v1_t
def states(path, T):
    out = {}
    for e in lcm.EventLog(path, "r"):
        if e.channel == "WMR_STATE":
            s = T.decode(e.data)  # a decoder of the other version refuses the fingerprint
            out.setdefault(s.step, (s, e))
    return out
v1, v2 = states(sys.argv[1], state_v1_t), states(sys.argv[2], state_t)
worst = 0.0
for k, (a, _) in v1.items():
    b = v2[k][0]
    for x, y in zip([a.t] + list(a.q) + list(a.qd) + list(a.tau), [b.t] + list(b.q) + list(b.qd) + list(b.tau)):
        worst = max(worst, abs(x - y) / max(1.0, abs(x)))
    assert math.isfinite(b.energy)  # carried since version 2
print("    %d steps in the version-1 log; largest difference from version 2: %.3g" % (len(v1), worst))
# the version-2 log cut to the fixture's steps, for the fit
out = lcm.EventLog(sys.argv[3], "w", overwrite=True)
for e in lcm.EventLog(sys.argv[2], "r"):
    if e.channel == "WMR_STATE" and state_t.decode(e.data).step in v1:
        out.write_event(e.timestamp, e.channel, e.data)
out.close()
sys.exit(0 if sorted(v1) == list(range(120)) and worst <= 1e-9 else 1)
PY
then ok "version-1 log: the same 120 states as the run recorded now (to 1e-9)"; else bad "version-1 log vs version 2: $(tail -3 "$tmp/v2rig.txt")"; fi
"$FIT" "$RIGSC" --lcm-log "$V1" --out "$tmp/v1fit" --maxeval 6 >"$tmp/v1fit.txt" 2>&1 || bad "wmr-fit on the version-1 log exit $?: $(cat "$tmp/v1fit.txt")"
"$FIT" "$RIGSC" --lcm-log "$tmp/v2.lcmlog" --out "$tmp/v2fit" --maxeval 6 >"$tmp/v2fit.txt" 2>&1 || bad "wmr-fit on the version-2 log exit $?: $(cat "$tmp/v2fit.txt")"
if python3 - "$tmp/v1fit/fit.json" "$tmp/v2fit/fit.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
pa, pb = ({p["name"]: p["fitted"] for p in f["parameters"]} for f in (a, b))
print("    version 1: %s; version 2: %s" % (pa, pb))
ok = a["rows"] == b["rows"] == 120 and a["input"]["format"] == "lcm" and set(pa) == set(pb)
sys.exit(0 if ok and all(abs(pa[n] - pb[n]) <= 1e-6 * abs(pb[n]) for n in pa) else 1)
PY
then ok "wmr-fit reads the version-1 log: 120 rows, the fit of the version-2 log (1e-6 relative)"; else bad "wmr-fit on the version-1 log"; fi

echo "fit: bad LCM logs exit 2 with a one-line message"
LL="$R/lockstep/run.lcmlog"
# logs made from the good one with the lcm package and the generated types: one cut in the middle
# of an event, one without the state channel, one with a state missing, one with a failed plant
# status in the middle, one with a broken event marker
PYTHONPATH="$BUILD/lcmgen/python${PYTHONPATH:+:$PYTHONPATH}" python3 - "$LL" "$tmp" <<'PY' >"$tmp/mkbad.txt" 2>&1 || bad "making the bad LCM logs: $(cat "$tmp/mkbad.txt")"
import struct, sys
import lcm
from wmr import state_t
src, d = sys.argv[1], sys.argv[2]
raw = open(src, "rb").read()
# event boundaries: magic (4), event number (8), timestamp (8), channel and data lengths (4 + 4)
starts, pos = [], 0
while pos < len(raw):
    magic, _, _, cl, dl = struct.unpack(">IqqII", raw[pos:pos + 28])
    assert magic == 0xEDA1DA01
    starts.append(pos)
    pos += 28 + cl + dl
k = len(starts) // 2
mid = starts[k]
open(d + "/trunc.lcmlog", "wb").write(raw[:mid + (starts[k + 1] - mid) // 2])  # event k cut in half
open(d + "/marker.lcmlog", "wb").write(raw[:mid] + b"\0" + raw[mid + 1:])  # its marker broken
print("cut", k, mid)
events = list(lcm.EventLog(src, "r"))
def write(name, evs):
    log = lcm.EventLog(d + "/" + name, "w", overwrite=True)
    for e in evs:
        log.write_event(e.timestamp, e.channel, e.data)
    log.close()
write("nostate.lcmlog", [e for e in events if e.channel != "WMR_STATE"])
states = [i for i, e in enumerate(events) if e.channel == "WMR_STATE"]
gap = [e for i, e in enumerate(events) if i != states[len(states) // 2]]
write("gap.lcmlog", gap)
fail = []
for i, e in enumerate(events):
    if i == states[len(states) // 2]:
        m = state_t.decode(e.data)
        m.status, m.status_name = 5, "off_terrain"
        e = type("E", (), {"timestamp": e.timestamp, "channel": e.channel, "data": m.encode()})
    fail.append(e)
write("failed.lcmlog", fail)
# non-finite values (the CSV reader rejects them; the LCM reader once replayed them): a NaN torque
# in the middle, a NaN delta_1 in the first state, an infinite rate at step 100
def patched(name, which, edit):
    out = []
    for i, e in enumerate(events):
        if e.channel == "WMR_STATE":
            m = state_t.decode(e.data)
            if which(m):
                edit(m)
                e = type("E", (), {"timestamp": e.timestamp, "channel": e.channel, "data": m.encode()})
        out.append(e)
    write(name, out)
mid = state_t.decode(events[states[len(states) // 2]].data).step
def put(m, field, i, v):
    a = list(getattr(m, field))
    a[i] = v
    setattr(m, field, a)
def set_tau(m): put(m, "tau", 0, float("nan"))
def set_delta(m): put(m, "q", 18, float("nan"))
def set_qd(m): put(m, "qd", 5, float("inf"))
patched("nantau.lcmlog", lambda m: m.step == mid, set_tau)
patched("nandelta.lcmlog", lambda m: m.step == 0, set_delta)
patched("infqd.lcmlog", lambda m: m.step == 100, set_qd)
print("mid", mid)
PY
read -r _ cutev cutpos <"$tmp/mkbad.txt"
midstep=$(sed -n 's/^mid //p' "$tmp/mkbad.txt")
echo "    bad logs made from the good one (the truncated one ends inside event $cutev, which starts at byte $cutpos)"
: >"$tmp/empty.lcmlog"
expect2 "LCM: missing log" "cannot open '$tmp/none.lcmlog'" "$RIGSC" --lcm-log "$tmp/none.lcmlog"
expect2 "LCM: empty log" "empty.lcmlog: empty file (no LCM events)" "$RIGSC" --lcm-log "$tmp/empty.lcmlog"
expect2 "LCM: log cut in the middle of an event" "trunc.lcmlog: truncated LCM log: event $cutev at byte $cutpos is cut short" "$RIGSC" --lcm-log "$tmp/trunc.lcmlog"
expect2 "LCM: broken event marker" "marker.lcmlog: corrupt LCM log: no event marker at byte $cutpos" "$RIGSC" --lcm-log "$tmp/marker.lcmlog"
expect2 "LCM: no state channel" "nostate.lcmlog: no state messages on channel 'WMR_STATE'" "$RIGSC" --lcm-log "$tmp/nostate.lcmlog"
expect2 "LCM: wrong --prefix" "no state messages on channel 'FOO_STATE'" "$RIGSC" --lcm-log "$LL" --prefix FOO_
expect2 "LCM: a missing state (gap)" "states missing" "$RIGSC" --lcm-log "$tmp/gap.lcmlog"
expect2 "LCM: plant failed in the middle" "has plant status 5 'off_terrain'" "$RIGSC" --lcm-log "$tmp/failed.lcmlog"
expect2 "LCM: NaN torque in the middle" "the state of step $midstep: field tau[0] (tau_1) is not finite (nan)" "$RIGSC" --lcm-log "$tmp/nantau.lcmlog"
expect2 "LCM: NaN delta_1 in the first state" "the state of step 0: field q[18] (delta_1) is not finite (nan)" "$RIGSC" --lcm-log "$tmp/nandelta.lcmlog"
expect2 "LCM: infinite rate at step 100" "the state of step 100: field qd[5] (u_2_dot) is not finite (inf)" "$RIGSC" --lcm-log "$tmp/infqd.lcmlog"
expect2 "LCM: decimated states (real time, --state-rate 100)" "record in lockstep" "$RIGSC" --lcm-log "$R/realtime/run.lcmlog"
expect2 "LCM: rig at another rate than the scenario's dt" "the scenario's solver.dt is 0.002 s" "$RIGSC" --lcm-log "$LL" --set solver.dt=0.002
expect2 "LCM: a CSV given as --lcm-log" "not an LCM log (no event marker at byte 0)" "$RIGSC" --lcm-log "$R/lockstep/trajectory.csv"
expect2 "LCM: an LCM log given as the CSV" "an LCM log, not a trajectory CSV: give it as --lcm-log" "$RIGSC" "$LL"

echo "fit: bad input exits 2 with a one-line message"
L="$tmp/log/trajectory.csv"
: >"$tmp/empty.csv"
head -1 "$L" >"$tmp/hdr.csv"
head -c $(($(stat -c %s "$L") - 7)) "$L" >"$tmp/trunc.csv"
head -20 "$L" >"$tmp/short.csv"; head -21 "$L" | tail -1 | cut -d, -f1-30 >>"$tmp/short.csv"
head -10 "$L" >"$tmp/nan.csv"; head -11 "$L" | tail -1 | sed 's/^\([^,]*\),[^,]*,/\1,nan,/' >>"$tmp/nan.csv"
python3 - "$L" "$tmp/notau.csv" <<'PY'
import sys
rows = [l.rstrip("\n").split(",") for l in open(sys.argv[1])]
k = rows[0].index("tau_2")
open(sys.argv[2], "w").write("".join(",".join(r[:k] + r[k + 1:]) + "\n" for r in rows))
PY
sed -e '1s/$/,t/' -e '2,$s/$/,99/' "$L" >"$tmp/dupt.csv"
expect2 "duplicate column" "dupt.csv:1: duplicate column 't' (columns 1 and $(($(head -1 "$L" | tr ',' '\n' | wc -l) + 1)))" "$SC" "$tmp/dupt.csv"
head -5 "$L" >"$tmp/nul.csv"; head -6 "$L" | tail -1 | sed 's/,/,9\x00/5' >>"$tmp/nul.csv"; tail -n +7 "$L" >>"$tmp/nul.csv"
expect2 "NUL byte in a row" "nul.csv:6: NUL byte in line" "$SC" "$tmp/nul.csv"
expect2 "missing CSV" "cannot open '$tmp/none.csv'" "$SC" "$tmp/none.csv"
expect2 "empty CSV" "empty.csv: empty file" "$SC" "$tmp/empty.csv"
expect2 "header only" "hdr.csv: no data rows" "$SC" "$tmp/hdr.csv"
expect2 "truncated CSV (no end of line)" "trunc.csv:$(wc -l <"$L"): truncated row" "$SC" "$tmp/trunc.csv"
expect2 "short row" "short.csv:21: 30 fields" "$SC" "$tmp/short.csv"
expect2 "non-finite value" "nan.csv:11: column 'u_1': not a finite number" "$SC" "$tmp/nan.csv"
expect2 "missing tau column" "notau.csv:1: no column 'tau_2'" "$SC" "$tmp/notau.csv"
expect2 "unknown channel" "--channel 'zeta': 'zeta' is not a coordinate" "$SC" "$L" --channel zeta
expect2 "unknown parameter" "unknown parameter 'k_9'" "$SC" "$L" --param k_9=1:2
expect2 "lower > upper" "lower bound 5 > upper bound 2" "$SC" "$L" --param k_1=5:2
expect2 "initial outside bounds" "initial value 50 outside [1, 20]" "$SC" "$L" --param k_1=1:20:50
expect2 "non-finite bound" "must be finite numbers" "$SC" "$L" --param k_1=1:inf
expect2 "bad scenario key" "unknown key 'solver.dtt'" "$SC" "$L" --set solver.dtt=1
expect2 "rows not whole steps of dt" "is not a whole number of steps" "$SC" "$L" --set solver.dt=0.003
expect2 "negative --window0" "--window0 '-1': expected a finite number >= 0" "$SC" "$L" --window0 -1
expect2 "unknown --precondition" "--precondition 'lm': expected gn, whiten or none" "$SC" "$L" --precondition lm
expect2 "--prefix without --lcm-log" "--prefix applies to --lcm-log only" "$SC" "$L" --prefix WMR_

echo "fit: $pass passed, $fail failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
