#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment at .venv and install tcs_identifier
# into it with every dependency pinned to ROS 2 Jazzy (constraints.txt).
# Usage: bash scripts/setup.sh [--test] [--lowest]
#   --test    also install the test and lint tools (requirements-test.txt)
#   --lowest  build .venv-lowest instead: the lowest supported versions (constraints-lowest.txt
#             over constraints.txt) on Python 3.12 (TCS_LOWEST_PYTHON names another), as
#             Ubuntu 24.04 / Jazzy users have them (README "Supported versions")
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
test_tools=0
lowest=0
for arg in "$@"; do
  case "$arg" in
    --test) test_tools=1 ;;
    --lowest) lowest=1 ;;
    *) echo "setup.sh: error: unknown option $arg (expected --test, --lowest)" >&2; exit 2 ;;
  esac
done
venv=.venv
python="${PYTHON:-python3}"
constraints=constraints.txt
if [ "$lowest" -eq 1 ]; then
  venv=.venv-lowest
  python="$(bash scripts/lowest_python.sh)"
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "[setup] creating $venv with $($python --version 2>&1)"
  "$python" -m venv "$venv"
fi
touch "$venv/COLCON_IGNORE"   # keep colcon from crawling the venv
if [ "$lowest" -eq 1 ]; then
  # constraints.txt with the pins of constraints-lowest.txt in place of its own
  constraints="$venv/constraints.txt"
  awk 'FNR == NR { if ($0 !~ /^#/ && NF) { split($0, a, "=="); low[tolower(a[1])] = 1 }; next }
       { split($0, a, "=="); if (!(tolower(a[1]) in low)) print }' \
    constraints-lowest.txt constraints.txt > "$constraints.tmp"
  grep -v '^#' constraints-lowest.txt | grep . >> "$constraints.tmp"
  mv "$constraints.tmp" "$constraints"
fi
reqs=(-r requirements.txt)
stamp="$venv/.tcs_stamp"
if [ "$test_tools" -eq 1 ]; then
  reqs+=(-r requirements-test.txt)
  stamp="$venv/.tcs_stamp-test"
fi
# Re-install only when the requirement files, the pins or setup.py changed.
want="$(cat requirements.txt requirements-test.txt "$constraints" setup.py | sha256sum | cut -c1-16)"
pip_install() {
  # pip on these machines warns about find-links folders that do not exist: keep the log readable.
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$@" \
    2> >(grep -v "^WARNING: Location 'file:" >&2)
}
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[setup] installing dependencies into $venv (pinned by $constraints)"
  pip_install -c "$constraints" setuptools wheel
  pip_install -c "$constraints" "${reqs[@]}"
  pip_install --no-deps --no-build-isolation -e .
  echo "$want" > "$stamp"
else
  echo "[setup] $venv is up to date"
fi
# The ament layout launch_ros needs (the editable install leaves out data_files): the package
# marker of the ament index and share/tcs_identifier (package.xml, config/, launch/) as a
# link to this tree, like colcon's --symlink-install; the executables are already in
# $venv/lib/tcs_identifier (setup.cfg).  scripts/env.sh puts $venv on AMENT_PREFIX_PATH.
mkdir -p "$venv/share/ament_index/resource_index/packages"
touch "$venv/share/ament_index/resource_index/packages/tcs_identifier"
ln -sfn "$root" "$venv/share/tcs_identifier"
# launch, launch_ros, launch_testing (not on the package registry): the vendored wheels of
# the shared folder beside the repository, when it is there (read only: install.sh only
# reads it; TCS_LAUNCH_VENDOR names another copy).  Without them, and without a ROS
# install, the launch tests skip.
vendor="${TCS_LAUNCH_VENDOR:-$root/../shared/vendor/ros2-launch-jazzy}"
if [ "$test_tools" -eq 1 ] && [ -f "$vendor/install.sh" ]; then
  have="$(cat "$vendor"/wheels/*.whl "$constraints" | sha256sum | cut -c1-16)"
  if [ ! -f "$venv/.tcs_launch_stamp" ] || [ "$(cat "$venv/.tcs_launch_stamp")" != "$have" ]; then
    # The vendored composition_interfaces wheel is built for Python 3.11 only, and launch_ros
    # imports it: on another interpreter (.venv-lowest) the launch tests skip, saying so.
    if ls "$vendor"/wheels/*-cp*.whl 2> /dev/null | grep -qv "cp$("$venv/bin/python" -c \
        'import sys; print("%d%d" % sys.version_info[:2])')-"; then
      echo "[setup] the vendored launch wheels are not built for $("$venv/bin/python" --version)" \
        "(composition_interfaces): no launch, launch_ros, launch_testing in $venv"
      exit 0
    fi
    echo "[setup] installing launch, launch_ros, launch_testing from $vendor"
    bash "$vendor/install.sh" "$venv" "$constraints" > "$venv/launch-install.log" 2>&1 || {
      cat "$venv/launch-install.log" >&2; exit 1; }
    echo "$have" > "$venv/.tcs_launch_stamp"
  fi
fi
