"""Builds wmr._wmr against the repository's position-independent libraries (make pic-libs).

The libraries are compiled by the repository's Makefile with the release build's flags
(-O3 -DNDEBUG, plus -fPIC), never by this file, so that the extension's steps are wmr-sim's bits.
"""
import os
import subprocess
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension
from setuptools import setup

HERE = Path(__file__).resolve().parent
ROOT = Path(os.environ.get("WMR_ROOT", HERE.parent)).resolve()
if not (ROOT / "lib" / "wmr.h").is_file():
    raise SystemExit(f"wmr: {ROOT} is not the wmr repository (set WMR_ROOT)")
PIC = ROOT / "build" / "pic"

# make is incremental: a no-op when the libraries are current, a rebuild after a change in lib/
if os.environ.get("WMR_SKIP_MAKE") != "1":
    subprocess.run(["make", "-C", str(ROOT), "--no-print-directory", "pic-libs"], check=True)

ext = Pybind11Extension(
    "wmr._wmr",
    ["src/_wmr.cpp", "src/rollout.cpp"],
    depends=["src/wmr_py.hpp"],
    include_dirs=[str(ROOT / d) for d in ("lib", "generated", "rig/runtime")],
    # the runtime before the plant library (the runner calls it): no LCM, no sockets
    extra_objects=[str(PIC / "libwmr_runtime.a"), str(PIC / "libwmr.a")],
    libraries=["m"],
    cxx_std=17,
    extra_compile_args=["-O2", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter"],
)

setup(ext_modules=[ext])
