#!/usr/bin/env python3
"""An ODrive CAN Simple host script, python-can + cantools, run against the wmr rig's three axes.

usage: tests/odrive_host.py [--interface socketcand|socketcan] [--host 127.0.0.1] [--port 29536]
                            [--channel vcan0] [--protocol 0.6|0.5] [--dbc FILE] [--nodes 0,1,2]
                            [--vel 0.5] [--seconds 6] [--settle 2.5] [--rate 50] [...]

Written the way ODrive's own host examples are (frames built and decoded with the DBC by message
name, heartbeats watched for the axis state), so that it runs unchanged against real ODrives:
  1. connect (socketcand: retried until --connect-timeout, the VM may still be booting), and wait
     for a heartbeat of every node;
  2. for each axis in turn: Set_Axis_State FULL_CALIBRATION_SEQUENCE (3), wait until its heartbeat
     shows a calibration state (the firmware shows the running step: 4 MOTOR_CALIBRATION, then 7
     ENCODER_OFFSET_CALIBRATION) and then IDLE (1) again with no error;
  3. Set_Controller_Mode VELOCITY_CONTROL (input PASSTHROUGH, or VEL_RAMP with --input-mode) on
     the drive axes (the first two nodes), POSITION_CONTROL PASSTHROUGH on the steering (the third);
     Set_Limits on all three;
  4. Set_Axis_State CLOSED_LOOP_CONTROL (8) on all three, and from that moment on a setpoint for
     every axis every 1/--rate s (the ODrive's watchdog needs a frame per axis more often than its
     timeout, 0.1 s on the rig): Set_Input_Vel 0 and Set_Input_Pos 0 until every heartbeat shows
     state 8, then Set_Input_Vel --vel on both drive axes and, on the steering, Set_Input_Pos of
     the whole turn nearest to its last encoder frame before the arming request (straight ahead:
     the plant rolls unpowered while the axes are IDLE, for as long as the host takes, and the
     steering turns with it; an absolute 0 would swing it back over every turn it made), for
     --seconds of the plant's time (counted in its encoder frames; at most --max-slowdown times
     that on the host's clock), while the Get_Encoder_Estimates frames the axes send are recorded;
  5. Set_Axis_State IDLE on all three, wait for their heartbeats to show it.
Then one line per check, with its figure, and a closing "odrive_host: N passed, M failed":
  every node heard; per axis, calibration seen (a state of 3, 4, 6, 7) and back in IDLE, no error,
  within [--calib-s - 0.2, --calib-s + --calib-tol] s of the request (--calib-s: the whole
  sequence); closed loop reached within 2 s and
  held for the whole stream; setpoints sent as planned (count, longest gap: the watchdog); encoder
  frames from every node; per drive axis, after --settle s of plant time (counted in encoder
  frames, so that a rig lagging the wall clock is judged on the same window): the mean Vel_Estimate within --vel-tol
  of the setpoint and every sample within 3 x --vel-tol, and the position advanced by setpoint x
  plant time within 10 % (plant time counted in encoder frames, one per 1/--encoder-rate); the steering's Pos_Estimate within --steer-tol of its hold position throughout the settled
  window; no heartbeat with an error (Axis_Error != 0, in 0.5 also the motor / encoder /
  controller error flags), Trajectory_Done_Flag 0 (nothing here starts a trajectory) or, in 0.6, a
  Procedure_Result other than SUCCESS / BUSY before the final IDLE request; every axis IDLE at the
  end. Exit status 0 only if every check holds; 1 if one fails; 2 on bad usage or no connection.

The plant side (rig/odrive/odrive_can.h): each calibration step lasts calib_s (default 1 s; the full
sequence two steps); the gains of rig/odrive/plant_tuned.json suit the plant; positive velocity on both drive axes drives the robot forward.
"""
import argparse
import os
import sys
import time

STATE_IDLE, STATE_FULL_CALIBRATION, STATE_CLOSED_LOOP = 1, 3, 8
CALIBRATION_STATES = (3, 4, 6, 7)
CONTROL_VELOCITY, CONTROL_POSITION = 2, 3
INPUT_MODES = {"passthrough": 1, "vel_ramp": 2}
PROC_SUCCESS, PROC_BUSY = 0, 1
HERE = os.path.dirname(os.path.abspath(__file__))


