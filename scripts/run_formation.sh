#!/usr/bin/env bash
# Run the AUV formation node graph of a scenario: scripts/run_formation.sh [SCENARIO] [options]
#
# A thin wrapper (`make run` and users call it): the launcher is the Python module
# auv_bringup.launcher (also `ros2 run auv_bringup run_formation` and `auv run`);
# `--help` lists its options, README "Running scenarios" explains them.
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -z "${AUV_WS:-}" ] || [ ! -d "${AUV_WS}/install" ]; then
  # shellcheck disable=SC1091
  . "$HERE/scripts/env.sh" || exit 2
fi
exec python -m auv_bringup.launcher "$@"
