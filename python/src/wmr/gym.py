"""A Gymnasium environment over the plant (pip install "wmr[gym]"): reset(seed), step(action).

    import wmr.gym
    env = wmr.gym.PlantEnv("rig/scenarios/paper_wmr.toml", control_period=0.01)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step([0.3, 0.3, 0.0])

The observation is what a real robot's firmware reads, not the plant's 27 coordinates: by default
the encoders of the three actuated joints (theta_1, theta_2, phi_3), the rear wheels' tilt sensors
(delta_1, delta_2) and an IMU (alpha, beta, gamma), each angle with its rate (SENSORS; docs/fit.md
names the same set for a partial log). Any coordinate or NAME_dot rate can be asked for instead.
The action is the torques (the model's inputs, N m), held over one control period of whole plant
steps, as a controller's command is: the steps are wmr.step's, so a run equals wmr.rollout of the
same torques repeated per plant step, bit for bit (python/tests/test_gym.py). The reward is the
user's: reward(obs, action, data) -> float, 0 when not given. The plant itself is deterministic;
the seed drives only the optional sensor noise (noise: one standard deviation per channel).
"""
from __future__ import annotations

import math
import os
from typing import Callable, Sequence

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # one line, naming the extra, in place of a traceback from deep inside
    raise ImportError('wmr.gym needs Gymnasium: pip install "wmr[gym]" (or "./python[gym]" in the '
                      "repository)") from e

from ._plant import PlantError, Scenario, step
from ._scenario import load

# (name, what it stands for); "NAME_dot" is the rate of coordinate NAME
SENSORS = ("theta_1", "theta_1_dot", "theta_2", "theta_2_dot", "phi_3", "phi_3_dot",
           "delta_1", "delta_1_dot", "delta_2", "delta_2_dot",
           "alpha", "alpha_dot", "beta", "beta_dot", "gamma", "gamma_dot")


def _channel_index(names, ch):
    """(is_rate, index) of a channel "NAME" or "NAME_dot"."""
    if ch in names:
        return False, names.index(ch)
    if ch.endswith("_dot") and ch[:-4] in names:
        return True, names.index(ch[:-4])
    raise ValueError(f"channels: unknown channel '{ch}' (a coordinate or NAME_dot: {', '.join(names)})")


class PlantEnv(gymnasium.Env):
    """The scenario's plant as an environment: its model, terrain and initial state.

    scenario: a path (loaded with wmr.load and overrides) or a wmr.Scenario.
    control_period: seconds per env step, a whole number of the scenario's solver.dt (default one).
    channels: the observation's channels (default SENSORS; the wheel model has no such joints:
    every coordinate and rate, when the model lacks one of them). max_torque: the action space's bound, a number or one per input (default
    unbounded); an action outside it is applied as given, as Gymnasium leaves clipping to wrappers.
    noise: sensor noise, one standard deviation per channel or one for all (default none).
    max_episode_steps: truncation (default: the scenario's solver.duration).
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario, control_period: float | None = None, channels: Sequence[str] | None = None,
                 reward: Callable | None = None, max_torque=None, noise=None, overrides=None,
                 max_episode_steps: int | None = None):
        sc = scenario if isinstance(scenario, Scenario) else load(os.fspath(scenario), overrides)
        self.model = sc.model
        self.model.input_hold = 0  # the command held over the period: the zero-order hold
        self._data0 = sc.data0
        dt = self.model.dt
        period = dt if control_period is None else float(control_period)
        n = round(period / dt)
        if n < 1 or not math.isclose(n * dt, period, rel_tol=1e-9, abs_tol=0.0):
            raise ValueError(f"control_period: {period} s is not a whole number of the plant's dt = {dt} s")
        self.substeps = n
        self.control_period = n * dt
        names = list(self.model.coord_names)
        if channels is None:
            full = all(c.removesuffix("_dot") in names for c in SENSORS)
            channels = SENSORS if full else tuple(names) + tuple(n + "_dot" for n in names)
        self.channels = tuple(channels)
        self._idx = [_channel_index(names, c) for c in self.channels]
        self._reward = reward
        nu = self.model.nu
        lim = np.full(nu, np.inf) if max_torque is None else np.broadcast_to(np.asarray(max_torque, float), (nu,))
        if not (lim > 0).all():
            raise ValueError(f"max_torque: {max_torque} must be > 0")
        self.action_space = spaces.Box(-lim, lim, shape=(nu,), dtype=np.float64)
        k = len(self.channels)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(k,), dtype=np.float64)
        sd = np.zeros(k) if noise is None else np.broadcast_to(np.asarray(noise, float), (k,)).copy()
        if not (np.isfinite(sd).all() and (sd >= 0).all()):
            raise ValueError(f"noise: {noise} must be finite and >= 0")
        self._noise = sd
        self.max_episode_steps = (max_episode_steps if max_episode_steps is not None
                                  else max(1, sc.steps // n))
        self.data = None
        self._steps = 0

    def _obs(self):
        q, qd = np.asarray(self.data.q), np.asarray(self.data.qd)
        o = np.array([qd[i] if rate else q[i] for rate, i in self._idx], dtype=np.float64)
        if self._noise.any():
            o += self.np_random.normal(0.0, 1.0, o.shape) * self._noise
        return o

    def _info(self, status="ok"):
        d = self.data
        return {"t": d.t, "status": status, "energy": d.energy, "work": d.work, "slip_speed": d.slip_speed,
                "residual_holonomic": d.residual_holonomic}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.data = self._data0.copy()
        self._steps = 0
        return self._obs(), self._info()

    def step(self, action):
        if self.data is None:
            raise RuntimeError("step: call reset() first")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (self.model.nu,):
            raise ValueError(f"action: {a.shape[0]} values, the {self.model.kind_name} has {self.model.nu} inputs "
                             f"({', '.join(self.model.input_names)})")
        if not np.isfinite(a).all():
            raise ValueError(f"action: non-finite value {a[~np.isfinite(a)][0]}")
        self.data.u.set(a)
        self.data.u_end.set(a)
        status = "ok"
        try:
            for _ in range(self.substeps):
                step(self.model, self.data)
        except PlantError as e:  # the plant stopped (fallen, singular, ...): data keeps its last valid state
            status = e.status
        self._steps += 1
        obs = self._obs()
        reward = 0.0 if self._reward is None else float(self._reward(obs, a, self.data))
        terminated = status != "ok"
        truncated = not terminated and self._steps >= self.max_episode_steps
        return obs, reward, terminated, truncated, self._info(status)
