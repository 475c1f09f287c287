#!/usr/bin/env python3
"""A stand-in for the rig's three ODrive axes, to test tests/odrive_host.py without the rig.

usage: tests/odrive_fake.py [--interface socketcand|socketcan|virtual] [--host H] [--port P]
                            [--channel vcan0] [--protocol 0.6|0.5] [--duration S] [--fault NAME]

Not the plant: a few lines per rule of rig/odrive/odrive_can.h that the host script relies on, decoding
and encoding with the same DBC: heartbeats (10 Hz) and Get_Encoder_Estimates (--encoder-rate,
default 50 Hz) of nodes 0, 1, 2; Set_Axis_State 3 reports state 4, then 7, for half of --calib-s
each (the firmware's sequence; 0.6: Procedure_Result BUSY) and then IDLE with SUCCESS; Set_Controller_Mode, Set_Limits, Set_Input_Vel,
Set_Input_Pos are taken as the ODrive takes them; in CLOSED_LOOP_CONTROL a velocity-controlled
axis follows its setpoint with a 0.2 s lag (and a little noise), a position-controlled one goes to
its setpoint; the watchdog (--watchdog, 0.1 s) latches WATCHDOG_TIMER_EXPIRED and IDLE when an
axis in closed loop hears nothing for longer. --fault makes it misbehave in one way, for the host
script's self-test (tests/odrive_host_selftest.py): calib_stuck (calibration never ends),
no_closed_loop (state 8 refused), error_bit (node 1 latches ESTOP_REQUESTED 1 s into closed
loop), slow (drives reach 80 % of the setpoint), drift (steering holds 0.05 rev off),
traj_flag (Trajectory_Done_Flag 0).
"""
import argparse
import os
import random
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
FAULTS = ("none", "calib_stuck", "no_closed_loop", "error_bit", "slow", "drift", "traj_flag")
ERR_WATCHDOG = {"0.6": 0x01000000, "0.5": 0x00000800}
ERR_ESTOP = {"0.6": 0x02000000, "0.5": 0x00004000}


class Axis:
    def __init__(self, node):
        self.node = node
        self.state, self.error, self.proc = 1, 0, 0
        self.chain, self.step = [], 0.0  # calibration steps still to run, the current one's length
        self.since = self.last_feed = 0.0
        self.control_mode, self.input_mode = 1, 1
        self.vel_limit = 2.0
        self.input_vel = self.input_pos = 0.0
        self.pos, self.vel = 0.0, 0.0
        self.closed_since = None


