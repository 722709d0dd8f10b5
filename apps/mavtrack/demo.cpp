#include <fmt/format.h>

#include "commands.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/track_output.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace mavtrack::cli {
namespace {

// The paper's open-area experiment: a Tello seen by a Livox Horizon on a ground robot in a hall
// with columns, flying from 2 m out to 17 m and back with changes of speed.
constexpr const char* kDemoScenario = R"(
seed: 1
sensor:
  model: horizon
  position: [0, 0, 0.45]
  rpy: [0, 7, 0]
scene:
  ground_z: 0.0
  ground_reflectivity: 0.25
  boxes:
    - {center: [24, 0, 4], size: [0.3, 30, 8], yaw: 0, reflectivity: 0.6}
    - {center: [9, 7.5, 4], size: [30, 0.3, 8], yaw: 0, reflectivity: 0.6}
    - {center: [9, -7.5, 4], size: [30, 0.3, 8], yaw: 0, reflectivity: 0.6}
    - {center: [8, 4.5, 3], size: [0.4, 0.4, 6], yaw: 0, reflectivity: 0.5}
    - {center: [8, -4.5, 3], size: [0.4, 0.4, 6], yaw: 0, reflectivity: 0.5}
    - {center: [16, 4.5, 3], size: [0.4, 0.4, 6], yaw: 0, reflectivity: 0.5}
    - {center: [16, -4.5, 3], size: [0.4, 0.4, 6], yaw: 0, reflectivity: 0.5}
target:
  model: tello
  reflectivity: 0.1
trajectory:
  type: waypoints
  points: [[2, 0, 1.0], [5, 1.2, 1.4], [9, -1.0, 1.8], [13, 0.8, 2.0], [17, 0.0, 2.2], [12, -1.5, 1.8], [6, 1.0, 1.4], [2.5, 0, 1.1]]
  speed: [0.8, 1.5, 2.0, 1.2, 2.5, 1.5, 0.8]
)";

}  // namespace

void add_demo(CLI::App& app) {
  auto out = std::make_shared<std::string>("mavtrack-demo");
  CLI::App* cmd = app.add_subcommand(
      "demo", "Simulate the built-in scenario (Tello, Livox Horizon, hall, 2-17 m), track it and report");
  cmd->add_option("--out", *out, "Output directory (default ./mavtrack-demo)");
  cmd->callback([out] {
    const Scenario scenario = parse_scenario(kDemoScenario, std::filesystem::current_path(), "built-in demo scenario");
    fmt::print("Demo: a Tello flying 2 -> 17 m -> 2 m in a hall, seen by a Livox Horizon ({:.0f} s)\n",
               scenario.duration);
    Progress progress("demo", scenario.duration);
    EvalOptions opt;
    opt.progress = [&](TimeNs t) { progress.update(ns_to_s(t)); };
    const EvalResult r = evaluate(scenario, TrackerConfig{}, opt);
    progress.done();
    const std::filesystem::path dir(*out);
    write_run_outputs(r, scenario, dir);
    write_json(metrics_json(r), dir / "metrics.json");
    print_eval_table(r, scenario.duration);
    fmt::print("Wrote {0}/trajectory.tum, {0}/metrics.json, {0}/trajectory.svg\n", dir.string());
  });
}

}  // namespace mavtrack::cli
