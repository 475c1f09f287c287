#!/usr/bin/env bash
# Integration tests of the offline runner: the paper's section 2 scenario meets its figures, and
# bad input gives a one-line error naming the file/line/key, exit status 2, and writes nothing.
set -u
BUILD=${1:-build}
SIM="$BUILD/wmr-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }

# against_fixture NAME: the first 2 s of rig/scenarios/NAME.toml against tests/fixtures/NAME_2s.csv,
# written by the plant before the speed work of issue 10 (fully symbolic kernels, the Schur
# complement): the same equations, so only rounding may differ; every t, q and qd within 1e-9.
# The fixtures were run on the hills as then shipped, heights rounded to 6 decimals: that grid is
# kept as tests/fixtures/hills_6dp.asc for this comparison (rig/terrains/hills.asc is now written
# at full precision, docs/scenario.md "DEM files").
against_fixture() { # scenario, then extra wmr-sim arguments
  local sc=$1
  shift
  if "$SIM" "rig/scenarios/$sc.toml" --out "$tmp/fx_$sc" --set solver.duration=2 --set terrain.file=tests/fixtures/hills_6dp.asc --quiet "$@" &&
    python3 - "$tmp/fx_$sc/trajectory.csv" "tests/fixtures/${sc}_2s.csv" <<'PY'
import csv, sys
new = list(csv.DictReader(open(sys.argv[1])))
old = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
if len(new) != len(old):
    sys.exit("    FAIL %d rows, fixture %d" % (len(new), len(old)))
worst, where = 0.0, ""
for a, b in zip(new, old):
    for k in b:
        e = abs(float(a[k]) - float(b[k]))
        if e > worst:
            worst, where = e, "%s at t = %s" % (k, b["t"])
print("    largest difference %.3g (%s) over %d rows x %d columns" % (worst, where, len(old), len(old[0])))
sys.exit(0 if worst <= 1e-9 else 1)
PY
  then ok "$sc 2 s within 1e-9 of the fixture"; else bad "$sc 2 s against the fixture"; fi
}

echo "integration: paper section 2 (rig/scenarios/paper_wheel.toml, 10 s at dt = 1 ms)"
if "$SIM" rig/scenarios/paper_wheel.toml --out "$tmp/pw" --quiet; then ok "paper_wheel runs to the end"; else bad "paper_wheel exit status $?"; fi
if python3 - "$tmp/pw" <<'PY'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
e0, e1 = s["energy_start"], s["energy_end"]
checks = [
    ("status ok", s["status"] == "ok"),
    ("10000 steps", s["steps"] == 10000),
    ("max_slip_speed %.3g <= 1e-10 m/s" % s["max_slip_speed"], s["max_slip_speed"] <= 1e-10),
    ("relative energy drift %.3g <= 1e-8" % (abs(e1 - e0) / e0), abs(e1 - e0) / e0 <= 1e-8),
    ("energy balance error %.3g <= 1e-8 E0" % s["max_energy_balance_error"], s["max_energy_balance_error"] <= 1e-8 * e0),
]
rows = list(csv.DictReader(open(d + "/trajectory.csv")))
checks.append(("trajectory has 1001 rows (every 10th step)", len(rows) == 1001))
for c in ("t", "u_w", "psi", "u_w_dot", "psi_dot", "xw", "zc", "slip_x", "ke", "pe", "energy"):
    checks.append(("column %s" % c, c in rows[0]))
checks.append(("last row is t = 10", abs(float(rows[-1]["t"]) - 10.0) < 1e-12))
# the wheel really rolls over the hills: it travels and its height changes
xs, ys, zs = ([float(r[c]) for r in rows] for c in ("xc", "yc", "zc"))
dist = sum(((xs[i + 1] - xs[i]) ** 2 + (ys[i + 1] - ys[i]) ** 2) ** 0.5 for i in range(len(rows) - 1))
checks.append(("contact path %.2f m > 3 m" % dist, dist > 3.0))
checks.append(("contact height varies by %.3f m > 0.02 m" % (max(zs) - min(zs)), max(zs) - min(zs) > 0.02))
bad = [n for n, c in checks if not c]
for n, c in checks:
    print("    %s %s" % ("ok  " if c else "FAIL", n))
