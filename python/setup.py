"""Builds wmr._wmr, the extension over the plant library and the scenario runtime.

The plant's floating-point code must be compiled exactly as in wmr-sim (the release build's
-O3 -DNDEBUG, plus -fPIC), which is what makes a rollout wmr-sim's bits. Two ways, one set of flags:

- in the repository (python/ inside it, or WMR_ROOT): `make pic-libs` builds
  build/pic/libwmr.a and build/pic/libwmr_runtime.a, and the extension links them;
- from the sdist (no repository, no make): the sdist carries the libraries' sources in csrc/ (lib/,
  generated/, rig/runtime/, laid out as in the repository) and csrc/flags.txt, the compilers,
  flags and source lists the Makefile's pic-libs use (`make python-flags`, written when the sdist
  was made), and this file compiles them with those flags. It needs a C and C++ compiler, ar,
  Eigen and the toml++ headers.

Only the extension's own glue (src/_wmr.cpp, src/rollout.cpp) is compiled with setuptools' flags.
"""
import os
import shlex
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

HERE = Path(__file__).resolve().parent
CSRC = HERE / "csrc"  # only in an sdist
# the directories of the libraries' sources and headers, relative to the repository (and to csrc/)
SRC_DIRS = ("lib", "generated", "rig/runtime")


def repo_root():
    root = Path(os.environ.get("WMR_ROOT", HERE.parent)).resolve()
    return root if (root / "lib" / "wmr.h").is_file() else None


def source_root():
    """where lib/, generated/, rig/runtime/ and lcmtypes/ are: the sdist's csrc/ or the repository"""
    root = CSRC if CSRC.is_dir() else repo_root()
    if root is None:
        raise SystemExit(f"wmr: {HERE} is neither inside the wmr repository (set WMR_ROOT) nor an sdist (csrc/)")
    return root


FLAG_KEYS = ("CC", "CXX", "CFLAGS", "GENFLAGS", "CXXFLAGS", "LIBWMR_SRC", "RT_SRC")


def parse_flags(text):
    """make python-flags' KEY=VALUE lines (whatever else a make around us printed left out)"""
    out = {}
    for line in text.splitlines():
        key, eq, value = line.partition("=")
        if eq and key in FLAG_KEYS:
            out[key] = value
    missing = [k for k in FLAG_KEYS if k not in out]
    if missing:
        raise SystemExit(f"wmr: make python-flags gave no {', '.join(missing)}")
    return out


