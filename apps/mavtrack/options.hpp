// Options shared by the sub-commands.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "mavtrack/eval/run.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack::cli {

/// Tracker configuration from an optional YAML file and a --mode string ("adaptive" or
/// "fixed:HZ"); throws InputError naming the option on a bad value.
TrackerConfig make_config(const std::string& config_file, const std::string& mode);
/// `base` with the mode given as "adaptive" or "fixed:HZ".
TrackerConfig make_config_mode(TrackerConfig base, const std::string& mode);
/// Parses "X,Y,Z" (metres).
Eigen::Vector3d parse_vector3(const std::string& text, const std::string& option);

/// `--pattern FILE`: drives the scenario's sensor from that Livox scan table (docs/FORMATS.md);
/// InputError naming the option or the file's line on bad input.
void use_scan_table(Scenario& scenario, const std::string& path);
/// Creates `dir` (and parents) and removes the files named `outputs` from it (a previous run's),
/// so that the command writes a fresh set; other files stay. Throws InputError when that fails.
void make_output_dir(const std::filesystem::path& dir, const std::vector<std::string>& outputs = {});

/// Writes trajectory.tum, estimates.csv, validations.csv, ground_truth.tum and trajectory.svg
/// (top view and error over time) of an evaluation into `dir`.
void write_run_outputs(const EvalResult& r, const Scenario& scenario, const std::filesystem::path& dir);

/// Prints the short result table of an evaluation.
void print_eval_table(const EvalResult& r, double duration_s);

}  // namespace mavtrack::cli