sys.exit(1 if bad else 0)
PY
then ok "paper_wheel figures"; else bad "paper_wheel figures"; fi

echo "integration: the wheel's first 2 s agree with the fixture of the pre-speed-work plant to 1e-9"
against_fixture paper_wheel

echo "integration: the paper's figures 3-6 are drawn from the run"
if python3 tools/plot_wheel.py "$tmp/pw" --terrain rig/terrains/hills.asc >/dev/null &&
  for f in fig3_params fig4_loci fig5_slip fig6_energy; do
    [ "$(head -c 8 "$tmp/pw/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] && [ "$(stat -c %s "$tmp/pw/$f.png")" -gt 20000 ] || exit 1
  done; then ok "plot_wheel.py writes four PNGs"; else bad "plot_wheel.py"; fi

echo "integration: paper section 5 (rig/scenarios/paper_wmr.toml, the robot, 20 s at dt = 1 ms)"
if "$SIM" rig/scenarios/paper_wmr.toml --out "$tmp/wmr" --quiet; then ok "paper_wmr runs to the end"; else bad "paper_wmr exit status $?"; fi
if python3 - "$tmp/wmr" <<'PY'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/trajectory.csv")))
big = max(max(abs(float(r["ke"])), abs(float(r["pe"]))) for r in rows)
tilt = max(max(abs(float(r["delta_1"])), abs(float(r["delta_2"]))) for r in rows)
moved = ((float(rows[-1]["x_c"]) - float(rows[0]["x_c"])) ** 2 + (float(rows[-1]["y_c"]) - float(rows[0]["y_c"])) ** 2) ** 0.5
checks = [
    ("status ok", s["status"] == "ok" and s["steps"] == 20000),
    ("max_slip_speed %.3g <= 1e-10 m/s" % s["max_slip_speed"], s["max_slip_speed"] <= 1e-10),
    ("max_holonomic_residual %.3g <= 1e-10" % s["max_holonomic_residual"], s["max_holonomic_residual"] <= 1e-10),
    ("energy balance %.3g J <= 1e-6 of the largest energy term %.1f J" % (s["max_energy_balance_error"], big),
     s["max_energy_balance_error"] <= 1e-6 * big),
    ("the torques did work (%.3g J)" % s["work"], abs(s["work"]) > 1.0),
    ("tilts bounded: max |delta| %.3f < pi/4" % tilt, tilt < 0.785),
    ("the robot moved %.2f m" % moved, moved > 0.5),
]
for n, c in checks:
    print("    %s %s" % ("ok  " if c else "FAIL", n))
sys.exit(0 if all(c for _, c in checks) else 1)
PY
then ok "paper_wmr figures"; else bad "paper_wmr figures"; fi

if python3 tools/plot_wmr.py "$tmp/wmr" --terrain rig/terrains/hills.asc >/dev/null &&
  for f in fig8_tilts fig9_constraints fig10_loci fig11_slip; do
    [ "$(head -c 8 "$tmp/wmr/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] && [ "$(stat -c %s "$tmp/wmr/$f.png")" -gt 20000 ] || exit 1
  done; then ok "plot_wmr.py writes four PNGs"; else bad "plot_wmr.py"; fi

# a full state (all 27 coordinates and rates, the end of the run above) is accepted as given
python3 - "$tmp/wmr/summary.json" rig/scenarios/paper_wmr.toml "$tmp/full.toml" "$PWD" <<'PY'
import json, sys
fs = json.load(open(sys.argv[1]))["final_state"]
src = open(sys.argv[2]).read().replace("../terrains/", sys.argv[4] + "/rig/terrains/")
head, rest = src.split("[initial]")
rest = rest[rest.index("[inputs.tau_1]"):]
init = "".join("%s = %.17g\n" % (k, v) for k, v in fs.items())
open(sys.argv[3], "w").write(head + "[initial]\n" + init + "\n" + rest.replace("duration = 20.0", "duration = 1.0"))
PY
if "$SIM" "$tmp/full.toml" --out "$tmp/full" --quiet && python3 -c "
import json,sys; s=json.load(open('$tmp/full/summary.json')); sys.exit(0 if s['status']=='ok' and s['max_holonomic_residual']<=1e-10 and s['max_slip_speed']<=1e-10 else 1)"; then
  ok "robot from a full 27-coordinate state (the end of the paper run), 1 s more"
