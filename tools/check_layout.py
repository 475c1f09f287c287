#!/usr/bin/env python3
"""The layout's rules (docs/design.md section 9), checked on the sources' #include lines.

usage: tools/check_layout.py [REPO]   (make test runs it; exit 1 and one line per broken rule)

- each layer includes only its own headers and those of the layers before it: lib/ and
  generated/ nothing of rig/ or tools/; rig/runtime/ nothing of rig/lcm, rig/odrive, rig/loop,
  and no LCM or socket header (the FMU and the Python extension link it alone);
- the transports (rig/lcm/, rig/odrive/) never include the loop's header, rig_loop.h: they see
  the loop only as its ports (rig_port.h);
- no cycle between modules (a module: foo.c and foo.h; a private header foo_int.h belongs to foo);
- every hand-written file (C, C++, Python, shell) at most 500 lines, every function at most 80
  (what a generator writes, generated/ and rig/odrive/odrive_frames.h, is not hand-written).
"""
import ast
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


MAX_FILE, MAX_FN = 500, 80
# written by a generator (each says so in its first lines): not hand-written
GENERATED = ("generated/", "rig/odrive/odrive_frames.h")
CODE = ("*.c", "*.cpp", "*.h", "*.hpp", "*.py", "*.sh")
OPEN = re.compile(r"\)\s*(?:const\s*)?(?:noexcept\s*)?(?:override\s*)?(?:->\s*[\w:<>*& ]+)?\{\s*$")
NOT_FN = re.compile(r"^\s*(?:\}|#|(?:if|for|while|switch|else|do|return|catch|case)\b)")


def _code(line):
    """line without strings, character literals and comments"""
    line = re.sub(r'"(\\.|[^"\\])*"|\'(\\.|[^\'\\])*\'', '""', line)
    return re.sub(r"//.*|/\*.*?\*/", "", line)


def c_functions(lines):
    """(signature, first line, last line) of each function definition: a line that ends a
    parenthesised signature with '{', back to where its parentheses open, on to its closing brace
    (control statements, lambdas and macros are not functions)."""
    code = [_code(x) for x in lines]
    out = []
    for i, c in enumerate(code):
        if not OPEN.search(c.rstrip()):
            continue
        depth, j = 0, i
        while j >= 0:
            depth += code[j].count(")") - code[j].count("(")
            if depth <= 0:
                break
            j -= 1
        if j < 0 or NOT_FN.match(code[j]) or "[" in code[j].split("(")[0] or "=" in code[j].split("(")[0]:
            continue
        depth, k = 0, i
        while k < len(code):
            depth += code[k].count("{") - code[k].count("}")
            if depth <= 0:
                break
            k += 1
        out.append((lines[j].strip()[:60], j + 1, k + 1))
    return out


def py_functions(text):
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.append((node.name, node.lineno, node.end_lineno))
    return out


def size_problems(repo):
    files = subprocess.run(["git", "ls-files", *CODE], cwd=repo, capture_output=True, text=True, check=True).stdout.split()
    bad = []
    for f in files:
        if f.startswith(GENERATED):
            continue
        text = open(os.path.join(repo, f), encoding="utf-8", errors="replace").read()
        n = text.count("\n")
        if n > MAX_FILE:
            bad.append(f"{f}: {n} lines (at most {MAX_FILE})")
        if f.endswith(".py"):
            fns = py_functions(text)
        elif f.endswith(".sh"):
            fns = []
        else:
            fns = c_functions(text.split("\n"))
        for name, a, b in fns:
            if b - a + 1 > MAX_FN:
                bad.append(f"{f}:{a}: {name}: {b - a + 1} lines (at most {MAX_FN})")
    return bad, len(files)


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
    sized, nsized = size_problems(REPO)
    bad += sized
    for b in bad:
        print(f"check_layout: {b}")
    if not bad:
        print(f"check_layout: {len(files)} sources, {len(deps)} modules: the layers hold, no module cycle; "
              f"{nsized} files within {MAX_FILE} lines, their functions within {MAX_FN}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
