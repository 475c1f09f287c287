# Part of tests/fit_test.sh, sourced by it (its variables, ok, bad and expect2):
# determinism of short runs, then LCM logs of the rig: a lockstep recording fitted (and against
# its trajectory.csv), a log recorded before wmr.state_t version 2.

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
# For the fit: the fixture's own states carried into version 2 (every field copied, energy the run
# recorded now's), so that both logs hold the same doubles and the fits are to agree bit for bit;
# the run recorded now differs from the fixture in the last bits when the plant's rounding does,
# and a fit stopped after a few evaluations follows such differences.
out = lcm.EventLog(sys.argv[3], "w", overwrite=True)
for e in lcm.EventLog(sys.argv[1], "r"):
    if e.channel == "WMR_STATE":
        a = state_v1_t.decode(e.data)
        b = state_t()
        for f in state_v1_t.__slots__:
            setattr(b, f, getattr(a, f))
        b.energy = v2[a.step][0].energy
        out.write_event(e.timestamp, e.channel, b.encode())
    else:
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
sys.exit(0 if ok and all(pa[n] == pb[n] for n in pa) else 1)
PY
then ok "wmr-fit reads the version-1 log: 120 rows, the fit of the same states in version 2, bit for bit"; else bad "wmr-fit on the version-1 log"; fi
