#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, -fsanitize=fuzzer,address,undefined) into build-fuzz and
# runs each one for SECONDS (default 60), one after another, from the committed seed corpora
# (fuzz/corpus/<target>; new inputs go to build-fuzz/corpus/<target>, never into the repository).
# Exits non-zero on any finding: a crash, sanitizer report, leak, uncaught exception other than
# InputError, an input taking longer than 10 s, or more than 2 GB of memory.
#   scripts/run-fuzzers.sh [SECONDS] [TARGET...]      (targets: e.g. pcd lvx; default: all)
# MAVTRACK_FUZZ_SEED (default 1) fixes libFuzzer's random seed so a short run explores the same
# inputs on every machine; 0 draws a fresh seed (the long runs of docs/RELIABILITY.md).
# MAVTRACK_FUZZ_ROS=1 adds the ROS bag target (a ROS build; off by default: rosbag_storage itself
# has an open heap overflow on damaged bags, docs/RELIABILITY.md). Findings are written to
# build-fuzz/findings/<target>/, logs to build-fuzz/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${MAVTRACK_FUZZ_BUILD:-build-fuzz}  # another directory lets two runs go side by side
jobs=${JOBS:-2}

ros_flag=OFF
[[ "${MAVTRACK_FUZZ_ROS:-0}" == 1 ]] && ros_flag=ON

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMAVTRACK_FUZZ=ON \
  -DMAVTRACK_WERROR=ON -DMAVTRACK_TESTS=OFF -DMAVTRACK_BENCH=OFF -DMAVTRACK_ROS="$ros_flag" > /dev/null
cmake --build "$build" -j "$jobs" --target fuzzers

targets=("$@")
if [[ ${#targets[@]} == 0 ]]; then
  for f in "$build"/fuzz/*_fuzz; do
    t=$(basename "$f" _fuzz)
    # A binary left from an earlier ROS configuration is not part of this one.
    [[ "$t" == bag && "$ros_flag" == OFF ]] && continue
    targets+=("$t")
  done
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
printf '%-20s %8s %12s %8s %8s %7s  %s\n' target seconds execs exec/s cov ft result
for t in "${targets[@]}"; do
  bin="$build/fuzz/${t}_fuzz"
  [[ -x "$bin" ]] || { echo "error: no fuzz target $t ($bin)" >&2; exit 2; }
  mkdir -p "$build/corpus/$t" "$build/findings/$t" "$build/logs"
  # Findings of an earlier run are not this run's (they stay in the log of that run).
  rm -f "$build/findings/$t"/*
  log="$build/logs/$t.log"
  # rosbag_storage allocates a record header's declared length (up to 4 GB of untouched virtual
  # memory) before finding the file too short: above libFuzzer's 2 GB malloc limit, harmless in a
  # real run (docs/RELIABILITY.md). The RSS limit still applies.
  extra=()
  [[ "$t" == bag ]] && extra=(-malloc_limit_mb=4200)
  rc=0
  "$bin" -seed="${MAVTRACK_FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${extra[@]}" \
    -artifact_prefix="$build/findings/$t/" "$build/corpus/$t" "fuzz/corpus/$t" > "$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  result=ok
  if [[ $rc != 0 ]] || compgen -G "$build/findings/$t/*" > /dev/null; then
    result="FINDING (exit $rc, see $log and $build/findings/$t/)"
    failed+=("$t")
  fi
  printf '%-20s %8s %12s %8s %8s %7s  %s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$result"
done
if [[ ${#failed[@]} != 0 ]]; then
  echo "fuzzing found problems in: ${failed[*]}" >&2
  for t in "${failed[@]}"; do
    grep -m1 -E 'ERROR|error|deadly|timeout|leak|out-of-memory|terminate' "$build/logs/$t.log" >&2 || true
  done
  exit 1
fi
