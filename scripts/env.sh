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
# install/setup.bash puts exactly one workspace command on PATH, `auv` (install/auv_cli/bin:
# colcon adds a package's bin/ to PATH): `auv bag play`, `auv analyze`, ...  The packages'
# executables stay in install/<pkg>/lib/<pkg>/, where `ros2 run <pkg> <exe>` finds them;
# they are not put on PATH (generic names such as play, info, analyze, bench would shadow
# other tools).
unset _here
