// mavtrack-bench: the tracker and the original implementation's per-frame pipeline on the
// standard workloads. `run` measures throughput, per-stream latency and accuracy on a recording
// held in memory; `stream` measures peak memory while streaming straight from the simulator.
// Output is Markdown (docs/PERFORMANCE.md is assembled from it by scripts/run-benchmarks.sh).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <malloc.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <optional>

#include "baseline.hpp"
#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/eval/run.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "workloads.hpp"

// Under valgrind --tool=callgrind --instr-atstart=no only the measured runs are instrumented
// (reading a recording costs far more instructions than tracking it).
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define MAVTRACK_INSTRUMENT_BEGIN() CALLGRIND_START_INSTRUMENTATION
#define MAVTRACK_INSTRUMENT_END() CALLGRIND_STOP_INSTRUMENTATION
#else
#define MAVTRACK_INSTRUMENT_BEGIN()
#define MAVTRACK_INSTRUMENT_END()
#endif

// Live heap bytes and their peak, counted by the replaced global operator new/delete below: the
// tracker's own memory, separate from the process's (binary, libraries, the simulator's input).
namespace {
std::size_t g_live = 0, g_peak = 0;
}  // namespace

void* operator new(std::size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  g_live += malloc_usable_size(p);
  g_peak = std::max(g_peak, g_live);
  return p;
}
void operator delete(void* p) noexcept {
  if (!p) return;
  g_live -= malloc_usable_size(p);
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

// The measured runs stay separate functions (callgrind attributes their instructions by name); GCC
// would otherwise fold the two identical baseline runs into one.
#if defined(__clang__)
#define MAVTRACK_MEASURED [[gnu::noinline]]
#else
#define MAVTRACK_MEASURED [[gnu::noipa]]
#endif

namespace mavtrack::bench {
namespace {

using Clock = std::chrono::steady_clock;

// Per emitted estimate (or validation): thread CPU and wall time of the process() call that
// emitted it, and the CPU time plus the wait for the packet that closed the frame.
struct Latencies {
  std::vector<double> cpu_s, wall_s, e2e_s;
};

struct OursRun {
  std::vector<Estimate> estimates;
  std::vector<IntegrationDecision> decisions;
  int validations = 0;
  Latencies hf, mf, lf;
  double cpu_s = 0, wall_s = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(q * static_cast<double>(v.size()), v.size() - 1.0));
  return v[i];
}

std::string ms3(const std::vector<double>& v) {
  if (v.empty()) return "-";
  return fmt::format("{:.3f} / {:.3f} / {:.3f}", 1e3 * percentile(v, 0.5), 1e3 * percentile(v, 0.99),
                     1e3 * *std::max_element(v.begin(), v.end()));
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

TrackerConfig tracker_config(const Workload& w, std::optional<double> lf_window) {
  TrackerConfig cfg = config_for_scenario(w.scenario, TrackerConfig{});
  // The ground given: the latencies are those of the steady state (without it the first
  // ground_survey_s of points are held for the ground survey, docs/TRACKER.md).
  cfg.sensor.ground_z = w.scenario.scene.ground_z;
  if (lf_window) {
    cfg.streams.lf_window_s = *lf_window;
    cfg.streams.lf_period_s = std::min(cfg.streams.lf_period_s, *lf_window);
  }
  return cfg;
}

// The tracker as a driver feeds it: one call per `chunk` points (a Livox packet holds ~100),
// outputs taken after every call. With `timed`, the call's time is the compute latency of
// everything it emitted (thread CPU time: on a shared machine the wall time also holds the time
// the thread was preempted); the sensor time from a frame's end to the last point of the packet
// that closed it is the wait for that packet. Untimed runs measure throughput without the clocks.
MAVTRACK_MEASURED OursRun run_ours(const Workload& w, std::span<const Point> points, const TrackerConfig& cfg,
                                   std::size_t chunk, bool timed) {
  OursRun out;
  out.estimates.reserve(static_cast<std::size_t>(w.scenario.duration * 200) + 16);
  const double cpu0 = thread_cpu_s();
  const auto wall0 = Clock::now();
  Tracker tracker(cfg);
  const Trajectory& truth = w.scenario.target.trajectory;
  tracker.initialize(0, truth.position(0), truth.velocity(0));
  for (const Estimate& e : tracker.take_estimates()) out.estimates.push_back(e);
  auto record = [&](Latencies& l, double cpu, double wall, TimeNs wait) {
    if (!timed) return;
    l.cpu_s.push_back(cpu);
    l.wall_s.push_back(wall);
    l.e2e_s.push_back(cpu + ns_to_s(std::max<TimeNs>(wait, 0)));
  };
  auto collect = [&](double cpu, double wall, TimeNs packet_end) {
    for (const Estimate& e : tracker.take_estimates()) {
      record(e.stream == StreamId::hf ? out.hf : out.mf, cpu, wall, packet_end - e.t);
      out.estimates.push_back(e);
    }
    for (const ValidationResult& v : tracker.take_validations()) {
      // Validations run every lf_period_s from the start; v.t_end is the window's last state.
      const TimeNs period = s_to_ns(cfg.streams.lf_period_s);
      const TimeNs event = (v.t_end + period - 1) / period * period;
      record(out.lf, cpu, wall, packet_end - event);
      ++out.validations;
    }
  };
  auto call = [&](auto&& f, TimeNs packet_end) {
    if (!timed) {
      f();
      collect(0, 0, packet_end);
      return;
    }
    const double c0 = thread_cpu_s();
    const auto w0 = Clock::now();
    f();
    const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
    collect(thread_cpu_s() - c0, wall, packet_end);
  };
  for (std::size_t i = 0; i < points.size(); i += chunk) {
    const std::span<const Point> c = points.subspan(i, std::min(chunk, points.size() - i));
    call([&] { tracker.process(c); }, c.back().t);
  }
  call([&] { tracker.finish(); }, points.empty() ? 0 : points.back().t);
  out.decisions = tracker.take_decisions();
  out.cpu_s = thread_cpu_s() - cpu0;
  out.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return out;
}

MAVTRACK_MEASURED BaselineRun run_pcl_baseline(std::span<const Point> points, std::span<const Frame> frames,
                                               const BaselineConfig& bc, const Workload& w, Pipeline& pipe) {
  const Trajectory& truth = w.scenario.target.trajectory;
  return run_baseline(points, frames, bc, 0, truth.position(0), truth.velocity(0), pipe);
}

MAVTRACK_MEASURED BaselineRun run_one_pass_baseline(std::span<const Point> points, std::span<const Frame> frames,
                                                    const BaselineConfig& bc, const Workload& w, Pipeline& pipe) {
  const Trajectory& truth = w.scenario.target.trajectory;
  return run_baseline(points, frames, bc, 0, truth.position(0), truth.velocity(0), pipe);
}

// The frames the tracker ran (HF and MF), ordered by end time.
std::vector<Frame> tracker_frames(const OursRun& ours, TimeNs last_t) {
  std::vector<Frame> frames;
  for (const IntegrationDecision& d : ours.decisions) {
    if (d.stream == StreamId::lf) continue;
    const Frame f{d.t, d.t + std::max<TimeNs>(s_to_ns(d.integration_s), 1), d.stream};
    if (f.to <= last_t + 1) frames.push_back(f);
  }
  std::stable_sort(frames.begin(), frames.end(), [](const Frame& a, const Frame& b) { return a.to < b.to; });
  return frames;
}

struct RunOptions {
  std::string workload = "tiny", cache, baseline = "all", summary, kv;
  double seconds = 0;
  std::optional<double> lf_window;
  std::size_t chunk = 100;
};

void cmd_run(const RunOptions& o) {
  const Workload w = make_workload(o.workload, o.seconds);
  bool simulated = false;
  const double load0 = thread_cpu_s();
  const std::vector<Point> points = load_points(w, o.cache, simulated);
  const double load_s = thread_cpu_s() - load0;
  const double n = static_cast<double>(points.size());
  const double duration = w.scenario.duration;
  const TrackerConfig cfg = tracker_config(w, o.lf_window);

  MAVTRACK_INSTRUMENT_BEGIN();
  const OursRun ours = run_ours(w, points, cfg, o.chunk, false);
  const std::vector<Frame> frames = tracker_frames(ours, points.empty() ? 0 : points.back().t);
  const Metrics m_ours = score_track(track_samples(ours.estimates), w.scenario.target.trajectory, 0, duration);

  BaselineConfig bc;
  bc.sensor_pose = w.scenario.sensor.pose;
  bc.ground_z = w.scenario.scene.ground_z.value_or(0.0);
  bc.target_size = cfg.target.size;
  bc.min_range = sensor_spec(w.scenario.sensor.model).min_range;
  std::optional<BaselineRun> pcl, one;
  std::optional<Agreement> agree;
  std::unique_ptr<Pipeline> pcl_pipe = make_pcl_pipeline(bc), one_pipe = make_one_pass_pipeline(bc);
  if ((o.baseline == "all" || o.baseline == "pcl") && pcl_pipe)
    pcl = run_pcl_baseline(points, frames, bc, w, *pcl_pipe);
  if (o.baseline == "all" || o.baseline == "onepass") one = run_one_pass_baseline(points, frames, bc, w, *one_pipe);
  MAVTRACK_INSTRUMENT_END();
  const OursRun timed = run_ours(w, points, cfg, o.chunk, true);
  if (pcl && o.baseline == "all") agree = compare(points, *pcl, *one_pipe);

  fmt::print("### {}: {}\n\n", w.name, w.description);
  fmt::print("{:g} s of sensor time, {:.2f} M points ({:.0f} k points/s); recording {} in {:.1f} s CPU", duration,
             n * 1e-6, n / duration * 1e-3, simulated ? "simulated (and cached)" : "read from the cache", load_s);
  if (o.lf_window) fmt::print("; LF window {:g} s", *o.lf_window);
  fmt::print("; {}-point chunks.\n\n", o.chunk);
  fmt::print(
      "| pipeline | frames | points per frame: all, in the search | CPU s | wall s | M points/s | x real time | ATE "
      "RMSE (m) | "
      "persistence |\n");
  fmt::print("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto row = [&](const std::string& name, std::size_t nframes, const std::string& searched, double cpu, double wall,
                 const Metrics& m) {
    fmt::print("| {} | {} | {} | {:.3f} | {:.3f} | {:.1f} | {:.0f} | {:.4f} | {:.3f} |\n", name, nframes, searched, cpu,
               wall, n / cpu * 1e-6, duration / cpu, m.ate_rmse_m, m.persistence);
  };
  row("mavtrack (HF + MF + LF)", ours.estimates.size() - 1, "-", ours.cpu_s, ours.wall_s, m_ours);
  auto baseline_row = [&](const std::string& name, const BaselineRun& b) {
    double wall = 0, in = 0, kept = 0;
    for (const BaselineFrame& f : b.frames) {
      wall += f.wall_s;
      in += static_cast<double>(f.frame_points);
      kept += f.result.filtered;
    }
    const double nf = std::max<double>(1.0, static_cast<double>(b.frames.size()));
    row(name, b.frames.size(), fmt::format("{:.0f}, {:.0f}", in / nf, kept / nf), b.cpu_s, wall,
        score_track(b.track, w.scenario.target.trajectory, 0, duration));
  };
  if (pcl) baseline_row("PCL baseline (HF + MF frames)", *pcl);
  if (one) baseline_row("same algorithm, one pass per frame", *one);
  fmt::print("\n");
  std::vector<std::string> notes;
  if (pcl)
    notes.push_back(
        fmt::format("Throughput mavtrack / PCL baseline: **{:.1f}x** (CPU time).", pcl->cpu_s / ours.cpu_s));
  if (one) notes.push_back(fmt::format("mavtrack / one pass per frame: {:.1f}x.", one->cpu_s / ours.cpu_s));
  if (agree)
    notes.push_back(fmt::format(
        "PCL and one-pass pipelines on the same searches: largest centroid difference {:.4f} mm over {} frames, {} "
        "with a different neighbour count.",
        agree->max_diff_m * 1e3, agree->compared, agree->mismatched));
  if (!pcl_pipe) notes.push_back("Built without PCL: no PCL baseline.");
  fmt::print("{}", fmt::join(notes, " "));
  fmt::print(
      "\n\nLatency per frame (p50 / p99 / max, ms): compute = thread CPU time of the call that emitted the "
      "estimate; frame end to estimate = that plus the wait for the packet that closed the frame.\n\n");
  fmt::print("| stream | frames | compute | wall (incl. preemption) | frame end to estimate |\n");
  fmt::print("|---|---:|---:|---:|---:|\n");
  auto lat = [&](const char* name, const Latencies& l) {
    fmt::print("| {} | {} | {} | {} | {} |\n", name, l.cpu_s.size(), ms3(l.cpu_s), ms3(l.wall_s), ms3(l.e2e_s));
  };
  lat("mavtrack HF", timed.hf);
  lat("mavtrack MF", timed.mf);
  lat("mavtrack LF validation", timed.lf);
  auto base_lat = [&](const char* name, const BaselineRun& b, StreamId id) {
    std::vector<double> cpu, wall;
    for (const BaselineFrame& f : b.frames)
      if (f.frame.stream == id) {
        cpu.push_back(f.cpu_s);
        wall.push_back(f.wall_s);
      }
    fmt::print("| {} | {} | {} | {} | - |\n", name, cpu.size(), ms3(cpu), ms3(wall));
  };
  if (pcl) {
    base_lat("PCL baseline HF", *pcl, StreamId::hf);
    base_lat("PCL baseline MF", *pcl, StreamId::mf);
  }
  fmt::print("\n");

  if (!o.kv.empty()) {
    // key=value lines for the goal checks of scripts/run-benchmarks.sh.
    std::ofstream s(o.kv, std::ios::app);
    const std::string k = o.lf_window ? fmt::format("{}.lf{:g}", w.name, *o.lf_window) : w.name;
    s << fmt::format("{}.points={}\n{}.ours_pts_per_s={:.6g}\n{}.hf_p99_ms={:.6g}\n{}.hf_e2e_p99_ms={:.6g}\n", k, n, k,
                     n / ours.cpu_s, k, 1e3 * percentile(timed.hf.cpu_s, 0.99), k,
                     1e3 * percentile(timed.hf.e2e_s, 0.99));
    s << fmt::format("{}.ours_ate={:.6g}\n{}.validations={}\n{}.sensor_rate={:.6g}\n", k, m_ours.ate_rmse_m, k,
                     ours.validations, k, sensor_spec(w.scenario.sensor.model).point_rate);
    if (pcl)
      s << fmt::format("{}.pcl_pts_per_s={:.6g}\n{}.ratio={:.6g}\n{}.pcl_ate={:.6g}\n", k, n / pcl->cpu_s, k,
                       pcl->cpu_s / ours.cpu_s, k,
                       score_track(pcl->track, w.scenario.target.trajectory, 0, duration).ate_rmse_m);
    if (agree) s << fmt::format("{}.agree_mm={:.6g}\n", k, agree->max_diff_m * 1e3);
  }
  if (!o.summary.empty()) {
    std::ofstream s(o.summary, std::ios::app);
    s << fmt::format(
        "| {} | {:.1f} | {:.1f} | {} | {} | {:.3f} | {:.4f} | {} |\n", w.name, n * 1e-6, n / ours.cpu_s * 1e-6,
        pcl ? fmt::format("{:.2f}", n / pcl->cpu_s * 1e-6) : "-",
        pcl ? fmt::format("{:.1f}x", pcl->cpu_s / ours.cpu_s) : "-", 1e3 * percentile(timed.hf.cpu_s, 0.99),
        m_ours.ate_rmse_m,
        pcl ? fmt::format("{:.4f}", score_track(pcl->track, w.scenario.target.trajectory, 0, duration).ate_rmse_m)
            : "-");
  }
}

void cmd_stream(const std::string& name, double seconds, bool sim_only, const std::string& kv) {
  const Workload w = make_workload(name, seconds);
  // Growth within one process: the peak RSS once W1's length has been streamed, against the end.
  const TimeNs first_part = s_to_ns(make_workload("W1", 0).scenario.duration);
  const double cpu0 = thread_cpu_s();
  auto source = open_stream(w, 100);
  std::optional<Tracker> tracker;
  if (!sim_only) {
    tracker.emplace(tracker_config(w, std::nullopt));
    tracker->initialize(0, w.scenario.target.trajectory.position(0), w.scenario.target.trajectory.velocity(0));
  }
  PointChunk c;
  std::int64_t points = 0, estimates = 0;
  source->next(c);  // the simulator's buffers have their size from the first chunk on
  const std::size_t live0 = g_live;
  g_peak = g_live;
  std::optional<long> rss_first_kb;
  do {
    if (!rss_first_kb && c.end() >= first_part) rss_first_kb = peak_rss_kb();
    points += static_cast<std::int64_t>(c.points.size());
    if (!tracker) continue;
    tracker->process(c.points);
    // Outputs are handed on as they come (a driver node publishes them), so nothing accumulates.
    estimates += static_cast<std::int64_t>(tracker->take_estimates().size());
    tracker->take_validations();
    tracker->take_decisions();
  } while (source->next(c));
  if (tracker) tracker->finish();
  const double heap_mb = static_cast<double>(g_peak - live0) / (1024.0 * 1024.0);
  const double cpu = thread_cpu_s() - cpu0;
  const double rss_mb = static_cast<double>(peak_rss_kb()) / 1024.0;
  const double rss_first_mb = static_cast<double>(rss_first_kb.value_or(peak_rss_kb())) / 1024.0;
  fmt::print("| {} | {} | {:g} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.2f} | {:.3f} |\n", w.name,
             sim_only ? "simulator only" : "simulator + tracker", w.scenario.duration,
             static_cast<double>(points) * 1e-6, cpu, w.scenario.duration / cpu, rss_first_mb, rss_mb,
             static_cast<double>(live0) / (1024.0 * 1024.0), heap_mb);
  (void)estimates;
  if (!kv.empty()) {
    std::ofstream s(kv, std::ios::app);
    const char* what = sim_only ? "sim" : "tracker";
    s << fmt::format("{}.{}_cpu_s={:.6g}\n{}.{}_rss_mb={:.6g}\n{}.{}_rss_first_mb={:.6g}\n{}.{}_heap_mb={:.6g}\n",
                     w.name, what, cpu, w.name, what, rss_mb, w.name, what, rss_first_mb, w.name, what, heap_mb);
  }
}

}  // namespace
}  // namespace mavtrack::bench

int main(int argc, char** argv) {
  using namespace mavtrack::bench;
  CLI::App app{"mavtrack-bench: the tracker and the PCL baseline on the standard workloads"};
  app.require_subcommand(1);
  RunOptions ro;
  ro.cache = "bench-workloads";
  CLI::App* run = app.add_subcommand("run", "throughput, latency and accuracy on a workload held in memory");
  run->add_option("--workload,-w", ro.workload, "W1 | W2 | W3 | W4 | tiny")->capture_default_str();
  run->add_option("--seconds", ro.seconds, "override the workload's length (s)");
  run->add_option("--cache", ro.cache, "directory of the cached recordings")->capture_default_str();
  run->add_option("--baseline", ro.baseline, "all | pcl | onepass | none")->capture_default_str();
  run->add_option("--lf-window", ro.lf_window, "LF validation window (s)");
  run->add_option("--chunk", ro.chunk, "points per process() call")->capture_default_str()->check(CLI::PositiveNumber);
  run->add_option("--summary", ro.summary, "append a summary table row to this file");
  run->add_option("--kv", ro.kv, "append key=value results to this file");
  std::string sname = "W1";
  double sseconds = 0;
  bool sim_only = false;
  std::string skv;
  CLI::App* stream = app.add_subcommand("stream", "peak memory streaming from the simulator (one table row)");
  stream->add_option("--workload,-w", sname)->capture_default_str();
  stream->add_option("--seconds", sseconds);
  stream->add_flag("--sim-only", sim_only, "simulate without tracking (the memory of the simulator alone)");
  stream->add_option("--kv", skv, "append key=value results to this file");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) cmd_run(ro);
    if (*stream) cmd_stream(sname, sseconds, sim_only, skv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mavtrack-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
