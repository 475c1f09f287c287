#!/usr/bin/env bash
# Benchmark of wmr-fit (a figure, not pass/fail): fits k_1, k_2, c_1, c_2 (default bounds and
# guess, --xtol 1e-7) to 20 s of synthetic data (wmr-sim with k_1 = 11, k_2 = 21, c_1 = 0.3,
# c_2 = 0.9 on the shipped hills, dt = 1 ms, a row every 10 steps, torques switching sign every
# 0.5 s between rows) and prints wmr-fit's table and schedule, the wall time, the number of plant
# simulations (every replay: probes, whitening Jacobians, Gauss-Newton steps, BOBYQA, the standard
# errors' Jacobian) and the simulated seconds they add up to, and whether the fit converged: every
# parameter within 1e-6 relative of the truth (the per-parameter errors are printed).
# Measured (2 cores, shared): before the continuation (BOBYQA in the parameters on the whole log)
# 704 s, 410 simulations, not converged (k_1 15.3 for 11); with it: see docs/benchmarks.md.
# Usage: bash tools/bench_fit.sh [BUILD]
set -eu
BUILD=${1:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "bench-fit: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; build flags: ${WMR_FLAGS:-unknown}"
# torque switch times between the steps at 0.5 k - 1 ms and 0.5 k s (the row 0.5 k - 10 ms holds until the row 0.5 k)
T=$(python3 -c 'print("[0, " + ", ".join("%.4f, %.4f" % (0.5 * k - 0.0007, 0.5 * k - 0.0003) for k in range(1, 41)) + "]")')
V1=$(python3 -c 'print("[0.6, " + ", ".join("%g, %g" % ((0.6, -0.6)[(k - 1) % 2], (-0.6, 0.6)[(k - 1) % 2]) for k in range(1, 41)) + "]")')
V2=$(python3 -c 'print("[-0.4, " + ", ".join("%g, %g" % ((-0.4, 0.8)[(k - 1) % 2], (0.8, -0.4)[(k - 1) % 2]) for k in range(1, 41)) + "]")')
# inputs.hold = "zero": the torques are held over each step, as wmr-fit's replay holds each row's
# (wmr-sim's default, "linear", would ramp them across the switches: another run than the replay's)
cat >"$tmp/sc.toml" <<TOML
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
table_v = $V1
[inputs.tau_2]
table_t = $T
table_v = $V2
[solver]
dt = 0.001
duration = 20.0
[output]
every = 10
TOML
"$BUILD/wmr-sim" "$tmp/sc.toml" --out "$tmp/log" --quiet --set robot.k_1=11 --set robot.k_2=21 --set robot.c_1=0.3 --set robot.c_2=0.9
# the same fit on 1 and on 2 threads (the Jacobians' columns and the candidates in parallel): the
# same bits, the wall times compared in one run (the machine's load applies to both)
t0=$(date +%s.%N)
"$BUILD/wmr-fit" "$tmp/sc.toml" "$tmp/log/trajectory.csv" --out "$tmp/fit1" --xtol 1e-7 --threads 1 >"$tmp/fit1.txt"
tm=$(date +%s.%N)
"$BUILD/wmr-fit" "$tmp/sc.toml" "$tmp/log/trajectory.csv" --out "$tmp/fit" --xtol 1e-7 --threads 2 >"$tmp/fit.txt"
t1=$(date +%s.%N)
sed 's/^/  /' "$tmp/fit.txt"
same=$(cmp -s "$tmp/fit1/fit.json" "$tmp/fit/fit.json" && echo "the same fit.json" || echo "DIFFERENT fit.json")
python3 -c "import sys; a, m, b = map(float, sys.argv[1:4]); print('bench-fit: threads 1: wall %.1f s; threads 2: wall %.1f s (%.2f x); %s' % (m - a, b - m, (m - a) / (b - m), sys.argv[4]))" "$t0" "$tm" "$t1" "$same"
t0=$tm
python3 - "$tmp/fit/fit.json" "$t0" "$t1" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))
wall = float(sys.argv[3]) - float(sys.argv[2])
n = f["simulations"]
want = {"k_1": 11.0, "k_2": 21.0, "c_1": 0.3, "c_2": 0.9}
err = {p["name"]: abs(p["fitted"] - want[p["name"]]) / want[p["name"]] for p in f["parameters"]}
conv = all(e <= 1e-6 for e in err.values())
stages = [s for s in f["schedule"]["stages"] if s["role"] == "fit"]
print("bench-fit: 4 parameters, %d rows (20 s, dt 1 ms, every 10 steps = 20000 steps per full replay)" % f["rows"])
print("bench-fit: wall %.1f s (2 threads), %d plant simulations (%d fit + %d standard errors + %d candidates + 1), %.0f simulated s (%.1f x the log), %.2f us per step"
      % (wall, n, f["evaluations"], f["jacobian_evaluations"], f["candidate_evaluations"], f["simulated_seconds"], f["simulated_seconds"] / 20.0,
         1e6 * wall / (f["plant_steps"])))
print("bench-fit: schedule %s" % ", ".join("%g s: %d evaluations" % (s["window_s"], s["evaluations"]) for s in stages))
print("bench-fit: %s (every parameter within 1e-6 relative): %s; %s" % ("converged" if conv else "NOT converged",
      ", ".join("%s %.2e" % (k, v) for k, v in err.items()), f["nlopt_result"]))
PY
