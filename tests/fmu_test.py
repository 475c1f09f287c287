#!/usr/bin/env python3
"""The FMUs (make fmu) against wmr-sim and the FMI rules (docs/fmu.md): make fmu-test.

  tests/fmu_test.py BUILD     (BUILD/wmr-sim; the FMUs in build/, as make fmu writes them)

- fmpy.validate_fmu reports nothing for either FMU; the shared objects export fmi* only and
  need no liblcm;
- FMPy's simulate_fmu with the torques of a commands.csv (switching at step boundaries) gives
  wmr-sim --commands' trajectory bit for bit, every output at every step;
- a communication step that is no whole multiple of dt, a NaN input, the robot falling: an
  error with a message through the logger, the last valid state kept;
- two instances with different parameters stepped side by side each give wmr-sim's run with those
  parameters (--set), bit for bit; reset, and restoring a saved FMU state, then rerunning gives the
  first run again; fixed parameters are refused during the run, tunable ones taken.
"""
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from ctypes import byref

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2LastSuccessfulTime)
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
SCENARIO = "rig/scenarios/rig_hills.toml"
# WMR_FMU_DIR: FMUs built elsewhere (e.g. with sanitizers), default build/ as make fmu writes them
FMU_DIR = os.environ.get("WMR_FMU_DIR", "build")
FMUS = {3: os.path.join(FMU_DIR, "wmr_robot.fmu"), 2: os.path.join(FMU_DIR, "wmr_robot_fmi2.fmu")}
DT = 0.001
passed = failed = 0


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAIL: {what}")


# the torques over each step: constant stretches, switching at step boundaries
SCHEDULE = [(100, (0.0, 0.0, 0.0)), (200, (3.5, 3.5, 0.0)), (200, (2.0, 4.25, 0.75)), (300, (-1.5, -1.0, -0.5))]
CMDS = [tau for n, tau in SCHEDULE for _ in range(n)]
NSTEP = len(CMDS)


def write_commands(path):
    with open(path, "w") as f:
        f.write("step,tau_1,tau_2,tau_3\n")
        for i, (a, b, c) in enumerate(CMDS):
            f.write(f"{i},{a!r},{b!r},{c!r}\n")


def wmr_sim(tmp, cmdfile, sets=(), tag="sim", scenario=SCENARIO):
    out = os.path.join(tmp, tag)
    args = [os.path.join(BUILD, "wmr-sim"), scenario, "--commands", cmdfile, "--out", out, "--quiet"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True)
    with open(os.path.join(out, "trajectory.csv")) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    return {h: [float(r[i]) for r in rows[1:]] for i, h in enumerate(head)}


# FMPy's FMI 2 logger proxy (it formats the variadic message) keeps one Python logger per process,
# the last one registered: the FMI 2 instances share one list, read from the index taken before a call
LOG2 = []
# the categories each FMU logged with, over the whole run (check_log_categories)
CATEGORIES = {2: set(), 3: set()}


class Plant:
    """One instance of either FMU through FMPy's low-level classes, its log captured."""

    def __init__(self, version, name="a"):
        self.v = version
        self.dir = extract(FMUS[version])
        self.md = read_model_description(self.dir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = [] if version == 3 else LOG2
        if version == 3:
            self.f = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier="wmr_robot", instanceName=name)
            self.f.instantiate(logMessage=lambda env, status, cat, msg: self.logged(cat, msg))
        else:
            self.f = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier="wmr_robot", instanceName=name)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.logged(cat, msg))
            from fmpy.fmi2 import calloc, free
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(byref(cb))
            self.cb = cb
            self.f.instantiate(callbacks=cb)

    def logged(self, cat, msg):
        CATEGORIES[self.v].add(cat.decode())
        self.log.append(msg.decode())

    def init(self, params=None):
        if self.v == 2:
            self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()
        if params:
            self.set(params)
        self.f.exitInitializationMode()

    def set(self, d):
        vrs, vals = [self.vr[k] for k in d], [float(x) for x in d.values()]
        (self.f.setFloat64 if self.v == 3 else self.f.setReal)(vrs, vals)

    def get(self, names):
        """names' values; `time` is FMI 3's variable, FMI 2's last successful time (it has no time variable)."""
        vrs = [self.vr[k] for k in names if self.v == 3 or k != "time"]
        vals = list((self.f.getFloat64 if self.v == 3 else self.f.getReal)(vrs))
        if self.v == 2 and "time" in names:
            vals.insert(names.index("time"), self.f.getRealStatus(fmi2LastSuccessfulTime))
        return vals

    def status(self):
        return (self.f.getInt32 if self.v == 3 else self.f.getInteger)([self.vr["status"]])[0]

    def step(self, t, h):
        """True on success, False on an error (FMPy raises)."""
        try:
            self.f.doStep(t, h)
            return True
        except Exception:
            return False

    def get_state(self):
        return self.f.getFMUState() if self.v == 3 else self.f.getFMUstate()

    def set_state(self, s):
        (self.f.setFMUState if self.v == 3 else self.f.setFMUstate)(s)

    def free(self):
        self.f.terminate()
        self.f.freeInstance()


