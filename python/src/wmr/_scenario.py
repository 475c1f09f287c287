"""wmr's scenarios: a scenario file as wmr-sim opens it (load), its inputs and its rollout."""
from __future__ import annotations

import os
from typing import Mapping

import numpy as np

from . import _wmr
from ._plant import HOLDS, Scenario, _remember_names
from ._rollout import rollout

def _toml_value(k, v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            raise ValueError(f"overrides: key '{k}': {v} is not finite")
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(k, x) for x in v) + "]"
    raise ValueError(f"overrides: key '{k}': cannot write a {type(v).__name__} as a scenario value")


def load(path, overrides: Mapping[str, object] | None = None) -> Scenario:
    """A scenario (docs/scenario.md) as wmr-sim opens it, with overrides {"robot.k_1": 12, ...}
    applied in order like --set KEY=VALUE (bad keys or values: ValueError with wmr-sim's line)."""
    sets = [f"{k}={_toml_value(k, v)}" for k, v in (overrides or {}).items()]
    sc = _wmr.load(os.fspath(path), sets)
    _remember_names(sc.model)
    return sc


def _sc_hold(self):
    return HOLDS[self.input_hold]


def _sc_times(self):
    """The step boundaries whose inputs the scenario's hold needs: t_n = n dt (as the library
    computes t), n = 0 .. steps - 1 (zero hold) or 0 .. steps (linear hold)."""
    n = self.steps + (1 if self.hold == "linear" else 0)
    return np.arange(n, dtype=np.float64) * self.dt


def _sc_u(self):
    """The scenario's inputs sampled for its hold (what wmr-sim applies)."""
    return self.inputs(_sc_times(self))


def _sc_rollout(self, every=None, **kw):
    return rollout(self.model, self.data0, self.u(), hold=self.hold, every=self.every if every is None else every, **kw)


Scenario.hold = property(_sc_hold, doc='the input hold wmr-sim uses for this scenario: "zero" or "linear"')
Scenario.dt = property(lambda self: self.model.dt)
Scenario.times = _sc_times
Scenario.u = _sc_u
Scenario.rollout = _sc_rollout
Scenario.__repr__ = lambda self: (f"<wmr.Scenario {self.model_name}: {self.steps} steps of {self.dt} s, "
                                  f"hold {self.hold}>")
