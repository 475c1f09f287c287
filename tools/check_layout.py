#!/usr/bin/env python3
"""The layout's rules (docs/design.md section 9), checked on the sources' #include lines.

usage: tools/check_layout.py [REPO]   (make test runs it; exit 1 and one line per broken rule)

- each layer includes only its own headers and those of the layers before it: lib/ and
  generated/ nothing of rig/ or tools/; rig/runtime/ nothing of rig/lcm, rig/odrive, rig/loop,
  and no LCM or socket header (the FMU and the Python extension link it alone);
- the transports (rig/lcm/, rig/odrive/) never include the loop's header, rig_loop.h: they see
  the loop only as its ports (rig_port.h);
- no cycle between modules (a module: foo.c and foo.h; a private header foo_int.h belongs to foo).
"""
import os
import re
import subprocess
import sys

REPO = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INC = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]', re.M)
LAYERS = ["rig/runtime", "rig/lcm", "rig/odrive", "rig/loop"]
FORBIDDEN_IN_RUNTIME = ("lcm/", "sys/socket.h", "linux/can.h", "netinet/", "arpa/inet.h")


def sources():
    out = subprocess.run(["git", "ls-files", "*.c", "*.cpp", "*.h", "*.hpp"], cwd=REPO, capture_output=True, text=True,
                         check=True).stdout.split()
    return [f for f in out if not f.startswith(("tests/", "build/"))]


def module(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    return stem[:-4] if stem.endswith("_int") else stem


def main():
    files = sources()
    where = {os.path.basename(f): f for f in files if f.endswith((".h", ".hpp"))}
    bad = []
    deps = {}
    for f in files:
        text = open(os.path.join(REPO, f), encoding="utf-8", errors="replace").read()
        for kind, inc in INC.findall(text):
            target = where.get(os.path.basename(inc)) if kind == '"' else None
            if f.startswith(("lib/", "generated/")) and target and not target.startswith(("lib/", "generated/")):
                bad.append(f"{f}: the plant library includes {target}")
            if f.startswith("rig/runtime/"):
                if target and any(target.startswith(l) for l in LAYERS[1:]):
                    bad.append(f"{f}: the runtime includes {target} (a later layer)")
                if kind == "<" and inc.startswith(FORBIDDEN_IN_RUNTIME):
                    bad.append(f"{f}: the runtime includes <{inc}> (no LCM, no sockets)")
            if f.startswith(("rig/lcm/", "rig/odrive/")) and os.path.basename(inc) == "rig_loop.h":
                bad.append(f"{f}: a transport includes the loop's header (it sees rig_port.h only)")
            if target and module(target) != module(f):
                deps.setdefault(module(f), set()).add(module(target))
    # cycles: a depth-first search that reports each back edge's loop once
    state, stack, seen = {}, [], set()

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(deps.get(m, ())):
            if state.get(d) == 1:
                loop = stack[stack.index(d):] + [d]
                key = frozenset(loop)
                if key not in seen:
                    seen.add(key)
                    bad.append("module cycle: " + " -> ".join(loop))
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(deps):
        if m not in state:
            visit(m)
    for b in bad:
        print(f"check_layout: {b}")
    if not bad:
        print(f"check_layout: {len(files)} sources, {len(deps)} modules: the layers hold, no module cycle")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
