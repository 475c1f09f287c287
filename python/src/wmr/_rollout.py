"""wmr's rollouts: a whole torque sequence in one C call, or N of them on threads (Rollout, Batch)."""
from __future__ import annotations

from typing import Mapping

import numpy as np

from . import _wmr
from ._plant import HOLDS, Data, Model, PlantError, _check, _ok_model, status_name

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
