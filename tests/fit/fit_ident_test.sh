# Part of tests/fit_test.sh, sourced by it (its variables, ok, bad and expect2): the
# long fits of identifiability (skipped with FIT_QUICK=1): a model mismatch, a partial log
# (encoders and an IMU), a log that does not excite the couplings.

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
