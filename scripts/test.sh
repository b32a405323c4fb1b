#!/usr/bin/env bash
# Set up .venv with the test tools and run the whole test suite (linters included).
# Extra arguments go to pytest, e.g. bash scripts/test.sh -k tracking
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" --test
. "$root/scripts/env.sh"
cd "$root"
export ROS_LOG_DIR="$(mktemp -d)"
exec timeout -k 30 1500 python -m pytest test "$@"
