"""Plant errors raise PlantError with the last valid state; bad arguments raise one-line ValueErrors."""
import numpy as np
import pytest

import wmr
from conftest import PAPER


@pytest.fixture(scope="module")
def short():
    return wmr.load(PAPER, overrides={"solver.duration": 0.2})


def test_fall_raises_with_the_last_valid_state(short):
    sc = wmr.load(PAPER, overrides={"solver.duration": 3.0})
    # the rear wheels driven hard in opposite senses: the robot spins up until a wheel lies flat
    u = np.tile([40.0, -40.0, 0.0], (sc.steps, 1))
    with pytest.raises(wmr.PlantError) as ei:
        wmr.rollout(sc.model, sc.data0, u, every=1)
    e = ei.value
    assert e.status == "fallen" and "fallen" in str(e)
    # the library keeps the last valid state and marks it halted with the error
    assert 0 < e.step < sc.steps and e.data.step == e.step and e.data.status_name == "fallen"
    r = e.result
    assert r.steps_done == e.step and r.status == "fallen"
    # the kept state is the last row reached, and the rows past it are NaN
    assert np.asarray(e.data.q).tobytes() == r.q[e.step].tobytes()
    assert np.isnan(r.q[e.step + 1:]).all()
    # it is a valid state: the largest tilt of a wheel is within max_tilt, and the next step fails
    m = sc.model
    tilt = max(abs(e.data.q[f"u_{i}"] - np.pi / 2) for i in (1, 2, 3))
    assert tilt <= m.max_tilt
    d = e.data.copy()
    np.asarray(d.u)[:] = u[e.step]
    with pytest.raises(wmr.PlantError, match="halted"):
        wmr.step(m, d)
    d.status = 0  # re-armed, the same step fails the same way
    with pytest.raises(wmr.PlantError, match="fallen"):
        wmr.step(m, d)
    assert d.step == e.step and np.asarray(d.q).tobytes() == r.q[e.step].tobytes()  # left as it was
    # check=False returns the same run instead of raising
    r2 = wmr.rollout(sc.model, sc.data0, u, every=1, check=False)
    assert r2.status == "fallen" and r2.steps_done == e.step
    # in a batch the failed run is reported, not raised, and the other runs go on
    b = wmr.rollout_batch(sc.model, sc.data0, np.stack([u, sc.inputs(sc.times()[:sc.steps])]), threads=2)
    assert b.status == ["fallen", "ok"] and b.steps_done[0] == e.step and b.steps_done[1] == sc.steps


def one_line(excinfo):
    msg = str(excinfo.value)
    assert msg and "\n" not in msg
    return msg


def test_nan_torque(short):
    u = short.u()
    u[17, 1] = np.nan
    with pytest.raises(ValueError) as ei:
        wmr.rollout(short.model, short.data0, u)
    assert "non-finite" in one_line(ei) and "(17, 1)" in one_line(ei)


def test_wrong_shapes(short):
    m, d = short.model, short.data0
    with pytest.raises(ValueError) as ei:
        wmr.rollout(m, d, np.zeros((10, 2)))
    assert "3 inputs" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.rollout(m, d, np.zeros(10))
    assert "expected shape" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.rollout_batch(m, [d, d], np.zeros((3, 10, 3)))
    assert "N = 2" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.Data(m, q=np.zeros(5))
    assert "27 values" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.rollout(m, d, short.u(), hold="cubic")
    assert "hold" in one_line(ei)


def test_unknown_names(short):
    with pytest.raises(ValueError) as ei:
        wmr.robot({"k_9": 1.0})
    assert "unknown name 'k_9'" in one_line(ei)
    m = short.model
    with pytest.raises(ValueError) as ei:
        m.param["spring"] = 3
    assert "spring" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        short.data0.q["zeta"]
    assert "zeta" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.consistent_rates(m, short.data0, ["theta_1", "theta_2", "omega"])
    assert "omega" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.load(PAPER, overrides={"robot.k_9": 12})
    assert "unknown key 'robot.k_9'" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.load(PAPER, overrides={"robot.k_1": float("nan")})
    assert "not finite" in one_line(ei)


def test_bad_parameter_value():
    with pytest.raises(ValueError) as ei:
        wmr.wheel({"tube_radius": 0.5, "rim_radius": 0.2})  # a self-intersecting torus
    assert "refused" in one_line(ei)
    with pytest.raises(ValueError) as ei:
        wmr.robot({"k_1": np.inf})
    assert "not finite" in one_line(ei)


def test_step_refuses_parameters_check_refuses(short):
    # set through the view, past wmr.robot()'s check: step and forward refuse as rollout does,
    # and the state is left as it was
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.01})
    m, d = sc.model, sc.data0.copy()
    m.param["platform_mass"] = -1.0
    q0 = np.asarray(d.q).copy()
    for call in (wmr.step, wmr.forward):
        with pytest.raises(ValueError) as ei:
            call(m, d)
        assert "parameters refused" in one_line(ei)
    assert np.asarray(d.q).tobytes() == q0.tobytes() and d.step == 0
    m.param["platform_mass"] = 10.0
    wmr.step(m, d)
    assert d.step == 1


def test_named_views_are_built_once_and_stay_views(short):
    d = short.data0.copy()
    m = short.model
    assert d.q is d.q and d.qd is d.qd and m.param is m.param
    n = len(d.q)
    # by name, by index and by negative index: the same element, read and written in the struct
    d.qd["theta_1_dot"] = 0.25
    assert d.qd[d.qd.names.index("theta_1_dot")] == 0.25
    assert d.qd[-1] == d.qd[n - 1] and np.asarray(d.qd)[d.qd.names.index("theta_1_dot")] == 0.25
    # a copy has views of its own: writes to it do not reach the original
    e = d.copy()
    e.qd["theta_1_dot"] = 0.5
    assert d.qd["theta_1_dot"] == 0.25 and e.qd["theta_1_dot"] == 0.5 and e.q is not d.q
    # indices are keys for reading, not members: `in` asks for a name
    assert "theta_1" in d.q and 0 not in d.q
    for bad, msg in ((n, "out of range"), (-n - 1, "out of range"), ("zeta", "unknown name"), ([1], "")):
        with pytest.raises((ValueError, TypeError)) as ei:
            d.q[bad]
        assert msg in one_line(ei)
    with pytest.raises(ValueError) as ei:
        d.q[0] = float("nan")
    assert "not finite" in one_line(ei)