else bad "robot from a full state"; fi

echo "integration: the robot's first 2 s agree with the fixture of the pre-speed-work plant to 1e-9"
# that plant held the inputs over each step: the fixture checks the solver under the same hold
against_fixture paper_wmr --set inputs.hold=zero

echo "integration: bad input"
expect_error() {  # name, expected substring of the message, then the wmr-sim arguments
  local name=$1 want=$2
  shift 2
  local out="$tmp/err_$pass$fail"
  "$SIM" "$@" --out "$out" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  local msg
  msg=$(cat "$tmp/stderr")
  if [ "$rc" -eq 2 ] && [ "$(wc -l <"$tmp/stderr")" -eq 1 ] && grep -qF -- "$want" "$tmp/stderr" && [ ! -e "$out" ]; then
    ok "$name: $msg"
  else
    bad "$name: exit $rc, message '$msg', output dir exists: $([ -e "$out" ] && echo yes || echo no)"
  fi
}
sc=rig/scenarios/paper_wheel.toml
expect_error "missing scenario" "cannot open 'nope.toml'" nope.toml
expect_error "unknown key" "unknown key 'solver.dtt'" "$sc" --set solver.dtt=0.1
expect_error "wrong type" "key 'solver.dt': expected a number" "$sc" --set solver.dt=fast
expect_error "non-finite" "solver.dt" "$sc" --set solver.dt=nan
expect_error "out of range" "key 'solver.dt': must be" "$sc" --set solver.dt=-1
expect_error "step count beyond 1e12 (llround once overflowed to 0 steps and exit 0)" "key 'solver.duration': 1e+07 s at dt = 1e-12 s is 1e+19 steps, more than the limit of 1e+12" "$sc" --set solver.dt=1e-12 --set solver.duration=1e7
expect_error "self-intersecting torus (wheel)" "key 'wheel.tube_radius': tube_radius 0.3 >= rim_radius 0.25: the torus self-intersects" "$sc" --set wheel.tube_radius=0.3
expect_error "self-intersecting torus (robot)" "key 'robot.rim_radius': tube_radius 0.05 >= rim_radius 0.05: the torus self-intersects" rig/scenarios/paper_wmr.toml --set robot.rim_radius=0.05
expect_error "missing terrain file" "hills_missing.asc" "$sc" --set terrain.file=rig/terrains/hills_missing.asc
sed -e 's/^u_g = .*/u_g = "four"/' "$sc" >"$tmp/typo.toml"
sed -i "s#\.\./terrains/#$PWD/rig/terrains/#" "$tmp/typo.toml"
expect_error "typed value in file names its line" "typo.toml:$(grep -n '^u_g' "$tmp/typo.toml" | cut -d: -f1): key 'initial.u_g'" "$tmp/typo.toml"
sed -e '/^v_w_dot/d' -e "s#\.\./terrains/#$PWD/rig/terrains/#" "$sc" >"$tmp/rates.toml"
expect_error "too few rates" "exactly 3 of them" "$tmp/rates.toml"
sed -e '/^gamma = /d' -e "s#\.\./terrains/#$PWD/rig/terrains/#" rig/scenarios/paper_wmr.toml >"$tmp/noyaw.toml"
expect_error "robot placement without yaw" "give all 27 coordinates, or a placement" "$tmp/noyaw.toml"
expect_error "robot input: table mixed with constant" "key 'inputs.tau_1.table_t': cannot be combined" rig/scenarios/paper_wmr.toml --set 'inputs.tau_1.table_t=[0, 1]' --set 'inputs.tau_1.table_v=[1, 2]'
printf 'ncols 6\nnrows 5\nxllcenter 0\nyllcenter 0\ncellsize 1\nNODATA_value -9999\n' >"$tmp/bad.asc"
for r in 1 2 3 4; do echo "1 2 3 4 5 6" >>"$tmp/bad.asc"; done
echo "1 2 3 -9999 5 6" >>"$tmp/bad.asc"
expect_error "NODATA in DEM" "bad.asc:11" "$sc" --set terrain.file="$tmp/bad.asc"

