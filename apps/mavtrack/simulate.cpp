#include <fmt/format.h>

#include "commands.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/tum.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace mavtrack::cli {

void add_simulate(CLI::App& app) {
  struct Args {
    std::string scenario, out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate a scenario: DIR/recording.ply, DIR/ground_truth.tum and a copy of the scenario");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML, see docs/FORMATS.md)")->required();
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->callback([args] {
    const Scenario scenario = load_scenario(args->scenario);
    const std::filesystem::path dir(args->out);
    make_output_dir(dir);
    std::filesystem::copy_file(args->scenario, dir / "scenario.yaml",
                               std::filesystem::copy_options::overwrite_existing);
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
