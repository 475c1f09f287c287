"""The package's metadata: the extras pin what requirements.txt pins."""
import tomllib

from conftest import ROOT


def pins(lines):
    return dict(l.split("#")[0].strip().split("==") for l in lines if "==" in l.split("#")[0])


def test_extras_match_requirements():
    project = tomllib.loads((ROOT / "python" / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    req = pins((ROOT / "python" / "requirements.txt").read_text().splitlines())
    assert set(extras) == {"ray", "test", "gym", "lcm"}
    for name, deps in extras.items():
        got = pins(deps)
        assert got and all(req.get(k) == v for k, v in got.items()), (name, got, req)


def test_lcm_types_are_lcmtypes():
    """wmr.lcm has a type for every struct of lcmtypes/ and lcmtypes/old/ (generated at build time)"""
    import re

    import wmr.lcm

    files = sorted((ROOT / "lcmtypes").glob("*.lcm")) + sorted((ROOT / "lcmtypes" / "old").glob("*.lcm"))
    structs = {m for f in files for m in re.findall(r"^struct\s+(\w+)", f.read_text(), re.M)}
    assert len(structs) == 5 and set(wmr.lcm.TYPES) == structs
    c = wmr.lcm.command_t()
    c.nu, c.tau, c.mode, c.seq = 3, [0.5, -0.25, 0.0], c.MODE_TORQUE, 7
    back = wmr.lcm.command_t.decode(c.encode())
    assert (back.nu, list(back.tau), back.mode, back.seq) == (3, [0.5, -0.25, 0.0], 1, 7)
