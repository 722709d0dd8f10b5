#include <fmt/format.h>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/tum.hpp"
#include "mavtrack/sim/simulator.hpp"
#ifdef MAVTRACK_HAVE_ROS
#include "mavtrack/ros/bag_recording.hpp"
#endif
#include "options.hpp"
#include "progress.hpp"

namespace mavtrack::cli {
namespace {

// A simulated recording stores up to 26 bytes per point (PLY and the driver2 layout; CustomMsg 19).
constexpr double kBytesPerPoint = 26.0;

/// Refuses a recording that cannot fit: its size from the duration and the sensor's point rate,
/// against the space free where it goes.
void check_space(const Scenario& scenario, const std::filesystem::path& where) {
  const double bytes = kBytesPerPoint * sensor_spec(scenario.sensor.model).point_rate * scenario.duration;
  std::error_code ec;
  const std::filesystem::space_info space = std::filesystem::space(where, ec);
  if (ec) return;  // nothing to compare with; a failed write will name the file
  if (bytes > static_cast<double>(space.available))
    throw InputError(
        fmt::format("{}: the recording needs about {:.2f} GB ({:.0f} s of {} points/s), the file system "
                    "has {:.2f} GB free",
                    where.string(), bytes * 1e-9, scenario.duration, sensor_spec(scenario.sensor.model).point_rate,
                    space.available * 1e-9));
}

}  // namespace

void add_simulate(CLI::App& app) {
  struct Args {
    std::string scenario, out, pattern;
    std::string format = "driver2", topic = "/livox/lidar";  // .bag output only
    double message_rate = 10.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate a scenario: DIR/recording.ply, DIR/ground_truth.tum and a copy of the scenario");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML, see docs/FORMATS.md)")->required();
  cmd->add_option("--out", args->out, "Output directory, or a FILE.bag (ROS 1 bag, docs/ROS.md)")->required();
  cmd->add_option("--pattern", args->pattern,
                  "A Livox scan table (docs/FORMATS.md) that drives the scenario's sensor instead of its built-in "
                  "pattern");
  cmd->add_option("--format", args->format, "Bag output: driver2 (PointCloud2) | custommsg (livox_ros_driver)");
  cmd->add_option("--topic", args->topic, "Bag output: point-cloud topic");
  cmd->add_option("--message-rate", args->message_rate, "Bag output: messages per second");
  cmd->callback([args] {
    Scenario scenario = load_scenario(args->scenario);
    if (!args->pattern.empty()) use_scan_table(scenario, args->pattern);
    if (std::filesystem::path(args->out).extension() == ".bag") {
#ifdef MAVTRACK_HAVE_ROS
      BagWriterOptions opt;
      const auto format = parse_bag_cloud_format(args->format);
      if (!format) throw InputError("--format: expected driver2 or custommsg, got '" + args->format + "'");
      if (!(args->message_rate >= 0.25)) throw InputError("--message-rate: must be at least 0.25 Hz");
      opt.format = *format;
      opt.topic = args->topic;
      opt.message_period_s = 1.0 / args->message_rate;
      const auto parent = std::filesystem::path(args->out).parent_path();
      if (!parent.empty()) make_output_dir(parent);
      check_space(scenario, parent.empty() ? std::filesystem::path(".") : parent);
      BagRecordingWriter writer(args->out, opt, {scenario.sensor.model, scenario.sensor.pose});
      writer.write_ground_truth(scenario.target.trajectory, 0.0, scenario.duration, 100.0);
      // Also as a file beside the bag, for trajectory tools that do not read bags.
      const auto truth_path = std::filesystem::path(args->out).replace_extension(".ground_truth.tum");
      write_ground_truth_tum(scenario.target.trajectory, 0.0, scenario.duration, 100.0, truth_path);
      Simulator sim(scenario);
      Progress progress("simulate", scenario.duration);
      PointChunk chunk;
      while (sim.next(chunk)) {
        writer.write(chunk);
        progress.update(ns_to_s(chunk.end()));
      }
      writer.close();
      progress.done();
      fmt::print("{} points in {} messages ({:.1f} s of {}) -> {} ({}, ground truth on /ground_truth and in {})\n",
                 writer.points_written(), writer.messages_written(), scenario.duration,
                 to_string(scenario.sensor.model), args->out, opt.topic, truth_path.string());
      return;
#else
      throw InputError(args->out + ": ROS bag output needs a build with -DMAVTRACK_ROS=ON");
#endif
    }
    const std::filesystem::path dir(args->out);
    make_output_dir(dir);
    check_space(scenario, dir);
    std::error_code ec;
    std::filesystem::copy_file(args->scenario, dir / "scenario.yaml", std::filesystem::copy_options::overwrite_existing,
                               ec);
    if (ec) throw InputError(fmt::format("{}: cannot write ({})", (dir / "scenario.yaml").string(), ec.message()));
    write_ground_truth_tum(scenario.target.trajectory, 0.0, scenario.duration, 100.0, dir / "ground_truth.tum");

    Simulator sim(scenario);
    PlyRecordingWriter writer(dir / "recording.ply", PlyRecordingInfo{0, scenario.sensor.model, scenario.sensor.pose});
    Progress progress("simulate", scenario.duration);
    PointChunk chunk;
    while (sim.next(chunk)) {
      writer.write(chunk);
      progress.update(ns_to_s(chunk.end()));
    }
    writer.close();
    progress.done();
    fmt::print("{} points ({:.1f} s of {}) -> {}\n", writer.points_written(), scenario.duration,
               to_string(scenario.sensor.model), (dir / "recording.ply").string());
  });
}

}  // namespace mavtrack::cli
