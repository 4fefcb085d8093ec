# Source this file to get the project's environment: the venv (ROS 2 Jazzy wheels) and
# the colcon install of this workspace.  Used by the Makefile, the launcher and the tests.
_here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -x "$_here/.venv/bin/python" ] || [ ! -f "$_here/install/setup.bash" ]; then
  echo "env.sh: $_here/.venv or $_here/install is missing; run 'make build' first" >&2
  return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
. "$_here/.venv/bin/activate"
# the message packages of the wheels live in the venv prefix (share/<pkg>)
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$_here/.venv:"*) ;;
  *) export AMENT_PREFIX_PATH="$_here/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
# colcon's setup scripts read unset variables
set +u
# shellcheck disable=SC1091
. "$_here/install/setup.bash"
export AUV_WS="$_here"
# the packages' executables (what `ros2 run <pkg> <exe>` finds) on PATH: player, recorder,
# analyze, make_params, lq_controller, ...
for _d in "$_here"/install/*/lib/*/; do
  case "$_d" in */lib/python*) continue ;; esac
  case ":$PATH:" in *":${_d%/}:"*) ;; *) PATH="${_d%/}:$PATH" ;; esac
done
export PATH
unset _here _d
