"""wmr.gym.PlantEnv: the environment steps the plant exactly as a rollout of the same torques does."""
import numpy as np
import pytest

from conftest import PAPER, ROOT

import gymnasium  # noqa: F401  (the [gym] extra: tools/deps.sh installs it for make python-test)
import wmr  # noqa: E402
import wmr.gym  # noqa: E402


def _torques(n, nu):
    """A torque sequence that switches sign, as a controller's would (rear wheels, steering)."""
    t = np.arange(n)
    a = np.zeros((n, nu))
    a[:, 0] = 0.4 * np.where((t // 7) % 2 == 0, 1.0, -0.5)
    a[:, 1] = 0.3 * np.where((t // 5) % 2 == 0, 1.0, -0.8)
    if nu > 2:
        a[:, 2] = 0.05 * np.sin(0.3 * t)
    return a


def test_env_equals_the_rollout_bit_for_bit():
    env = wmr.gym.PlantEnv(PAPER, control_period=0.01)
    assert env.substeps == 10
    obs0, info = env.reset(seed=3)
    actions = _torques(40, env.model.nu)
    seen = [obs0]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        assert not terminated and not truncated and reward == 0.0 and info["status"] == "ok"
        seen.append(obs)
    sc = wmr.load(PAPER)
    r = wmr.rollout(sc.model, sc.data0, np.repeat(actions, env.substeps, axis=0), hold="zero", every=env.substeps)
    names = list(sc.model.coord_names)
    for j, ch in enumerate(env.channels):
        col = r.qd[:, names.index(ch[:-4])] if ch.endswith("_dot") else r.q[:, names.index(ch)]
        got = np.array([o[j] for o in seen])
        assert np.array_equal(got, col), f"channel {ch}: the env and the rollout differ"
    assert np.array_equal(np.asarray(env.data.q), r.q[-1]) and env.data.t == r.t[-1]


def test_spaces_and_sensor_channels():
    env = wmr.gym.PlantEnv(PAPER, max_torque=[5.0, 5.0, 2.0])
    assert env.channels == wmr.gym.SENSORS and "x_c" not in env.channels  # no onboard sensor gives x_c
    assert env.observation_space.shape == (16,) and env.action_space.shape == (3,)
    assert env.action_space.high.tolist() == [5.0, 5.0, 2.0]
    obs, _ = env.reset()
    assert env.observation_space.contains(obs)
    # the default episode is the scenario's duration
    assert env.max_episode_steps == wmr.load(PAPER).steps
    # Gymnasium's own checker of the API contract (spaces, reset/step signatures, seeding)
    from gymnasium.utils.env_checker import check_env
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its advice on unbounded spaces, not contract failures
        check_env(env, skip_render_check=True)


def test_seed_drives_only_the_noise():
    def run(seed, noise):
        env = wmr.gym.PlantEnv(PAPER, control_period=0.005, noise=noise)
        out = [env.reset(seed=seed)[0]]
        out += [env.step([0.2, 0.2, 0.0])[0] for _ in range(5)]
        return np.array(out)

    clean = run(1, None)
    assert np.array_equal(clean, run(2, None))              # a deterministic plant
    a, b, c = run(1, 1e-3), run(1, 1e-3), run(2, 1e-3)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert 1e-5 < np.std(a - clean) < 1e-2                  # the noise has the size asked for


def test_reward_and_termination():
    calls = []

    def reward(obs, action, data):
        calls.append(data.t)
        return -float(np.sum(np.square(action)))

    env = wmr.gym.PlantEnv(PAPER, control_period=0.002, reward=reward, max_episode_steps=3)
    env.reset()
    outs = [env.step([0.5, 0.5, 0.0]) for _ in range(3)]
    assert [o[1] for o in outs] == [-0.5, -0.5, -0.5] and calls == pytest.approx([0.002, 0.004, 0.006])
    assert [o[3] for o in outs] == [False, False, True]
    # a robot driven into a fall: terminated with the plant's status, the last valid state kept
    # (a tilt limit of 0.1 rad from upright, where the plant's default is 1.4)
    env = wmr.gym.PlantEnv(PAPER, control_period=0.01)
    env.model.max_tilt = 0.1
    env.reset()
    for k in range(400):
        obs, _, terminated, _, info = env.step([4.0, -4.0, 1.0])
        if terminated:
            break
    assert terminated and info["status"] == "fallen" and 0.0 < info["t"] < 4.0
    # the state is the last valid one, inside the period whose step failed
    assert k * env.substeps <= env.data.step < (k + 1) * env.substeps and env.data.t == info["t"]
    assert np.isfinite(obs).all()


def test_bad_arguments_say_what_is_wrong():
    with pytest.raises(ValueError, match="control_period: 0.0015 s is not a whole number"):
        wmr.gym.PlantEnv(PAPER, control_period=0.0015)
    with pytest.raises(ValueError, match="channels: unknown channel 'speed'"):
        wmr.gym.PlantEnv(PAPER, channels=["alpha", "speed"])
    env = wmr.gym.PlantEnv(PAPER)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0, 0, 0])
    env.reset()
    with pytest.raises(ValueError, match="action: 2 values, the robot has 3 inputs"):
        env.step([0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        env.step([0, np.nan, 0])


def test_the_wheel_observes_its_coordinates():
    env = wmr.gym.PlantEnv(ROOT / "rig" / "scenarios" / "paper_wheel.toml")
    names = list(env.model.coord_names)
    assert env.channels == tuple(names) + tuple(n + "_dot" for n in names)
