"""A rollout through Python is wmr-sim's run, bit for bit; a batch is its runs done one by one."""
import numpy as np
import pytest

import wmr
from conftest import PAPER


def same_bits(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("overrides", [{}, {"inputs.hold": "zero"}], ids=["own_hold", "zero_hold"])
def test_paper_wmr_equals_wmr_sim(run_sim, overrides):
    header, rows, summary = run_sim(overrides)
    sc = wmr.load(PAPER, overrides=overrides)
    r = sc.rollout()  # the scenario's inputs, hold and output.every, as wmr-sim applies them
    assert r.ok and r.steps_done == sc.steps == 20000
    assert summary["input_hold"] == sc.hold
    csv = np.array(rows)
    assert csv.shape[0] == len(r.t)
    col = {name: csv[:, i] for i, name in enumerate(header)}
    m = sc.model
    checked = set()

    def eq(name, ours):
        assert same_bits(col[name], ours), f"column {name} differs from wmr-sim"
        checked.add(name)

    eq("t", r.t)
    for i, n in enumerate(m.coord_names):
        eq(n, r.q[:, i])
        eq(n + "_dot", r.qd[:, i])
    for k in range(m.ncontact):
        s = str(k + 1)
        for j, ax in enumerate("xyz"):
            eq(f"{ax}w{s}", r.center[:, k, j])
            eq(f"{ax}c{s}", r.contact[:, k, j])
            eq(f"slip_{ax}{s}", r.slip[:, k, j])
    for n, _unit, _meaning in wmr.OBSERVABLES:  # the CSV's scalars are the table's, but slip_speed
        if n != "slip_speed":
            eq(n, getattr(r, n))
    # tau_i of a row: the scenario's inputs at its time (rig/runtime/inputs.c), the samples the run was given
    assert same_bits(r.u[r.step[:-1]], sc.inputs(r.t[:-1]))
    for i in range(m.nu):
        eq(f"tau_{i + 1}", sc.inputs(r.t)[:, i])
    assert checked == set(header), f"columns not compared: {set(header) - checked}"
    # the summary's figures: the same metrics code (rig/runtime/plant.c)
    assert summary["status"] == r.status == "ok"
    assert summary["steps"] == r.steps_done
    for k in ("energy_start", "max_kinetic_energy"):
        assert summary[k] == getattr(r, k), k
    for k in ("max_slip_speed", "max_holonomic_residual", "max_nonholonomic_residual", "max_energy_balance_error"):
        assert summary[k] == float(f"{getattr(r, k):.6e}"), k  # printed with %.6e
    assert summary["energy_end"] == r.data.energy and summary["work"] == r.data.work
    for i, n in enumerate(m.coord_names):
        assert summary["final_state"][n] == r.data.q[n]
        assert summary["final_state"][n + "_dot"] == r.data.qd[n + "_dot"]


def test_observables_one_meaning():
    """pe is gravity only and energy adds the tilt springs (lib/wmr.h, WMR_OBSERVABLES), in the
    rollout's rows as in the final Data."""
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.5})
    r = sc.rollout()
    assert r.ok
    names = [n for n, _unit, _meaning in wmr.OBSERVABLES]
    assert names[:4] == ["ke", "pe", "energy", "work"] and "slip_speed" in names
    d, m = r.data, sc.model
    for n in names:
        assert getattr(r, n)[-1] == getattr(d, n), n
    springs = 0.5 * (m.param["k_1"] * d.q["delta_1"] ** 2 + m.param["k_2"] * d.q["delta_2"] ** 2)
    assert springs > 0
    assert abs(d.energy - (d.ke + d.pe + springs)) <= 1e-12 * abs(d.energy)


def test_every_row_is_the_state_after_its_step():
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.05})
    full = sc.rollout(every=1)
    sub = sc.rollout(every=7)
    assert list(sub.step) == list(range(0, 50, 7)) + [50]
    assert same_bits(sub.q, full.q[sub.step]) and same_bits(sub.energy, full.energy[sub.step])
    assert same_bits(full.t, np.arange(51) * sc.dt)


