// Files the tracker's front ends write: trajectory.tum, estimates.csv, validations.csv and the
// JSON summaries. Writers flush after every record so an interrupted run keeps what it produced.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mavtrack/io/tum.hpp"
#include "mavtrack/tracker/guarded_tracker.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

struct EvalResult;  // eval/run.hpp

std::string_view to_string(TrackStatus s);
std::string_view to_string(StreamId s);

/// trajectory.tum (non-lost estimates, one per time; identity orientation) + estimates.csv (every estimate:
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
  /// Writes the last pose of trajectory.tum (held back until its time is known to be its own).
  void close() { tum_.close(); }

  /// The files a TrackWriter writes into a directory.
  static std::vector<std::string> file_names() { return {"trajectory.tum", "estimates.csv", "validations.csv"}; }

 private:
  TumWriter tum_;
  std::ofstream csv_, validations_;
  std::filesystem::path csv_path_, validations_path_;
  std::streamoff csv_good_ = 0, validations_good_ = 0;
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

/// The input checks of a run (summary.json): "points_read", "points_processed",
/// "points_rejected" {"non_finite", "ahead", "late"}, "points_reordered", "clock_resets" and
/// "clock_reset_list" [{"last_t", "first_t"}] (seconds).
nlohmann::json input_json(const InputReport& input);
/// "N of M points rejected (ahead 1, ...)" with the nonzero reasons, and the clock resets; empty
/// when nothing was rejected and the clock never reset.
std::string input_summary(const InputReport& input);

/// JSON object with the metrics of an evaluation (the keys of `mavtrack eval --json`).
nlohmann::json metrics_json(const EvalResult& r);

/// Writes `j` to `path` (pretty-printed); throws InputError on failure.
void write_json(const nlohmann::json& j, const std::filesystem::path& path);

}  // namespace mavtrack
