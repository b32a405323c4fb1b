#!/usr/bin/env bash
# Set up .venv with the test tools and run the test suite (linters included).
# Arguments go to pytest as given: bash scripts/test.sh test/test_session.py runs that file
# (test/x.py::test_y one test); when no argument names a test file or folder the whole suite
# runs with them, e.g. bash scripts/test.sh -q -k tracking.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" --test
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
