#!/usr/bin/env bash
# Print the interpreter of the lowest-versions environment (scripts/setup.sh --lowest):
# $TCS_LOWEST_PYTHON, else python3.12 on PATH, else a pyenv 3.12; Python 3.12 is what
# Ubuntu 24.04 (ROS 2 Jazzy) has.  Without one, python3 with a notice on stderr.
set -euo pipefail
if [ -n "${TCS_LOWEST_PYTHON:-}" ]; then
  echo "$TCS_LOWEST_PYTHON"
  exit 0
fi
if command -v python3.12 > /dev/null 2>&1 && python3.12 -c '' 2> /dev/null; then
  command -v python3.12
  exit 0
fi
for p in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.12*/bin/python3.12; do
  if [ -x "$p" ]; then
    echo "$p"
    exit 0
  fi
done
echo "[setup] no Python 3.12 found (set TCS_LOWEST_PYTHON): using $(python3 --version)" >&2
command -v python3
