#!/usr/bin/env python3
"""Malformed calls into the FMUs' C API (docs/fmu.md, "Errors"): refused, never a crash. make fmu-test, make fmu-asan.

  tests/fmu_null_test.py BUILD     (the FMUs in build/ or $WMR_FMU_DIR, as tests/fmu_test.py)

- every exported fmi2* / fmi3* function that takes an instance (the list from `nm -D`, each
  signature from the standard's header that the FMUs are compiled against), called with a NULL
  instance and 0 / NULL for the other arguments: fmi*Error (nothing to log with);
  fmi*FreeInstance(NULL) is a no-op;
- with a real instance (initialized, its logger captured): every getter and setter with 1 value
  reference and one of its arrays NULL, the FMU-state calls with a NULL state or output,
  SetDebugLogging with NULL categories: fmi*Error and one logged message naming the function and
  the argument; after them all the instance still steps.
The calls run in child processes (this script with --child): a crash fails the call in flight, and
a new child goes on with the next call.
"""
import ctypes
import json
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from ctypes import byref

import fmpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_test import DT, FMUS, check  # noqa: E402  (the FMUs' paths and the shared count)
import fmu_test  # noqa: E402

PLATFORM = {3: "x86_64-linux", 2: "linux64"}
HEADERS = os.path.join(os.path.dirname(fmpy.__file__), "c-code")  # fmu/gen_fmu.py headers: what the FMUs are built with
ERROR = 3  # fmi2Error and fmi3Error


# the scalar argument types of the FMI functions; a type not here fails the run (a signature this test cannot call)
SCALARS = {"size_t": ctypes.c_size_t, "fmi2Real": ctypes.c_double, "fmi3Float64": ctypes.c_double, "fmi3Float32": ctypes.c_float,
           "fmi2Boolean": ctypes.c_int, "fmi3Boolean": ctypes.c_bool, "fmi2Integer": ctypes.c_int32, "fmi3Int32": ctypes.c_int32,
           "fmi2ValueReference": ctypes.c_uint32, "fmi3ValueReference": ctypes.c_uint32, "fmi2StatusKind": ctypes.c_int,
           "fmi2Type": ctypes.c_int}
POINTERS = {"fmi2Component", "fmi3Instance", "fmi2FMUstate", "fmi3FMUState", "fmi2String", "fmi3String",
            "fmi2ComponentEnvironment", "fmi3InstanceEnvironment", "fmi3LogMessageCallback", "fmi3ClockUpdateCallback",
            "fmi3LockPreemptionCallback", "fmi3UnlockPreemptionCallback", "fmi3IntermediateUpdateCallback"}
# the front ends' spelling of the FMI 3 getters' and setters' arguments, which their messages use
ALIAS = {"valueReferences": "vr", "nValueReferences": "nvr"}


def signatures(v):
    """{name: (returns a status, [(argument name, ctypes type or None for a pointer, C type)])} from fmi{v}FunctionTypes.h."""
    text = open(os.path.join(HEADERS, f"fmi{v}FunctionTypes.h")).read()
    text = re.sub(r"/\*.*?\*/|//[^\n]*", "", text, flags=re.S)
    out = {}
    for ret, name, params in re.findall(r"typedef\s+([\w\s*]+?)\s*\b(fmi%d\w+)TYPE\s*\(([^;]*?)\)\s*;" % v, text, flags=re.S):
        args = []
        for p in params.split(","):
            p = p.strip()
            if p in ("void", ""):
                continue
            words = p.replace("*", " * ").replace("[]", " [] ").split()
            base = [w for w in words if w not in ("const", "*", "[]")]
            typ, argname = base[0], base[-1]
            if "*" in words or "[]" in words or typ in POINTERS:
                args.append((argname, None, typ))
            elif typ in SCALARS:
                args.append((argname, SCALARS[typ], typ))
            else:
                raise SystemExit(f"fmu_null_test: {name}: no ctypes type for '{p}'")
        out[name] = (ret.strip() == f"fmi{v}Status", args)
    return out


def takes_instance(args, v):
    return bool(args) and args[0][2] == ("fmi2Component" if v == 2 else "fmi3Instance")


def exported(so):
    r = subprocess.run(["nm", "-D", "--defined-only", so], capture_output=True, text=True, check=True)
    return sorted(l.split()[-1] for l in r.stdout.splitlines() if l.split() and l.split()[-1].startswith("fmi"))


def function(lib, sig, name):
    status, args = sig[name]
    f = getattr(lib, name)
    f.restype = ctypes.c_int if status else None
    f.argtypes = [ctypes.c_void_p if t is None else t for _, t, _ in args]
    return f


def zero_args(args):
    return [None if t is None else t(0) for _, t, _ in args[1:]]


# ---- the child: runs the cases from START, one line before and one after each ----------------

