#!/usr/bin/env bash
# End-to-end test of mavtrack_node against a real roscore: simulate a bag, start roscore on its own
# port, the node and a recorder, play the bag, then check the recorded track against the ground
# truth (sensor time stamps). Every process is started in its own process group and stopped by
# its PID; the whole test is bounded by ctest's timeout and per-step timeouts.
# Usage: roscore_test.sh MAVTRACK_CLI MAVTRACK_NODE SOURCE_DIR
set -euo pipefail
cli=$1 node=$2 src=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/mavtrack_roscore.XXXXXX")
# An own master port (a developer's roscore on 11311 and parallel runs do not clash).
port=$((20000 + ($$ % 20000)))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros_home ROS_LOG_DIR=$work/log
pids=()

stop() {  # SIGINT to the process group, SIGKILL after 5 s
  local pid=$1
  kill -INT -- "-$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -KILL -- "-$pid" 2>/dev/null || true
}
cleanup() {
  local rc=$?
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do stop "${pids[i]}"; done
  wait 2>/dev/null || true
  if [[ $rc -ne 0 ]]; then
    echo "--- node log"; cat "$work/node.log" 2>/dev/null || true
    echo "--- roscore log"; tail -20 "$work/roscore.log" 2>/dev/null || true
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
  local seconds=$1 what=$2
  shift 2
  for _ in $(seq $((seconds * 5))); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  echo "timeout waiting for $what" >&2
  return 1
}
subscribed() {  # subscribed TOPIC NODE: NODE is among TOPIC's subscribers
  rostopic info "$1" 2>/dev/null | sed -n '/Subscribers:/,$p' | grep -q "$2"
}

cat >"$work/flight.yaml" <<'YAML'
seed: 5
duration: 4
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
YAML
cat >"$work/tracker.yaml" <<'YAML'
sensor: {model: horizon, position: [0, 0, 0.5], pitch_deg: 5, ground_z: 0.0}
YAML
"$cli" simulate "$work/flight.yaml" --out "$work/sim.bag" --format custommsg >/dev/null

setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
wait_for 20 "roscore" rostopic list

setsid "$node" __name:=mavtrack_node _config:="$work/tracker.yaml" _init:="[3.0, 0.0, 1.0]" \
  _queue_size:=50 >"$work/node.log" 2>&1 &
pids+=($!)
setsid /usr/lib/rosbag/record -O "$work/out.bag" /mavtrack/pose /mavtrack/status /mavtrack/odometry \
  __name:=mavtrack_test_record >"$work/record.log" 2>&1 &
record=$!
pids+=($record)
wait_for 15 "the node's subscription" subscribed /livox/lidar mavtrack_node
wait_for 15 "the recorder's subscription" subscribed /mavtrack/pose mavtrack_test_record

timeout 30 rosbag play -q --topics /livox/lidar -- "$work/sim.bag" >/dev/null
# Let the node finish the last messages, then stop the recorder (it closes the bag on SIGINT).
sleep 1.5
stop "$record"
wait "$record" 2>/dev/null || true

/usr/bin/python3 "$src/tests/ros/check_track.py" "$work/out.bag" "$work/sim.bag"