def run(p, cmds, names):
    """Step p through cmds one plant step at a time: names' values at every step (row 0 the start)."""
    rows = [p.get(names)]
    for i, tau in enumerate(cmds):
        p.set({"tau_1": tau[0], "tau_2": tau[1], "tau_3": tau[2]})
        if not p.step(i * DT, DT):
            return rows, i
        rows.append(p.get(names))
    return rows, None


def same_bits(a, b):
    return np.array_equal(np.asarray(a, dtype=np.float64).view(np.uint64), np.asarray(b, dtype=np.float64).view(np.uint64))


def check_shared_objects():
    """validate_fmu finds nothing; each shared object exports fmi* only and needs no liblcm."""
    for v, path in FMUS.items():
        problems = validate_fmu(path)
        check(problems == [], f"validate_fmu(FMI {v}): {problems}")
        so = os.path.join(extract(path), "binaries", "x86_64-linux" if v == 3 else "linux64", "wmr_robot.so")
        ldd = subprocess.run(["ldd", so], capture_output=True, text=True).stdout
        check("lcm" not in ldd, f"FMI {v} shared object needs no liblcm:\n{ldd}")
        dyn = subprocess.run(["nm", "-D", "--defined-only", so], capture_output=True, text=True).stdout.split("\n")
        exported = [l.split()[-1] for l in dyn if l.strip()]
        check(exported and all(s.startswith(f"fmi{v}") for s in exported),
              f"FMI {v} exports fmi{v}* only: {[s for s in exported if not s.startswith(f'fmi{v}')][:5]}")
        syms = subprocess.run(["nm", so], capture_output=True, text=True).stdout
        check("lcm_" not in syms, f"FMI {v}: no LCM object linked in")


def input_signal():
    """The commands' torques as simulate_fmu's input (times and values, the torques switching at step boundaries)."""
    times = [0.0]
    values = [CMDS[0]]
    for i in range(1, NSTEP):
        if CMDS[i] != CMDS[i - 1]:  # a switch: the old value up to t_i, the new one from it (an input event)
            times += [i * DT, i * DT]
            values += [CMDS[i - 1], CMDS[i]]
    times.append(NSTEP * DT)
    values.append(CMDS[-1])
    sig = np.array([(t,) + tuple(v) for t, v in zip(times, values)],
                   dtype=[("time", np.float64), ("tau_1", np.float64), ("tau_2", np.float64), ("tau_3", np.float64)])
    return sig


def check_time_variable(ref):
    """FMI 3 declares the independent time (the standard requires it); FMI 2 leaves it out (libcosim's
    FMI Library refuses an explicit one without a start value) and answers no value reference 0; the
    other variables are the same, under the same value references."""
    md = {v: read_model_description(path) for v, path in FMUS.items()}
    t3 = [x for x in md[3].modelVariables if x.causality == "independent"]
    check([(x.name, x.valueReference) for x in t3] == [("time", 0)], f"FMI 3: time is the independent variable, VR 0: {t3}")
    check(not any(x.name == "time" or x.causality == "independent" for x in md[2].modelVariables), "FMI 2: no time variable")
    by_vr = {v: {x.valueReference: (x.name, x.causality, x.variability) for x in md[v].modelVariables} for v in FMUS}
    del by_vr[3][0]
    check(by_vr[2] == by_vr[3], "FMI 2's variables = FMI 3's but time, by value reference, name, causality, variability")
    p = Plant(2)
    p.init()
    for call in (lambda: p.f.getReal([0]), lambda: p.f.setReal([0], [1.0])):
        n = len(p.log)
        try:
            call()
            check(False, "FMI 2: value reference 0 answered")
        except Exception:
            check(any("value reference 0" in m for m in p.log[n:]), f"FMI 2: value reference 0 refused: {p.log[n:]}")
    check(p.step(0.0, 3 * DT) and p.get(["time"]) == [ref["t"][3]], f"FMI 2: fmi2LastSuccessfulTime is wmr-sim's time: {p.get(['time'])}")
    p.free()


