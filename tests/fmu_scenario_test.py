#!/usr/bin/env python3
"""Another scenario's FMUs (make fmu FMU_SCENARIO=...; docs/fmu.md) against wmr-sim on that scenario:
make fmu-test.

  tests/fmu_scenario_test.py BUILD SCENARIO FMU3 FMU2

- validate_fmu reports nothing; the constant `scenario` names the scenario, the packed resources are
  its file (and, for a DEM terrain, the DEM file), and the FMU's file name is not the default's;
- FMPy's simulate_fmu with tests/fmu_test.py's commands gives wmr-sim SCENARIO --commands bit for
  bit, every output at every step, for both FMUs; and it differs from the default scenario's run
  (so the scenario packed is the one run).
"""
import os
import sys
import tempfile
import tomllib
import zipfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fmu_test  # noqa: E402
from fmu_test import DT, NSTEP, check, input_signal, same_bits, wmr_sim, write_commands  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402


def check_packed(scenario, path):
    """What the FMU carries: the scenario under its name (and its DEM), a name of its own."""
    name = os.path.basename(scenario)
    check(os.path.basename(path) not in ("wmr_robot.fmu", "wmr_robot_fmi2.fmu") and name[:-5] in os.path.basename(path),
          f"{path}: named after {name}, not the default FMU's name")
    check(validate_fmu(path) == [], f"validate_fmu({path}): {validate_fmu(path)}")
    md = read_model_description(path)
    start = {v.name: v.start for v in md.modelVariables}
    check(start["scenario"] == name, f"{path}: scenario = {start['scenario']!r}, not {name!r}")
    with open(scenario, "rb") as f:
        scn = tomllib.load(f)
    want = {f"resources/{name}"}
    if isinstance(scn.get("terrain", {}).get("file"), str):
        want.add(f"resources/{os.path.basename(scn['terrain']['file'])}")
    with zipfile.ZipFile(path) as z:
        res = {n for n in z.namelist() if n.startswith("resources/")}
        packed = z.read(f"resources/{name}") if f"resources/{name}" in res else b""
    with open(scenario, "rb") as f:
        check(res == want and packed == f.read(), f"{path}: resources {sorted(res)}, want {sorted(want)} (the scenario as it is)")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    fmu_test.BUILD, scenario, fmus = sys.argv[1], sys.argv[2], {3: sys.argv[3], 2: sys.argv[4]}
    tmp = tempfile.mkdtemp(prefix="wmr-fmu-scenario-test-")
    cmdfile = os.path.join(tmp, "commands.csv")
    write_commands(cmdfile)
    ref = wmr_sim(tmp, cmdfile, scenario=scenario)
    default = wmr_sim(tmp, cmdfile, tag="default")
    check(len(ref["t"]) == NSTEP + 1, f"wmr-sim {scenario} replayed the commands")
    sig = input_signal()
    for v, path in fmus.items():
        check_packed(scenario, path)
        md = read_model_description(path)
        outputs = [x.name for x in md.modelVariables if x.causality == "output" and x.name in ref]
        check(len(outputs) == 27 * 2 + 27 + 6, f"FMI {v}: compared outputs: {len(outputs)}")
        res = simulate_fmu(path, stop_time=NSTEP * DT, output_interval=DT, input=sig, output=outputs + ["status"])
        ok = len(res) == NSTEP + 1
        bad = [n for n in outputs if not ok or not same_bits(res[n], ref[n])]
        check(ok and not bad, f"FMI {v} {os.path.basename(path)} = wmr-sim {scenario} --commands bit for bit "
                              f"({len(res)} rows; differ: {bad[:5]})")
        check(ok and (res["status"] == 0).all(), f"FMI {v}: status 0 throughout")
        check(ok and not same_bits(res["x_c"], default["x_c"]), f"FMI {v}: not the default scenario's run")
    print(f"fmu-scenario-test: {fmu_test.passed} passed, {fmu_test.failed} failed")
    return 1 if fmu_test.failed else 0


if __name__ == "__main__":
    sys.exit(main())