def log(msg):
    print(f"odrive_host: {msg}", flush=True)


# ------------------------------------------------------------------------------ the bus side
def listening(port):
    """True if a TCP socket listens on loopback `port` (read from /proc/net/tcp: no connection is
    made, which would use up a one-session server); None where that cannot be known."""
    try:
        with open("/proc/net/tcp") as fh:
            rows = fh.read().split("\n")[1:]
    except OSError:
        return None
    for r in rows:
        f = r.split()
        if len(f) > 3 and f[3] == "0A":  # TCP_LISTEN
            ip, p = f[1].split(":")
            if int(p, 16) == port and ip in ("0100007F", "00000000"):
                return True
    return False


def connect_socketcand(host, port, channel, timeout):
    """(python-can socketcand Bus, seconds it took). Retried until `timeout`: the server may not be
    up yet, and through qemu's forward the port accepts before the guest's server does (then the
    handshake fails and is tried again). python-can's own connect loop spins, logging each
    refusal, for 10 s: it is entered only once something listens."""
    import can
    import logging
    t0 = time.monotonic()
    last = None
    while time.monotonic() - t0 < timeout:
        if host in ("127.0.0.1", "localhost") and listening(port) is False:
            time.sleep(0.1)
            continue
        try:
            prev = logging.getLogger("can.interfaces.socketcand").level
            logging.getLogger("can.interfaces.socketcand").setLevel(logging.ERROR)
            try:
                bus = can.Bus(interface="socketcand", host=host, port=port, channel=channel)
            finally:
                logging.getLogger("can.interfaces.socketcand").setLevel(prev)
            return bus, time.monotonic() - t0
        except (can.CanError, OSError) as e:  # refused, or the handshake met a closing forward
            last = e
            time.sleep(0.25)
    raise ConnectionError(f"no socketcand session with {host}:{port} within {timeout:g} s: {last}")


def connect(args):
    """A python-can Bus on --interface."""
    import can
    if args.interface == "socketcan":
        return can.Bus(interface="socketcan", channel=args.channel)
    bus, dt = connect_socketcand(args.host, args.port, args.channel, args.connect_timeout)
    log(f"connected to socketcand {args.host}:{args.port} ({args.channel}) after {dt:.1f} s")
    return bus


class Axes:
    """Sends by message name and keeps what every received frame said, per node."""

    def __init__(self, bus, db, nodes, protocol, clock=time.monotonic):
        self.bus, self.db, self.nodes, self.protocol, self.clock = bus, db, nodes, protocol, clock
        self.by_id = {m.frame_id: m for m in db.messages}
        self.last_hb = {n: None for n in nodes}      # node -> (t, signals) of the last heartbeat
        self.heartbeats = {n: [] for n in nodes}     # node -> [(t, signals)]
        self.encoder = {n: [] for n in nodes}        # node -> [(t, pos, vel)]
        self.sent = {n: [] for n in nodes}           # node -> [t] of setpoint frames
        self.unknown = 0

    def send(self, node, name, **signals):
        import can
        m = self.db.get_message_by_name(f"Axis{node}_{name}")
        data = m.encode(signals)
        self.bus.send(can.Message(arbitration_id=m.frame_id, data=data, is_extended_id=False))

    def feed(self, msg):
        """Record one received frame."""
        m = self.by_id.get(msg.arbitration_id)
        if m is None or msg.is_extended_id or msg.is_error_frame or msg.is_remote_frame:
            self.unknown += 1
            return
        node, cmd = msg.arbitration_id >> 5, msg.arbitration_id & 0x1F
        if node not in self.nodes or len(msg.data) < m.length:
            return  # requests (DLC 0) and other nodes' frames
        t = self.clock()
        sig = m.decode(bytes(msg.data), decode_choices=False)
        if cmd == 0x01:
            self.last_hb[node] = (t, sig)
            self.heartbeats[node].append((t, sig))
        elif cmd == 0x09:
            self.encoder[node].append((t, float(sig["Pos_Estimate"]), float(sig["Vel_Estimate"])))

    def pump(self, seconds, until=None, tick=None, period=None):
        """Receive for up to `seconds`, until until() is true; call tick() every `period` s
        (the first call at once). Returns until()'s last value (True without until)."""
        end = self.clock() + seconds
        next_tick = self.clock()
        while True:
            now = self.clock()
            if until is not None and until():
                return True
            if now >= end:
                return until is None
            if tick is not None and now >= next_tick:
                tick()
                next_tick += period
                if next_tick < now:  # we fell behind (a stall): do not burst to catch up
                    next_tick = now + period
                continue
            wait = end - now if tick is None else min(end, next_tick) - now
            msg = self.bus.recv(timeout=max(0.0, min(wait, 0.05)))
            if msg is not None:
                self.feed(msg)

    def state(self, node):
        hb = self.last_hb[node]
        return None if hb is None else int(hb[1]["Axis_State"])


