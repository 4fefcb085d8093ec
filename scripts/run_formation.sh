#!/usr/bin/env bash
# Run the AUV formation node graph: one process per node (or all in one process).
#
#   scripts/run_formation.sh [SCENARIO] [options]
#
#   SCENARIO            scenario name (scenario1..3) or YAML path (default scenario1)
#   --vehicles N        number of vehicles (the formation scales)
#   --mode M            lockstep (default) | realtime
#   --rtf F             real-time factor of the realtime mode (default 1.0)
#   --duration S        sim duration in s (default: the scenario's)
#   --plant P           seed | coupled | fossen (vehicle.profile; another plant brings its defaults)
#   --current V,DEG     constant ocean current: V m/s toward DEG deg (map, ccw from x)
#   --out DIR           output folder (default runs/<scenario>-<timestamp>)
#   --domain-id ID      ROS_DOMAIN_ID (default: a random id in 1..100)
#   --no-record         do not start the MCAP recorder
#   --container         all graph nodes in ONE process on one executor (like a component
#                       container); the recorder stays a separate process
#   --executor E        events (default; rclpy's C++ EventsExecutor) | single
#   --stop-timeout S    seconds to wait after SIGINT and after SIGTERM (default 10)
#   --drain-timeout S   lockstep + recorder: seconds to wait, once the clock is done, for
#                       the recorder to hold every step before the graph is stopped
#                       (default 120); a bag that still lacks steps fails the run
#   --extra-params F    a further ROS 2 params file given to every node after params.yaml
#                       (overrides, e.g. '/auv1/formation_planner: ros__parameters: ...')
#   --no-analysis       do not print the metrics summary at the end
#
# Writes DIR/params.yaml, DIR/nodes.txt and DIR/run.json (make_params), DIR/logs/<node>.log,
# DIR/bag (recorder) and DIR/analysis (metrics.json and figures of the bag).  Every node runs as `ros2 run <pkg> <exe> --ros-args ...` when the ros2
# command exists, else as the same executable of the colcon install.  Follows the sim
# clock's progress lines; at the end (clock done, a node exiting early, or Ctrl-C) stops
# every node (SIGINT, then SIGTERM, then SIGKILL) and reaps it.  Exit status: 0 when the
# run completed and every node stopped cleanly; 1 naming the failing node and its last log
# line otherwise; 2 for bad options or a bad scenario.
set -u

usage() { sed -n '2,32p' "$0" | sed 's/^# \{0,1\}//'; }

SCENARIO=scenario1
VEHICLES=''
MODE=lockstep
RTF=1.0
DURATION=''
PLANT=''
CURRENT=''
OUT=''
DOMAIN=''
RECORD=1
CONTAINER=0
STOP_TIMEOUT=10
DRAIN_TIMEOUT=120
EXTRA_PARAMS=''
ANALYSIS=1
scenario_set=0
while [ $# -gt 0 ]; do
  case "$1" in
    --vehicles) VEHICLES="${2:?--vehicles needs a value}"; shift 2 ;;
    --mode) MODE="${2:?--mode needs a value}"; shift 2 ;;
    --rtf) RTF="${2:?--rtf needs a value}"; shift 2 ;;
    --duration) DURATION="${2:?--duration needs a value}"; shift 2 ;;
    --plant) PLANT="${2:?--plant needs a value}"; shift 2 ;;
    --current) CURRENT="${2:?--current needs a value}"; shift 2 ;;
    --out) OUT="${2:?--out needs a value}"; shift 2 ;;
    --domain-id) DOMAIN="${2:?--domain-id needs a value}"; shift 2 ;;
    --no-record) RECORD=0; shift ;;
    --container) CONTAINER=1; shift ;;
    --executor) export AUV_EXECUTOR="${2:?--executor needs a value}"; shift 2 ;;
    --stop-timeout) STOP_TIMEOUT="${2:?--stop-timeout needs a value}"; shift 2 ;;
    --drain-timeout) DRAIN_TIMEOUT="${2:?--drain-timeout needs a value}"; shift 2 ;;
    --extra-params) EXTRA_PARAMS="${2:?--extra-params needs a value}"; shift 2 ;;
    --no-analysis) ANALYSIS=0; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "run_formation: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) if [ $scenario_set -eq 1 ]; then
         echo "run_formation: more than one scenario given ($SCENARIO, $1)" >&2; exit 2
       fi
       SCENARIO="$1"; scenario_set=1; shift ;;
  esac
