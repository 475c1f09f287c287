"""The package's metadata: the extras pin what requirements.txt pins."""
import tomllib

from conftest import ROOT


def pins(lines):
    return dict(l.split("#")[0].strip().split("==") for l in lines if "==" in l.split("#")[0])


def test_extras_match_requirements():
    project = tomllib.loads((ROOT / "python" / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    req = pins((ROOT / "python" / "requirements.txt").read_text().splitlines())
    assert set(extras) == {"ray", "test", "gym"}
    for name, deps in extras.items():
        got = pins(deps)
        assert got and all(req.get(k) == v for k, v in got.items()), (name, got, req)