def check_fmutool():
    """fmutool -check (fmu-manipulation-toolbox: the XML schema and the FMI rules) finds nothing."""
    for v, path in FMUS.items():
        r = subprocess.run([shutil.which("fmutool") or "fmutool", "-input", path, "-check"], capture_output=True, text=True)
        out = r.stdout + r.stderr
        check(r.returncode == 0 and f"compliant with FMI-{v}.0" in out and f"No semantic error against the FMI-{v}" in out
              and "ERROR" not in out and "WARNING" not in out, f"fmutool -check, FMI {v} (exit {r.returncode}):\n{out}")


def check_bounds(v):
    """The lower bounds, from the library's table: min is inclusive in FMI, so a strict one (a mass
    > 0) is the smallest double above it, which the FMU takes while refusing the bound itself; an
    inclusive one is taken, the double below refused. The description says the bound in words."""
    p = Plant(v, "bounds")
    kinds = {">": 0, ">=": 0}
    for x in read_model_description(FMUS[v]).modelVariables:
        if x.causality != "parameter":
            continue
        words = re.search(r"\(must be (>=?) (\S+)\)$", x.description or "")
        check((x.min is None) == (words is None), f"FMI {v}: {x.name}'s min {x.min} and its description agree")
        if x.min is None or words is None:
            continue
        op, bound = words.group(1), float(words.group(2))
        kinds[op] += 1
        good, bad = (math.nextafter(bound, math.inf), bound) if op == ">" else (bound, math.nextafter(bound, -math.inf))
        check(float(x.min) == good, f"FMI {v}: {x.name} (must be {op} {bound}) has min {x.min}, not {good!r}")
        p.set({x.name: good})
        n = len(p.log)
        try:
            p.set({x.name: bad})
            check(False, f"FMI {v}: {x.name} = {bad!r} taken")
        except Exception:
            check(any(x.name in m and f"must be {op}" in m for m in p.log[n:]), f"FMI {v}: {x.name} = {bad!r} refused: {p.log[n:]}")
    # masses, inertias and radii strictly positive; gravity, stiffnesses and dampings may be 0
    check(kinds == {">": 13, ">=": 5}, f"FMI {v}: bounded parameters {kinds}")
    p.f.freeInstance()


def check_log_categories():
    """Every message the run logged (all the error cases above) came with a declared category, and
    every declared category was used."""
    for v, path in FMUS.items():
        declared = {c.name for c in read_model_description(path).logCategories}
        check(declared == {"logStatusError"} and CATEGORIES[v] == declared,
              f"FMI {v}: declared log categories {declared}, logged {CATEGORIES[v]}")


def check_simulate(ref, md, outputs, sig):
    """simulate_fmu = wmr-sim --commands bit for bit, at every step and at every 10th; the energies' meaning."""
    for v, path in FMUS.items():
        res = simulate_fmu(path, stop_time=NSTEP * DT, output_interval=DT, input=sig, output=outputs + ["status"])
        ok = len(res) == NSTEP + 1
        bad = [n for n in outputs if not ok or not same_bits(res[n], ref[n])]
        check(ok and not bad, f"FMI {v} simulate_fmu = wmr-sim --commands bit for bit ({len(res)} rows; differ: {bad[:5]})")
        check(ok and (res["status"] == 0).all(), f"FMI {v} status 0 throughout")
        check(ok and not same_bits(res["x_c"][:1], res["x_c"][-1:]), f"FMI {v}: the robot moved")
        # one meaning of the energies (lib/wmr.h, WMR_OBSERVABLES): pe is gravity only, energy adds
        # the tilt springs, in the FMU's outputs and in their descriptions
        if ok:
            k1, k2 = (float(next(x.start for x in md.modelVariables if x.name == n)) for n in ("k_1", "k_2"))
            springs = 0.5 * (k1 * res["delta_1"] ** 2 + k2 * res["delta_2"] ** 2)
            gap = np.max(np.abs(res["energy"] - (res["ke"] + res["pe"] + springs)))
            check(springs[-1] > 1e-6 and gap <= 1e-12 * np.max(np.abs(res["energy"])),
                  f"FMI {v}: energy = ke + pe + the springs (gap {gap:.3e} J, springs {springs[-1]:.3e} J at the end)")
        desc = {x.name: x.description for x in read_model_description(path).modelVariables}
        check("gravity only" in desc["pe"] and "springs" in desc["energy"], f"FMI {v}: pe and energy described as the library's")

        # communication steps of 10 dt (the torques switch at multiples of 10 steps): every 10th row
        res = simulate_fmu(path, stop_time=NSTEP * DT, output_interval=10 * DT, input=sig, output=outputs)
        ok = len(res) == NSTEP // 10 + 1
        bad = [n for n in outputs if not ok or not same_bits(res[n], ref[n][::10])]
        check(ok and not bad, f"FMI {v} simulate_fmu at 10 dt = every 10th row of wmr-sim ({len(res)} rows; differ: {bad[:5]})")


