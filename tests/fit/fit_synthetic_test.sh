# Part of tests/fit_test.sh, sourced by it (its variables, ok, bad and expect2): the
# synthetic log and its scenario, the short fit of a [robot] table without the fitted parameters,
# the first-order hold, a first row off the constraints (the short runs, in FIT_QUICK=1 too).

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
