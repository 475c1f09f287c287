import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "rig" / "scenarios" / "paper_wmr.toml"


@pytest.fixture(scope="session")
def wmr_sim():
    """The wmr-sim executable of the build under test (WMR_SIM, default build/wmr-sim)."""
    exe = Path(os.environ.get("WMR_SIM", ROOT / "build" / "wmr-sim"))
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: make {exe.relative_to(ROOT) if exe.is_relative_to(ROOT) else exe}")
    return exe


@pytest.fixture(scope="session")
def run_sim(wmr_sim, tmp_path_factory):
    """run_sim(overrides) -> wmr-sim's trajectory.csv and summary.json of paper_wmr.toml with
    --set overrides: (header, rows as floats, summary)."""
    import json

    def run(overrides):
        out = tmp_path_factory.mktemp("paper_wmr")
        sets = [a for k, v in overrides.items() for a in ("--set", f"{k}={v}")]
        subprocess.run([str(wmr_sim), str(PAPER), "--out", str(out), "--quiet", *sets], check=True)
        lines = (out / "trajectory.csv").read_text().splitlines()
        header = lines[0].split(",")
        # float() of a field is the double wmr-sim wrote, bit for bit (its shortest round-trip form)
        rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
        return header, rows, json.loads((out / "summary.json").read_text())

    return run