def heartbeat_problems(sig, protocol, check_procedure):
    """What is wrong with one heartbeat (a list of short texts, empty if nothing)."""
    bad = []
    if int(sig["Axis_Error"]) != 0:
        bad.append(f"Axis_Error 0x{int(sig['Axis_Error']):08X}")
    if protocol == "0.5":
        for f in ("Motor_Error_Flag", "Encoder_Error_Flag", "Controller_Error_Flag"):
            if int(sig[f]) != 0:
                bad.append(f"{f} 1")
    elif check_procedure and int(sig["Procedure_Result"]) not in (PROC_SUCCESS, PROC_BUSY):
        bad.append(f"Procedure_Result {int(sig['Procedure_Result'])}")
    if int(sig["Trajectory_Done_Flag"]) != 1:
        bad.append("Trajectory_Done_Flag 0")
    return bad


# ------------------------------------------------------------------------------ the sequence
class Checks:
    def __init__(self):
        self.rows = []

    def add(self, ok, text):
        self.rows.append((bool(ok), text))
        print(f"  {'ok  ' if ok else 'FAIL'} {text}", flush=True)

    def summary(self):
        n_ok = sum(1 for ok, _ in self.rows if ok)
        log(f"{n_ok} passed, {len(self.rows) - n_ok} failed")
        return 0 if n_ok == len(self.rows) else 1


def calibrate(ax, ck, n, args, clock):
    """2. FULL_CALIBRATION_SEQUENCE on node n: a calibration state, then IDLE in time, no error."""
    log(f"node {n}: Set_Axis_State FULL_CALIBRATION_SEQUENCE")
    t_req = clock()
    ax.send(n, "Set_Axis_State", Axis_Requested_State=STATE_FULL_CALIBRATION)
    hb_before = len(ax.heartbeats[n])
    seen = ax.pump(2.0, until=lambda: ax.state(n) in CALIBRATION_STATES)
    back = seen and ax.pump(args.calib_s + args.calib_tol + 1.0, until=lambda: ax.state(n) == STATE_IDLE)
    dt = clock() - t_req
    sig = ax.last_hb[n][1]
    err = int(sig["Axis_Error"])
    proc_ok = args.protocol == "0.5" or int(sig["Procedure_Result"]) == PROC_SUCCESS
    lo, hi = args.calib_s - 0.2, args.calib_s + args.calib_tol
    ok = seen and back and err == 0 and proc_ok and lo <= dt <= hi
    what = ("no calibration state shown" if not seen else "no IDLE again" if not back else
            f"IDLE again after {dt:.2f} s" + (f", Axis_Error 0x{err:08X}" if err else "")
            + ("" if proc_ok else f", Procedure_Result {int(sig['Procedure_Result'])}"))
    cal = [int(s["Axis_State"]) for _, s in ax.heartbeats[n][hb_before:] if int(s["Axis_State"]) in CALIBRATION_STATES]
    steps = [s for i, s in enumerate(cal) if i == 0 or cal[i - 1] != s]
    ck.add(ok, f"node {n}: calibration (states {steps} in {len(cal)} heartbeats), "
           f"{what} (expected {lo:.2f}..{hi:.2f} s, no error"
           + (", SUCCESS)" if args.protocol == "0.6" else ")"))
    return ok


