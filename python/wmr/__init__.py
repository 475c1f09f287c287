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

import math
import os
from typing import Mapping, Sequence

import numpy as np

from . import _wmr

__all__ = [
    "PlantError", "Named", "Model", "Data", "Scenario", "Rollout", "Batch", "load", "robot", "wheel", "plane",
    "step", "forward", "observe", "consistent_rates", "applied_force", "robot_place", "solve_closure",
    "rollout", "rollout_batch", "status_name", "HOLDS", "OBSERVABLES",
]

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


# ---- rollouts --------------------------------------------------------------------------------

# the scalar observables come from the library's one list of them (lib/wmr.h, WMR_OBSERVABLES)
_FIELDS = ("t", "q", "qd") + tuple(name for name, _unit, _meaning in _wmr.OBSERVABLES) + ("contact", "center", "slip")
_METRICS = ("energy_start", "max_slip_speed", "max_holonomic_residual", "max_nonholonomic_residual",
            "max_energy_balance_error", "max_kinetic_energy")


class Rollout:
    """One run's rows (row i is the state after step[i] steps; rows are every `every` steps and the
    last): t (R,), q and qd (R, nq), each of OBSERVABLES (ke, pe, energy, work, ...: (R,)), contact,
    center, slip (R, ncontact, 3); step (R,) the rows' step
    counts; u the inputs given; status (name), code, steps_done; the run's maxima as in wmr-sim's
    summary (max_slip_speed, ..., max_energy_balance_error, energy_start); data: the final state
    (the last valid one after an error). Rows a failed run did not reach are NaN."""

    def __init__(self, raw, names, u, every, index=None):
        sel = (lambda a: a[index]) if index is not None else (lambda a: a)
        for f in _FIELDS:
            setattr(self, f, sel(raw[f]))
        met = sel(raw["metrics"])
        for i, n in enumerate(_METRICS):
            setattr(self, n, float(met[i]))
        self.code = int(sel(raw["status"]))
        self.status = status_name(self.code)
        self.steps_done = int(sel(raw["steps_done"]))
        self.data = raw["final"][index if index is not None else 0]
        self.coord_names = names
        self.u = u
        self.every = every
        self.step = np.minimum(np.arange(self.t.shape[0], dtype=np.int64) * every, raw["_steps"])

    @property
    def ok(self):
        return self.code == 0

    def col(self, name):
        """A coordinate's column by name ("alpha"; "alpha_dot" for its rate)."""
        if name.endswith("_dot") and name[:-4] in self.coord_names:
            return self.qd[:, self.coord_names.index(name[:-4])]
        if name in self.coord_names:
            return self.q[:, self.coord_names.index(name)]
        raise ValueError(f"rollout: unknown coordinate '{name}' (known: {', '.join(self.coord_names)})")

    def __repr__(self):
        return f"<wmr.Rollout {len(self.t)} rows, status {self.status} after {self.steps_done} steps>"


def _hold_code(hold):
    if hold not in HOLDS:
        raise ValueError(f"hold: '{hold}' is not one of {', '.join(HOLDS)}")
    return HOLDS.index(hold)


def _inputs(model, u, hold, batch=None):
    a = np.asarray(u, dtype=np.float64)
    want = "(steps + 1, nu)" if hold == "linear" else "(steps, nu)"
    if a.ndim == 1 and model.nu == 1:
        a = a[:, None]
    if batch is None and a.ndim != 2:
        raise ValueError(f"u: expected shape {want}, got {a.shape}")
    if batch is not None and not (a.ndim == 2 or (a.ndim == 3 and a.shape[0] == batch)):
        raise ValueError(f"u: expected shape {want} or (N, {want[1:]} with N = {batch}, got {a.shape}")
    if a.shape[-1] != model.nu:
        raise ValueError(f"u: {a.shape[-1]} columns, the {model.kind_name} has {model.nu} inputs "
                         f"({', '.join(model.input_names)})")
    if hold == "linear" and a.shape[-2] < 1:
        raise ValueError("u: the linear hold needs steps + 1 >= 1 rows (the inputs at the step boundaries)")
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"u: non-finite value {a[idx]} at index {idx}")
    return np.ascontiguousarray(a)


def _every(every):
    e = int(every)
    if e < 1 or e != every:
        raise ValueError(f"every: {every} must be an integer >= 1")
    return e


