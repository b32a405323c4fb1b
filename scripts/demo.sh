#!/usr/bin/env bash
# The main job: set up .venv, then simulate the tracking system and identify it online.
# Extra arguments go to tcs-demo (see tcs-demo --help).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
. "$root/scripts/env.sh"
exec tcs-demo "$@"