class Instance:
    """A real instance through FMPy (its logger proxy formats FMI 2's variadic messages), initialized."""

    def __init__(self, v, unzipped):
        from fmpy import read_model_description
        md = read_model_description(unzipped)
        self.log = []
        if v == 3:
            from fmpy.fmi3 import FMU3Slave
            self.f = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="wmr_robot", instanceName="null")
            self.f.instantiate(logMessage=lambda env, status, cat, msg: self.log.append(msg.decode()))
        else:
            from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
            from fmpy.logging import addLoggerProxy
            self.f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="wmr_robot", instanceName="null")
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append(msg.decode()))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(byref(cb))
            self.cb = cb
            self.f.instantiate(callbacks=cb)
            self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()
        self.f.exitInitializationMode()
        self.c = self.f.component

    # the FMU-state calls' inputs: a state, its serialized size and bytes (the calls themselves checked first)
    def states(self, v, lib, sig):
        n = {2: ("fmi2GetFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate"),
             3: ("fmi3GetFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState")}[v]
        self.state, size, self.out = ctypes.c_void_p(), ctypes.c_size_t(), ctypes.c_void_p()
        ok = function(lib, sig, n[0])(self.c, byref(self.state)) == 0
        ok = ok and function(lib, sig, n[1])(self.c, self.state, byref(size)) == 0
        self.size = size.value
        self.buf = ctypes.create_string_buffer(self.size)
        if not (ok and function(lib, sig, n[2])(self.c, self.state, self.buf, self.size) == 0):
            raise RuntimeError(f"a state, its size and bytes not had: {self.log}")


def refused(ctx, fn, arg, call):
    """call() returns fmi*Error and logs one message naming fn and arg."""
    n = len(ctx.log)
    rc = call()
    new = ctx.log[n:]
    ok = rc == ERROR and len(new) == 1 and new[0].startswith(f"{fn}: ") and f"{ALIAS.get(arg, arg)} is NULL" in new[0]
    return ok, f"status {rc}, logged {new}"


# the calls with a real instance and one NULL output or input: (function, the NULL argument, the other arguments)
STATE_CASES = {
    2: [("fmi2GetFMUstate", "state", lambda x: [None]),
        ("fmi2SetFMUstate", "state", lambda x: [None]),
        ("fmi2SerializedFMUstateSize", "size", lambda x: [x.state, None]),
        ("fmi2SerializeFMUstate", "state", lambda x: [None, x.buf, x.size]),
        ("fmi2SerializeFMUstate", "bytes", lambda x: [x.state, None, x.size]),
        ("fmi2DeSerializeFMUstate", "bytes", lambda x: [None, x.size, byref(x.out)]),
        ("fmi2DeSerializeFMUstate", "state", lambda x: [x.buf, x.size, None]),
        ("fmi2GetRealStatus", "value", lambda x: [2, None]),  # fmi2LastSuccessfulTime
        ("fmi2GetBooleanStatus", "value", lambda x: [3, None]),  # fmi2Terminated
        ("fmi2SetDebugLogging", "categories", lambda x: [1, 2, None])],
    3: [("fmi3GetFMUState", "state", lambda x: [None]),
        ("fmi3SetFMUState", "state", lambda x: [None]),
        ("fmi3SerializedFMUStateSize", "size", lambda x: [x.state, None]),
        ("fmi3SerializeFMUState", "state", lambda x: [None, x.buf, x.size]),
        ("fmi3SerializeFMUState", "serializedState", lambda x: [x.state, None, x.size]),
        ("fmi3DeserializeFMUState", "serializedState", lambda x: [None, x.size, byref(x.out)]),
        ("fmi3DeserializeFMUState", "state", lambda x: [x.buf, x.size, None]),
        ("fmi3SetDebugLogging", "categories", lambda x: [True, 2, None])],
}
ACCESSORS = {2: r"fmi2(Get|Set)(Real|Integer|Boolean|String)$",
             3: r"fmi3(Get|Set)(Float32|Float64|U?Int(8|16|32|64)|Boolean|String|Binary|Clock)$"}