def test_python_steps_equal_the_c_rollout():
    """wmr.step one call at a time is the rollout's step (the same C function, the same bits)."""
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.02})
    u = sc.u()
    r = sc.rollout(every=1)
    m, d = sc.model, sc.data0
    m.input_hold = wmr.HOLDS.index(sc.hold)  # what the rollout sets on its copy of the model
    for k in range(sc.steps):
        np.asarray(d.u)[:] = u[k]
        if sc.hold == "linear":
            np.asarray(d.u_end)[:] = u[k + 1]
        wmr.step(m, d)
        assert same_bits(d.q, r.q[k + 1]) and same_bits(d.qd, r.qd[k + 1])
    assert d.step == sc.steps and d.work == r.work[-1]


def cases(n):
    return [{"k_1": 16.2376 * (0.5 + 0.25 * i), "c_2": 0.574 * (1 + 0.1 * i)} for i in range(n)]


def test_batch_equals_sequential():
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.5})
    u = sc.u()
    b = wmr.rollout_batch(sc.model, sc.data0, u, params=cases(4), hold=sc.hold, every=10, threads=1)
    assert len(b) == 4 and all(s == "ok" for s in b.status)
    for i, p in enumerate(cases(4)):
        # the same case built the other way: a scenario with the parameters overridden
        sci = wmr.load(PAPER, overrides={"solver.duration": 0.5, **{f"robot.{k}": v for k, v in p.items()}})
        r = wmr.rollout(sci.model, sci.data0, sci.u(), hold=sci.hold, every=10)
        for f in ("t", "q", "qd", "energy", "work", "slip_speed", "contact", "residual_velocity"):
            assert same_bits(getattr(b, f)[i], getattr(r, f)), (i, f)
        assert b.max_energy_balance_error[i] == r.max_energy_balance_error
        assert same_bits(b[i].q, r.q)
    # the stiffness changes the motion: the runs are not one run four times
    assert not same_bits(b.q[0], b.q[3])


def test_batch_threads_do_not_change_bits():
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.3})
    d0 = sc.data0
    datas = []
    for i in range(5):  # initial states: the robot placed at five yaws, at rest
        m = sc.model
        q = wmr.robot_place(m, 4.5, 1.83, 0.0066 + 0.05 * i)
        datas.append(wmr.Data(m, q=q))
    us = np.stack([sc.u() * (1 + 0.1 * i) for i in range(5)])
    b1 = wmr.rollout_batch(sc.model, datas, us, hold=sc.hold, threads=1, every=5)
    b2 = wmr.rollout_batch(sc.model, datas, us, hold=sc.hold, threads=2, every=5)
    for f in ("t", "q", "qd", "energy", "work", "contact", "slip", "center"):
        assert same_bits(getattr(b1, f), getattr(b2, f)), f
    assert list(b1.status) == list(b2.status) == ["ok"] * 5
    assert d0.step == 0  # the inputs are not changed


def test_holds():
    sc = wmr.load(PAPER, overrides={"solver.duration": 0.3})
    m, d = sc.model, sc.data0
    n = sc.steps
    # constant torques: the ramp from u to u is u, so the two holds give the same bits
    const = np.tile([-0.35, -0.5, 0.1], (n + 1, 1))
    z, lin = wmr.rollout(m, d, const[:-1]), wmr.rollout(m, d, const, hold="linear")
    assert same_bits(z.q, lin.q) and same_bits(z.work, lin.work)
    # a ramp: the linear hold differs from the zero hold and is closer to a run at dt / 4 (the
    # zero hold is first order in dt for a ramp, the linear one keeps RK4's order)
    t = sc.times()
    tt = np.arange(n + 1) * sc.dt
    ramp = np.stack([-0.35 + 2.0 * tt, -0.5 - 2.0 * tt, 0.5 * tt], axis=1)
    z, lin = wmr.rollout(m, d, ramp[:-1]), wmr.rollout(m, d, ramp, hold="linear")
    assert not same_bits(z.q, lin.q)
    fine = m.copy()
    fine.dt = sc.dt / 4
    tf = np.arange(4 * n + 1) * fine.dt
    rf = wmr.rollout(fine, d, np.stack([-0.35 + 2.0 * tf, -0.5 - 2.0 * tf, 0.5 * tf], axis=1), hold="linear")
    ref = rf.q[-1]
    ez, el = np.abs(z.q[-1] - ref).max(), np.abs(lin.q[-1] - ref).max()
    assert el < ez / 100, (el, ez)
    # the linear hold's shape: steps + 1 rows
    with pytest.raises(ValueError, match="expected shape"):
        wmr.rollout(m, d, ramp[:, :, None], hold="linear")
    assert len(t) == (n + 1 if sc.hold == "linear" else n)
