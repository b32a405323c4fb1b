# Source this file (". scripts/env.sh") to use the project's .venv with DDS kept on loopback
# (TCS_VENV=.venv-lowest . scripts/env.sh: the lowest-versions environment, setup.sh --lowest).
# Sets FASTRTPS_DEFAULT_PROFILES_FILE to the shipped loopback profile (DDS stays on loopback),
# selects Fast DDS, and keeps ROS logs out of ~/.ros unless ROS_LOG_DIR is already set.
_tcs_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)"
export FASTRTPS_DEFAULT_PROFILES_FILE="$_tcs_root/config/dds/loopback.xml"
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
unset ROS_AUTOMATIC_DISCOVERY_RANGE ROS_STATIC_PEERS
export ROS_LOG_DIR="${ROS_LOG_DIR:-$_tcs_root/log/ros}"
# Console scripts install to lib/tcs_identifier (the ament_python layout that ros2 run uses).
_tcs_venv="$_tcs_root/${TCS_VENV:-.venv}"
export PATH="$_tcs_venv/lib/tcs_identifier:$_tcs_venv/bin:$PATH"
export VIRTUAL_ENV="$_tcs_venv"
# launch_ros finds packages and their executables through the ament index of these prefixes.
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VIRTUAL_ENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
unset _tcs_root _tcs_venv