def rollout(model: Model, data: Data, u, hold: str = "zero", every: int = 1, check: bool = True) -> Rollout:
    """A whole torque sequence in one C call (wmr-sim's loop, no per-step Python).

    u: (steps, nu) under hold="zero" (u[k] held over step k), (steps + 1, nu) under hold="linear"
    (the inputs at the step boundaries t_0 .. t_steps). data is not changed (the Rollout has the
    final state). PlantError when a step fails (its .result is the Rollout up to the last valid
    state); check=False returns that Rollout instead, with its status."""
    h = _hold_code(hold)
    _ok_model(model)
    a = _inputs(model, u, hold)
    e = _every(every)
    if model.input_hold != h:  # the hold asked for, whatever the model had
        model = model.copy()
        model.input_hold = h
    raw = _wmr.rollout(model, data, a, h, e)
    raw["_steps"] = a.shape[0] - h
    r = Rollout(raw, model.coord_names, a, e)
    if check and not r.ok:
        raise PlantError(r.code, "rollout", data=r.data, step=r.steps_done, result=r)
    return r


class Batch:
    """N runs: the Rollout fields with a leading axis N (rows a failed run did not reach are NaN),
    status (N,) names, code (N,), steps_done (N,), the maxima (N,) each, data: the N final
    states; batch[i] is run i as a Rollout."""

    def __init__(self, raw, names, u, every, n):
        self._raw = raw
        self._names = names
        self._u = u
        self._every = every
        for f in _FIELDS:
            setattr(self, f, raw[f])
        for i, m in enumerate(_METRICS):
            setattr(self, m, raw["metrics"][:, i])
        self.code = raw["status"].astype(int)
        self.status = [status_name(c) for c in self.code]
        self.steps_done = raw["steps_done"]
        self.data = raw["final"]
        self.n = n
        self.step = np.minimum(np.arange(self.t.shape[1], dtype=np.int64) * every, raw["_steps"])

    def __len__(self):
        return self.n

    def __getitem__(self, i):
        if not -self.n <= i < self.n:
            raise IndexError(i)
        i %= self.n
        u = self._u if self._u.ndim == 2 else self._u[i]
        return Rollout(self._raw, self._names, u, self._every, index=i)


def rollout_batch(model, data, u, params=None, hold: str = "zero", every: int = 1, threads: int = 1) -> Batch:
    """N rollouts on `threads` C++ threads with the GIL released.

    model: one Model or a list of N; data: one Data or a list of N (initial states); params: None,
    or a list of N {name: value} overlays (or an (N, np) array) applied to model, each run's initial
    observables recomputed (wmr_observe) under its parameters; u: (steps, nu) for every run or
    (N, steps, nu), (steps + 1) rows under hold="linear". N comes from whichever is a list. Runs
    that fail do not raise: see Batch.status. The results do not depend on threads."""
    h = _hold_code(hold)
    e = _every(every)
    models = list(model) if isinstance(model, (list, tuple)) else [model]
    datas = list(data) if isinstance(data, (list, tuple)) else [data]
    if params is not None:
        if len(models) != 1:
            raise ValueError("rollout_batch: params need one base model")
        base = models[0]
        plist = list(params) if not isinstance(params, np.ndarray) else params
        models = []
        for i, p in enumerate(plist):
            m = base.copy()
            if isinstance(p, Mapping):
                for k, v in p.items():
                    m.param[k] = v
            else:
                m.param.set(p)
            code = m.check()
            if code != 0:
                raise ValueError(f"params[{i}]: refused by the model ({status_name(code)})")
            models.append(m)
        if not models:
            raise ValueError("rollout_batch: params is empty")
    ns = {len(models), len(datas)} - {1}
    if len(ns) > 1:
        raise ValueError(f"rollout_batch: {len(models)} models and {len(datas)} data (one or N of each)")
    n = ns.pop() if ns else 1
    for m in models:
        _ok_model(m)
        if m.kind != models[0].kind:
            raise ValueError("rollout_batch: models of different kinds")
    if int(threads) < 1:
        raise ValueError(f"threads: {threads} must be >= 1")
    if any(m.input_hold != h for m in models):
        models = [m.copy() for m in models]
        for m in models:
            m.input_hold = h
    if params is not None:
        # the initial observables (spring energy, ...) under each run's own parameters
        ds = []
        for i, m in enumerate(models):
            d = datas[0 if len(datas) == 1 else i].copy()
            _check(_wmr.observe(m, d), f"params[{i}]: observe", d)
            ds.append(d)
        datas = ds
    m0 = models[0]
    a = np.asarray(u)
    if n == 1 and a.ndim == 3:
        n = a.shape[0]  # N torque sequences on one model and one initial state
    a = _inputs(m0, a, hold, batch=n)
    raw = _wmr.rollout_batch(models, datas, a, h, e, int(threads))
    raw["_steps"] = (a.shape[-2]) - h
    return Batch(raw, m0.coord_names, a, e, n)


# ---- scenarios -------------------------------------------------------------------------------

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
# the names of both models' coordinates and inputs, for Data made anywhere
_remember_names(robot())
_remember_names(wheel())
Scenario.__repr__ = lambda self: (f"<wmr.Scenario {self.model_name}: {self.steps} steps of {self.dt} s, "
                                  f"hold {self.hold}>")
