"""wmr: the torus-wheel plant (Chakraborty & Ghosal 2005) from Python.

    import wmr
    sc = wmr.load("rig/scenarios/paper_wmr.toml", overrides={"robot.k_1": 12})
    r = sc.rollout()                       # wmr-sim's run, as NumPy arrays
    r = wmr.rollout(sc.model, sc.data0, sc.u(), hold=sc.hold)   # the same, spelled out
    m = wmr.robot({"k_1": 12.0}, terrain=wmr.plane())
    d = wmr.Data(m, q=wmr.robot_place(m, 0.0, 0.0, 0.0))
    wmr.consistent_rates(m, d, ["theta_1", "theta_2", "phi_3"])

Named access: model.param, data.q, data.qd, data.qdd and data.u are Named vectors, views on the C
structs: v["alpha"] or v[6] reads and writes one value, np.asarray(v) is the array (no copy),
v.names the names. Everything that fails in the plant raises PlantError (its status named, the
last valid state kept); a bad argument raises ValueError with one line. docs/python.md has more.
"""
from __future__ import annotations

# the names the package has had (its modules' imports included), from the modules that now hold them
import math
import os
from typing import Mapping, Sequence

import numpy as np

from . import _wmr
from ._plant import (HOLDS, OBSERVABLES, Data, Model, Named, PlantError, Scenario, Terrain, applied_force,
                     consistent_rates, forward, observe, plane, robot, robot_place, solve_closure, status_name, step,
                     wheel)
from ._rollout import Batch, Rollout, rollout, rollout_batch
from ._scenario import load

__all__ = [
    "PlantError", "Named", "Model", "Data", "Scenario", "Rollout", "Batch", "load", "robot", "wheel", "plane",
    "step", "forward", "observe", "consistent_rates", "applied_force", "robot_place", "solve_closure",
    "rollout", "rollout_batch", "status_name", "HOLDS", "OBSERVABLES",
]

# defined in the package's modules, documented, pickled and printed as the package's own
for _name in __all__:
    _obj = globals()[_name]
    if getattr(_obj, "__module__", "").startswith(__name__ + "._") and _obj.__module__ != _wmr.__name__:
        _obj.__module__ = __name__
del _name, _obj