done
case "$MODE" in lockstep|realtime) ;; *)
  echo "run_formation: --mode: expected lockstep or realtime, found $MODE" >&2; exit 2 ;; esac
case "${AUV_EXECUTOR:-events}" in events|single) ;; *)
  echo "run_formation: --executor: expected events or single, found $AUV_EXECUTOR" >&2
  exit 2 ;; esac

# ---- environment -------------------------------------------------------------------------
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -z "${AUV_WS:-}" ] || [ ! -d "${AUV_WS}/install" ]; then
  # shellcheck disable=SC1091
  . "$HERE/scripts/env.sh" || exit 2
fi
WS="${AUV_WS:-$HERE}"
if [ -n "$EXTRA_PARAMS" ]; then
  [ -f "$EXTRA_PARAMS" ] || { echo "run_formation: --extra-params: no file $EXTRA_PARAMS" >&2
                              exit 2; }
  EXTRA_PARAMS="$(cd "$(dirname "$EXTRA_PARAMS")" && pwd)/$(basename "$EXTRA_PARAMS")"
fi
if [ -z "$DOMAIN" ]; then DOMAIN=$(( (RANDOM % 100) + 1 )); fi
export ROS_DOMAIN_ID="$DOMAIN"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export PYTHONUNBUFFERED=1
export RCUTILS_COLORIZED_OUTPUT=0

name="$(basename "$SCENARIO")"; name="${name%.yaml}"; name="${name%.yml}"
[ -n "$OUT" ] || OUT="runs/${name}-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$OUT/logs" || exit 2
OUT="$(cd "$OUT" && pwd)"
LOGS="$OUT/logs"

# ---- parameters ----------------------------------------------------------------------------
mp=("$WS/install/auv_bringup/lib/auv_bringup/make_params" "$SCENARIO" --out "$OUT"
    --mode "$MODE" --rtf "$RTF")
[ -n "$VEHICLES" ] && mp+=(--vehicles "$VEHICLES")
[ -n "$DURATION" ] && mp+=(--duration "$DURATION")
[ $RECORD -eq 0 ] && mp+=(--no-record)
[ -n "$PLANT" ] && mp+=("--plant=$PLANT")
[ -n "$CURRENT" ] && mp+=("--current=$CURRENT")   # = : a negative value is no option
"${mp[@]}"; rc=$?
if [ $rc -ne 0 ]; then
  # nothing ran: remove the output directory again if it is still empty
  rmdir "$LOGS" "$OUT" 2>/dev/null
  # exit 2: make_params printed the one-line reason (option, expected, found)
  [ $rc -eq 2 ] || echo "run_formation: make_params failed for scenario $SCENARIO" >&2
  exit 2
fi
PARAMS="$OUT/params.yaml"
[ -f "$PARAMS" ] && [ -f "$OUT/nodes.txt" ] || {
  echo "run_formation: make_params wrote no $PARAMS / nodes.txt" >&2; exit 2; }

clock_extra=()
if command -v ros2 >/dev/null 2>&1; then USE_ROS2=1; else USE_ROS2=0; fi

# ---- processes -------------------------------------------------------------------------------
PIDS=()
LABELS=()
declare -A CODE=()
STOPPING=0
RESULT=''

start_node() {   # label pkg exe ns name [extra ros args...]
  local label="$1" pkg="$2" exe="$3" ns="$4" node="$5"; shift 5
  local args=(--ros-args -r "__node:=$node" --params-file "$PARAMS")
  [ -n "$EXTRA_PARAMS" ] && args+=(--params-file "$EXTRA_PARAMS")
  [ "$ns" != "/" ] && args+=(-r "__ns:=$ns")
  args+=("$@")
  local cmd
  if [ $USE_ROS2 -eq 1 ]; then
    cmd=(ros2 run "$pkg" "$exe")
  else
    cmd=("$WS/install/$pkg/lib/$pkg/$exe")
    [ -x "${cmd[0]}" ] || { echo "run_formation: ${cmd[0]} not found (make build?)" >&2
                            return 1; }
  fi
  setsid "${cmd[@]}" "${args[@]}" >"$LOGS/$label.log" 2>&1 </dev/null &
  PIDS+=($!)
  LABELS+=("$label")
}