class Fake:
    def __init__(self, bus, db, args, stop=None):
        self.bus, self.db, self.a = bus, db, args
        self.stop = stop or threading.Event()
        self.axes = {n: Axis(n) for n in (0, 1, 2)}
        self.by_id = {m.frame_id: m for m in db.messages}
        self.rng = random.Random(1)

    def send(self, node, name, **sig):
        import can
        m = self.db.get_message_by_name(f"Axis{node}_{name}")
        self.bus.send(can.Message(arbitration_id=m.frame_id, data=m.encode(sig), is_extended_id=False))

    def handle(self, msg, now):
        m = self.by_id.get(msg.arbitration_id)
        node, cmd = msg.arbitration_id >> 5, msg.arbitration_id & 0x1F
        if m is None or node not in self.axes or msg.is_remote_frame or len(msg.data) == 0:
            return
        x = self.axes[node]
        sig = m.decode(bytes(msg.data) + bytes(m.length - len(msg.data)), decode_choices=False)
        x.last_feed = now
        if cmd == 0x07:
            want = int(sig["Axis_Requested_State"])
            if want == 8 and (x.error or self.a.fault == "no_closed_loop"):
                return
            if want in (1, 3, 4, 6, 7, 8):
                if x.state in (3, 4, 6, 7) and want != x.state:
                    x.proc = 2  # CANCELLED
                # the firmware's task chain: 3 runs 4 (MOTOR_CALIBRATION), then 7, half of calib_s each
                x.state, x.since = (4 if want == 3 else want), now
                x.chain = [7] if want == 3 else []
                x.step = self.a.calib_s / 2 if want == 3 else self.a.calib_s
                x.proc = 1 if want in (3, 4, 6, 7) else x.proc
                if want == 8:
                    x.input_pos, x.closed_since = x.pos, now
                else:
                    x.input_vel, x.closed_since = 0.0, None
        elif cmd == 0x0B:
            x.control_mode, x.input_mode = int(sig["Control_Mode"]), int(sig["Input_Mode"])
        elif cmd == 0x0F:
            x.vel_limit = float(sig["Velocity_Limit"])
        elif cmd == 0x0D:
            x.input_vel = float(sig["Input_Vel"])
        elif cmd == 0x0C:
            x.input_pos = float(sig["Input_Pos"])
        elif cmd == 0x18:
            x.error = 0

    def update(self, now, dt):
        a = self.a
        for x in self.axes.values():
            if x.state in (4, 6, 7) and now - x.since >= x.step and a.fault != "calib_stuck":
                if x.chain:
                    x.state, x.since, x.chain = x.chain[0], now, x.chain[1:]
                else:
                    x.state, x.since, x.proc = 1, now, 0
            if x.state == 8:
                if a.watchdog > 0 and now - x.last_feed > a.watchdog:
                    x.error |= ERR_WATCHDOG[a.protocol]
                if a.fault == "error_bit" and x.node == 1 and now - x.closed_since > 1.0:
                    x.error |= ERR_ESTOP[a.protocol]
                if x.error:
                    x.state, x.since, x.input_vel, x.closed_since = 1, now, 0.0, None
            target = 0.0
            if x.state == 8 and x.control_mode == 2:
                target = max(-x.vel_limit, min(x.vel_limit, x.input_vel)) * (0.8 if a.fault == "slow" else 1.0)
            elif x.state == 8 and x.control_mode == 3:
                goal = x.input_pos + (0.05 if a.fault == "drift" else 0.0)
                target = max(-x.vel_limit, min(x.vel_limit, 20.0 * (goal - x.pos)))
            if x.control_mode == 3 and x.state == 8:
                x.vel = target
            else:
                x.vel += (target - x.vel) * min(1.0, dt / 0.2)
            x.pos += x.vel * dt

    def heartbeat(self, x):
        flags = {"Trajectory_Done_Flag": 0 if self.a.fault == "traj_flag" else 1}
        if self.a.protocol == "0.6":
            flags["Procedure_Result"] = x.proc
        else:
            flags.update(Motor_Error_Flag=0, Encoder_Error_Flag=0, Controller_Error_Flag=0)
        self.send(x.node, "Heartbeat", Axis_Error=x.error, Axis_State=x.state, **flags)

    def run(self):
        a = self.a
        t0 = last = time.monotonic()
        next_hb = next_enc = t0
        step = 0.005
        while not self.stop.is_set() and (a.duration <= 0 or last - t0 < a.duration):
            msg = self.bus.recv(timeout=step)
            now = time.monotonic()
            if msg is not None:
                self.handle(msg, now)
            if now - last >= step:
                self.update(now, 0.0)  # timers only: the motion advances with the encoder frames
                last = now
            if now >= next_enc:
                # like the rig, one encoder frame per 1/--encoder-rate of plant time: a fake that
                # falls behind the host's clock moves its axes less, not faster
                self.update(now, 1.0 / a.encoder_rate)
                for x in self.axes.values():
                    noise = 0.004 * (self.rng.random() - 0.5) if x.control_mode == 2 and x.state == 8 else 0.0
                    self.send(x.node, "Get_Encoder_Estimates", Pos_Estimate=x.pos, Vel_Estimate=x.vel + noise)
                next_enc = max(next_enc + 1.0 / a.encoder_rate, now)
            if now >= next_hb:
                for x in self.axes.values():
                    self.heartbeat(x)
                next_hb = max(next_hb + 0.1, now)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--interface", choices=("socketcand", "socketcan", "virtual"), default="socketcand")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=29537)
    ap.add_argument("--channel", default="vcan0")
    ap.add_argument("--protocol", choices=("0.5", "0.6"), default="0.6")
    ap.add_argument("--dbc")
    ap.add_argument("--duration", type=float, default=0, help="seconds to run (0 = until killed)")
    ap.add_argument("--calib-s", type=float, default=1.0)
    ap.add_argument("--watchdog", type=float, default=0.1)
    ap.add_argument("--encoder-rate", type=float, default=100.0)
    ap.add_argument("--fault", choices=FAULTS, default="none")
    ap.add_argument("--connect-timeout", type=float, default=120.0)
    a = ap.parse_args(argv)
    a.dbc = a.dbc or os.path.join(HERE, "..", "rig", f"odrive-{a.protocol}.dbc")
    return a


def main(argv=None):
    import can
    import cantools
    a = parse_args(argv)
    db = cantools.database.load_file(a.dbc)
    if a.interface == "socketcand":
        sys.path.insert(0, HERE)
        from odrive_host import connect_socketcand
        bus, _ = connect_socketcand(a.host, a.port, a.channel, a.connect_timeout)
    else:
        bus = can.Bus(interface=a.interface, channel=a.channel)
    print(f"odrive_fake: serving nodes 0, 1, 2 ({a.protocol}, fault {a.fault}) on {a.interface} {a.channel}",
          file=sys.stderr, flush=True)
    try:
        Fake(bus, db, a).run()
    except KeyboardInterrupt:
        pass
    finally:
        bus.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