def set_modes(ax, args):
    """3. Controller modes (velocity on the drives, position on the steering) and limits."""
    drives, steer = args.node_list[:2], args.node_list[2]
    in_mode = INPUT_MODES[args.input_mode]
    for n in drives:
        ax.send(n, "Set_Controller_Mode", Control_Mode=CONTROL_VELOCITY, Input_Mode=in_mode)
    ax.send(steer, "Set_Controller_Mode", Control_Mode=CONTROL_POSITION, Input_Mode=INPUT_MODES["passthrough"])
    for n in args.node_list:
        ax.send(n, "Set_Limits", Velocity_Limit=args.vel_limit, Current_Limit=args.current_limit)
    log(f"drives {drives}: VELOCITY_CONTROL {args.input_mode.upper()}, steering {steer}: POSITION_CONTROL "
        f"PASSTHROUGH; limits {args.vel_limit:g} rev/s, {args.current_limit:g} A")


def stream(ax, ck, args, clock):
    """4. Closed loop, and the setpoint stream that feeds the watchdogs from the first moment. The
    robot rolled unpowered for as long as the calibrations took on the host's clock, and the
    steering turned with it (up to five turns in 20 s on the hills): it is held straight ahead at
    the nearest whole turn, not swung back over all of them (the drives' equal speeds need it
    straight)."""
    nodes = args.node_list
    drives, steer = nodes[:2], nodes[2]
    hold = float(round(ax.encoder[steer][-1][1])) if ax.encoder[steer] else 0.0
    setpoint = {"vel": 0.0}

    def tick():
        now = clock()
        for n in drives:
            ax.send(n, "Set_Input_Vel", Input_Vel=setpoint["vel"], Input_Torque_FF=0.0)
            ax.sent[n].append(now)
        ax.send(steer, "Set_Input_Pos", Input_Pos=hold, Vel_FF=0.0, Torque_FF=0.0)
        ax.sent[steer].append(now)

    t_arm = clock()
    for n in nodes:
        ax.send(n, "Set_Axis_State", Axis_Requested_State=STATE_CLOSED_LOOP)
    period = 1.0 / args.rate
    armed = ax.pump(2.0, until=lambda: all(ax.state(n) == STATE_CLOSED_LOOP for n in nodes), tick=tick, period=period)
    ck.add(armed, f"closed loop (state 8) on every axis {clock() - t_arm:.2f} s after the request (limit 2 s)"
           + ("" if armed else f": states {[ax.state(n) for n in nodes]}"))
    t_go = clock()
    hb_go = None
    if armed:
        setpoint["vel"] = args.vel
        log(f"streaming Set_Input_Vel {args.vel:g} rev/s to {drives}, Set_Input_Pos {hold:+.0f} (straight ahead) to {steer}, "
            f"{args.rate:g} Hz for {args.seconds:g} s")
        hb_go = {n: len(ax.heartbeats[n]) for n in nodes}
        # --seconds of the plant's time (its encoder frames, one per 1/--encoder-rate of it): a rig
        # that cannot keep real time (a loaded VM) gets as long as it needs, up to --max-slowdown x
        n0 = {n: len(ax.encoder[n]) for n in nodes}
        plant_s = lambda: min(len(ax.encoder[n]) - n0[n] for n in nodes) / args.encoder_rate
        ax.pump(args.seconds * args.max_slowdown, until=lambda: plant_s() >= args.seconds, tick=tick, period=period)
    t_end = clock()
    # for the checks: the times of the arming request, of the setpoint's start, of the stream's end
    return argparse.Namespace(armed=armed, hold=hold, t_arm=t_arm, t_go=t_go, t_end=t_end, hb_go=hb_go)


