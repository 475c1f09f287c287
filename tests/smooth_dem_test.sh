#!/usr/bin/env bash
# The issue's test for terrain.smoothing: the shipped hills' formula (tools/make_dem.py) sampled on
# its 101 x 101 grid and quantized to 1 mm, as a survey grid is. The paper's wheel runs 10 s on
#   (a) the exact surface (the formula as a "sines" terrain: no spline at all),
#   (b) the full-precision grid, interpolated (what the shipped scenario does),
#   (c) the 1 mm grid, interpolated: its third partials are mostly quantization noise,
#   (d) the 1 mm grid with terrain.smoothing = "auto" (GCV),
# each at dt = 4, 2, 1 ms. Asserted: (c)'s energy-balance error is far above (a)'s and (b)'s, and its
# orders in dt collapse; (d) brings the error back near (b)'s and the orders back (RK4 on a C^3
# spline: see docs/design.md section 5.7), and the summary reports the smoothing.
set -u
BUILD=${1:-build}
SIM="$BUILD/wmr-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "smooth_dem: the wheel on the hills quantized to 1 mm, interpolated and smoothed (GCV)"
python3 - "$tmp" <<'PY' || exit 1
import math, sys
d = sys.argv[1]
def height(x, y):   # tools/make_dem.py
    return (2.0 + 0.16 * math.sin(2 * math.pi * x / 6 + 0.5) * math.cos(2 * math.pi * y / 7 - 0.3)
            + 0.04 * math.sin(2 * math.pi * (x + 0.6 * y) / 6.0 + 1.1)
            + 0.14 * math.exp(-((x - 6.5) ** 2 + (y - 4.0) ** 2) / (2 * 1.2 ** 2)))
for name, q in (("full", None), ("mm", 1e-3)):
    rows = []
    for r in range(101):
        y = (50 - r) / 10.0
        v = [height((i - 10) / 10.0, y) for i in range(101)]
        rows.append(" ".join("%.17g" % (z if q is None else q * round(z / q)) for z in v))
    open("%s/%s.asc" % (d, name), "w").write(
        "ncols 101\nnrows 101\nxllcenter -1\nyllcenter -5\ncellsize 0.1\n" + "\n".join(rows) + "\n")
base = open("rig/scenarios/paper_wheel.toml").read()
head, rest = base.split("[terrain]", 1)
rest = rest[rest.index("[wheel]"):]
a, b = 2 * math.pi / 6, 2 * math.pi / 7
# 0.16 sin(a x + 0.5) cos(b y - 0.3) = 0.08 (sin(a x + b y + 0.2) + sin(a x - b y + 0.8))
exact = ('kind = "sines"\nz0 = 2.0\nsine_a = [0.08, 0.08, 0.04]\nsine_kx = [%r, %r, %r]\n'
         'sine_ky = [%r, %r, %r]\nsine_phase = [0.2, 0.8, 1.1]\n'
         'bump_a = [0.14]\nbump_x = [6.5]\nbump_y = [4.0]\nbump_sigma = [1.2]\n' % (a, a, a, b, -b, 0.6 * a))
terr = {"exact": exact,
        "full": 'kind = "dem"\nfile = "full.asc"\n',
        "mm": 'kind = "dem"\nfile = "mm.asc"\n',
        "mm_auto": 'kind = "dem"\nfile = "mm.asc"\nsmoothing = "auto"\n'}
for k, t in terr.items():
    open("%s/%s.toml" % (d, k), "w").write(head + "[terrain]\n" + t + "\n" + rest)
PY
for c in exact full mm mm_auto; do
  for dt in 0.004 0.002 0.001; do
    "$SIM" "$tmp/$c.toml" --out "$tmp/out_${c}_$dt" --set solver.dt=$dt --set output.every=1000 --quiet ||
      { echo "  FAIL wmr-sim on $c at dt = $dt"; exit 1; }
  done
done
"$SIM" "$tmp/mm_auto.toml" --out "$tmp/txt" --set solver.duration=0.01 > "$tmp/stdout.txt" || exit 1
python3 - "$tmp" <<'PY'
import json, math, sys
d = sys.argv[1]
dts = ["0.004", "0.002", "0.001"]
res, fail = {}, 0
for c in ("exact", "full", "mm", "mm_auto"):
    e = [json.load(open("%s/out_%s_%s/summary.json" % (d, c, dt)))["max_energy_balance_error"] for dt in dts]
    o = [math.log2(e[i] / e[i + 1]) for i in range(2)]
    res[c] = (e, o)
    print("    %-8s max energy-balance error at dt = 4, 2, 1 ms: %.2e %.2e %.2e J (orders %.2f %.2f)" % (c, *e, *o))
s = json.load(open("%s/out_mm_auto_0.001/summary.json" % d))
t = s.get("terrain")
def check(cond, what):
    global fail
    print("  %s %s" % ("ok  " if cond else "FAIL", what))
    fail += 0 if cond else 1
check(t is not None and t["by_gcv"] is True, "summary.json has the terrain object, lambda by GCV")
if t:
    print("    lambda %.3e m^10, deviation rms %.2e max %.2e m, rms fxx+fyy %.4f -> %.4f, rms third %.3f -> %.3f, %.3f s"
          % (t["smoothing_lambda"], t["rms_deviation"], t["max_deviation"], t["rms_laplacian_interpolated"],
             t["rms_laplacian_smoothed"], t["rms_third_interpolated"], t["rms_third_smoothed"], t["setup_s"]))
    check(2e-4 < t["rms_deviation"] < 3.5e-4 and t["max_deviation"] < 1e-3,
          "deviation at the nodes about the quantization's (1 mm / sqrt 12 = 2.9e-4 m)")
    check(t["rms_third_smoothed"] < 0.1 * t["rms_third_interpolated"], "third partials' noise removed")
check("terrain smoothed: lambda" in open(d + "/stdout.txt").read(), "stdout summary reports it")
check("terrain" not in json.load(open("%s/out_mm_0.001/summary.json" % d)), "no terrain object without smoothing")
ea, eb, ec, ed = (res[c][0][2] for c in ("exact", "full", "mm", "mm_auto"))
check(ec > 30 * eb, "quantized, interpolated: error at 1 ms %.1e J, > 30x the full grid's" % ec)
check(ed < 3 * eb, "quantized, smoothed: error at 1 ms %.1e J, < 3x the full grid's" % ed)
check(min(res["mm"][1]) < 1.0, "quantized, interpolated: the order in dt is lost")
check(min(res["mm_auto"][1]) > 1.5, "quantized, smoothed: orders back above 1.5")
sys.exit(1 if fail else 0)
PY
