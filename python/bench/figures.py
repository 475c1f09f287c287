"""The figures of docs/python.md: a rollout's per-step overhead against the bare C loop, a batch's
throughput on 1 and 2 threads, and a read of one element of a Named view.

    PYTHONPATH=build/python python3 python/bench/figures.py [--pairs 15] [--steps 2000] [--runs 8]
    PYTHONPATH=build/python python3 python/bench/figures.py --callgrind

Overhead: the bare loop (wmr._wmr.c_loop: inputs set, wmr_plant_step, nothing recorded: wmr-sim's
loop without its files) and wmr.rollout (every=1: every state recorded; every=10: wmr-sim's
output.every) timed alternately in one process, pair by pair, so that a load change on the shared
machine hits both of a pair; the median of the pairs' ratios is the figure. Throughput: the same
N runs on 1 and on 2 threads, alternately; the ratio is the figure (the machine is shared).
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import wmr
from wmr import _wmr

PAPER = Path(__file__).resolve().parents[2] / "rig" / "scenarios" / "paper_wmr.toml"


def clock(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def child(mode, steps):
    """One run, for callgrind: the bare C loop or a rollout (every=1 or 10) of `steps` steps."""
    sc = wmr.load(PAPER, overrides={"solver.duration": steps * 1e-3, "inputs.hold": "zero"})
    m, d, u = sc.model, sc.data0, sc.u()
    if mode == "c":
        _wmr.c_loop(m, d, u)
    else:
        wmr.rollout(m, d, u, every=int(mode[1:]))


def callgrind():
    """Instructions (callgrind; a machine's load does not change them) of the bare C loop and of
    the rollout's C function (its rows' copies and arrays included), each counted inside that
    function only. The Python side of a call (checks, the Rollout object) is a fixed cost per
    call, measured in wall time by the default mode."""
    import re
    import subprocess
    import tempfile

    def count(mode, steps, only=None):
        env = dict(os.environ, PYTHONHASHSEED="0")  # the same dict layouts, so start-up cancels exactly
        with tempfile.TemporaryDirectory() as tmp:
            cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cg.out"]
            if only:  # count inside this function only
                cmd += ["--collect-atstart=no", f"--toggle-collect={only}"]
            r = subprocess.run(cmd + [sys.executable, __file__, "--child", mode, str(steps)], capture_output=True,
                               text=True, check=True, env=env)
            return int(re.search(r"Collected : (\d+)", r.stderr).group(1))

    n = 2000
    loop = {"c": count("c", n, "*bare_loop*"), "r1": count("r1", n, "*run_batch*"), "r10": count("r10", n, "*run_batch*")}
    print(f"instructions (callgrind), {n} robot steps of paper_wmr:")
    print(f"  C loop (bare_loop)         {loop['c'] / n:10.0f} per step")
    for m, name in (("r1", "rollout every=1 "), ("r10", "rollout every=10")):
        print(f"  {name} (run_batch)  {loop[m] / n:10.0f} per step, {100 * (loop[m] / loop['c'] - 1):+.3f} %")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=15)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--runs", type=int, default=8, help="runs per batch")
    ap.add_argument("--callgrind", action="store_true", help="instruction counts instead of wall times")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        return child(a.child[0], int(a.child[1]))
    if a.callgrind:
        return callgrind()
    sc = wmr.load(PAPER, overrides={"solver.duration": a.steps * 1e-3, "inputs.hold": "zero"})
    m, d, u = sc.model, sc.data0, sc.u()
    c = lambda: _wmr.c_loop(m, d, u)
    r1 = lambda: wmr.rollout(m, d, u, every=1)
    r10 = lambda: wmr.rollout(m, d, u, every=10)
    for f in (c, r1, r10):  # warm up: page in the code, the allocator
        f()
    rows = []
    for _ in range(a.pairs):
        tc, t1, t10 = clock(c), clock(r1), clock(r10)
        rows.append((tc, t1 / tc - 1, t10 / tc - 1))
    tc = statistics.median(r[0] for r in rows)
    print(f"overhead, {a.pairs} pairs of {a.steps} robot steps (paper_wmr):")
    print(f"  C loop            median {1e6 * tc / a.steps:8.2f} us/step")
    for k, name in ((1, "rollout every=1 "), (2, "rollout every=10")):
        ov = sorted(r[k] for r in rows)
        print(f"  {name}  median overhead {100 * statistics.median(ov):+6.2f} %  "
              f"(pairs: min {100 * ov[0]:+.2f} %, max {100 * ov[-1]:+.2f} %)")

    # the fixed cost of a call: a 1-step rollout against a 1-step C loop, many times
    u1 = u[:1]
    k = 2000
    fixed = []
    for _ in range(5):
        tc = clock(lambda: [_wmr.c_loop(m, d, u1) for _ in range(k)])
        tr = clock(lambda: [wmr.rollout(m, d, u1) for _ in range(k)])
        fixed.append((tr - tc) / k)
    print(f"  fixed cost of a rollout call (its Python checks, arrays, Rollout): median "
          f"{1e6 * statistics.median(fixed):.1f} us = {statistics.median(fixed) / (tc / k):.2f} steps")

    # one element by name, by index, and a plain dict lookup beside them (the floor of any named
    # read in Python), interleaved in rounds so that a load change hits all three
    dd = d.copy()
    plain = {"theta_1_dot": 0.0}
    reads = {"d.qd['theta_1_dot']": lambda: dd.qd["theta_1_dot"], "d.qd[15]": lambda: dd.qd[15],
             "m.param['k_1']": lambda: m.param["k_1"], "dict['theta_1_dot']": lambda: plain["theta_1_dot"]}
    per = {k: [] for k in reads}
    k = 20000
    for _ in range(7):
        for name, f in reads.items():
            per[name].append(clock(lambda: [f() for _ in range(k)]) / k)
    print(f"element reads, median of 7 rounds of {k} (each through a lambda, as in a loop body):")
    for name in reads:
        print(f"  {name:22s} {1e6 * statistics.median(per[name]):6.3f} us")

    n = a.runs
    params = [{"k_1": 16.2376 * (0.6 + 0.1 * i)} for i in range(n)]
    b = lambda th: wmr.rollout_batch(m, d, u, params=params, every=10, threads=th)
    b(1)
    t = {1: [], 2: []}
    cpu = {1: [], 2: []}
    for _ in range(max(3, a.pairs // 3)):
        for th in (1, 2):
            c0 = time.process_time()
            t[th].append(clock(lambda: b(th)))
            cpu[th].append(time.process_time() - c0)
    print(f"batch of {n} runs x {a.steps} steps:")
    for th in (1, 2):
        med = statistics.median(t[th])
        print(f"  threads={th}: median {med:.3f} s wall, {statistics.median(cpu[th]):.3f} s CPU "
              f"(CPU / wall {statistics.median(c / w for c, w in zip(cpu[th], t[th])):.2f}: above 1 only when "
              f"threads ran at once), {n / med:.1f} runs/s, {n * a.steps / med / 1e3:.1f} k steps/s")
    ratios = sorted(t1 / t2 for t1, t2 in zip(t[1], t[2]))
    print(f"  speed-up 2 threads / 1 thread: median {statistics.median(ratios):.2f}x "
          f"(pairs: {ratios[0]:.2f}x .. {ratios[-1]:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
