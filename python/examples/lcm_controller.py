#!/usr/bin/env python3
"""A controller for wmr-rig over LCM in lockstep, in Python: wmr.lcm's types and the lcm package.

    wmr-rig rig/scenarios/rig_hills.toml --clock lockstep --duration 5 --out out/rig &
    python3 python/examples/lcm_controller.py --duration 5

The lockstep protocol (docs/rig.md, Clocks): the rig repeats its initial state on WMR_STATE every
100 ms until the first command; then each accepted command on WMR_COMMAND advances the plant one
period and is answered by the new state, whose cmd_seq is the command's seq. So: wait for a state,
then per step compute the torques from the last state, send them with the next seq, and wait for
the state that echoes it. The law: the two rear wheels held at --wheel-rate (a P law on
theta_1_dot, theta_2_dot), the steering joint phi_3 held at 0 (PD), every torque within --limit.
The rig's commands.csv (--out) replays the run in wmr-sim --commands, bit for bit.
"""
import argparse
import os
import sys
import time

import lcm

import wmr
import wmr.lcm as wl


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=5.0, help="plant time to drive [s] (the rig's --duration)")
    ap.add_argument("--rate", type=float, default=1000.0, help="the rig's --rate [Hz]: one command per period")
    ap.add_argument("--wheel-rate", type=float, default=-4.0, help="the rear wheels' rate [rad/s]")
    ap.add_argument("--limit", type=float, default=2.0, help="largest torque sent [N m] (the rig rejects above its --torque-limit)")
    ap.add_argument("--lcm", default=None, help="LCM URL (default: LCM_DEFAULT_URL, else LCM's default)")
    ap.add_argument("--prefix", default="WMR_", help="the rig's channel prefix")
    ap.add_argument("--timeout", type=float, default=5.0, help="how long to wait for the rig's answer [s]")
    a = ap.parse_args(argv)
    if not (a.duration > 0 and a.rate > 0 and a.limit > 0 and a.timeout > 0):
        ap.error("--duration, --rate, --limit and --timeout must be positive")

    m = wmr.robot()  # the robot's coordinate order and input joints, as the rig's state carries them
    i1, i2, i3 = m.input_coords
    last = {}
    lc = lcm.LCM(a.lcm) if a.lcm else lcm.LCM()
    lc.subscribe(a.prefix + "STATE", lambda ch, data: last.update(s=wl.state_t.decode(data)))

    def wait(cond, what):
        end = time.monotonic() + a.timeout
        while not ("s" in last and cond(last["s"])):
            if time.monotonic() > end:
                t = last["s"].t if "s" in last else 0.0
                raise SystemExit(f"lcm_controller: no {what} from the rig within {a.timeout} s (plant t = {t:.3f} s)")
            lc.handle_timeout(50)
        return last["s"]

    s = wait(lambda s: True, "state")
    if s.nq != m.nq or s.nu != m.nu:
        raise SystemExit(f"lcm_controller: the rig's state has nq = {s.nq}, nu = {s.nu}: not the robot ({m.nq}, {m.nu})")
    session = time.time_ns() ^ os.getpid()  # a new boot id per process (docs/rig.md, Safety)
    steps = round(a.duration * a.rate)
    clip = lambda x: max(-a.limit, min(a.limit, x))
    for seq in range(steps):
        tau = [clip(3.0 * (a.wheel_rate - s.qd[i1])), clip(3.0 * (a.wheel_rate - s.qd[i2])),
               clip(-20.0 * s.q[i3] - 2.0 * s.qd[i3])]
        c = wl.command_t()
        c.utime, c.seq, c.session, c.nu, c.tau, c.mode = time.monotonic_ns() // 1000, seq, session, 3, tau, c.MODE_TORQUE
        lc.publish(a.prefix + "COMMAND", c.encode())
        s = wait(lambda s, seq=seq: s.cmd_seq >= seq, f"answer to command {seq}")
    # a clean end, as firmware's: zero torque (the rig has stopped at --duration already)
    c = wl.command_t()
    c.utime, c.seq, c.session, c.nu, c.tau, c.mode = time.monotonic_ns() // 1000, steps, session, 3, [0.0] * 3, c.MODE_IDLE
    lc.publish(a.prefix + "COMMAND", c.encode())
    x, y = s.q[m.coord_names.index("x_c")], s.q[m.coord_names.index("y_c")]
    print(f"lcm_controller: {steps} steps, t = {s.t:.3f} s, status {s.status_name}, platform at ({x:.4f}, {y:.4f}) m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