class Sdist(sdist):
    """The sdist with csrc/: the sources of lib/, generated/ and rig/runtime/ and the pic-libs' flags."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        dest = Path(base_dir) / "csrc"
        if CSRC.is_dir():  # an sdist made from an unpacked sdist: the same csrc/
            shutil.copytree(CSRC, dest)
            return
        root = repo_root()
        if root is None:
            raise SystemExit(f"wmr: the sdist needs the wmr repository around {HERE} (or WMR_ROOT)")
        out = subprocess.run(["make", "-C", str(root), "-s", "--no-print-directory", "python-flags"],
                             check=True, capture_output=True, text=True).stdout
        fl = parse_flags(out)
        names = set(fl["LIBWMR_SRC"].split() + fl["RT_SRC"].split())
        for d in SRC_DIRS:  # every header of these directories (the Makefile's -I list), the sources it builds
            names.update(str(p.relative_to(root)) for p in (root / d).iterdir() if p.suffix in (".h", ".hpp"))
        for name in sorted(names):
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / name, dest / name)
        for p in sorted(root.glob("lcmtypes/*.lcm")) + sorted(root.glob("lcmtypes/old/*.lcm")):
            (dest / p.relative_to(root)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(p, dest / p.relative_to(root))
        (dest / "flags.txt").write_text("".join(f"{k}={fl[k]}\n" for k in FLAG_KEYS))


def compile_libs(build_temp):
    """csrc/'s libraries, compiled with the pic-libs' flags: the paths of libwmr_runtime.a and libwmr.a"""
    fl = parse_flags((CSRC / "flags.txt").read_text())
    out = Path(build_temp).resolve() / "wmrlib"
    # the compilers the environment names, as make takes them; the flags are the Makefile's but
    # -Werror (another compiler's new warnings must not stop an install; a warning changes no code)
    cc = shlex.split(os.environ.get("CC", fl["CC"]))
    cxx = shlex.split(os.environ.get("CXX", fl["CXX"]))

    def flags(key):
        # the repository's include directories the sdist does not carry (LCM, the rig) left out
        return [f for f in shlex.split(fl[key])
                if f != "-Werror" and not (f.startswith("-I") and not f.startswith("-I/") and not (CSRC / f[2:]).is_dir())]

    def job(src):
        obj = out / (os.path.splitext(src)[0] + ".o")
        obj.parent.mkdir(parents=True, exist_ok=True)
        if src.startswith("generated/"):
            cmd = cc + flags("GENFLAGS")
        elif src.endswith(".cpp"):
            cmd = cxx + flags("CXXFLAGS")
        else:
            cmd = cc + flags("CFLAGS")
        cmd += ["-c", src, "-o", str(obj)]
        print(" ".join(cmd), flush=True)  # as make echoes it: the flags are what the bits depend on
        subprocess.run(cmd, cwd=CSRC, check=True)
        return obj

    libs = []
    with ThreadPoolExecutor(int(os.environ.get("WMR_JOBS", os.cpu_count() or 1))) as pool:
        for name, key in (("libwmr_runtime.a", "RT_SRC"), ("libwmr.a", "LIBWMR_SRC")):
            objs = list(pool.map(job, fl[key].split()))
            lib = out / name
            lib.unlink(missing_ok=True)
            subprocess.run([os.environ.get("AR", "ar"), "rcs", str(lib), *map(str, objs)], check=True)
            libs.append(str(lib))
    return libs


class BuildPy(build_py):
    """wmr.lcm's types: lcm-gen's Python bindings of lcmtypes/ (and lcmtypes/old/), generated here
    as the Makefile generates build/lcmgen/python, under the prefix wmr._lcmtypes (the LCM package
    is also called wmr; the prefix changes no fingerprint)"""

    def run(self):
        super().run()
        src = source_root()
        types = sorted(src.glob("lcmtypes/*.lcm")) + sorted(src.glob("lcmtypes/old/*.lcm"))
        gen = shutil.which("lcm-gen")
        if gen is None:
            raise SystemExit("wmr: lcm-gen is missing (pip install lcm==1.5.3, or Debian's liblcm-bin)")
        tmp = Path(self.get_finalized_command("build").build_temp).resolve() / "lcmgen"
        shutil.rmtree(tmp, ignore_errors=True)
        subprocess.run([gen, "-p", "--package-prefix", "wmr._lcmtypes", "--ppath", str(tmp), *map(str, types)], check=True)
        # lcm-gen also writes a wmr/__init__.py of its own: only its wmr/_lcmtypes/ is taken
        dest = Path(self.build_lib) / "wmr" / "_lcmtypes"
        shutil.rmtree(dest, ignore_errors=True)
        shutil.copytree(tmp / "wmr" / "_lcmtypes", dest)


class BuildExt(build_ext):
    def run(self):
        root = source_root()
        if root == CSRC:
            objects = compile_libs(self.build_temp)
        else:
            # make is incremental: a no-op when the libraries are current, a rebuild after a change in lib/
            if os.environ.get("WMR_SKIP_MAKE") != "1":
                subprocess.run(["make", "-C", str(root), "--no-print-directory", "pic-libs"], check=True)
            pic = root / "build" / "pic"
            objects = [str(pic / "libwmr_runtime.a"), str(pic / "libwmr.a")]
        for ext in self.extensions:
            ext.include_dirs += [str(root / d) for d in SRC_DIRS]
            # the runtime before the plant library (the runner calls it): no LCM, no sockets
            ext.extra_objects = objects
        super().run()


ext = Pybind11Extension(
    "wmr._wmr",
    ["src/_wmr.cpp", "src/rollout.cpp"],
    depends=["src/wmr_py.hpp"],
    libraries=["m"],
    cxx_std=17,
    extra_compile_args=["-O2", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter"],
    # the libraries' debug information is 80 MB of the 81 (the code is untouched, as in the FMU)
    extra_link_args=["-Wl,--strip-debug"],
)

setup(ext_modules=[ext], cmdclass={"build_ext": BuildExt, "build_py": BuildPy, "sdist": Sdist})