# control characters in echoed values are escaped: the error stays one line, no ESC reaches the terminal
expect_error "control characters escaped (model)" 'got "wh\x1b[2Jeel\nx"' "$sc" --set 'model="wh\u001b[2Jeel\nx"'
expect_error "control characters escaped (DEM path)" 'no\x1b[31mpe.asc' "$sc" --set "terrain.file=$tmp/no"$'\x1b'"[31mpe.asc"
printf 'step,tau_1,tau_2,tau_3\n0,0,0,0\n' >"$tmp/cmds.csv"
expect_error "--commands with the wheel model names the mismatch" "the scenario's model is the wheel, which has no inputs to replay" "$sc" --commands "$tmp/cmds.csv"
printf 'step,tau_1,tau_2,tau_3\n0,0,0x1p-2,0\n' >"$tmp/hexcmds.csv"
expect_error "--commands: a hex float names file, line and field" "hexcmds.csv:2: field 'tau_2' is not a finite decimal number" rig/scenarios/paper_wmr.toml --commands "$tmp/hexcmds.csv"
for exe in wmr-sim wmr-rig wmr-fit; do
  args=(rig/scenarios/paper_wmr.toml)
  [ $exe = wmr-fit ] && args+=("$tmp/cmds.csv")
  "$BUILD/$exe" "${args[@]}" --out "" >/dev/null 2>"$tmp/stderr"
  rc=$?
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/stderr")" -eq 1 ] && grep -qF "$exe: option --out: empty directory name" "$tmp/stderr"; then
    ok "$exe --out '': $(cat "$tmp/stderr")"
  else bad "$exe --out '': exit $rc, '$(cat "$tmp/stderr")'"; fi
done

echo "integration: the plant stops on leaving the terrain, keeps the last valid state, exit 1"
# a flat 1 m x 1 m DEM around the start; the wheel rolls off its y = 0 edge after ~0.8 s
printf 'ncols 11\nnrows 11\nxllcenter 3.5\nyllcenter 0\ncellsize 0.1\n' >"$tmp/small.asc"
for r in $(seq 11); do echo "2 2 2 2 2 2 2 2 2 2 2" >>"$tmp/small.asc"; done
"$SIM" "$sc" --out "$tmp/off" --set terrain.file="$tmp/small.asc" --quiet 2>"$tmp/stderr"
rc=$?
if [ "$rc" -eq 1 ] && python3 - "$tmp/off" <<'PY'
import csv, json, math, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
rows = list(csv.DictReader(open(sys.argv[1] + "/trajectory.csv")))
last = rows[-1]
ok = s["status"] == "off_terrain" and all(math.isfinite(float(v)) for v in last.values())
ok = ok and abs(float(last["t"]) - s["duration"]) < 1e-9 and 500 < s["steps"] < 1500
ok = ok and float(last["v_g"]) >= 0.0  # the last valid state is still on the terrain
print("    status %s after %d steps; last row t = %s" % (s["status"], s["steps"], last["t"]))
sys.exit(0 if ok else 1)
PY
then ok "off-terrain run: status, last valid state in both files"; else bad "off-terrain run (exit $rc): $(cat "$tmp/stderr")"; fi

if bash tests/fit_test.sh "$BUILD"; then ok "wmr-fit tests (tests/fit_test.sh)"; else bad "wmr-fit tests (tests/fit_test.sh)"; fi

echo "integration: $pass passed, $fail failed"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
