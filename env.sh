# quad-bench shell environment. Source it (bash) from any directory:
#
#   source /path/to/quad-bench/env.sh
#
# - activates .venv (Python 3.11 with rclpy and the message packages from the ROS 2 wheels)
# - QUAD_BENCH_ROOT: this checkout, whose quad_* and training packages .venv's path file
#   (installed by ./bootstrap.sh setup) then imports, even from a .venv another checkout made
# - AMENT_PREFIX_PATH: the venv prefix first (the wheels keep their ament index in
#   .venv/share/ament_index), then the colcon workspace ros2_ws/install on top of it
# - ROS_LOG_DIR defaults to ~/.ros/log (<repo>/.ros/log when HOME is unset)
# - puts the project's minimal `ros2` (tools/ros2) on PATH only when no real `ros2` is there
# Run ./bootstrap.sh setup first. Sourcing twice is harmless.

if [ -z "${BASH_VERSION:-}" ]; then
    echo "env.sh: source this file from bash" >&2
    return 1 2>/dev/null || exit 1
fi

_qb_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ ! -x "$_qb_root/.venv/bin/python" ] || [ ! -f "$_qb_root/ros2_ws/install/setup.bash" ]; then
    echo "env.sh: workspace not set up; run $_qb_root/bootstrap.sh setup" >&2
    unset _qb_root
    return 1 2>/dev/null || exit 1
fi

# The sourced scripts (venv activate, colcon setup) are not `set -eu` clean: relax that here and
# restore the caller's shell options afterwards.
_qb_opts="$(set +o)"  # (errexit is not visible in a command substitution: add it)
case $- in *e*) _qb_opts+=$'\nset -e' ;; esac
set +eu

# shellcheck source=/dev/null
source "$_qb_root/.venv/bin/activate"
export QUAD_BENCH_ROOT="$_qb_root"
if ! compgen -G "$VIRTUAL_ENV/lib/python3*/site-packages/quad_bench.pth" >/dev/null; then
    # (a borrowed .venv, a symlink to another checkout's, is set up by that checkout)
    echo "env.sh: .venv lacks the project's packages (quad_bench.pth); run" \
        "$(dirname "$(readlink -f "$_qb_root/.venv")")/bootstrap.sh setup" >&2
fi

case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac

# shellcheck source=/dev/null
source "$_qb_root/ros2_ws/install/setup.bash"

if [ -z "${ROS_LOG_DIR:-}" ]; then
    if [ -n "${HOME:-}" ]; then
        export ROS_LOG_DIR="$HOME/.ros/log"
    else
        export ROS_LOG_DIR="$_qb_root/.ros/log"
    fi
fi

if ! command -v ros2 >/dev/null 2>&1; then
    export PATH="$_qb_root/tools/ros2:$PATH"
fi
hash -r 2>/dev/null

eval "$_qb_opts"
unset _qb_root _qb_opts
