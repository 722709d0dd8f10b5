#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <optional>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/io/recording.hpp"
#include "mavtrack/io/track_output.hpp"
#include "mavtrack/tracker/run_tracker.hpp"
#ifdef MAVTRACK_HAVE_ROS
#include "mavtrack/ros/bag_recording.hpp"
#include "mavtrack/ros/track_bag.hpp"
#endif
#include "options.hpp"
#include "progress.hpp"

namespace mavtrack::cli {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

/// Ends the stream on SIGINT/SIGTERM or on a read error, so that everything read before is
/// still tracked and written; the error is reported afterwards.
class GuardedSource : public PointSource {
 public:
  explicit GuardedSource(PointSource& inner) : inner_(inner) {}
  bool next(PointChunk& chunk) override {
    if (g_interrupted || error_) return false;
    try {
      return inner_.next(chunk);
    } catch (const InputError& e) {
      error_ = e;
      return false;
    }
  }
  const std::optional<InputError>& error() const { return error_; }

 private:
  PointSource& inner_;
  std::optional<InputError> error_;
};

}  // namespace

void add_track(CLI::App& app) {
  struct Args {
    std::string input, init, config, mode = "adaptive", out;
    std::string topic, bag_out;  // ROS bags (docs/ROS.md)
    bool no_smooth = false, strict = false;
    std::optional<double> ground_z;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("track", "Track the MAV in a recording");
  cmd->add_option("input", args->input,
#ifdef MAVTRACK_HAVE_ROS
                  "Recording: PLY, PCD, LVX/LVX2, KITTI .bin (docs/FORMATS.md) or a ROS 1 bag (docs/ROS.md)")
#else
                  "Recording: PLY, PCD, LVX/LVX2 or KITTI .bin (docs/FORMATS.md)")
#endif
      ->required();
  cmd->add_option("--init", args->init,
                  "Initial MAV position X,Y,Z (m, world frame), or auto: search for a moving object of the MAV's "
                  "size")
      ->required();
  cmd->add_option("--config", args->config, "Tracker configuration (YAML, defaults: config/tracker.yaml)");
  cmd->add_option("--mode", args->mode, "adaptive | fixed:HZ");
  cmd->add_option("--ground-z", args->ground_z,
                  "Ground height (m, world frame), overriding sensor.ground_z; without either the ground plane is "
                  "fitted to the scene's first returns");
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_flag("--no-smooth", args->no_smooth,
                "No trajectory_smoothed.tum: memory stays flat however long the recording (the smoothing keeps "
                "~1.3 KB per estimate)");
  cmd->add_flag("--strict", args->strict,
                "Any point rejected by the input checks is an error (exit code 2); by default a run fails above "
                "input.max_rejected_fraction (0.1 %)");
#ifdef MAVTRACK_HAVE_ROS
  cmd->add_option("--topic", args->topic, "ROS bag input: point-cloud topic (default: the only one)");
  cmd->add_option("--bag-out", args->bag_out, "Also write the track as a ROS bag (docs/ROS.md)");
#endif
  cmd->callback([args] {
    TrackerConfig user = make_config(args->config, args->mode);
    if (args->ground_z && !std::isfinite(*args->ground_z)) throw InputError("--ground-z: must be a finite number");
    if (args->ground_z) user.sensor.ground_z = args->ground_z;
    const bool auto_init = args->init == "auto";
    TrackStart start;
    if (!auto_init) start.position = parse_vector3(args->init, "--init");
    RecordingOptions ropt;
    ropt.sensor = user.sensor.model;  // gives frames without per-point times the configured model's timing
#ifdef MAVTRACK_HAVE_ROS
    Recording recording =
        is_ros_bag(args->input) ? open_bag_recording(args->input, args->topic) : open_recording(args->input, ropt);
#else
    Recording recording = open_recording(args->input, ropt);
#endif
    PointSource& reader = *recording.source;
    const TrackerConfig cfg = config_for_recording(user, recording.info.sensor, recording.info.sensor_pose);
    const std::filesystem::path dir(args->out);
    std::vector<std::string> outputs = TrackWriter::file_names();
    outputs.insert(outputs.end(), {"trajectory_smoothed.tum", "summary.json"});
    make_output_dir(dir, outputs);

    Tracker tracker(cfg);
    if (!args->no_smooth) tracker.keep_filter_log();
    TrackWriter writer(dir);
    GuardedSource source(reader);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    TrackSink sink;
    sink.estimate = [&](const Estimate& e) { writer.write(e); };
    sink.validation = [&](const ValidationResult& v) { writer.write(v); };
    std::vector<Demotion> demotions;
    sink.demotion = [&](const Demotion& d) {
      writer.write(d);
      demotions.push_back(d);
    };
#ifdef MAVTRACK_HAVE_ROS
    std::optional<TrackBagWriter> bag_out;
    if (!args->bag_out.empty()) {
      bag_out.emplace(args->bag_out, cfg);
      sink.estimate = [&](const Estimate& e) {
        writer.write(e);
        bag_out->write(e);
        bag_out->write_yaw_rate(e.t, tracker.yaw_rate_command());
      };
      sink.validation = [&](const ValidationResult& v) {
        writer.write(v);
        bag_out->write(v);
      };
    }
#endif
    std::optional<Progress> progress;
    TimeNs t0 = 0;
    auto before = [&](const PointChunk& chunk) {
      if (!progress) {
        t0 = chunk.begin();
        progress.emplace("track", recording.info.duration_s);
      }
    };
    sink.progress = [&](TimeNs t) { progress->update(ns_to_s(t - t0)); };
    sink.progress_period_s = 0.1;
    int estimates = 0, lost = 0;
    std::vector<Estimate> all;  // for the smoothed track
    auto count = sink.estimate;
    sink.estimate = [&](const Estimate& e) {
      count(e);
      if (!args->no_smooth) all.push_back(e);
      ++estimates;
      lost += e.status == TrackStatus::lost;
    };
    const RunStats stats = run_tracker(source, tracker, sink, start, before);
    writer.close();
    if (progress) progress->done();
#ifdef MAVTRACK_HAVE_ROS
    if (bag_out) bag_out->close();
#endif

    // Whatever was tracked, also smoothed over the whole recording (each state given the
    // measurements after it too).
    int smoothed_lost = -1;  // -1: not smoothed
    if (!args->no_smooth) {
      const std::vector<Estimate> smoothed = mavtrack::smoothed(tracker, std::move(all), stats.input);
      smoothed_lost = static_cast<int>(std::count_if(smoothed.begin(), smoothed.end(),
                                                     [](const Estimate& e) { return e.status == TrackStatus::lost; }));
      write_track_tum(smoothed, dir / "trajectory_smoothed.tum");
    }
    nlohmann::json summary = {
        {"input", args->input},
        {"mode", args->mode},
        {"sensor", std::string(to_string(cfg.sensor.model))},
        {"points_processed", stats.points_processed},
        {"processing_s", stats.processing_s},
        {"total_s", stats.total_s},
        {"sensor_time_s", ns_to_s(stats.last_t - stats.first_t)},
        {"recording_duration_s", recording.info.duration_s},
        {"estimates", estimates},
        {"lost_estimates", lost},
        {"smoothed_lost_estimates", smoothed_lost},
        {"init", auto_init ? "auto" : "given"},
        // Sensor time from the first point to the automatic start's lock (-1: none).
        {"first_lock_s", !auto_init            ? 0.0
                         : tracker.lock_time() ? ns_to_s(stats.input.to_sensor(*tracker.lock_time()) - t0)
                                               : -1.0},
        {"ground", ground_json(tracker.ground_plane())},
        {"demotions", demotions.size()},
        {"demotion_list", demotions_json(demotions)},
        {"interrupted", g_interrupted.load()}};
    summary.update(input_json(stats.input));
    // A read error or an interruption first; then too many rejected points.
    const std::string checks = input_summary(stats.input);
    const double fraction = stats.input.rejected_fraction();
    std::string error = source.error() ? source.error()->what() : "";
    if (error.empty() && !g_interrupted &&
        (fraction > cfg.input.max_rejected_fraction || (args->strict && stats.input.counts.rejected_total() > 0)))
      error = args->strict
                  ? fmt::format("{}: {} (--strict)", args->input, checks)
                  : fmt::format("{}: {}: {:.3g} % of the points, more than input.max_rejected_fraction ({:.3g} %)",
                                args->input, checks, 100 * fraction, 100 * cfg.input.max_rejected_fraction);
    summary["error"] = error;
    write_json(summary, dir / "summary.json");
    fmt::print("{} estimates from {} points -> {}\n", estimates, stats.points_processed, dir.string());
    if (!checks.empty()) fmt::print(stderr, "mavtrack: warning: {}: {}\n", args->input, checks);
    if (source.error()) throw InputError(source.error()->what());
    if (g_interrupted) throw InputError("interrupted; the outputs hold everything tracked until then");
    if (!error.empty()) throw InputError(error);
  });
}

}  // namespace mavtrack::cli
