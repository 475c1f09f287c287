#!/usr/bin/env bash
# Prerequisites of the project: Debian packages and the pinned Python packages of tools/.
#   tools/deps.sh install   install whatever is missing (needs root for apt-get)
#   tools/deps.sh check     the same, but only when something is missing (make run/test call this)
#   tools/deps.sh check fuzz   also clang for `make fuzz` (install always installs it; make test
#                              does not need it: the fuzz replays build with gcc)
#   tools/deps.sh check spy    also what `make lcm-spy` needs; spy-check: and `make lcm-spy-check`
#   tools/deps.sh check soak   also cyclictest for `make soak`
#   tools/deps.sh check fmu    also the pins of fmu/requirements.txt: FMPy, fmutool, libcosimpy
#                              (make fmu, make test; install always installs them)
#   tools/deps.sh check python    also the Python package's pins (python/requirements.txt: make
#                                 python, make python-test; install always installs them)
set -euo pipefail
cd "$(dirname "$0")/.."

# build + unit tests (toml++ parses the scenarios); LCM (library, lcm-gen, lcm-logger, Java for
# lcm-spy); the vcan virtual machine
DEB_PKGS=(g++ make pkg-config libeigen3-dev libtomlplusplus-dev check python3-pip libnlopt-dev
          liblcm-dev liblcm-bin liblcm-java default-jdk-headless
          iproute2 util-linux qemu-system-x86 busybox-static cpio can-utils xz-utils binutils)
# make fuzz: clang 14 with libFuzzer and the sanitizer runtimes (Debian 12 ships them apart)
FUZZ_PKGS=(clang libclang-rt-14-dev)
# make lcm-spy: a JRE with AWT and jchart2d (its message viewer's charts; liblcm-java lacks the
# dependency); make lcm-spy-check: also a virtual X display and xwininfo
SPY_PKGS=(default-jre libjchart2d-java)
SPY_CHECK_PKGS=(xvfb x11-utils)
# the Python package's extension: Python's headers for Debian's python3
PYEXT_PKGS=(python3-dev)
# make soak: cyclictest, the machine's own lateness beside the rig's
SOAK_PKGS=(rt-tests)
case "${1:-check}:${2:-}" in
  install:*) DEB_PKGS+=("${FUZZ_PKGS[@]}" "${SPY_PKGS[@]}" "${SPY_CHECK_PKGS[@]}" "${PYEXT_PKGS[@]}" "${SOAK_PKGS[@]}") ;;
  *:soak) DEB_PKGS+=("${SOAK_PKGS[@]}") ;;
  *:python) DEB_PKGS+=("${PYEXT_PKGS[@]}") ;;
  *:fuzz) DEB_PKGS+=("${FUZZ_PKGS[@]}") ;;
  *:spy) DEB_PKGS+=("${SPY_PKGS[@]}") ;;
  *:spy-check) DEB_PKGS+=("${SPY_PKGS[@]}" "${SPY_CHECK_PKGS[@]}") ;;
esac
PY=${PYTHON:-python3}
FMU_PY=0
case "${1:-check}:${2:-}" in install:* | *:fmu) FMU_PY=1 ;; esac
# the Python package (python/): checked only where it is built, so make all and make run need none of it
PY_REQS=(tools/requirements.txt)
case "${1:-check}:${2:-}" in
  install:* | *:python) PY_REQS+=(python/requirements.txt) ;;
esac

missing_deb=()
for p in "${DEB_PKGS[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing_deb+=("$p")
done
py_ok=1
"$PY" - "${PY_REQS[@]}" <<'PY' 2>/dev/null || py_ok=0
import sys
import sympy, numpy, matplotlib, lcm, cantools, can
pins = dict(l.strip().split("==") for l in open("tools/requirements.txt") if "==" in l)
# the exact pins that matter: the generator's output (sympy), the socketcand client (python-can)
ok = sympy.__version__ == pins["sympy"] and can.__version__ == pins["python-can"]
if len(sys.argv) > 2:
    # python/requirements.txt: every exact pin installed, at its version
    from importlib.metadata import version
    for line in open(sys.argv[2]):
        line = line.split("#")[0].strip()
        if "==" in line:
            name, want = line.split("==")
            ok = ok and version(name) == want
sys.exit(0 if ok else 1)
PY
fmu_ok=1
if [ "$FMU_PY" -eq 1 ]; then
  "$PY" - <<'PY' 2>/dev/null || fmu_ok=0
import sys
from importlib.metadata import version
# every pin of fmu/requirements.txt installed, at its version (a missing one raises: not ok)
pins = dict(l.split("#")[0].strip().split("==") for l in open("fmu/requirements.txt") if "==" in l.split("#")[0])
sys.exit(0 if all(version(name) == want for name, want in pins.items()) else 1)
PY
fi

if [ "${#missing_deb[@]}" -eq 0 ] && [ "$py_ok" -eq 1 ] && [ "$fmu_ok" -eq 1 ]; then
  [ "${1:-check}" = install ] && echo "deps: everything is installed"
  exit 0
fi

if [ "${#missing_deb[@]}" -gt 0 ]; then
  echo "deps: installing Debian packages: ${missing_deb[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "deps: need root for apt-get; run: sudo apt-get install ${missing_deb[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing_deb[@]}" >/dev/null
fi
if [ "$py_ok" -eq 0 ]; then
  echo "deps: installing Python packages from ${PY_REQS[*]}"
  reqs=()
  for r in "${PY_REQS[@]}"; do reqs+=(-r "$r"); done
  # Debian's own python3 refuses pip installs (PEP 668) unless told; a pyenv/venv python does not.
  "$PY" -m pip install -q --disable-pip-version-check "${reqs[@]}" ||
    "$PY" -m pip install -q --disable-pip-version-check --break-system-packages "${reqs[@]}"
fi
if [ "$fmu_ok" -eq 0 ]; then
  echo "deps: installing Python packages from fmu/requirements.txt"
  "$PY" -m pip install -q --disable-pip-version-check -r fmu/requirements.txt ||
    "$PY" -m pip install -q --disable-pip-version-check --break-system-packages -r fmu/requirements.txt
fi
