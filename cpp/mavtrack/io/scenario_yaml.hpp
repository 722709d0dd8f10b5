// The YAML scenario format (docs/FORMATS.md): sensor, scene, target, flight and distractors.
// Validation is strict so that a typo never silently falls back to a default: unknown keys,
// wrong types, impossible values and missing files throw InputError naming the file, the line,
// the key path (e.g. "trajectory.radius") and the problem.
#pragma once

#include <filesystem>
#include <string>

#include "mavtrack/sim/scenario.hpp"

namespace mavtrack {

/// Reads a scenario file; relative file names inside it are resolved against its directory.
Scenario load_scenario(const std::filesystem::path& path);

/// Parses scenario text. `base_dir` resolves relative file names, `source_name` names the input
/// in error messages.
Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& base_dir,
                        const std::string& source_name);

}  // namespace mavtrack
