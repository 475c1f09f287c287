"""wmr's plant objects: statuses and PlantError, Named views on the C structs, the models and their
data, the C calls (the package's namespace: wmr/__init__.py)."""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from . import _wmr

HOLDS = ("zero", "linear")
OBSERVABLES = _wmr.OBSERVABLES  # (name, unit, meaning) of each scalar observable: Data's and Rollout's
Terrain = _wmr.Terrain
Model = _wmr.Model
Data = _wmr.Data
Scenario = _wmr.Scenario


def status_name(code: int) -> str:
    """The library's snake_case name of a wmr_status ("ok", "fallen", ...)."""
    return _wmr.status_name(int(code))


class PlantError(RuntimeError):
    """The plant refused a step (or a setup call) with a wmr_status other than ok.

    status: its name ("fallen", "off_terrain", ...); code: its number; step: the step count of
    the last valid state (the failed step is step + 1); data: that state (a Data); result: for a
    rollout, the Rollout up to it (rows not reached are NaN)."""

    def __init__(self, code, what, data=None, step=None, result=None):
        self.code = int(code)
        self.status = status_name(self.code)
        self.data = data
        self.step = step
        self.result = result
        at = f" after step {step} (t = {data.t:.6f} s)" if data is not None and step is not None else ""
        super().__init__(f"{what}: {self.status}{at}")


def _check(code, what, data=None):
    if code != 0:
        raise PlantError(code, what, data=data.copy() if data is not None else None,
                         step=data.step if data is not None else None)


class Named:
    """A vector with names: a view on a C struct's array (writes go to the struct)."""

    __slots__ = ("_a", "names", "_index", "_lookup", "_what")

    def __init__(self, array, names, what):
        self._a = array
        self.names = tuple(names)
        self._index = {n: i for i, n in enumerate(self.names)}
        # one dict for every valid key, names and indices (negative too): a read is one lookup
        n = len(self.names)
        self._lookup = dict(self._index)
        self._lookup.update({i: i for i in range(n)})
        self._lookup.update({i - n: i for i in range(n)})
        self._what = what

    def index(self, key) -> int:
        if isinstance(key, str):
            if key not in self._index:
                raise ValueError(f"{self._what}: unknown name '{key}' (known: {', '.join(self.names)})")
            return self._index[key]
        i = int(key)
        if not -len(self.names) <= i < len(self.names):
            raise ValueError(f"{self._what}: index {i} out of range (0..{len(self.names) - 1})")
        return i % len(self.names)

    def __getitem__(self, key):
        try:
            i = self._lookup[key]
        except (KeyError, TypeError):  # TypeError: unhashable; index() says what is wrong
            i = self.index(key)
        return self._a.item(i)  # a Python float, without a numpy scalar between

    def __setitem__(self, key, value):
        try:
            i = self._lookup[key]
        except (KeyError, TypeError):
            i = self.index(key)
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{self._what}['{self.names[i]}']: {v} is not finite")
        self._a[i] = v

    def __len__(self):
        return len(self.names)

    def __iter__(self):
        return iter(self.names)

    def __contains__(self, key):
        return key in self._index

    def __array__(self, dtype=None, copy=None):
        return self._a if dtype is None else self._a.astype(dtype)

    def keys(self):
        return self.names

    def items(self):
        return [(n, float(self._a[i])) for i, n in enumerate(self.names)]

    def to_dict(self):
        return dict(self.items())

    def __repr__(self):
        return f"Named({self.to_dict()!r})"

    def set(self, values):
        """Set from an array of len(self) or from a {name: value} mapping."""
        if isinstance(values, Mapping):
            for k, v in values.items():
                self[k] = v
            return
        a = _vector(values, len(self), self._what)
        self._a[:] = a


def _vector(v, n, what):
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (n,):
        raise ValueError(f"{what}: expected {n} values, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: non-finite value at index {int(np.flatnonzero(~np.isfinite(a))[0])}")
    return np.ascontiguousarray(a)


# ---- names on the C objects ------------------------------------------------------------------

# The Named views are built once per object and kept in its __dict__: a view on the struct's
# array stays valid for the object's life (its arrays never move), and building one (the names,
# the index, the array from the extension) costs ~10 us, a read through it ~0.3 us.
def _model_param(self):
    v = self.__dict__.get("_named_param")
    if v is None:
        v = self.__dict__["_named_param"] = Named(self.param_array, self.param_names, "param")
    return v


def _data_named(attr, what):
    key = "_named_" + attr

    def get(self):
        v = self.__dict__.get(key)
        if v is not None:
            return v
        names = _DATA_NAMES.get((self.kind, self.nq))
        if names is None:
            raise ValueError("data: unknown model kind")
        if attr in ("u_array", "u_end_array"):
            names = names[1]
        else:
            names = names[0] if attr != "qd_array" else [n + "_dot" for n in names[0]]
        v = self.__dict__[key] = Named(getattr(self, attr), names, what)
        return v
    return property(get)


_DATA_NAMES = {}


def _remember_names(m):
    _DATA_NAMES[(m.kind, m.nq)] = (m.coord_names, m.input_names)
    return m


Model.param = property(_model_param, doc="the parameters by name (Named view on wmr_model.param)")
Model.data = lambda self, q=None, qd=None: Data(self, q, qd)
Model.kind_name = property(lambda self: {1: "wheel", 2: "robot"}[self.kind])
Model.__repr__ = lambda self: f"<wmr.Model {self.kind_name}: nq={self.nq} nc={self.nc} nu={self.nu} dt={self.dt}>"
Data.q = _data_named("q_array", "q")
Data.qd = _data_named("qd_array", "qd")
Data.qdd = _data_named("qdd_array", "qdd")
Data.u = _data_named("u_array", "u")
Data.u_end = _data_named("u_end_array", "u_end")
Data.status_name = property(lambda self: status_name(self.status))
Data.__repr__ = lambda self: f"<wmr.Data t={self.t} step={self.step} status={status_name(self.status)}>"