start_container() {
  local extra=() cmd
  [ -n "$EXTRA_PARAMS" ] && extra=(--params-file "$EXTRA_PARAMS")
  if [ $USE_ROS2 -eq 1 ]; then cmd=(ros2 run auv_common graph_container)
  else cmd=("$WS/install/auv_common/lib/auv_common/graph_container"); fi
  setsid "${cmd[@]}" "$OUT/nodes.txt" --ros-args --params-file "$PARAMS" "${extra[@]}" \
    "${clock_extra[@]}" >"$LOGS/container.log" 2>&1 </dev/null &
  PIDS+=($!)
  LABELS+=(container)
}

alive() { local s; s=$(ps -o stat= -p "$1" 2>/dev/null) && [ -n "$s" ] && [ "${s:0:1}" != Z ]; }

last_line() {   # the last meaningful log line of a label
  grep -v -e '^\s*$' -e 'RTPS_TRANSPORT_SHM' "$LOGS/$1.log" 2>/dev/null | tail -n 1
}

stop_all() {
  local sig pid i t
  STOPPING=1
  for sig in INT TERM KILL; do
    local left=0
    for i in "${!PIDS[@]}"; do
      pid=${PIDS[$i]}
      if alive "$pid"; then kill -s $sig -- -"$pid" 2>/dev/null || kill -s $sig "$pid" 2>/dev/null
                            left=1; fi
    done
    [ $left -eq 0 ] && break
    [ $sig = KILL ] && break
    t=0
    while [ "$t" -lt $(( STOP_TIMEOUT * 10 )) ]; do
      left=0
      for pid in "${PIDS[@]}"; do alive "$pid" && left=1; done
      [ $left -eq 0 ] && break
      sleep 0.1; t=$((t + 1))
    done
    [ $left -eq 0 ] && break
    echo "run_formation: nodes still running after SIG$sig: sending the next signal" >&2
  done
  for i in "${!PIDS[@]}"; do
    pid=${PIDS[$i]}
    if [ -z "${CODE[$i]+x}" ]; then wait "$pid" 2>/dev/null; CODE[$i]=$?; fi
    kill -s KILL -- -"$pid" 2>/dev/null   # leftovers in the node's process group
  done
  [ -n "${TAIL_PID:-}" ] && kill "$TAIL_PID" 2>/dev/null && wait "$TAIL_PID" 2>/dev/null
  TAIL_PID=''
}

on_signal() {
  if [ $STOPPING -eq 0 ]; then
    echo "run_formation: interrupted; stopping every node" >&2
    RESULT=${RESULT:-interrupted}
    stop_all
  fi
}
on_exit() { [ $STOPPING -eq 0 ] && stop_all; }
trap on_signal INT TERM
trap on_exit EXIT

echo "run_formation: $name, mode $MODE, output $OUT, ROS_DOMAIN_ID=$ROS_DOMAIN_ID" \
     "($([ $USE_ROS2 -eq 1 ] && echo 'ros2 run' || echo 'install executables'))"
CLOCK_LABEL=''
if [ $CONTAINER -eq 1 ]; then
  start_container
  CLOCK_LABEL=container
fi
while read -r pkg exe ns node _rest; do
  [ -z "${pkg:-}" ] && continue
  case "$pkg" in \#*) continue ;; esac
  if [ "$pkg $exe" = "auv_bag record" ]; then
    [ $RECORD -eq 1 ] || continue
    start_node recorder "$pkg" "$exe" "$ns" "$node" -p "output:=$OUT/bag" || exit 1
    continue
  fi
  [ $CONTAINER -eq 1 ] && continue
  label="$node"
  [ "$ns" != "/" ] && label="${ns#/}_$node"
  if [ "$exe" = sim_clock ]; then
    start_node "$label" "$pkg" "$exe" "$ns" "$node" "${clock_extra[@]}" || exit 1
    CLOCK_LABEL="$label"
  else
    start_node "$label" "$pkg" "$exe" "$ns" "$node" || exit 1
  fi