def check_bad_steps(v, qnames, ref):
    """A step that is no whole multiple of dt, a step of 0, a NaN input: refused with a message, the state kept."""
    p = Plant(v)
    p.init()
    q0 = p.get(qnames)
    check(not p.step(0.0, 1.5 * DT), f"FMI {v}: 1.5 dt refused")
    check(any("not a whole multiple" in m for m in p.log), f"FMI {v}: its message logged: {p.log[-1:]}")
    check(same_bits(p.get(qnames), q0), f"FMI {v}: state kept after a bad step size")
    check(not p.step(0.0, 0.0), f"FMI {v}: step 0 refused")
    check(p.step(0.0, 10 * DT * (1 + 1e-9)), f"FMI {v}: 10 dt (1 + 1e-9) taken as 10 steps: {p.log[-1:]}")
    check(p.get(["time"])[0] == ref["t"][10], f"FMI {v}: 10 plant steps")
    q10 = p.get(qnames)
    check(same_bits(q10, [ref[n][10] for n in qnames]), f"FMI {v}: 10 steps in one doStep = 10 of wmr-sim's")
    p.set({"tau_1": float("nan")})
    nlog = len(p.log)
    check(not p.step(10 * DT, DT), f"FMI {v}: NaN input refused")
    check(any("tau_1" in m and "nan" in m for m in p.log[nlog:]), f"FMI {v}: NaN message: {p.log[nlog:]}")
    check(same_bits(p.get(qnames), q10), f"FMI {v}: state kept after a NaN input")
    p.set({"tau_1": 0.0})
    check(p.step(10 * DT, DT), f"FMI {v}: steps again with a finite input")
    p.free()


def check_fall(v, qnames):
    """The plant falling: one plant step at a time, then in one long communication step; the last valid
    state kept."""
    p = Plant(v)
    p.init()
    rows, fell = run(p, [(100.0, -100.0, 0.0)] * 2000, qnames + ["time"])
    check(fell is not None and p.status() == 8, f"FMI {v}: the robot falls (status {p.status()}, step {fell})")
    check(any("fallen" in m for m in p.log), f"FMI {v}: fall logged: {p.log[-1:]}")
    check(same_bits(p.get(qnames + ["time"]), rows[-1]), f"FMI {v}: the last valid state kept after the fall")
    check(not p.step(fell * DT, DT) and "stopped earlier" in p.log[-1], f"FMI {v}: no step after the fall: {p.log[-1:]}")
    p.free()
    p = Plant(v)
    p.init()
    p.set({"tau_1": 100.0, "tau_2": -100.0, "tau_3": 0.0})
    check(not p.step(0.0, 2.0), f"FMI {v}: the fall inside one long doStep is an error")
    check(same_bits(p.get(qnames + ["time"]), rows[-1]), f"FMI {v}: it keeps the state of the last successful plant step")
    p.free()


def check_instances(v, qnames, tmp, cmdfile):
    """Two instances side by side, different parameters, each = wmr-sim --set with them; returns them,
    the first's parameters and its run."""
    sets_a = {"k_1": 30.0, "platform_mass": 12.5}
    sets_b = {"tube_radius": 0.06, "rim_radius": 0.24, "c_2": 1.0}
    a, b = Plant(v, "a"), Plant(v, "b")
    a.init(sets_a)
    b.init(sets_b)
    ra, rb = [a.get(qnames)], [b.get(qnames)]
    for i, tau in enumerate(CMDS):
        for p, r in ((a, ra), (b, rb)):
            p.set({"tau_1": tau[0], "tau_2": tau[1], "tau_3": tau[2]})
            p.step(i * DT, DT)
            r.append(p.get(qnames))
    for tag, sets, r in (("a", sets_a, ra), ("b", sets_b, rb)):
        sim = wmr_sim(tmp, cmdfile, [f"robot.{k}={x!r}" for k, x in sets.items()], tag)
        want = [[sim[n][i] for n in qnames] for i in range(NSTEP + 1)]
        check(same_bits(r, want), f"FMI {v}: instance {tag} ({sets}) = wmr-sim --set, bit for bit")
    check(not same_bits(ra[-1], rb[-1]), f"FMI {v}: the two instances differ")
    return a, b, sets_a, ra


