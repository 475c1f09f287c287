"""python -m wmr.sweep SPEC.toml: a grid or a seeded Monte Carlo over scenario keys, one rollout per
case, as Ray tasks (a local Ray by default, --address for a cluster) or in this process (--local).

The spec (TOML; paths relative to it):

    scenario = "../rig/scenarios/paper_wmr.toml"
    table = "sweep_k.csv"                 # the results (CSV); --out overrides
    [set]                                 # overrides every case has
    "solver.duration" = 5.0
    [grid]                                # the cartesian product of these lists, in this order
    "robot.k_1" = [4.0, 8.0, 16.0]
    [montecarlo]                          # n samples, numpy's PCG64 seeded: the same cases every run
    n = 20
    seed = 1
    uniform = { "robot.c_1" = [0.2, 1.0] }           # [low, high)
    normal = { "initial.gamma" = [0.0066, 0.05] }    # [mean, standard deviation]
    choice = { "terrain.file" = ["a.asc", "b.asc"] }

    [same]                                # keys that take another key's value in every case
    "robot.k_2" = "robot.k_1"

With both [grid] and [montecarlo], every grid point gets every sample. Each case is the scenario
with [set], then its own keys, as --set overrides. A row per case: `case` (its index), the case's
keys, then its figures: status, steps, t_end, the run's maxima (slip, closure and velocity
residuals, energy balance), energy_start, energy_end, work, distance (path length of the contact
points' centroid), max_tilt (the largest wheel tilt |u - pi/2|), max_delta (the robot's largest
passive tilt |delta_1|, |delta_2|, the joints the coupling springs k_1, k_2 hold), the final pose. Numbers as repr()
(shortest round trip). Rows are appended as cases finish; a rerun skips the cases in the table;
when all are done the table is rewritten in case order, so it is the same bytes whether run on 1
worker, 2 workers or --local.
"""
from __future__ import annotations

import argparse
import csv
import itertools
import math
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

FIGURES = ("status", "steps", "t_end", "max_slip_speed", "max_holonomic_residual", "max_nonholonomic_residual",
           "max_energy_balance_error", "energy_start", "energy_end", "work", "distance", "max_tilt", "max_delta")
POSE = {"robot": ("x_c", "y_c", "z_c", "alpha", "beta", "gamma"), "wheel": ("u_g", "v_g", "u_w", "v_w", "psi")}


class SpecError(ValueError):
    pass


