#!/usr/bin/env bash
# Runs the benchmark suite and writes a Markdown report (docs/PERFORMANCE.md quotes it):
# mavtrack-bench on the standard workloads W1, W2, W4 (tracker vs the PCL baseline), peak memory
# streaming W1 and W3, callgrind instruction counts and the stage profile, the LF-window scaling
# and the Google Benchmark micro benchmarks.
# Usage: scripts/run-benchmarks.sh [build-dir] [--quick] [--update-doc] [--report-only]
#   --quick        the tiny workload only, once (CI: keeps the binaries compiling and honest)
#   --update-doc   replaces the measured part of docs/PERFORMANCE.md with this run's report
#   --report-only  rebuilds the report from the results of the last run
set -euo pipefail
cd "$(dirname "$0")/.."
build=build quick=0 update=0 report_only=0
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    --update-doc) update=1 ;;
    --report-only) report_only=1 ;;
    -*) echo "unknown option: $a" >&2; exit 2 ;;
    *) build=$a ;;
  esac
done
bench="$build/bench/mavtrack-bench"
gbench="$build/bench/mavtrack_bench"
cache="$build/bench-workloads"
out="$build/bench-report"
mkdir -p "$out"
kv="$out/kv.txt"
report="$out/report.md"
if [[ $report_only == 0 ]]; then
  rm -f "$out"/*.md "$out"/*.txt "$out"/*.cg
fi

# Runs a command, recording it for the report's command list.
run() {
  echo "$*" >> "$out/commands.txt"
  echo "+ $*" >&2
  "$@"
}
# Value of a key in the key=value file (empty when absent).
val() { awk -F= -v k="$1" '$1 == k { v = $2 } END { print v }' "$kv"; }
# Inclusive instruction count of the first function whose name contains $2 in callgrind file $1.
ir() {
  callgrind_annotate --inclusive=yes --threshold=100 "$1" 2>/dev/null |
    awk -v pat="$2" '!found && index($0, pat) { gsub(",", "", $1); v = $1; found = 1 } END { print found ? v : 0 }'
}
# (The awk scripts read to the end: an early exit would kill callgrind_annotate with SIGPIPE.)
self_ir() {
  callgrind_annotate --threshold=100 "$1" 2>/dev/null |
    awk -v pat="$2" '!found && index($0, pat) { gsub(",", "", $1); v = $1; found = 1 } END { print found ? v : 0 }'
}
total_ir() { callgrind_annotate "$1" 2>/dev/null | awk '/PROGRAM TOTALS/ && !v { gsub(",", "", $1); v = $1 } END { print v }'; }
calc() { awk "BEGIN { printf \"$1\", $2 }"; }

if [[ $quick == 1 ]]; then
  run "$bench" run --workload tiny --cache "$cache" --kv "$kv" > "$out/tiny.md"
  run "$bench" stream --workload tiny --kv "$kv" > "$out/stream.md"
  run "$gbench" --benchmark_min_time=0.01 --benchmark_filter='Track/horizon|Simulate/horizon' > "$out/gbench.txt"
  cat "$out/tiny.md" "$out/stream.md" "$out/gbench.txt"
  # The run must have produced a tracker throughput and, when built with PCL, a baseline that
  # agrees with the one-pass implementation of the same algorithm.
  [[ -n "$(val tiny.ours_pts_per_s)" ]] || { echo "error: no tracker result" >&2; exit 1; }
  agree=$(val tiny.agree_mm)
  if [[ -n "$agree" ]] && ! awk -v a="$agree" 'BEGIN { exit !(a < 1.0) }'; then
    echo "error: PCL baseline and one-pass baseline differ by $agree mm" >&2
    exit 1
  fi
  exit 0
fi

summary="$out/summary-rows.md"
stream="$out/stream.md"
have_cg=0
command -v callgrind_annotate > /dev/null && [[ -f "$out/ours.cg" || $report_only == 0 ]] && have_cg=1
if [[ $report_only == 0 ]]; then
  : > "$summary"
  for w in W1 W2 W4; do
    run "$bench" run --workload "$w" --cache "$cache" --kv "$kv" --summary "$summary" > "$out/$w.md"
  done

  # Peak memory: streamed straight from the simulator, nothing kept (W3 is 10 min = 144 M points).
  for w in W1 W3; do
    run "$bench" stream --workload "$w" --sim-only --kv "$kv" >> "$stream"
    run "$bench" stream --workload "$w" --kv "$kv" >> "$stream"
  done

  # Instruction counts (deterministic, unlike wall time on a shared machine): the tracker and the
  # PCL baseline on the first 10 s of W1, each measured alone.
  command -v valgrind > /dev/null || have_cg=0
  if [[ $have_cg == 1 ]]; then
    prof=(run --workload W1 --seconds 10 --cache "$cache" --kv "$out/kv-profile.txt")
    run "$bench" "${prof[@]}" --baseline none > /dev/null  # records the workload outside valgrind
    cg=(valgrind --tool=callgrind --instr-atstart=no)
    run "${cg[@]}" --toggle-collect='*run_ours*' --callgrind-out-file="$out/ours.cg" \
      "$bench" "${prof[@]}" --baseline none > /dev/null 2> "$out/valgrind.log"
    if [[ -n "$(val W1.pcl_pts_per_s)" ]]; then
      run "${cg[@]}" --toggle-collect='*run_pcl_baseline*' --callgrind-out-file="$out/pcl.cg" \
        "$bench" "${prof[@]}" --baseline pcl > /dev/null 2>> "$out/valgrind.log"
    fi
    run "${cg[@]}" --toggle-collect='*run_one_pass_baseline*' --callgrind-out-file="$out/onepass.cg" \
      "$bench" "${prof[@]}" --baseline onepass > /dev/null 2>> "$out/valgrind.log"
    # The tracker and the PCL baseline on the first 10 s of W2 too (the lowest CPU-time ratio).
    prof2=(run --workload W2 --seconds 10 --cache "$cache" --kv "$out/kv-profile.txt")
    run "$bench" "${prof2[@]}" --baseline none > /dev/null
    run "${cg[@]}" --toggle-collect='*run_ours*' --callgrind-out-file="$out/ours-W2.cg" \
      "$bench" "${prof2[@]}" --baseline none > /dev/null 2>> "$out/valgrind.log"
    if [[ -n "$(val W2.pcl_pts_per_s)" ]]; then
      run "${cg[@]}" --toggle-collect='*run_pcl_baseline*' --callgrind-out-file="$out/pcl-W2.cg" \
        "$bench" "${prof2[@]}" --baseline pcl > /dev/null 2>> "$out/valgrind.log"
    fi
    # LF window scaling: the validation's instructions per validation for windows of 1-5 s.
    for lf in 1 2 4 5; do
      run "$bench" run --workload W1 --seconds 12 --cache "$cache" --baseline none --lf-window "$lf" \
        --kv "$kv" > /dev/null
      run "${cg[@]}" --toggle-collect='*run_ours*' --callgrind-out-file="$out/lf$lf.cg" \
        "$bench" run --workload W1 --seconds 12 --cache "$cache" --baseline none --lf-window "$lf" \
        > /dev/null 2>> "$out/valgrind.log"
    done
  fi

  run "$gbench" --benchmark_min_time=1 > "$out/gbench.txt"
fi

# ---- report -------------------------------------------------------------------------------
{
  echo "## Machine"
  echo
  echo "- CPU: $(lscpu | awk -F: '/Model name/ { gsub(/^ +/, "", $2); print $2; exit }'), $(nproc) cores" \
    "(shared with other work: wall times are noisy, CPU times and instruction counts are what to compare)"
  echo "- Memory: $(awk '/MemTotal/ { printf "%.0f GB", $2 / 1048576 }' /proc/meminfo)"
  echo "- OS: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
  bt=$(awk -F= '/^CMAKE_BUILD_TYPE/ { print $2 }' "$build/CMakeCache.txt")
  echo "- Compiler: $(c++ --version | head -1), build type ${bt:-Release, the project default}"
  echo "- PCL: $(dpkg-query -W -f='${Version}' libpcl-dev 2>/dev/null || echo "not installed")," \
    "valgrind: $(valgrind --version 2>/dev/null || echo "not installed")"
  echo "- Source: commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- cpp bench 2>/dev/null || echo " with local changes"), $(date -u +%Y-%m-%d)"
  echo
  echo "## Summary"
  echo
  echo "Throughput is input points (returns and no-returns) per second of single-thread CPU time;"
  echo "the baseline runs the same frames (the tracker's HF and MF windows) over the same points."
  echo
  echo "| workload | M points | mavtrack M points/s | PCL baseline M points/s | mavtrack / PCL | HF p99 compute (ms) | mavtrack ATE RMSE (m) | PCL baseline ATE RMSE (m) |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
  cat "$summary"
  echo
  echo "### Goals"
  echo
  echo "| goal | measured | met |"
  echo "|---|---|---|"
  goal() { echo "| $1 | $2 | $(awk "BEGIN { print ($3) ? \"yes\" : \"**no**\" }") |"; }
  for w in W1 W2 W4; do
    t=$(val $w.ours_pts_per_s)
    goal ">= 50 M points/s on one core, all three streams ($w)" "$(calc "%.1f M points/s" "$t / 1e6")" "$t >= 50e6"
  done
  t=$(val W1.ours_pts_per_s) r=$(val W1.sensor_rate)
  goal ">= 200x real time for a Horizon (W1)" "$(calc "%.0fx" "$t / $r")" "$t / $r >= 200"
  if [[ -n "$(val W1.ratio)" ]]; then
    for w in W1 W2 W4; do
      goal ">= 20x the PCL baseline throughput ($w)" "$(calc "%.1fx" "$(val $w.ratio)")" "$(val $w.ratio) >= 20"
      goal "accuracy at least the baseline's ($w, ATE RMSE)" \
        "$(calc "%.4f m vs %.4f m" "$(val $w.ours_ate), $(val $w.pcl_ate)")" "$(val $w.ours_ate) <= $(val $w.pcl_ate)"
      goal "PCL and one-pass pipelines agree within 1 mm ($w)" "$(calc "%.4f mm" "$(val $w.agree_mm)")" \
        "$(val $w.agree_mm) < 1"
    done
  fi
  for w in W1 W2 W4; do
    goal "p99 HF frame latency <= 1 ms ($w, compute / frame end to estimate)" \
      "$(calc "%.3f / %.3f ms" "$(val $w.hf_p99_ms), $(val $w.hf_e2e_p99_ms)")" "$(val $w.hf_e2e_p99_ms) <= 1"
  done
  m1=$(val W1.tracker_rss_mb) m3=$(val W3.tracker_rss_mb)
  goal "peak RSS <= 64 MB (W3, simulator + tracker)" "$(calc "%.1f MB" "$m3")" "$m3 <= 64"
  f3=$(val W3.tracker_rss_first_mb)
  goal "RSS flat in stream length (W3 after 600 s vs after its first 60 s, one process, within 10 %)" \
    "$(calc "%.1f vs %.1f MB, %+.1f %%" "$m3, $f3, 100 * ($m3 / $f3 - 1)")" "$m3 <= 1.1 * $f3"
  goal "RSS of a W3 process vs a W1 process within 10 % (the simulator's input grows with the flight)" \
    "$(calc "%.1f vs %.1f MB, %+.1f %%" "$m3, $m1, 100 * ($m3 / $m1 - 1)")" "$m3 <= 1.1 * $m1"
  h1=$(val W1.tracker_heap_mb) h3=$(val W3.tracker_heap_mb) g1=$(val W1.sim_heap_mb) g3=$(val W3.sim_heap_mb)
  goal "tracker memory flat in stream length (heap growth with the tracker minus without, W3 vs W1 within 10 %)" \
    "$(calc "%.3f vs %.3f MB" "$h3 - $g3, $h1 - $g1")" "($h3 - $g3) <= 1.1 * ($h1 - $g1) + 0.01"
  s1=$(val W1.sim_cpu_s)
  goal "simulator >= 10x real time (W1 in <= 6 s)" "$(calc "%.1f s (%.1fx)" "$s1, 60 / $s1")" "$s1 <= 6"
  if [[ $have_cg == 1 ]]; then
    i1=$(ir "$out/lf1.cg" "TrajectoryValidator::validate") i5=$(ir "$out/lf5.cg" "TrajectoryValidator::validate")
    n1=$(val W1.lf1.validations) n5=$(val W1.lf5.validations)
    for w in W1 W2; do
      f=$out/ours-$w.cg g=$out/pcl-$w.cg
      [[ $w == W1 ]] && f=$out/ours.cg g=$out/pcl.cg
      if [[ -f "$g" ]]; then
        x=$(calc "%.6g" "$(total_ir "$g") / $(total_ir "$f")")
        goal ">= 20x the PCL baseline by instruction count ($w, first 10 s)" "$(calc "%.1fx" "$x")" "$x >= 20"
      fi
    done
    goal "LF validation cost grows at most linearly with the window (1 s -> 5 s)" \
      "$(calc "exponent %.2f" "log(($i5 / $n5) / ($i1 / $n1)) / log(5)")" "log(($i5 / $n5) / ($i1 / $n1)) / log(5) <= 1.1"
  fi
  echo
  for w in W1 W2 W4; do cat "$out/$w.md"; done
  echo "### Peak memory (streamed from the simulator)"
  echo
  echo "Peak RSS is the whole process's, after the first 60 s of the stream (W1's length) and at its"
  echo "end. Heap at start: live heap bytes (counted by the benchmark's operator new) after the first"
  echo "chunk, i.e. the workload's scenario with its ground-truth flight and the simulator; heap growth:"
  echo "the peak of live heap bytes above that while streaming."
  echo
  echo "| workload | run | sensor s | M points | CPU s | x real time | peak RSS after 60 s (MB) | peak RSS (MB) | heap at start (MB) | heap growth (MB) |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  cat "$stream"
  echo
  if [[ $have_cg == 1 ]]; then
    points=$(awk -F= '$1 == "W1.points" { print $2 }' "$out/kv-profile.txt")
    o=$(total_ir "$out/ours.cg") q=$(total_ir "$out/onepass.cg")
    echo "## Instruction counts (callgrind, first 10 s of W1)"
    echo
    echo "| pipeline | instructions | per input point |"
    echo "|---|---:|---:|"
    echo "| mavtrack | $o | $(calc "%.1f" "$o / $points") |"
    if [[ -f "$out/pcl.cg" ]]; then
      p=$(total_ir "$out/pcl.cg")
      echo "| PCL baseline | $p | $(calc "%.1f" "$p / $points") |"
    fi
    echo "| same algorithm, one pass per frame | $q | $(calc "%.1f" "$q / $points") |"
    echo
    [[ -f "$out/pcl.cg" ]] && echo "Instruction ratio PCL baseline / mavtrack: **$(calc "%.1fx" "$p / $o")**." && echo
    if [[ -f "$out/pcl-W2.cg" ]]; then
      o2=$(total_ir "$out/ours-W2.cg") p2=$(total_ir "$out/pcl-W2.cg")
      echo "First 10 s of W2: mavtrack $o2, PCL baseline $p2 instructions; ratio **$(calc "%.1fx" "$p2 / $o2")**."
      echo
    fi
    echo "### Where the tracker's instructions go"
    echo
    echo "Inclusive counts (a function's share includes what it calls)."
    echo
    echo "| stage | function | instructions | share |"
    echo "|---|---|---:|---:|"
    stage() { local n; n=$(ir "$2" "$3"); echo "| $1 | \`$3\` | $n | $(calc "%.1f %%" "100 * $n / $4") |"; }
    stage "whole tracker" "$out/ours.cg" "Tracker::process(" "$o"
    stage "prefilter: region of interest, transform, ground cut, buffer" "$out/ours.cg" "Tracker::insert_slice(" "$o"
    stage "frame and validation events" "$out/ours.cg" "Tracker::run_events_until(" "$o"
    stage "HF and MF frames" "$out/ours.cg" "Tracker::run_frame(" "$o"
    stage "extraction (gate, clustering, centroid)" "$out/ours.cg" "Extractor::extract(" "$o"
    stage "reacquisition (lost track)" "$out/ours.cg" "Extractor::reacquire(" "$o"
    stage "Kalman prediction" "$out/ours.cg" "KalmanFilter::predict(" "$o"
    stage "Kalman update" "$out/ours.cg" "KalmanFilter::update(" "$o"
    stage "LF trajectory validation" "$out/ours.cg" "TrajectoryValidator::validate(" "$o"
    stage "LF: spline construction" "$out/ours.cg" "HermiteSpline::HermiteSpline(" "$o"
    stage "LF: voxel hash map" "$out/ours.cg" "std::__detail::_Map_base<" "$o"
    stage "keep-in-FoV command" "$out/ours.cg" "FovController::command(" "$o"
    echo
    echo "Largest functions by own (exclusive) instructions:"
    echo
    echo '```'
    callgrind_annotate --threshold=95 "$out/ours.cg" 2>/dev/null | awk '/file:function/ { on = 1; next } on && NF && !/^-/ && n++ < 15' |
      sed -E 's/ \[[^]]*\]$//; s/\?\?\?://' | cut -c1-150
    echo '```'
    echo
    if [[ -f "$out/pcl.cg" ]]; then
      echo "### Where the PCL baseline's instructions go"
      echo
      echo "| stage | function | instructions | share |"
      echo "|---|---|---:|---:|"
      stage "whole baseline" "$out/pcl.cg" "PclPipeline::extract(" "$p"
      stage "PassThrough filters (range, ground)" "$out/pcl.cg" "pcl::FilterIndices<pcl::PointXYZ>::applyFilter(pcl::PointCloud" "$p"
      stage "sensor-to-world transform" "$out/pcl.cg" "pcl::transformPointCloud" "$p"
      stage "KdTreeFLANN build" "$out/pcl.cg" "KdTreeFLANN<pcl::PointXYZ, flann::L2_Simple<float> >::setInputCloud(" "$p"
      stage "radiusSearch" "$out/pcl.cg" "KdTreeFLANN<pcl::PointXYZ, flann::L2_Simple<float> >::radiusSearch(" "$p"
      n=$(self_ir "$out/pcl.cg" "PclPipeline::extract(")
      echo "| frame copy into the cloud, centroid (inlined) | \`PclPipeline::extract\` itself | $n | $(calc "%.1f %%" "100 * $n / $p") |"
      echo
    fi
    echo "### LF window scaling (first 12 s of W1)"
    echo
    echo "| LF window (s) | validations | instructions per validation | per validation and window second | whole tracker |"
    echo "|---:|---:|---:|---:|---:|"
    for lf in 1 2 4 5; do
      v=$(ir "$out/lf$lf.cg" "TrajectoryValidator::validate(") n=$(val W1.lf$lf.validations) t=$(total_ir "$out/lf$lf.cg")
      echo "| $lf | $n | $(calc "%.0f" "$v / $n") | $(calc "%.0f" "$v / $n / $lf") | $t |"
    done
    echo
  fi
  echo "## Google Benchmark micro benchmarks"
  echo
  echo '```'
  cat "$out/gbench.txt"
  echo '```'
  echo
  echo "## Commands"
  echo
  echo "Run by \`scripts/run-benchmarks.sh $build\` (\`make bench\`), in this order:"
  echo
  echo '```'
  cat "$out/commands.txt"
  echo '```'
} > "$report"
cat "$report"

if [[ $update == 1 ]]; then
  doc=docs/PERFORMANCE.md
  awk -v rep="$report" '
    /<!-- measured: begin -->/ { print; while ((getline line < rep) > 0) print line; skip = 1; next }
    /<!-- measured: end -->/ { skip = 0 }
    !skip { print }' "$doc" > "$doc.tmp"
  mv "$doc.tmp" "$doc"
  echo "updated $doc" >&2
fi
