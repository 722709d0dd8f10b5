#!/usr/bin/env bash
# Runs the benchmark suite and prints the results (docs/PERFORMANCE.md quotes them).
set -euo pipefail
build=${1:-build}
"$build/bench/mavtrack_bench" --benchmark_min_time=1 "${@:2}"