def cases(v, so, unzipped):
    """[(label, call returning (ok, detail))], the same list in every child."""
    sig = signatures(v)
    lib = ctypes.CDLL(so)  # the file FMPy loads too: one copy of the library in the process
    made = {}

    def inst():
        if "i" not in made:
            x = Instance(v, unzipped)
            x.states(v, lib, sig)
            made["i"] = x
        return made["i"]

    out = []
    for name in exported(so):
        if name not in sig:
            out.append((f"{name}: its signature", lambda: (False, "exported but not in the standard's header")))
        elif takes_instance(sig[name][1], v):
            def null_instance(f=function(lib, sig, name), status=sig[name][0], args=sig[name][1]):
                rc = f(None, *zero_args(args))
                return (rc == ERROR if status else rc is None), f"returned {rc}"
            out.append((f"{name}(NULL, 0...)", null_instance))
    for name in sorted(n for n in sig if re.match(ACCESSORS[v], n)):
        args = sig[name][1]
        ptrs = [k for k in range(1, len(args)) if args[k][1] is None]
        for k in ptrs:
            def accessor(f=function(lib, sig, name), name=name, args=args, k=k, ptrs=ptrs):
                x = inst()
                vals = []
                for j, (_, t, _) in enumerate(args[1:], 1):
                    if j == k:
                        vals.append(None)
                    elif t is None:  # the value references 1 (tau_1, an input), the other arrays zeros
                        vals.append((ctypes.c_uint32 * 16)(*[1] * 16) if j == ptrs[0] else (ctypes.c_uint64 * 16)())
                    else:
                        vals.append(t(1))
                return refused(x, name, args[k][0], lambda: f(x.c, *vals))
            out.append((f"{name}(c, {args[k][0]} = NULL, n = 1)", accessor))
    for name, arg, rest in STATE_CASES[v]:
        def state_call(f=function(lib, sig, name), name=name, arg=arg, rest=rest):
            x = inst()
            return refused(x, name, arg, lambda: f(x.c, *rest(x)))
        out.append((f"{name}(c, {arg} = NULL)", state_call))

    def free_null_state(f=function(lib, sig, f"fmi{v}FreeFMU{'s' if v == 2 else 'S'}tate")):
        rc = f(inst().c, None)
        return rc == 0, f"returned {rc} (a NULL state pointer is ignored, as the standard says)"

    def still_steps():
        x = inst()
        f = function(lib, sig, f"fmi{v}DoStep")
        if v == 2:
            rc = f(x.c, 0.0, DT, 1)
        else:
            flags, last = [ctypes.c_bool() for _ in range(3)], ctypes.c_double()
            rc = f(x.c, 0.0, DT, False, *[byref(b) for b in flags], byref(last))
        return rc == 0, f"doStep returned {rc}: {x.log[-1:]}"
    out += [(f"fmi{v}FreeFMUstate(c, NULL)", free_null_state), ("the instance steps after the refused calls", still_steps)]
    return out


def child(v, so, unzipped, start):
    todo = cases(v, so, unzipped)
    print(json.dumps({"total": len(todo)}), flush=True)
    for i in range(start, len(todo)):
        label, call = todo[i]
        print(json.dumps({"start": i, "label": label}), flush=True)
        try:
            ok, detail = call()
        except Exception as e:  # a Python-side failure of the case, not of the FMU
            ok, detail = False, repr(e)
        print(json.dumps({"done": i, "ok": bool(ok), "detail": detail}), flush=True)
    return 0


# ---- the parent: a child per crash ----------------------------------------------------------

def run_cases(v, unzipped):
    so = os.path.join(unzipped, "binaries", PLATFORM[v], "wmr_robot.so")
    start, total, seen, names = 0, None, 0, set()
    while True:
        r = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", str(v), so, unzipped, str(start)],
                           capture_output=True, text=True, timeout=600)
        inflight = None
        for line in r.stdout.splitlines():
            if not line.startswith("{"):
                continue
            m = json.loads(line)
            if "total" in m:
                total = m["total"]
            elif "start" in m:
                inflight = (m["start"], m["label"])
            elif "done" in m:
                check(m["ok"], f"FMI {v}: {inflight[1]}: {m['detail']}")
                names.add(inflight[1].split("(")[0])
                seen, inflight = seen + 1, None
        if inflight is None:
            check(r.returncode == 0 and total is not None, f"FMI {v}: the child failed between calls (exit {r.returncode}): {r.stderr[-3000:]}")
            break
        seen += 1
        check(False, f"FMI {v}: {inflight[1]} crashed the process (exit {r.returncode}):\n{r.stderr[-3000:]}")
        start = inflight[0] + 1
        if start >= total:
            break
    check(total is not None and seen == total, f"FMI {v}: {seen} of {total} cases ran")
    return total or 0


def main():
    tmp = tempfile.mkdtemp(prefix="wmr-fmu-null-")
    counts = {}
    for v, path in FMUS.items():
        unzipped = os.path.join(tmp, f"fmi{v}")
        with zipfile.ZipFile(path) as z:
            z.extractall(unzipped)
        counts[v] = run_cases(v, unzipped)
        so = os.path.join(unzipped, "binaries", PLATFORM[v], "wmr_robot.so")
        sig = signatures(v)
        with_instance = [n for n in exported(so) if n in sig and takes_instance(sig[n][1], v)]
        # the standard's every function that takes an instance is exported (and so called above)
        missing = [n for n, (_, args) in sig.items() if takes_instance(args, v) and n not in with_instance]
        check(not missing and len(with_instance) >= (40 if v == 2 else 70),
              f"FMI {v}: {len(with_instance)} exported functions take an instance; not exported: {missing}")
    print(f"fmu-null-test: {fmu_test.passed} passed, {fmu_test.failed} failed ({counts[3]} FMI 3 and {counts[2]} FMI 2 calls)")
    return 1 if fmu_test.failed else 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        sys.exit(child(int(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5])))
    sys.exit(main())
