# Part of tests/fit_test.sh, sourced by it (its variables, ok, bad and expect2): the
# long fits of the synthetic log (skipped with FIT_QUICK=1): convergence to 1e-6, the fitted
# scenario, fit_channels.csv and plot_fit.py, 1 mrad noise, a noisy first row projected or fitted.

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