done < "$OUT/nodes.txt"
[ -n "$CLOCK_LABEL" ] || { echo "run_formation: nodes.txt has no sim_clock" >&2; exit 1; }

# progress: the clock's own lines
: >>"$LOGS/$CLOCK_LABEL.log"
tail -n +1 -F --pid=$$ "$LOGS/$CLOCK_LABEL.log" 2>/dev/null | grep --line-buffered '^\[sim_clock\]' &
TAIL_PID=$!

# ---- wait for the end of the run ---------------------------------------------------------------
FAILED_LABEL=''
while [ -z "$RESULT" ]; do
  finished=''
  wait -n -p finished "${PIDS[@]}"
  rc=$?
  [ -n "$RESULT" ] && break          # a signal arrived
  [ -z "$finished" ] && continue
  for i in "${!PIDS[@]}"; do
    if [ "${PIDS[$i]}" = "$finished" ]; then CODE[$i]=$rc; lab=${LABELS[$i]}; fi
  done
  if [ "$lab" = "$CLOCK_LABEL" ] && [ "$rc" -eq 0 ]; then
    RESULT=done
  else
    RESULT=failed
    FAILED_LABEL="$lab"
    FAILED_RC=$rc
  fi
done
# drain barrier: the publishers stay up until the recorder holds the final step, so a
# recorder that fell behind (CPU starved, paused) still gets everything, or the run fails
INCOMPLETE=''
if [ "$RESULT" = done ] && [ $RECORD -eq 1 ] && [ "$MODE" = lockstep ]; then
  t=0
  while ! grep -q '^recorder: complete:' "$LOGS/recorder.log" 2>/dev/null; do
    if [ "$t" -ge $(( DRAIN_TIMEOUT * 10 )) ]; then
      INCOMPLETE="the recorder did not hold every step ${DRAIN_TIMEOUT} s after the clock was done"
      break
    fi
    sleep 0.1; t=$((t + 1))
  done
fi
sleep 0.3
[ $STOPPING -eq 0 ] && stop_all

# ---- report ----------------------------------------------------------------------------------
status=0
if [ "$RESULT" = failed ]; then
  echo "run_formation: FAILED: node $FAILED_LABEL exited early with code $FAILED_RC:" \
       "$(last_line "$FAILED_LABEL")" >&2
  status=1
elif [ "$RESULT" = interrupted ]; then
  status=130
elif [ -n "$INCOMPLETE" ]; then
  echo "run_formation: FAILED: incomplete bag: $INCOMPLETE:" \
       "$(grep -h '^recorder: incomplete:' "$LOGS/recorder.log" 2>/dev/null | tail -n 1)" >&2
  status=1
fi
for i in "${!PIDS[@]}"; do
  c=${CODE[$i]:-0}
  lab=${LABELS[$i]}
  if [ "$c" -ne 0 ] && [ "$lab" != "$FAILED_LABEL" ]; then
    echo "run_formation: node $lab exited with code $c: $(last_line "$lab")" >&2
    [ $status -eq 0 ] && status=1
  fi
  if grep -q '^Traceback' "$LOGS/$lab.log" 2>/dev/null; then
    echo "run_formation: node $lab printed a traceback (see $LOGS/$lab.log)" >&2
    [ $status -eq 0 ] && status=1
  fi
done
if [ "$RESULT" = done ]; then
  if [ $ANALYSIS -eq 1 ] && [ $RECORD -eq 1 ] && [ -d "$OUT/bag" ]; then
    # metrics summary, metrics.json and the chapter-6 figures of the recorded run
    "$WS/install/auv_analysis/lib/auv_analysis/analyze" "$OUT/bag" --out "$OUT/analysis" \
      --require-complete 2>"$LOGS/analyze.log" || {
        echo "run_formation: FAILED: analysis: $(tail -n 1 "$LOGS/analyze.log")" >&2
        [ $status -eq 0 ] && status=1; }
  fi
fi
echo "run_formation: output in $OUT (exit $status)"
trap - EXIT
exit $status
