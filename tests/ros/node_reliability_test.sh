#!/usr/bin/env bash
# mavtrack_node on what goes wrong live (docs/ROS.md, docs/RELIABILITY.md), against a real roscore
# on its own port: no master at all; the sensor mounting from TF, from the recording info, or
# assumed (loudly); messages lost at 10x playback with a stopped consumer, counted exactly; a lost
# track and a silent topic at diagnostic level WARN. Every process is started in its own process
# group and stopped by its PID.
# Usage: node_reliability_test.sh MAVTRACK_CLI MAVTRACK_NODE SOURCE_DIR
set -euo pipefail
cli=$1 node=$2 src=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/mavtrack_node_rel.XXXXXX")
port=$((20000 + (($$ + 7919) % 20000)))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros_home ROS_LOG_DIR=$work/log
pids=()
check="/usr/bin/python3 $src/tests/ros/check_status.py"

stop() {  # SIGINT to the process group, SIGKILL after 5 s
  local pid=$1
  kill -CONT -- "-$pid" 2>/dev/null || true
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
    for f in "$work"/*.log; do
      echo "--- $f"
      tail -30 "$f"
    done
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
subscribed() {  # subscribed TOPIC NODE
  rostopic info "$1" 2>/dev/null | sed -n '/Subscribers:/,$p' | grep -q "$2"
}
fail() {
  echo "FAILED: $*" >&2
  exit 1
}

# start_node NAME ARGS...: the node and a recorder of its outputs, both subscribed.
start_node() {
  local name=$1
  shift
  setsid /usr/lib/rosbag/record -O "$work/$name.bag" /mavtrack/pose /mavtrack/status __name:=mavtrack_test_record \
    >"$work/$name.record.log" 2>&1 &
  record_pid=$!
  pids+=($record_pid)
  wait_for 15 "the recorder's subscription" subscribed /mavtrack/status mavtrack_test_record
  setsid "$node" __name:=mavtrack_node "$@" >"$work/$name.log" 2>&1 &
  node_pid=$!
  pids+=($node_pid)
  wait_for 15 "the node's subscription" subscribed "${input_topic:-/livox/lidar}" mavtrack_node
}
stop_node() {
  sleep 1.5  # the node finishes the messages it holds
  stop "$record_pid"
  stop "$node_pid"
  wait "$record_pid" "$node_pid" 2>/dev/null || true
}

# --- No master: the node says so and exits (it used to wait for one forever).
set +e
ROS_MASTER_URI=http://127.0.0.1:$((port + 1)) timeout 20 "$node" >"$work/nomaster.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "without a master the node exited with $rc, expected 2"
grep -q "no ROS master at http://127.0.0.1:$((port + 1))" "$work/nomaster.log" || fail "no 'no ROS master' message"
echo "no master: exit 2, '$(cat "$work/nomaster.log")'"

cat >"$work/flight.yaml" <<'YAML'
seed: 5
duration: 6
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 0.6}
YAML
"$cli" simulate "$work/flight.yaml" --out "$work/sim.bag" --format custommsg >/dev/null
sed 's/duration: 6/duration: 20/; s/speed: 0.6/speed: 0.2/' "$work/flight.yaml" >"$work/long.yaml"
"$cli" simulate "$work/long.yaml" --out "$work/long.bag" --format custommsg >/dev/null

setsid roscore -p "$port" >"$work/roscore.log" 2>&1 &
pids+=($!)
wait_for 20 "roscore" rostopic list

# --- Mounting from TF: no YAML at all; the bag's /tf_static gives world <- livox_frame.
start_node tf _init:="[3.0, 0.0, 1.0]"
timeout 30 rosbag play -q --wait-for-subscribers --topics /livox/lidar /tf_static -- "$work/sim.bag" >/dev/null
stop_node
grep -q "mounting from TF world <- livox_frame: position (0.000, 0.000, 0.500) m, roll 0.00 pitch 5.00 yaw 0.00" \
  "$work/tf.log" || fail "the mounting did not come from TF"
/usr/bin/python3 "$src/tests/ros/check_track.py" "$work/tf.bag" "$work/sim.bag"

# --- Without TF, from the recording info.
start_node info _init:="[3.0, 0.0, 1.0]"
timeout 30 rosbag play -q --wait-for-subscribers --topics /livox/lidar /mavtrack/recording_info -- "$work/sim.bag" \
  >/dev/null
stop_node
grep -q "mounting from recording info: position (0.000, 0.000, 0.500) m, roll 0.00 pitch 5.00" "$work/info.log" ||
  fail "the mounting did not come from the recording info"
/usr/bin/python3 "$src/tests/ros/check_track.py" "$work/info.bag" "$work/sim.bag"

# --- Neither: a loud warning, once, that the identity is assumed. This run also searches for the
# MAV (~init auto): while there is no track its status is lost, at diagnostic level WARN.
start_node identity _init:=auto
timeout 30 rosbag play -q --wait-for-subscribers --topics /livox/lidar -- "$work/sim.bag" >/dev/null
stop_node
[[ $(grep -c "NO SENSOR MOUNTING" "$work/identity.log") -eq 1 ]] || fail "no single identity warning"
$check --when status=lost "$work/identity.bag" level=1 message~lost mounting="identity (assumed)"

# --- 10x playback, the node stopped for 0.5 s: every message lost on the way is counted.
start_node drops _init:="[3.0, 0.0, 1.0]" _queue_size:=3
total=$($check --count "$work/long.bag" /livox/lidar)
setsid rosbag play -q --wait-for-subscribers --queue=2 -r 10 --topics /livox/lidar /tf_static -- "$work/long.bag" \
  >/dev/null 2>&1 &
play=$!
pids+=($play)
sleep 1.0
kill -STOP "$node_pid"
sleep 0.5
kill -CONT "$node_pid"
wait_for 30 "the playback" bash -c "! kill -0 $play"
stop_node
summary=$(grep "mavtrack_node: .* messages received" "$work/drops.log") || fail "no final counters"
echo "$summary"
read -r received dropped processed < <(sed -E 's/.*: ([0-9]+) messages received, ([0-9]+) dropped .*, ([0-9]+) processed.*/\1 \2 \3/' <<<"$summary")
echo "bag: $total messages; node: $received received, $dropped dropped, $processed processed"
[[ $dropped -gt 0 ]] || fail "nothing was lost: the test did not exercise the counting"
[[ $((processed + dropped)) -eq $total ]] || fail "processed $processed + dropped $dropped != $total messages"
$check "$work/drops.bag" level=1 message~"messages dropped"

# --- A topic that delivers nothing: WARN naming it, 2 s after the start.
input_topic=/mavtrack_test/silent start_node silent _input_topic:=/mavtrack_test/silent _init:="[3.0, 0.0, 1.0]"
sleep 3
stop_node
grep -q "no message on /mavtrack_test/silent" "$work/silent.log" || fail "no warning about the silent topic"
$check "$work/silent.bag" level=1 message~"no message on /mavtrack_test/silent" input_topic=/mavtrack_test/silent
echo "node reliability: all checks passed"
