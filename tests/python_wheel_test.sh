#!/usr/bin/env bash
# The sdist builds alone and its wheel is wmr-sim's bits: the sdist of python/, unpacked in a
# temporary directory outside the repository, built into a wheel there with no make on the PATH
# (a make that fails stands first on it), the wheel installed into a fresh venv, and the package's
# tests run from that venv beside copies of the files they read, against this build's wmr-sim;
# then the LCM controller from that venv against wmr-rig (tests/python_lcm_test.sh).
#   tests/python_wheel_test.sh BUILD   (make python-test runs it; BUILD holds wmr-sim)
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
SIM=$REPO/${1:-build}/wmr-sim
PY=${PYTHON:-python3}
[ -x "$SIM" ] || { echo "python_wheel_test: $SIM is missing (make $SIM)" >&2; exit 1; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

t0=$(date +%s)
"$PY" -m build --sdist --no-isolation --outdir "$T/sdist" python >"$T/sdist.log" 2>&1 ||
  { cat "$T/sdist.log" >&2; echo "python_wheel_test: the sdist did not build" >&2; exit 1; }
sdist=$(echo "$T"/sdist/wmr-*.tar.gz)
mkdir -p "$T/src" "$T/nomake"
tar -xzf "$sdist" -C "$T/src"
printf '#!/bin/sh\necho "python_wheel_test: make called from the sdist build" >&2\nexit 1\n' >"$T/nomake/make"
chmod +x "$T/nomake/make"
# no build isolation: the pinned setuptools and pybind11 of this environment (no download)
(cd "$T"/src/wmr-* && env -u WMR_ROOT PATH="$T/nomake:$PATH" \
   "$PY" -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation -w "$T/wheel" .) \
   >"$T/wheel.log" 2>&1 || { cat "$T/wheel.log" >&2; echo "python_wheel_test: the wheel did not build from the sdist" >&2; exit 1; }
t1=$(date +%s)
whl=$(echo "$T"/wheel/wmr-*.whl)
echo "python_wheel_test: $(basename "$sdist") -> $(basename "$whl") in $((t1 - t0)) s"

# the venv sees this environment's NumPy, pytest and Ray (--system-site-packages) and nothing of
# the repository; the wheel is the only wmr in it
"$PY" -m venv --system-site-packages "$T/venv"
"$T/venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps --no-index "$whl"
# the tests read ROOT/rig/scenarios/paper_wmr.toml and paper_wheel.toml (and their terrain), ROOT/python/*.toml|txt and
# ROOT/lcmtypes, with ROOT two levels above conftest.py: the same layout, copied
mkdir -p "$T/root/rig/scenarios" "$T/root/rig/terrains" "$T/root/python"
cp rig/scenarios/paper_wmr.toml rig/scenarios/paper_wheel.toml "$T/root/rig/scenarios/"
cp rig/terrains/hills.asc "$T/root/rig/terrains/"
cp python/pyproject.toml python/requirements.txt "$T/root/python/"
cp -r lcmtypes "$T/root/lcmtypes"
cp -r python/tests "$T/root/python/tests"
cd "$T/root/python/tests"
env -u PYTHONPATH "$T/venv/bin/python" - "$T/venv" <<'PY'
import sys
import wmr
assert wmr.__file__.startswith(sys.argv[1]), f"wmr imported from {wmr.__file__}, not the venv"
PY
env -u PYTHONPATH WMR_SIM="$SIM" RAY_USAGE_STATS_ENABLED=0 "$T/venv/bin/python" -m pytest -q -p no:cacheprovider .
# the LCM controller with the wheel's wmr.lcm (the example is the repository's; its wmr the venv's)
cd "$REPO"
env -u PYTHONPATH PYTHON="$T/venv/bin/python" bash tests/python_lcm_test.sh "${1:-build}" ""