def check_reset_and_state(v, a, sets_a, ra, qnames, ref):
    """Reset and rerun; a saved state restored (and, in FMI 3, a serialized one), rerun."""
    a.f.reset()
    a.init(sets_a)
    again, _ = run(a, CMDS, qnames)
    check(same_bits(again, ra), f"FMI {v}: reset + rerun = the first run")
    a.f.reset()
    a.init()
    first, _ = run(a, CMDS[:200], qnames)
    check(same_bits(first, [[ref[n][i] for n in qnames] for i in range(201)]), f"FMI {v}: after reset, the scenario's parameters")
    s = a.get_state()
    tail1, _ = run(a, CMDS[200:400], qnames)
    a.set_state(s)
    check(same_bits(a.get(qnames), first[-1]), f"FMI {v}: restored state = the saved one")
    tail2, _ = run(a, CMDS[200:400], qnames)
    check(same_bits(tail1, tail2), f"FMI {v}: rerun from a restored state = the first")
    if v == 3:
        blob = a.f.serializeFMUState(s)
        a.set_state(a.f.deserializeFMUState(blob))
        check(same_bits(a.get(qnames), first[-1]), f"FMI {v}: deserialized state = the saved one")


def check_run_parameters(v, a):
    """During the run: a fixed parameter refused, a tunable one taken, a bound enforced."""
    n = len(a.log)
    try:
        a.set({"tube_radius": 0.07})
        check(False, f"FMI {v}: fixed parameter taken during the run")
    except Exception:
        check(any("tube_radius" in m and "fixed" in m for m in a.log[n:]), f"FMI {v}: fixed parameter refused: {a.log[n:]}")
    a.set({"k_1": 25.0})
    check(a.get(["k_1"])[0] == 25.0, f"FMI {v}: tunable parameter taken during the run")
    n = len(a.log)
    try:
        a.set({"platform_mass": 0.0})
        check(False, f"FMI {v}: platform_mass = 0 taken")
    except Exception:
        check(any("platform_mass" in m and "> 0" in m for m in a.log[n:]), f"FMI {v}: bound refused: {a.log[n:]}")


def check_bad_geometry(v):
    """Parameters that give no valid plant: refused when initialization ends, with the reason."""
    c = Plant(v, "c")
    n = len(c.log)
    try:
        c.init({"tube_radius": 0.3})  # >= rim_radius 0.25: a self-intersecting torus
        check(False, f"FMI {v}: tube_radius >= rim_radius taken")
    except Exception:
        check(any("ExitInitializationMode: parameter 'tube_radius'" in m and "rim_radius" in m for m in c.log[n:]),
              f"FMI {v}: bad geometry refused at init: {c.log[n:]}")
    c.f.freeInstance()


def main():
    tmp = tempfile.mkdtemp(prefix="wmr-fmu-test-")
    cmdfile = os.path.join(tmp, "commands.csv")
    write_commands(cmdfile)
    ref = wmr_sim(tmp, cmdfile)
    check(len(ref["t"]) == NSTEP + 1 and ref["tau_1"][150] == 3.5, "wmr-sim replayed the commands")

    check_shared_objects()
    check_time_variable(ref)
    check_fmutool()

    # ---- simulate_fmu with the commands' torques = wmr-sim --commands, bit for bit
    md = read_model_description(FMUS[3])
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.name in ref]
    check(len(outputs) == 27 * 2 + 27 + 6, f"compared outputs: {len(outputs)}")
    check_simulate(ref, md, outputs, input_signal())

    qnames = [n for n in outputs if n in ref][:54]
    for v in FMUS:
        check_bad_steps(v, qnames, ref)
        check_fall(v, qnames)
        a, b, sets_a, ra = check_instances(v, qnames, tmp, cmdfile)
        check_reset_and_state(v, a, sets_a, ra, qnames, ref)
        check_run_parameters(v, a)
        a.free()
        b.free()
        check_bad_geometry(v)
        check_bounds(v)
    check_log_categories()

    print(f"fmu-test: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
