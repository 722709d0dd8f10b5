// Tracker configuration files (config/tracker.yaml holds every default, documented). Every key
// is optional and overrides the built-in default; unknown keys, wrong types and impossible values
// throw InputError naming the file, the line and the key path (e.g. "streams.hf.min_points").
#pragma once

#include <filesystem>
#include <string>

#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {

TrackerConfig load_tracker_config(const std::filesystem::path& path);

/// Parses configuration text on top of `base`; `source_name` names the input in error messages.
TrackerConfig parse_tracker_config(const std::string& yaml_text, const std::string& source_name,
                                   const TrackerConfig& base = {});

}  // namespace mavtrack
