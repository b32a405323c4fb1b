#!/usr/bin/env bash
# Set up .venv with the test tools and run the test suite (linters included).
# Arguments go to pytest as given: bash scripts/test.sh test/test_session.py runs that file
# (test/x.py::test_y one test); when no argument names a test file or folder the whole suite
# runs with them, e.g. bash scripts/test.sh -q -k tracking.
# bash scripts/test.sh --lowest [ARGS]: the same in .venv-lowest, the lowest supported
# versions on Python 3.12 (scripts/setup.sh --lowest; README "Supported versions").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${1:-}" = "--lowest" ]; then
  shift
  bash "$root/scripts/setup.sh" --test --lowest
  export TCS_VENV=.venv-lowest
else
  bash "$root/scripts/setup.sh" --test
fi
. "$root/scripts/env.sh"
cd "$root"
export ROS_LOG_DIR="$(mktemp -d)"
named=0
for arg in "$@"; do
  case "$arg" in -*) ;; *) [ -e "${arg%%::*}" ] && named=1 ;; esac
done
if [ "$named" -eq 0 ]; then
  set -- test "$@"
fi
exec timeout -k 30 1500 python -m pytest "$@"
