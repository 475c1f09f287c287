#!/usr/bin/env python3
"""Self-test of tests/odrive_host.py's logic, in-process, no CAN and no rig: the host sequence runs
against tests/odrive_fake.py over python-can's "virtual" bus, once as it should pass (both
protocols) and once per fault of the fake, each of which must fail the named check and only
checks after it. Short timings (0.3 s calibration, a 2.5 s stream): about 40 s in all.

usage: tests/odrive_host_selftest.py
Prints one line per case and "odrive_host_selftest: N passed, M failed"; exit 0 if all pass.
"""
import contextlib
import io
import os
import sys
import threading

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import odrive_fake  # noqa: E402
import odrive_host  # noqa: E402

FAST = ["--calib-s", "0.3", "--calib-tol", "0.5", "--seconds", "2.5", "--settle", "1.0"]
# (fault, protocol, expected exit status, text a FAIL line must contain)
CASES = [
    ("none", "0.6", 0, None),
    ("none", "0.5", 0, None),
    ("calib_stuck", "0.6", 1, "calibration"),
    ("no_closed_loop", "0.6", 1, "closed loop (state 8) on every axis"),
    ("error_bit", "0.5", 1, "error bit or a wrong flag"),
    ("slow", "0.6", 1, "Vel_Estimate after settling"),
    ("drift", "0.6", 1, "steering held at"),
    ("traj_flag", "0.6", 1, "Trajectory_Done_Flag 0"),
]


def run_case(k, fault, protocol):
    import can
    import cantools
    channel = f"odrive-selftest-{k}"
    host_args = odrive_host.parse_args(["--protocol", protocol, "--interface", "socketcan"] + FAST)
    fake_args = odrive_fake.parse_args(["--interface", "virtual", "--channel", channel, "--protocol", protocol,
                                        "--calib-s", "0.3", "--fault", fault])
    db = cantools.database.load_file(host_args.dbc)
    fake_bus = can.Bus(interface="virtual", channel=channel)
    host_bus = can.Bus(interface="virtual", channel=channel)
    stop = threading.Event()
    fake = odrive_fake.Fake(fake_bus, db, fake_args, stop)
    th = threading.Thread(target=fake.run, daemon=True)
    th.start()
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            rc = odrive_host.run(host_bus, db, host_args)
    finally:
        stop.set()
        th.join(5)
        host_bus.shutdown()
        fake_bus.shutdown()
    return rc, out.getvalue()


def main():
    passed = failed = 0
    for k, (fault, protocol, want_rc, want_text) in enumerate(CASES):
        rc, text = run_case(k, fault, protocol)
        fails = [ln.strip() for ln in text.splitlines() if ln.strip().startswith("FAIL")]
        ok = rc == want_rc and (want_text is None or any(want_text in ln for ln in fails)) \
            and (want_rc != 0 or not fails)
        passed += ok
        failed += not ok
        first = fails[0] if fails else "no check failed"
        print(f"  {'ok  ' if ok else 'FAIL'} fake '{fault}' ({protocol}): exit {rc} (want {want_rc}); {first[:150]}")
        if not ok:
            print("    " + text.replace("\n", "\n    "))
    print(f"odrive_host_selftest: {passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
