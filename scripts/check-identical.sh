#!/usr/bin/env bash
# Bit-exact check for changes that must not change behaviour (refactoring):
#   scripts/check-identical.sh record DIR   # on the code before the change
#   scripts/check-identical.sh check DIR    # after it: fails on any difference
# Digests everything the tracker emits (estimates, integration decisions, validations) in the
# tracker tests, for every shipped scenario open and closed loop, with an automatic start and in
# the fixed-rate mode, and the demo's output files. BUILD (default build) must be built with the
# tests. The real-flight replays need ../shared/data; without it they are listed as skipped.
set -euo pipefail
mode=${1:?record|check}
dir=${2:?directory}
build=${BUILD:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

: >"$out/tests.txt"
MAVTRACK_DIGEST="$out/tests.txt" ctest --test-dir "$build" -R '^(Tracker|Smoother)\.' -j "$(nproc)" >"$out/ctest.log" ||
  { tail -20 "$out/ctest.log"; echo "check-identical: tests failed" >&2; exit 1; }
sort -o "$out/tests.txt" "$out/tests.txt"
"$build/tests/scenario_digest" "$root/config/scenarios" | sed "s|$root/||" >"$out/scenarios.txt"
"$build/apps/mavtrack/mavtrack" demo --out "$out/demo" >/dev/null
(cd "$out/demo" && sha256sum estimates.csv validations.csv trajectory.tum trajectory_smoothed.tum) >"$out/demo.txt"

case "$mode" in
  record)
    mkdir -p "$dir"
    cp "$out"/tests.txt "$out"/scenarios.txt "$out"/demo.txt "$dir"/
    echo "recorded $(cat "$dir"/*.txt | wc -l) digests in $dir"
    ;;
  check)
    status=0
    for f in tests.txt scenarios.txt demo.txt; do
      if ! diff -u "$dir/$f" "$out/$f"; then status=1; fi
    done
    if [ $status -eq 0 ]; then echo "identical: $(cat "$out"/*.txt | wc -l) digests"; else echo "DIFFERENT" >&2; fi
    exit $status
    ;;
  *) echo "usage: $0 record|check DIR" >&2; exit 2 ;;
esac