def check_stream(ax, ck, args, st, hb_idle):
    """Closed loop held through the stream, and the setpoints sent as planned (the watchdog)."""
    nodes = args.node_list
    states = [(n, int(s["Axis_State"])) for n in nodes for _, s in ax.heartbeats[n][st.hb_go[n]:hb_idle[n]]]
    off = [f"node {n} state {x}" for n, x in states if x != STATE_CLOSED_LOOP]
    ck.add(states and not off, f"closed loop held for the {st.t_end - st.t_go:.1f} s stream: {len(states)} heartbeats, "
           + (f"{len(off)} not in state 8 (first: {off[0]})" if off else "all in state 8"))
    gaps = []
    for n in nodes:
        ts = [t for t in ax.sent[n] if t >= st.t_arm]
        gaps += [b - a for a, b in zip(ts, ts[1:])]
    want = int(args.seconds * args.rate * 0.9)
    n_min = min(len(ax.sent[n]) for n in nodes)
    gap = max(gaps, default=float("inf"))
    ck.add(n_min >= want and gap < args.watchdog,
           f"setpoints streamed: {n_min} or more per axis (>= {want}), longest gap {1e3 * gap:.0f} ms "
           f"(watchdog {1e3 * args.watchdog:.0f} ms)")


def settled_encoders(ax, ck, args, st):
    """node -> its encoder frames (t, pos, vel) after --settle s of plant time, counted in encoder
    frames (one per 1/--encoder-rate of it: a rig that cannot keep real time, a loaded VM, lags the
    host's clock, whose window would judge the plant's transient); checks there are enough."""
    nodes = args.node_list
    skip = int(round(args.settle * args.encoder_rate))
    enc = {n: [e for e in ax.encoder[n] if st.t_go <= e[0] <= st.t_end][skip:] for n in nodes}
    n_enc = {n: len(enc[n]) for n in nodes}
    need = max(3, int(5 * (args.seconds - args.settle)))  # >= 5 Hz; the rig sends 100 Hz by default
    ck.add(all(v >= need for v in n_enc.values()),
           f"Get_Encoder_Estimates in the settled window {args.settle:g}..{args.seconds:g} s: "
           + ", ".join(f"node {n} {n_enc[n]}" for n in nodes) + f" (>= {need} each)")
    return enc


def check_drive(ck, args, n, e):
    """Drive axis n's settled frames e: its velocity at the setpoint, its position advanced by it."""
    if len(e) < 2:
        ck.add(False, f"node {n}: no velocity to judge")
        return
    vels = [v for _, _, v in e]
    mean = sum(vels) / len(vels)
    worst = max(abs(v - args.vel) for v in vels)
    ck.add(abs(mean - args.vel) <= args.vel_tol and worst <= 3 * args.vel_tol,
           f"node {n}: Vel_Estimate after settling mean {mean:.4f} rev/s, worst |error| {worst:.4f} "
           f"(setpoint {args.vel:g}; tolerance {args.vel_tol:g} on the mean, {3 * args.vel_tol:g} on "
           f"every sample; {len(vels)} samples)")
    # the encoder frames come every 1/--encoder-rate of the plant's time: their count is the
    # plant's clock, which lags the host's when the rig cannot keep real time (a loaded VM)
    moved, wall = e[-1][1] - e[0][1], e[-1][0] - e[0][0]
    span = (len(e) - 1) / args.encoder_rate
    expect = args.vel * span
    ck.add(span > 0 and abs(moved - expect) <= 0.1 * abs(expect),
           f"node {n}: Pos_Estimate advanced {moved:.3f} rev in {span:.2f} s of plant time ({wall:.2f} s of host time; setpoint x time "
           f"{expect:.3f} rev, within 10 %)")


