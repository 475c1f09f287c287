"""python -m wmr.sweep: the same table, bit for bit, on a 2-worker local Ray and --local; resumable;
without Ray, one line naming the [ray] extra and --local."""
import os
import subprocess
import sys

import pytest

from conftest import PAPER
from wmr import sweep

SPEC = f"""
scenario = "{PAPER}"
table = "t.csv"
[set]
"solver.duration" = 0.4
[grid]
"robot.c_1" = [0.3, 0.8]
[montecarlo]
n = 10
seed = 14
uniform = {{ "robot.k_1" = [4.0, 30.0] }}
normal = {{ "y_c" = [1.83, 0.01] }}
[same]
"robot.k_2" = "robot.k_1"
"""


@pytest.fixture()
def spec(tmp_path):
    p = tmp_path / "spec.toml"
    # y_c is the placement key initial.y_c
    p.write_text(SPEC.replace('"y_c"', '"initial.y_c"'))
    return p


def run(spec, out, *flags):
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    subprocess.run([sys.executable, "-m", "wmr.sweep", str(spec), "--out", str(out), "--quiet", *flags],
                   check=True, env=env, timeout=600)
    return out.read_bytes()


def test_ray_equals_local(spec, tmp_path):
    local = run(spec, tmp_path / "local.csv", "--local")
    lines = local.decode().splitlines()
    assert len(lines) == 21 and lines[0].startswith("case,robot.c_1,robot.k_1,initial.y_c,status,")
    rows = [l.split(",") for l in lines[1:]]
    assert [r[0] for r in rows] == [str(i) for i in range(20)]
    assert all(r[4] == "ok" for r in rows)
    assert len({r[2] for r in rows}) == 10  # ten stiffnesses, each on both dampings
    assert run(spec, tmp_path / "ray2.csv", "--workers", "2") == local
    assert run(spec, tmp_path / "ray1.csv", "--workers", "1") == local


def test_resume_skips_finished_cases(spec, tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    full = run(spec, out, "--local")
    lines = full.decode().splitlines(keepends=True)
    # a run stopped after 12 cases, the 13th row cut in the middle
    out.write_text("".join(lines[:13]) + lines[13][:20])
    ran = []
    real = sweep.run_case
    monkeypatch.setattr(sweep, "run_case", lambda sc, ov: ran.append(ov) or real(sc, ov))
    sweep.sweep(sweep.load_spec(spec), out=str(out), local=True, quiet=True)
    assert len(ran) == 8 and out.read_bytes() == full


def test_bad_spec(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(f'scenario = "{PAPER}"\n[grid]\n"robot.k_9" = [1.0]\n')
    r = subprocess.run([sys.executable, "-m", "wmr.sweep", str(p), "--local", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 2 and "unknown key 'robot.k_9'" in r.stderr and r.stderr.count("\n") == 1


def test_without_ray(spec, tmp_path):
    # a ray.py first on the path that fails as an absent package does: what a machine without the
    # [ray] extra sees
    shim = tmp_path / "noray"
    shim.mkdir()
    (shim / "ray.py").write_text("raise ModuleNotFoundError(\"No module named 'ray'\", name='ray')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(shim), os.environ.get("PYTHONPATH", "")]))
    out = tmp_path / "noray.csv"
    r = subprocess.run([sys.executable, "-m", "wmr.sweep", str(spec), "--out", str(out), "--quiet"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 2, r.stderr
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("wmr.sweep: Ray is not importable"), r.stderr
    assert 'pip install "wmr[ray]"' in r.stderr and 'pip install "./python[ray]"' in r.stderr
    assert "--local" in r.stderr and not out.exists()
    # and --local, which the message offers, runs without it
    r = subprocess.run([sys.executable, "-m", "wmr.sweep", str(spec), "--out", str(out), "--quiet", "--local"],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0 and r.stderr == "" and out.read_text().count("\n") == 21, r.stderr
