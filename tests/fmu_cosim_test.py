#!/usr/bin/env python3
"""The FMI 2 FMU in DNV's libcosim (pip libcosimpy, fmu/requirements.txt), a second importer beside
FMPy (docs/fmu.md): make fmu-test.

  tests/fmu_cosim_test.py BUILD     (BUILD/wmr-sim; build/wmr_robot_fmi2.fmu, as make fmu writes it)

- driven by libcosim with the torques of tests/fmu_test.py's commands, at communication steps of
  1 ms and 10 ms, it gives wmr-sim --commands bit for bit (every output at every communication
  point);
- two instances (two slaves in one execution) both give those bits;
- a 1.5 ms communication step is refused: the step fails and libcosim reports the FMU's message;
- loading it prints no [error] line (FMI Library's reader complains there about what it refuses).

libcosim logs to the process's standard output (FMI Library's messages and the FMU's, which it
passes on), not to a callback, so each libcosim run is a child process (this script with --child)
whose output the parent reads: the log lines, then one line of JSON with the samples (repr floats:
they read back as the same doubles).
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_test import CMDS, DT, NSTEP, check, same_bits, wmr_sim, write_commands  # noqa: E402
import fmu_test  # noqa: E402

FMU = os.path.join(os.environ.get("WMR_FMU_DIR", "build"), "wmr_robot_fmi2.fmu")
NS = 1_000_000  # libcosim's time is in integer nanoseconds: dt = 1 ms is 1e6


def child(step_ns, nslaves, nsteps):
    """One libcosim execution: nslaves instances of the FMU, the commands' torques overridden before
    each communication step, every output read after it; prints {outputs, rows, ok, error}."""
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    from libcosimpy._internal import get_last_error_message

    # info too: FMI Library says there which line of the description an [error] is about
    log_output_level(CosimLogLevel.INFO)
    md = read_model_description(FMU)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    ex = CosimExecution.from_step_size(step_ns)
    slaves = [CosimLocalSlave(fmu_path=os.path.abspath(FMU), instance_name=f"robot{i}") for i in range(nslaves)]
    idx = [ex.add_local_slave(s) for s in slaves]
    over, obs = CosimManipulator.create_override(), CosimObserver.create_last_value()
    ex.add_manipulator(over)
    ex.add_observer(obs)
    per = step_ns // NS if step_ns % NS == 0 else 1
    taus = [vr["tau_1"], vr["tau_2"], vr["tau_3"]]
    rows = [[] for _ in idx]
    ok, err = True, ""
    for k in range(nsteps):
        for i in idx:
            over.slave_real_values(i, taus, list(CMDS[k * per]))
        if not ex.step(1):
            ok, err = False, get_last_error_message()
            break
        for r, i in zip(rows, idx):
            r.append(obs.last_real_values(i, [vr[n] for n in outputs]) +
                     [float(x) for x in obs.last_integer_values(i, [vr["status"]])])
    print(json.dumps({"outputs": outputs + ["status"], "idx": idx, "rows": rows, "ok": ok, "error": err,
                      "time": ex.status().current_time}))
    return 0


def cosim(step_ns, nslaves, nsteps):
    """A child's result and its log (standard output but the last line, and standard error)."""
    r = subprocess.run([sys.executable, __file__, "--child", str(step_ns), str(nslaves), str(nsteps)],
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0 or not r.stdout.strip():
        check(False, f"libcosim child ({step_ns} ns, {nslaves} slaves) exited {r.returncode}:\n{r.stderr[-2000:]}")
        return None, r.stdout + r.stderr
    lines = r.stdout.strip().splitlines()
    return json.loads(lines[-1]), "\n".join(lines[:-1]) + "\n" + r.stderr


def errors(stderr):
    return [l for l in stderr.splitlines() if "[error]" in l.lower() or "[fatal]" in l.lower()]


def check_run(ref, step_ns, nslaves):
    """At step_ns, nslaves instances: every one = wmr-sim's trajectory at the communication points."""
    per = step_ns // NS
    res, log = cosim(step_ns, nslaves, NSTEP // per)
    what = f"libcosim, {step_ns / NS:g} ms steps, {nslaves} instance(s)"
    if res is None:
        return
    check(not errors(log), f"{what}: libcosim logs no [error]: {errors(log)[:3]}")
    check(res["ok"] and len(res["idx"]) == nslaves, f"{what}: every step taken: {res['error']}")
    names = [n for n in res["outputs"] if n in ref or n == "status"]
    check(len(names) == 27 * 2 + 27 + 6 + 1, f"{what}: compared outputs: {len(names)}")
    for i, rows in enumerate(res["rows"]):
        col = {n: [r[res["outputs"].index(n)] for r in rows] for n in names}
        ok = len(rows) == NSTEP // per
        bad = [n for n in names if n != "status" and (not ok or not same_bits(col[n], ref[n][per::per]))]
        check(ok and not bad, f"{what}: instance {i} = wmr-sim --commands bit for bit ({len(rows)} rows; differ: {bad[:5]})")
        check(ok and set(col["status"]) == {0.0}, f"{what}: instance {i} status 0 throughout")
        check(ok and col["x_c"][0] != col["x_c"][-1], f"{what}: instance {i}: the robot moved")


def check_bad_step():
    """1.5 dt: the FMU refuses it (fmi2Error with its message), libcosim's step fails, no time passes."""
    res, log = cosim(3 * NS // 2, 1, 1)
    if res is None:
        return
    check(not res["ok"], f"libcosim: a 1.5 ms step refused: {res}")
    check(res["time"] == 0, f"libcosim: no time passed after the refused step: {res['time']} ns")
    mine = [l for l in errors(log) if "category=logStatusError" in l and "fmi2DoStep: communication step 0.0015 s" in l]
    check(len(mine) == 1, f"libcosim logs the FMU's message as an [error]: {errors(log)}")
    check("not a whole multiple" in res["error"], f"libcosim's error names the FMU's reason: {res['error']!r}")


def main():
    if sys.argv[1:2] == ["--child"]:
        return child(*(int(a) for a in sys.argv[2:5]))
    fmu_test.BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
    tmp = tempfile.mkdtemp(prefix="wmr-fmu-cosim-test-")
    cmdfile = os.path.join(tmp, "commands.csv")
    write_commands(cmdfile)
    ref = wmr_sim(tmp, cmdfile)
    check(len(ref["t"]) == NSTEP + 1 and DT == 0.001, "wmr-sim replayed the commands")
    check_run(ref, NS, 1)
    check_run(ref, 10 * NS, 1)
    check_run(ref, NS, 2)
    check_bad_step()
    print(f"fmu-cosim-test: {fmu_test.passed} passed, {fmu_test.failed} failed")
    return 1 if fmu_test.failed else 0


if __name__ == "__main__":
    sys.exit(main())
