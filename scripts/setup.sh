#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment at .venv and install tcs_identifier
# into it with every dependency pinned to ROS 2 Jazzy (constraints.txt).
# Usage: bash scripts/setup.sh [--test]     (--test also installs the test and lint tools)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
python="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "[setup] creating .venv with $($python --version 2>&1)"
  "$python" -m venv .venv
fi
touch .venv/COLCON_IGNORE   # keep colcon from crawling the venv
reqs=(-r requirements.txt)
stamp=.venv/.tcs_stamp
if [ "${1:-}" = "--test" ]; then
  reqs+=(-r requirements-test.txt)
  stamp=.venv/.tcs_stamp-test
fi
# Re-install only when the requirement files, the pins or setup.py changed.
want="$(cat requirements.txt requirements-test.txt constraints.txt setup.py | sha256sum | cut -c1-16)"
pip_install() {
  # pip on these machines warns about find-links folders that do not exist: keep the log readable.
  .venv/bin/python -m pip install --quiet --disable-pip-version-check "$@" \
    2> >(grep -v "^WARNING: Location 'file:" >&2)
}
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[setup] installing dependencies into .venv (pinned by constraints.txt)"
  pip_install -c constraints.txt setuptools wheel
  pip_install -c constraints.txt "${reqs[@]}"
  pip_install --no-deps --no-build-isolation -e .
  echo "$want" > "$stamp"
else
  echo "[setup] .venv is up to date"
fi