def _by_name(v, names, what):
    if isinstance(v, Mapping):
        a = np.zeros(len(names))
        for k, x in v.items():
            if k not in names:
                raise ValueError(f"{what}: unknown name '{k}' (known: {', '.join(names)})")
            a[names.index(k)] = x
        return a
    return v


# Data(model, q=None, qd=None): q, qd arrays or {name: value}; the state set by wmr_data_reset
_c_data_init = Data.__init__


def _data_init(self, model, q=None, qd=None):
    _remember_names(model)
    qa = np.zeros(model.nq) if q is None else _vector(_by_name(q, model.coord_names, "q"), model.nq, "q")
    qda = np.zeros(model.nq) if qd is None else _vector(
        _by_name(qd, [n + "_dot" for n in model.coord_names], "qd"), model.nq, "qd")
    _c_data_init(self, model, qa, qda)


Data.__init__ = _data_init


# ---- models ----------------------------------------------------------------------------------

def plane(z0: float = 0.0, slope_x: float = 0.0, slope_y: float = 0.0) -> Terrain:
    """A plane terrain z = z0 + slope_x x + slope_y y."""
    return _wmr.plane(float(z0), float(slope_x), float(slope_y))


def _make(builder, params, terrain, what):
    if terrain is None:
        terrain = plane()
    m = builder(terrain, None)
    if params:
        p = m.param
        for k, v in dict(params).items():
            p[k] = v
        code = m.check()
        if code != 0:
            raise ValueError(f"{what}: parameters refused ({status_name(code)}: a value out of its range)")
    return _remember_names(m)


def robot(params: Mapping[str, float] | None = None, terrain: Terrain | None = None) -> Model:
    """The three-wheeled robot (wmr_model_robot): default parameters, overridden by name."""
    return _make(_wmr.model_robot, params, terrain, "robot")


def wheel(params: Mapping[str, float] | None = None, terrain: Terrain | None = None) -> Model:
    """One torus wheel (wmr_model_wheel): default parameters, overridden by name."""
    return _make(_wmr.model_wheel, params, terrain, "wheel")


# ---- the C calls -----------------------------------------------------------------------------

def _coord_indices(model, names, what):
    out = []
    for k in names:
        if isinstance(k, str):
            if k not in model.coord_names:
                raise ValueError(f"{what}: unknown coordinate '{k}' (known: {', '.join(model.coord_names)})")
            out.append(model.coord_names.index(k))
        else:
            i = int(k)
            if not 0 <= i < model.nq:
                raise ValueError(f"{what}: coordinate index {i} out of range (0..{model.nq - 1})")
            out.append(i)
    return out


def _ok_model(model):
    code = model.check()
    if code != 0:
        raise ValueError(f"model: parameters refused ({status_name(code)})")


def step(model: Model, data: Data) -> None:
    """One fixed step (wmr_step) with data.u held; PlantError if refused (data keeps its state);
    ValueError if the model's parameters are out of their ranges (model.check(), as rollout)."""
    _ok_model(model)
    _check(_wmr.step(model, data), "step", data)


def forward(model: Model, data: Data) -> None:
    """Accelerations and multipliers at the current state (data.qdd, data.lambda_); ValueError
    for a model whose parameters model.check() refuses."""
    _ok_model(model)
    _check(_wmr.forward(model, data), "forward", data)


def observe(model: Model, data: Data) -> None:
    """Refresh data's observables from (q, qd)."""
    _check(_wmr.observe(model, data), "observe", data)


def consistent_rates(model: Model, data: Data, given: Sequence) -> None:
    """Solve the rates not in given (coordinate names or indices, nq - nc of them) so Psi qd = 0."""
    idx = _coord_indices(model, given, "consistent_rates")
    if len(idx) != model.nq - model.nc:
        raise ValueError(f"consistent_rates: {len(idx)} given rates, the model needs {model.nq - model.nc}")
    _check(_wmr.consistent_rates(model, data, idx), "consistent_rates", data)


def applied_force(model: Model, data: Data) -> np.ndarray:
    code, Q = _wmr.applied_force(model, data)
    _check(code, "applied_force")
    return Q


def robot_place(model: Model, x_c: float, y_c: float, gamma: float, joints=None) -> np.ndarray:
    """q (27,) placing the robot by x_c, y_c, yaw gamma and joints (theta_1, theta_2, theta_3,
    delta_1, delta_2, phi_3; None: zero), the closure solved (wmr_robot_place)."""
    if model.kind != 2:
        raise ValueError("robot_place: the model is not the robot")
    for n, v in (("x_c", x_c), ("y_c", y_c), ("gamma", gamma)):
        if not np.isfinite(v):
            raise ValueError(f"robot_place: {n} = {v} is not finite")
    j = None if joints is None else _vector(joints, 6, "robot_place: joints")
    code, q = _wmr.robot_place(model, float(x_c), float(y_c), float(gamma), j)
    _check(code, "robot_place")
    return q


def solve_closure(model: Model, q, unknown: Sequence) -> np.ndarray:
    """q with the holonomic constraints solved for the coordinates in unknown (names or indices)."""
    idx = _coord_indices(model, unknown, "solve_closure")
    code, out = _wmr.solve_closure(model, _vector(q, model.nq, "q"), idx)
    _check(code, "solve_closure")
    return out


# the names of both models' coordinates and inputs, for Data made anywhere
_remember_names(robot())
_remember_names(wheel())
