#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ (small, one valid example of each input form and a
few near-misses). Run from the repository root after `make all` (needs build/wmr-sim and the
generated LCM Python types in build/lcmgen/python):  python3 tests/fuzz/make_seeds.py
Why generated: the seeds follow the formats as the executables write them today."""
import glob
import os
import shutil
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, "build/lcmgen/python")
import lcm  # noqa: E402
from wmr import command_t, contact_t, state_t  # noqa: E402

C = "tests/fuzz/corpus"


def put(h, name, data):
    os.makedirs(os.path.join(C, h), exist_ok=True)
    with open(os.path.join(C, h, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# ---- scenario: the shipped scenarios, with --set overrides after NUL bytes, and other terrains
for p in sorted(glob.glob("rig/scenarios/*.toml")):
    put("scenario", os.path.basename(p), open(p, "rb").read())
wmr = open("rig/scenarios/paper_wmr.toml").read()
put("scenario", "paper_wmr_sets", wmr + "\0solver.dt=0.002\0solver.duration=1e3\0robot.k_1=20\0output.every=5")
put("scenario", "plane_table", """model = "robot"
[terrain]
kind = "plane"
slope_x = 0.01
[initial]
x_c = 0
y_c = 0
gamma = 0.5
theta_1_dot = 0.1
theta_2_dot = 0.1
phi_3_dot = 0
[inputs.tau_1]
table_t = [0, 1.5, 3]
table_v = [-1, 2, 0.5]
limit = 1.5
[inputs.tau_2]
constant = 0.25
slope = -1e-3
limit = 2
[solver]
dt = 5e-4
duration = 3
position_iterations = 2
velocity_projection = true
integrator = 'rk4'
""")
put("scenario", "wheel_sines", """model = "wheel"
terrain.kind = "sines"
terrain.z0 = 0.1
terrain.sine_a = [0.05, 0.02,]
terrain.sine_kx = [1, 0.5]
terrain.sine_ky = [0, 2]
terrain.sine_phase = [0, 1.5707963267948966]
terrain.bump_a = [0.1]
terrain.bump_x = [2]
terrain.bump_y = [0]
terrain.bump_sigma = [0.3]
[wheel]
mass = 2
[initial]
u_w = 1.5707963267948966
v_w = 0
u_g = 0
v_g = 0
psi = 0
u_w_dot = 0
v_w_dot = 1
psi_dot = 0
[solver]
dt = 0.001
duration = 1_000
""")
put("scenario", "syntax", "a = 0x1F\nb = 0o17\nc = 0b101\nd = \"t\\u00e9\\n\\\"x\\\"\"\ne = 'lit'\n"
    "f = [\n  \"x\", # c\n  \"y\",\n]\ng = false\nh = []\n[s . t]\nk = 6.02e+23\n\0s.t.k=1\0s.t.z=plain\0h=[1, 2]")
# TOML forms beyond the former hand-written subset: accepted (inline tables, multi-line strings,
# quoted bare keys) in a scenario that sets up, with --set values taken as written; and each form
# the module refuses on top of TOML
put("scenario", "toml_forms", 'model = """robot"""\n'
    'terrain = {kind = "plane", slope_x = 0.01}\n'
    '"initial" = {x_c = 0, \'y_c\' = 0.5, gamma = 0.25, theta_1_dot = 0.1, theta_2_dot = 0.1, phi_3_dot = 0}\n'
    "[robot]\n'k_1' = 12.5\nc_2 = 1_0.0e-1\n"
    "[inputs]\ntau_1 = { table_t = [0, 0.25], table_v = [1, -1] }\n"
    "[solver]\ndt = 1e-3\nduration = 0.5\nintegrator = '''rk4'''\n"
    "\0terrain.slope_y=0.02\0solver.integrator='rk4'")
for name, text in [("toml_date", "model = 'robot'\nt = 1979-05-27T07:32:00Z\n"),
                   ("toml_bool_array", "a = [true, false]\n"),
                   ("toml_nested_array", "a = [[1], [2]]\n"),
                   ("toml_array_of_tables", "[[robot]]\nk_1 = 1\n"),
                   ("toml_inline_table_array", "a = [{b = 1}, {b = 2}]\n"),
                   ("toml_nan_inline", "robot = {k_1 = -nan}\n"),
                   ("toml_empty_inline_table", "model = 'robot'\nrobot = {}\n"),
                   ("toml_quoted_dotted_key", "[robot]\n\"k.1\" = 1\n"),
                   ("toml_escape_e", "model = \"\\e\"\n"),
                   ("toml_nul_escape", "model = \"ro\\u0000bot\"\n"),
                   ("toml_table_after_dotted", "robot.k_1 = 1\n[robot]\nk_2 = 2\n"),
                   ("toml_set_forms", "model = 'wheel'\n\0solver.dt=1979-05-27\0c={b = 1}\0a=1 # c\0b=\"x\" # c")]:
    put("scenario", name, text)

# ---- dem: tiny grids (5 x 5 is the smallest the spline accepts)
rows = "\n".join(" ".join("%.3f" % (0.1 * i - 0.05 * j + 0.01 * i * j) for i in range(5)) for j in range(5))
put("dem", "tiny.asc", "ncols 5\nnrows 5\nxllcenter -1\nyllcenter -2\ncellsize 0.5\n" + rows + "\n")
put("dem", "corner_nodata_crlf.asc", ("NCOLS 6\r\nNROWS 5\r\nxllcorner 0\r\nyllcorner 0\r\ncellsize 1e-1\r\n"
    "NODATA_value -9999\r\n" + "\r\n".join(" ".join(str(i + j) for i in range(6)) for j in range(5)) + "\r\n"))
put("dem", "nodata_used.asc", "ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 1\nnodata_value -9999\n1 -9999\n3 4\n")
put("dem", "one_row.asc", "ncols 3\nnrows 1\nxllcenter 1e3\nyllcenter -1e3\ncellsize 0.25\n\n1.5 -2.5e-3 7\n")

# ---- commands: byte 0 picks nu = 1 + b % 3
put("commands", "nu3.csv", b"\x02" + b"step,tau_1,tau_2,tau_3\n0,-0.35,-0.5,-0\n1,-0.35,-0.5,-1.0000000000000001e-06\n"
    b"2,1e-300,5,0.125\n")
put("commands", "nu1_crlf.csv", b"\x00" + b"step,tau_1\r\n0,1.5\r\n\n1,-2\r\n")
put("commands", "bad_step.csv", b"\x01" + b"step,tau_1,tau_2\n0,1,2\n2,1,2\n")

# ---- trajectory: byte 0 = model (bit 0 robot) and channels; real wmr-sim output, a few rows
tmp = tempfile.mkdtemp()
try:
    for name, scn, b0, dur in (("wheel", "paper_wheel", 0x00 | (2 << 2) | 2, "0.04"),
                               ("robot", "paper_wmr", 0x01 | (15 << 2) | 2, "0.03")):
        out = os.path.join(tmp, name)
        subprocess.run(["build/wmr-sim", "rig/scenarios/%s.toml" % scn, "--out", out, "--quiet",
                        "--set", "solver.duration=" + dur], check=True)
        put("trajectory", name + ".csv", bytes([b0]) + open(os.path.join(out, "trajectory.csv"), "rb").read())
finally:
    shutil.rmtree(tmp)
put("trajectory", "wheel_min.csv", b"\x00t,u_w,v_w,u_g,v_g,psi,u_w_dot,v_w_dot,u_g_dot,v_g_dot,psi_dot\n"
    b"0,1.5,4.7,4,0.5,-3.1,0,2,0.1,0.2,0\n0.002,1.5,4.7,4,0.5,-3.1,0,2,0.1,0.2,0\n")


# ---- lcmlog: the rig's states on WMR_STATE (a repeat, another channel), as lcm-logger writes them
def state(step, t, tau, nq=27):
    s = state_t()
    s.utime, s.t, s.step, s.cmd_seq, s.status, s.status_name = round(t * 1e6), t, step, step - 1, 0, "ok"
    s.nu, s.tau = len(tau), list(tau)
    s.nq = nq
    s.q = [0.01 * i for i in range(nq)]
    s.qd = [0.001 * i * step for i in range(nq)]
    s.ncontact, s.contact = 3, [contact_t() for _ in range(3)]
    return s.encode()


def lcmlog(name, events):
    path = os.path.join(tempfile.mkdtemp(), "log")
    log = lcm.EventLog(path, "w", overwrite=True)
    for i, (ch, data) in enumerate(events):
        log.write_event(1700000000000000 + i, ch, data)
    log.close()
    put("lcmlog", name, open(path, "rb").read())
    shutil.rmtree(os.path.dirname(path))


cmd = command_t()
cmd.utime, cmd.seq, cmd.nu, cmd.tau, cmd.mode = 5, 1, 3, [0.1, -0.2, 0.3], 1
lcmlog("three_states", [("WMR_STATE", state(0, 0.0, (0, 0, 0))), ("WMR_STATE", state(0, 0.0, (0, 0, 0))),
                        ("WMR_COMMAND", cmd.encode()), ("WMR_STATE", state(1, 0.001, (0.1, -0.2, 0.3))),
                        ("WMR_STATE", state(2, 0.002, (0.1, -0.2, 0.3)))])
lcmlog("other_channel_only", [("WMR_RIG_STATUS", b"\1\2\3")])
lcmlog("wrong_nq", [("WMR_STATE", state(0, 0.0, (0, 0, 0))), ("WMR_STATE", state(1, 0.001, (0, 0, 0), nq=5))])
lcmlog("wrong_nu", [("WMR_STATE", state(0, 0.0, (0, 0, 0))), ("WMR_STATE", state(1, 0.001, (0, 0)))])
lcmlog("gap", [("WMR_STATE", state(5, 0.005, (0, 0, 0))), ("WMR_STATE", state(7, 0.007, (0, 0, 0)))])


# ---- odrive: candump -L lines, and 16-byte struct can_frame records (id, len, pad, res, len8, data)
def frame(cid, data=b"", dlc=None):
    return struct.pack("<IBBBB8s", cid, len(data) if dlc is None else dlc, 0, 0, 0, data)


put("odrive", "torque.log", "(1700000000.123456) vcan0 00E#0000803F\n")
put("odrive", "rtr.log", "(0.000001) can1 029#R8\r\n")
put("odrive", "ext_dots.log", "(12.345678) vcan0 1234ABCD#DE.AD.BE.EF\n")
put("odrive", "err.log", "(1.000000) vcan0 20000004#0000000000000000\n")
put("odrive", "sync_empty.log", "(99.999999) x 080#\n")
f32 = lambda v: struct.pack("<f", v)  # noqa: E731
put("odrive", "session.bin", b"".join([
    frame(0 << 5 | 0x07, struct.pack("<I", 8)), frame(1 << 5 | 0x07, struct.pack("<I", 8), dlc=8),
    frame(0 << 5 | 0x0E, f32(1.5)), frame(1 << 5 | 0x0E, f32(-3.0) + b"\0" * 4, dlc=8),
    frame(2 << 5 | 0x0E, f32(float("nan"))), frame(2 << 5 | 0x0E, f32(9.0)), frame(0x080),
    frame(0 << 5 | 0x09 | 0x40000000), frame(1 << 5 | 0x02), frame(1 << 5 | 0x18, b"\0"),
    frame(1 << 5 | 0x07, struct.pack("<I", 3)), frame(2 << 5 | 0x01, b"\0" * 8), frame(0x1FFFFFFF | 0x80000000),
    frame(0x20000000 | 0x04, b"\0" * 8), frame(3 << 5 | 0x0E, f32(1.0)), frame(0 << 5 | 0x0E, f32(1.0), dlc=3)]))

# the ODrive emulation: records with __pad = plant periods to run after the frame (low 4 bits),
# __res0 = 0xA5 for a plant fault; the harness runs them on a 0.6 and a 0.5 bus
def frame2(cid, data=b"", dlc=None, run=0, res0=0):
    return struct.pack("<IBBBB8s", cid, len(data) if dlc is None else dlc, run, res0, 0, data)


u32 = lambda *v: struct.pack("<%dI" % len(v), *v)  # noqa: E731
ff = lambda *v: struct.pack("<%df" % len(v), *v)  # noqa: E731
RTR = 0x40000000
put("odrive", "modes.bin", b"".join([
    frame2(0 << 5 | 0x0B, u32(2, 1)), frame2(1 << 5 | 0x0B, u32(2, 2)), frame2(2 << 5 | 0x0B, u32(3, 1)),
    frame2(0 << 5 | 0x07, u32(8)), frame2(1 << 5 | 0x07, u32(8)), frame2(2 << 5 | 0x07, u32(8), run=1),
    frame2(0 << 5 | 0x0D, ff(0.5, 0.25), run=3), frame2(1 << 5 | 0x0D, ff(-1.0), dlc=4, run=3),
    frame2(2 << 5 | 0x0C, ff(0.1) + struct.pack("<hh", 100, -200), run=4),
    frame2(0 << 5 | 0x1B, ff(5.0, 10.0)), frame2(2 << 5 | 0x1A, ff(30.0), run=2),
    frame2(1 << 5 | 0x0F, ff(2.0, 3.0), run=2), frame2(0 << 5 | 0x14 | RTR, run=1),
    frame2(1 << 5 | 0x17), frame2(2 << 5 | 0x1C | RTR, dlc=8), frame2(0 << 5 | 0x00 | RTR),
    frame2(1 << 5 | 0x03 | RTR), frame2(2 << 5 | 0x04 | RTR), frame2(0 << 5 | 0x1D | RTR, run=2),
    frame2(1 << 5 | 0x0B, u32(1, 6)), frame2(1 << 5 | 0x0E, ff(3.5), run=5),
    frame2(0 << 5 | 0x0B, u32(0, 1)), frame2(0 << 5 | 0x0B, u32(2, 5)), frame2(0 << 5 | 0x0F, ff(-1.0, 1.0)),
    frame2(0 << 5 | 0x0D, ff(float("inf"), 0.0)), frame2(0 << 5 | 0x1B, ff(1.0), dlc=4),
    frame2(0 << 5 | 0x14, ff(1.0, 1.0)), frame2(0x080, run=15)]))
put("odrive", "faults.bin", b"".join([
    frame2(0 << 5 | 0x07, u32(8)), frame2(1 << 5 | 0x07, u32(8)), frame2(2 << 5 | 0x07, u32(3)),
    frame2(0 << 5 | 0x0E, ff(2.0), run=8), frame2(1 << 5 | 0x02, run=2), frame2(2 << 5 | 0x07, u32(1)),
    frame2(2 << 5 | 0x07, u32(4), run=5), frame2(1 << 5 | 0x07, u32(8)), frame2(1 << 5 | 0x18, b"\0"),
    frame2(1 << 5 | 0x07, u32(8), run=3), frame2(0 << 5 | 0x07, u32(6)), frame2(0 << 5 | 0x07, u32(8)),
    frame2(0 << 5 | 0x09 | RTR, run=1, res0=0xA5), frame2(0 << 5 | 0x18), frame2(0 << 5 | 0x07, u32(8), run=2),
    frame2(0 << 5 | 0x09, run=1)]))
put("odrive", "cancel_ramp.bin", b"".join([
    frame2(0 << 5 | 0x07, u32(8), run=1), frame2(0 << 5 | 0x07, u32(1)), frame2(0 << 5 | 0x07, u32(3), run=1),
    frame2(0 << 5 | 0x07, u32(1)), frame2(0 << 5 | 0x07, u32(7)), frame2(0 << 5 | 0x07, u32(8), run=2),
    frame2(1 << 5 | 0x0B, u32(1, 6)), frame2(1 << 5 | 0x07, u32(8)), frame2(1 << 5 | 0x0E, ff(3.5), run=4),
    frame2(1 << 5 | 0x0E, ff(-3.5), run=4), frame2(1 << 5 | 0x0F, ff(1.0, 0.5), run=3),
    frame2(2 << 5 | 0x0B, u32(2, 1)), frame2(2 << 5 | 0x07, u32(8)), frame2(2 << 5 | 0x0D, ff(-5.0), dlc=4, run=4)]))

# every frame of the frame table (rig/odrive/odrive_frames.py) to node 1, as the host may send it:
# RTR, one byte short of its min_dlc, at it, and at 8 bytes of 1.0f; then the cmd_ids no version has
sys.path.insert(0, "rig/odrive")
from odrive_frames import FRAMES  # noqa: E402

table = []
for fr in FRAMES:
    cid = 1 << 5 | fr.cmd
    table.append(frame2(cid | RTR, run=1))
    table += [frame2(cid, ff(1.0, 1.0)[:n], dlc=n) for n in sorted({max(fr.min_dlc - 1, 0), fr.min_dlc})]
    table.append(frame2(cid, ff(1.0, 1.0), run=1))
for cmd in sorted(set(range(32)) - {fr.cmd for fr in FRAMES}):
    table += [frame2(1 << 5 | cmd | RTR), frame2(1 << 5 | cmd, ff(1.0, 1.0))]
put("odrive", "frame_table.bin", b"".join(table))

# ---- gate: records (op: bits 0-1 kind, bits 2-7 ms to advance), messages as wmr-rig receives them
def msg(seq, tau, mode):
    c = command_t()
    c.utime, c.seq, c.nu, c.tau, c.mode = seq * 1000, seq, len(tau), list(tau), mode
    b = c.encode()
    return bytes([1 | 1 << 2, len(b)]) + b


put("gate", "session", msg(1, (0.5, -0.5, 0.1), 1) + bytes([0 | 1 << 2]) + msg(1, (1, 1, 1), 1) +
    msg(2, (9, 0, 0), 1) + msg(3, (0, 0, 0), 2) + bytes([0 | 1 << 2]) + msg(4, (1, 2, 3), 1) +
    msg(5, (0, 0, 0), 0) + msg(6, (4.9, -5, 5), 1) + bytes([0 | 63 << 2, 0 | 63 << 2]) + msg(7, (0, 0, 0), 7) +
    bytes([2 | 1 << 2, 1]) + struct.pack("<d", 2.5) + bytes([0]))
put("gate", "wrong_nu", msg(1, (0.5, -0.5), 1) + msg(2, (0.5, -0.5, 0.1, 0.2), 1) + msg(3, (0.5, -0.5, 0.1), 1) +
    bytes([0 | 1 << 2]))
put("gate", "truncated", bytes([1 | 1 << 2, 20]) + msg(1, (0, 0, 0), 1)[2:22] + bytes([3]))
print("seeds written to", C)
