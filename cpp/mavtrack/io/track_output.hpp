// Files the tracker's front ends write: trajectory.tum, estimates.csv, validations.csv and the
// JSON summaries. Writers flush after every record so an interrupted run keeps what it produced.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mavtrack/io/tum.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

struct EvalResult;  // eval/run.hpp

std::string_view to_string(TrackStatus s);
std::string_view to_string(StreamId s);

/// trajectory.tum (non-lost estimates; identity orientation) + estimates.csv (every estimate:
/// t, x, y, z, vx, vy, vz, sigma, stream, points, integration time, status, confidence,
/// failed_validations) +
/// validations.csv, all in `dir`.
class TrackWriter {
 public:
  explicit TrackWriter(const std::filesystem::path& dir);
  void write(const Estimate& e);
  void write(const ValidationResult& v);
  /// A comment line in trajectory.tum (TUM readers skip '#' lines): the poses before it back to
  /// `since` were of a track the LF validation rejected.
  void write(const Demotion& d);

 private:
  TumWriter tum_;
  std::ofstream csv_, validations_;
  std::filesystem::path csv_path_;
};

/// The non-lost `estimates` as a TUM file (identity orientation), e.g. the smoothed track.
void write_track_tum(const std::vector<Estimate>& estimates, const std::filesystem::path& path);

/// The ground the tracker used: {"source": "given" | "estimated" | "local", and for a plane
/// "height_m" (under the sensor), "slope_x", "slope_y", "tilt_deg", and for an estimated one
/// "inliers", "rms_m", "extent_m"}. "local": no plane (no ground in view), heights estimated
/// around the MAV.
nlohmann::json ground_json(const std::optional<GroundPlane>& plane);

/// [{"t", "since", "failed", "x", "y", "z"}, ...] (seconds, metres).
nlohmann::json demotions_json(const std::vector<Demotion>& demotions);

/// JSON object with the metrics of an evaluation (the keys of `mavtrack eval --json`).
nlohmann::json metrics_json(const EvalResult& r);

/// Writes `j` to `path` (pretty-printed); throws InputError on failure.
void write_json(const nlohmann::json& j, const std::filesystem::path& path);

}  // namespace mavtrack
