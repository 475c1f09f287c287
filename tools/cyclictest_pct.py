#!/usr/bin/env python3
"""Lateness percentiles [us] from a cyclictest histogram (cyclictest -q -h N > FILE): min, p50,
p99, p999, max and the loop count; what beyond the histogram overflowed counts as its max. Used
by make soak's report and make bench-rt, which run cyclictest beside wmr-rig at its period.

    tools/cyclictest_pct.py FILE     prints "min p50 p99 p999 max n" (nothing if no histogram)"""
import re
import sys


def cyclictest(path):
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    hist, over, mx = [], 0, None
    for ln in text.splitlines():
        m = re.match(r"^(\d{6}) (\d+)$", ln)
        if m:
            hist.append((int(m.group(1)), int(m.group(2))))
        elif ln.startswith("# Histogram Overflows:"):
            over = int(ln.split(":")[1].split()[0])
        elif ln.startswith("# Max Latencies:"):
            mx = int(ln.split(":")[1].split()[0])
    n = sum(c for _, c in hist) + over
    if n == 0 or mx is None:
        return None
    pct = {}
    for name, p in (("p50", 0.5), ("p99", 0.99), ("p999", 0.999)):
        want, acc, v = p * n, 0, mx
        for us, c in hist:
            acc += c
            if acc >= want:
                v = us
                break
        pct[name] = v
    pct["min"] = next((us for us, c in hist if c > 0), mx)
    pct["max"] = mx
    pct["n"] = n
    return pct


if __name__ == "__main__":
    c = cyclictest(sys.argv[1])
    if c:
        print(c["min"], c["p50"], c["p99"], c["p999"], c["max"], c["n"])