def load_spec(path):
    path = Path(path)
    try:
        spec = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SpecError(f"{path}: {e}") from None
    known = {"scenario", "table", "set", "grid", "montecarlo", "same"}
    for k in spec:
        if k not in known:
            raise SpecError(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    if "scenario" not in spec:
        raise SpecError(f"{path}: key 'scenario' missing")
    base = path.resolve().parent
    scenario = str((base / spec["scenario"]).resolve())
    table = str((base / spec.get("table", path.stem + ".csv")).resolve())
    fixed = dict(spec.get("set", {}))
    grid = dict(spec.get("grid", {}))
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise SpecError(f"{path}: grid key '{k}': expected a non-empty list")
    mc = dict(spec.get("montecarlo", {}))
    same = dict(spec.get("same", {}))
    return {"path": str(path), "scenario": scenario, "table": table, "set": fixed, "grid": grid, "montecarlo": mc,
            "same": same}


def overrides(spec, case):
    """The --set list of a case: [set], the case's keys, then the [same] keys copied from them."""
    ov = {**spec["set"], **case}
    for k, src in spec["same"].items():
        if src not in case:
            raise SpecError(f"{spec['path']}: [same] '{k}' = '{src}': not a grid or Monte Carlo key")
        ov[k] = case[src]
    return ov


def cases(spec):
    """The cases in order: a list of {key: value} (the case's own keys, without [set])."""
    grid = spec["grid"]
    points = [dict(zip(grid, vals)) for vals in itertools.product(*grid.values())] if grid else [{}]
    mc = spec["montecarlo"]
    if not mc:
        return points
    where = f"{spec['path']}: [montecarlo]"
    for k in mc:
        if k not in ("n", "seed", "uniform", "normal", "choice"):
            raise SpecError(f"{where}: unknown key '{k}'")
    n, seed = mc.get("n"), mc.get("seed")
    if not isinstance(n, int) or n < 1 or not isinstance(seed, int):
        raise SpecError(f"{where}: n (>= 1) and seed (an integer) are needed")
    rng = np.random.Generator(np.random.PCG64(seed))
    draws = {}
    # one key at a time in the spec's order, all n draws of it: the samples depend on the seed
    # and the spec only
    for kind in ("uniform", "normal", "choice"):
        for k, arg in dict(mc.get(kind, {})).items():
            if kind == "choice":
                if not isinstance(arg, list) or not arg:
                    raise SpecError(f"{where}: choice '{k}': expected a non-empty list")
                draws[k] = [arg[int(i)] for i in rng.integers(0, len(arg), n)]
            else:
                if not (isinstance(arg, list) and len(arg) == 2 and all(isinstance(x, (int, float)) for x in arg)):
                    raise SpecError(f"{where}: {kind} '{k}': expected [a, b]")
                f = rng.uniform if kind == "uniform" else rng.normal
                draws[k] = [float(x) for x in f(float(arg[0]), float(arg[1]), n)]
    samples = [{k: v[i] for k, v in draws.items()} for i in range(n)]
    return [{**p, **s} for p in points for s in samples]


def _num(x):
    return repr(float(x))


def run_case(scenario, overrides):
    """One case: its figures as strings (the table's cells)."""
    import wmr

    try:
        sc = wmr.load(scenario, overrides=overrides)
    except ValueError as e:
        return {"status": "bad_case: " + str(e).replace(",", ";")}
    r = sc.rollout(every=1, check=False)
    m = sc.model
    n = r.steps_done + 1  # rows reached (every = 1: row i is step i)
    c = r.contact[:n, :, :2].mean(axis=1)
    dist = float(np.sum(np.hypot(np.diff(c[:, 0]), np.diff(c[:, 1])))) if n > 1 else 0.0
    names = m.coord_names
    tilt_cols = [names.index(x) for x in names if x == "u_w" or (x.startswith("u_") and x[2:].isdigit())]
    tilt = float(np.max(np.abs(r.q[:n, tilt_cols] - np.pi / 2))) if tilt_cols else float("nan")
    row = {"status": r.status, "steps": str(r.steps_done), "t_end": _num(r.data.t),
           "max_slip_speed": _num(r.max_slip_speed), "max_holonomic_residual": _num(r.max_holonomic_residual),
           "max_nonholonomic_residual": _num(r.max_nonholonomic_residual),
           "max_energy_balance_error": _num(r.max_energy_balance_error), "energy_start": _num(r.energy_start),
           "energy_end": _num(r.data.energy), "work": _num(r.data.work), "distance": _num(dist),
           "max_tilt": _num(tilt)}
    deltas = [names.index(x) for x in ("delta_1", "delta_2") if x in names]
    row["max_delta"] = _num(float(np.max(np.abs(r.q[:n, deltas]))) if deltas else float("nan"))
    for p in POSE.get(sc.model_name, ()):
        row["final_" + p] = _num(r.data.q[p])
    return row


def _cell(v):
    return _num(v) if isinstance(v, float) else str(v)


def case_keys(spec):
    return list(spec["grid"]) + [k for kind in ("uniform", "normal", "choice")
                                 for k in spec["montecarlo"].get(kind, {}) if k not in spec["grid"]]


def columns(spec, model_name):
    return ["case"] + case_keys(spec) + list(FIGURES) + ["final_" + p for p in POSE.get(model_name, ())]


def key_cells(spec, case):
    return [_cell(case[k]) for k in case_keys(spec)]


def read_done(spec, table, header, todo):
    """Cases already in the table (a rerun skips them); a table of another spec is refused."""
    if not os.path.exists(table):
        return {}
    with open(table, newline="") as f:
        rd = csv.reader(f)
        got = next(rd, None)
        if got is None:
            return {}
        if got != header:
            raise SpecError(f"{table}: its columns are not this spec's (another sweep's table?)")
        done = {}
        for row in rd:
            if len(row) != len(header):
                continue  # a row cut by a crash: that case runs again
            i = int(row[0])
            want = key_cells(spec, todo[i]) if 0 <= i < len(todo) else None
            if want is None or row[1:1 + len(want)] != want:
                raise SpecError(f"{table}: case {row[0]} has other keys than this spec's case {row[0]}")
            done[i] = row
        return done


class Progress:
    def __init__(self, total, done):
        self.total, self.n, self.t0 = total, done, time.monotonic()
        self.tty = sys.stderr.isatty()
        self.show()

    def step(self):
        self.n += 1
        self.show()

    def show(self):
        if not self.tty and self.n not in (self.total,):
            return
        w = 30
        k = w * self.n // max(self.total, 1)
        sys.stderr.write(f"\rsweep [{'#' * k}{'.' * (w - k)}] {self.n}/{self.total} cases, "
                         f"{time.monotonic() - self.t0:.1f} s")
        if self.n == self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


class MissingRay(RuntimeError):
    pass


def need_ray():
    # before the table is opened: a run without Ray leaves no half-written table behind
    try:
        import ray  # noqa: F401
    except ImportError as e:
        raise MissingRay(f"Ray is not importable ({e}): pip install \"wmr[ray]\" (from the repository: "
                         f"pip install \"./python[ray]\"), or run the cases in this process with --local") from None


def sweep(spec, out=None, local=False, workers=None, address=None, quiet=False):
    import wmr

    if not local:
        need_ray()
    table = out or spec["table"]
    todo = cases(spec)
    base = wmr.load(spec["scenario"], overrides=overrides(spec, todo[0]))
    header = columns(spec, base.model_name)
    done = read_done(spec, table, header, todo)
    os.makedirs(os.path.dirname(os.path.abspath(table)), exist_ok=True)
    new = not os.path.exists(table) or os.path.getsize(table) == 0
    f = open(table, "a", newline="")
    w = csv.writer(f, lineterminator="\n")
    if new:
        w.writerow(header)
        f.flush()
    prog = None if quiet else Progress(len(todo), len(done))

    def emit(i, res):
        row = [str(i)] + key_cells(spec, todo[i])
        row += [res.get(k, "") for k in header[len(row):]]
        w.writerow(row)
        f.flush()  # appended as it finishes: a crash loses at most the case being written
        done[i] = row
        if prog:
            prog.step()

    pending = [i for i in range(len(todo)) if i not in done]
    if local:
        for i in pending:
            emit(i, run_case(spec["scenario"], overrides(spec, todo[i])))
    elif pending:
        import ray

        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers or os.cpu_count(), include_dashboard=False, log_to_driver=False)
        try:
            task = ray.remote(num_cpus=1)(run_case)
            refs = {task.remote(spec["scenario"], overrides(spec, todo[i])): i for i in pending}
            while refs:
                ready, _ = ray.wait(list(refs), num_returns=1)
                for ref in ready:
                    emit(refs.pop(ref), ray.get(ref))
        finally:
            ray.shutdown()
    f.close()
    # every case done: the table in case order (the same bytes however the cases were run)
    tmp = table + ".tmp"
    with open(tmp, "w", newline="") as g:
        wg = csv.writer(g, lineterminator="\n")
        wg.writerow(header)
        for i in range(len(todo)):
            wg.writerow(done[i])
    os.replace(tmp, table)
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m wmr.sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("spec")
    ap.add_argument("--out", help="the table (default: the spec's table)")
    ap.add_argument("--local", action="store_true", help="run the cases in this process, without Ray")
    ap.add_argument("--workers", type=int, help="CPUs of the local Ray (default: all)")
    ap.add_argument("--address", help="an existing Ray cluster (ray.init(address=...))")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    try:
        spec = load_spec(a.spec)
        t = sweep(spec, out=a.out, local=a.local, workers=a.workers, address=a.address, quiet=a.quiet)
    except (ValueError, MissingRay) as e:
        print(f"wmr.sweep: {e}", file=sys.stderr)
        return 2
    if not a.quiet:
        print(f"wmr.sweep: {t}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
