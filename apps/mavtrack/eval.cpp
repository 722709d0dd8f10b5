#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <optional>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/track_output.hpp"
#include "options.hpp"
#include "progress.hpp"

namespace mavtrack::cli {

void add_eval(CLI::App& app) {
  struct Args {
    std::string scenario, config, mode = "adaptive", json, out, sensor, pattern, init = "truth";
    bool fov_control = false;
    std::optional<double> ground_z;
    std::optional<std::int64_t> seed;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("eval", "Simulate a scenario, track it and score the track");
  cmd->add_option("scenario", args->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--config", args->config, "Tracker configuration (YAML)");
  cmd->add_option("--mode", args->mode, "adaptive | fixed:HZ");
  cmd->add_option("--ground-z", args->ground_z,
                  "Give the tracker this ground height (m), as `track --ground-z` does; by default it fits the ground "
                  "plane to the scene");
  cmd->add_option("--json", args->json, "Write the metrics to this JSON file")->required();
  cmd->add_option("--out", args->out,
                  "Also write trajectory.tum, trajectory_smoothed.tum, estimates.csv, ground_truth.tum and plots here");
  cmd->add_option("--sensor", args->sensor,
                  "Replace the scenario's sensor model (horizon, avia, mid40, mid70, mid360, tele15)");
  cmd->add_option("--pattern", args->pattern,
                  "Drive the sensor from a Livox scan table (docs/FORMATS.md) instead of its built-in pattern");
  cmd->add_option("--init", args->init, "truth (the true start state) | auto (search for the MAV)")
      ->check(CLI::IsMember({"truth", "auto"}));
  cmd->add_option("--seed", args->seed,
                  "Replace the scenario's seed (scan-pattern phases and noise): another draw of the same flight");
  cmd->add_flag("--fov-control", args->fov_control,
                "Closed loop: turn the simulated robot to keep the MAV in view, as the ROS node does live (without "
                "it, eval tracks exactly what `simulate` then `track` would)");
  cmd->callback([args] {
    TrackerConfig cfg = make_config(args->config, args->mode);
    if (args->ground_z && !std::isfinite(*args->ground_z)) throw InputError("--ground-z: must be a finite number");
    if (args->ground_z) cfg.sensor.ground_z = args->ground_z;
    Scenario scenario = load_scenario(args->scenario);
    if (!args->sensor.empty()) {
      const auto model = parse_sensor_model(args->sensor);
      if (!model) throw InputError(fmt::format("--sensor '{}': unknown sensor model", args->sensor));
      scenario.sensor.model = *model;
    }
    if (!args->pattern.empty()) use_scan_table(scenario, args->pattern);
    if (args->seed && *args->seed < 0)
      throw InputError(fmt::format("--seed {}: expected a whole number >= 0", *args->seed));
    if (args->seed) scenario.seed = static_cast<std::uint64_t>(*args->seed);
    Progress progress("eval", scenario.duration);
    EvalOptions opt;
    opt.keep_in_fov = args->fov_control;
    opt.auto_init = args->init == "auto";
    opt.progress = [&](TimeNs t) { progress.update(ns_to_s(t)); };
    const EvalResult r = evaluate(scenario, cfg, opt);
    progress.done();
    nlohmann::json j = metrics_json(r);
    j["scenario"] = args->scenario;
    j["mode"] = args->mode;
    j["init"] = args->init;
    write_json(j, args->json);
    if (!args->out.empty()) write_run_outputs(r, scenario, args->out);
    fmt::print("{} ({})\n", args->scenario, args->mode);
    print_eval_table(r, scenario.duration);
  });
}

}  // namespace mavtrack::cli