def check_steering(ck, args, steer, e, hold):
    """The steering's settled frames e: held at its hold position throughout."""
    if e:
        # measured in process (the rig's plant and tuned gains at 200 Hz, armed after 0 to 20 s
        # of rolling unpowered on the hills): worst 2e-5 rev, and the drives within 0.028 rev/s;
        # the default tolerance is 500 x that, the fake's drift (0.05 rev) 5 x the tolerance
        worst = max(abs(p - hold) for _, p, _ in e)
        mean = sum(p - hold for _, p, _ in e) / len(e)
        ck.add(worst <= args.steer_tol,
               f"node {steer}: steering held at {hold:+.0f} rev: Pos_Estimate - hold mean {mean:+.5f} rev, worst {worst:.5f} rev "
               f"(tolerance {args.steer_tol:g} rev = {360 * args.steer_tol:.1f} deg; {len(e)} samples)")
    else:
        ck.add(False, f"node {steer}: no position to judge")


def check_heartbeats(ax, ck, args, t0, hb_idle, idle):
    """No heartbeat with an error (Procedure_Result: before the final IDLE request); all IDLE at the end."""
    nodes = args.node_list
    problems, n_hb = [], 0
    for n in nodes:
        for i, (t, s) in enumerate(ax.heartbeats[n]):
            n_hb += 1
            for p in heartbeat_problems(s, args.protocol, check_procedure=i < hb_idle[n]):
                problems.append(f"node {n} at {t - t0:.2f} s: {p}")
    ck.add(not problems, f"no heartbeat with an error bit or a wrong flag ({n_hb} heartbeats)"
           + ("" if not problems else f": {len(problems)} bad, first: {'; '.join(problems[:3])}"))
    ck.add(idle, "every axis IDLE after the final Set_Axis_State IDLE"
           + ("" if idle else f": states {[ax.state(n) for n in nodes]}"))


def run(bus, db, args, clock=time.monotonic):
    """The host sequence and its checks against an open bus; returns the exit status."""
    nodes = args.node_list
    drives, steer = nodes[:2], nodes[2]
    ax = Axes(bus, db, nodes, args.protocol, clock)
    ck = Checks()

    # Flush the receive buffer so that no old frame is taken for an answer (as ODrive's examples do)
    while bus.recv(timeout=0) is not None:
        pass

    # 1. every node heard
    t0 = clock()
    heard = ax.pump(5.0, until=lambda: all(ax.last_hb[n] for n in nodes))
    ck.add(heard, f"heartbeats from nodes {', '.join(map(str, nodes))} within {clock() - t0:.2f} s"
           + ("" if heard else f" (missing: {[n for n in nodes if not ax.last_hb[n]]})"))
    if not heard:
        return ck.summary()
    # 2. calibration, one axis after the other
    for n in nodes:
        if not calibrate(ax, ck, n, args, clock):
            return ck.summary()
    set_modes(ax, args)
    st = stream(ax, ck, args, clock)

    # 5. IDLE
    for n in nodes:
        ax.send(n, "Set_Axis_State", Axis_Requested_State=STATE_IDLE)
    hb_idle = {n: len(ax.heartbeats[n]) for n in nodes}
    idle = ax.pump(2.0, until=lambda: all(len(ax.heartbeats[n]) > hb_idle[n] and ax.state(n) == STATE_IDLE
                                          for n in nodes))

    if st.armed:
        check_stream(ax, ck, args, st, hb_idle)
        enc = settled_encoders(ax, ck, args, st)
        for n in drives:
            check_drive(ck, args, n, enc[n])
        check_steering(ck, args, steer, enc[steer], st.hold)
    check_heartbeats(ax, ck, args, t0, hb_idle, idle)
    if ax.unknown:
        log(f"{ax.unknown} frames not in the DBC (ignored)")
    return ck.summary()


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--interface", choices=("socketcand", "socketcan"), default="socketcand")
    ap.add_argument("--host", default="127.0.0.1", help="socketcand server (default 127.0.0.1)")
    ap.add_argument("--port", type=int, default=29536, help="socketcand port (default 29536)")
    ap.add_argument("--channel", default="vcan0", help="CAN interface (default vcan0)")
    ap.add_argument("--protocol", choices=("0.5", "0.6"), default="0.6", help="ODrive firmware line (default 0.6)")
    ap.add_argument("--dbc", help="DBC file (default rig/odrive-<protocol>.dbc)")
    ap.add_argument("--nodes", default="0,1,2", help="drive, drive, steering node ids (default 0,1,2)")
    ap.add_argument("--vel", type=float, default=0.5, help="drive setpoint [rev/s] (default 0.5)")
    # 6 s at 0.5 rev/s: ~5.6 m with the bundled robot's 0.3 m wheels, and rig_hills.toml starts it
    # 7.5 m from the end of the map
    ap.add_argument("--seconds", type=float, default=6.0, help="length of the setpoint stream [s] (default 6)")
    ap.add_argument("--encoder-rate", type=float, default=100.0, help="the rig's --encoder-rate [Hz] (default 100)")
    ap.add_argument("--settle", type=float, default=2.5, help="judged from this time in the stream on [s] (default 2.5)")
    ap.add_argument("--max-slowdown", type=float, default=5.0,
                    help="the stream lasts --seconds of plant time, at most this many times that on the host's clock (default 5)")
    ap.add_argument("--rate", type=float, default=50.0, help="setpoint rate per axis [Hz] (default 50)")
    ap.add_argument("--input-mode", choices=sorted(INPUT_MODES), default="passthrough",
                    help="input mode of the drive axes (default passthrough)")
    ap.add_argument("--vel-limit", type=float, default=2.0, help="Set_Limits Velocity_Limit [rev/s] (default 2)")
    ap.add_argument("--current-limit", type=float, default=10.0, help="Set_Limits Current_Limit [A] (default 10)")
    ap.add_argument("--vel-tol", type=float, default=0.05, help="mean velocity tolerance [rev/s] (default 0.05)")
    ap.add_argument("--steer-tol", type=float, default=0.01, help="steering position tolerance [rev] (default 0.01)")
    ap.add_argument("--calib-s", type=float, default=1.0, help="the plant's calibration time [s] (default 1)")
    ap.add_argument("--calib-tol", type=float, default=1.0, help="allowed lateness of the calibration [s] (default 1)")
    ap.add_argument("--watchdog", type=float, default=0.1, help="the axes' watchdog timeout [s] (default 0.1)")
    ap.add_argument("--connect-timeout", type=float, default=120.0, help="socketcand connect retries [s] (default 120)")
    a = ap.parse_args(argv)
    try:
        a.node_list = [int(x) for x in a.nodes.split(",")]
    except ValueError:
        ap.error(f"--nodes '{a.nodes}': not a list of integers")
    if len(a.node_list) != 3 or len(set(a.node_list)) != 3 or any(not 0 <= n <= 63 for n in a.node_list):
        ap.error("--nodes: three distinct node ids 0..63 (drive, drive, steering)")
    if not (a.rate > 0 and a.seconds > a.settle >= 0 and a.watchdog > 0):
        ap.error("need --rate > 0, --seconds > --settle >= 0, --watchdog > 0")
    if 1.0 / a.rate >= a.watchdog:
        ap.error(f"--rate {a.rate:g} Hz does not feed a {a.watchdog:g} s watchdog")
    a.dbc = a.dbc or os.path.join(HERE, "..", "rig", f"odrive-{a.protocol}.dbc")
    return a


class _DropPartialReads:
    """python-can's socketcand client warns for every TCP read that ends inside a message, which
    is normal: drop that one record, keep the others."""

    def filter(self, record):
        return not str(record.msg).startswith("Got incomplete message")


def main(argv=None):
    import logging
    logging.getLogger("can.interfaces.socketcand.socketcand").addFilter(_DropPartialReads())
    a = parse_args(argv)
    try:
        import can  # noqa: F401
        import cantools
    except ImportError as e:
        print(f"odrive_host: {e} (pip install -r tools/requirements.txt)", file=sys.stderr)
        return 2
    try:
        db = cantools.database.load_file(a.dbc)
    except Exception as e:  # cantools raises several types on a bad file
        print(f"odrive_host: {a.dbc}: {e}", file=sys.stderr)
        return 2
    try:
        bus = connect(a)
    except Exception as e:
        print(f"odrive_host: {e}", file=sys.stderr)
        return 2
    try:
        return run(bus, db, a)
    finally:
        bus.shutdown()


if __name__ == "__main__":
    sys.exit(main())
