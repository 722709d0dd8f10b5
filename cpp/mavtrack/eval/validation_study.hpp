// How well the low-frequency trajectory validator (the paper's Algorithm 2) tells the real MAV
// from objects a track may lock onto by mistake: validation windows simulated for a Tello and for
// distractors (wall corner, column, walking person, larger drone) across distances, speeds and
// seeds, each validated against the states of a track that follows it.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"

namespace mavtrack {

/// What the validated track follows. Only `tello` is the real MAV.
enum class ValidationClass { tello, corner, column, person, large_drone };

const std::vector<ValidationClass>& all_validation_classes();
std::string_view to_string(ValidationClass c);
/// Static classes (corner, column) have no speed: the track stands still on them.
bool is_static(ValidationClass c);

struct ValidationCase {
  ValidationClass cls = ValidationClass::tello;
  SensorModel sensor = SensorModel::horizon;
  double distance = 5;  ///< m, sensor to the middle of the window's path
  double speed = 0;     ///< m/s (0 for static classes)
  std::uint64_t seed = 1;
};

struct ValidationStudyOptions {
  std::vector<SensorModel> sensors{SensorModel::horizon};
  std::vector<double> distances{2, 4, 6, 8, 10, 12, 14, 16, 18, 20};
  std::vector<double> speeds{0.5, 1.5, 3.0};  ///< moving classes; static ones get as many seeds instead
  int seeds = 2;
  double window_s = 2.0;      ///< the tracker's LF window (TrackerConfig::lf_window_s)
  double state_rate_hz = 20;  ///< states per second of the validated track
  /// The density model the validator uses (the tracker's target assumptions).
  double target_reflectivity = 0.3, target_fill = 0.62;
  Eigen::Vector3d target_size{0.098, 0.0925, 0.041};
};

/// Every (sensor, class, distance, speed, seed) of the study, in a stable order.
std::vector<ValidationCase> validation_cases(const ValidationStudyOptions& options);

/// One simulated validation window: the track's states, the observed world points near them
/// (beams far from the track are not simulated; the validator only looks inside its corridor)
/// and the sensor position.
struct ValidationWindow {
  std::vector<StateSample> states;
  std::vector<WorldPoint> points;
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  bool in_view = false;  ///< false: no placement kept the whole path in the field of view (not run)
};

/// Simulates the window of one case. Deterministic for a given case (placement, heading, height and
/// reflectivity are drawn from the case's seed).
ValidationWindow simulate_validation_window(const ValidationCase& c, const ValidationStudyOptions& options);

struct ValidationSample {
  ValidationCase c;
  bool in_view = false;
  ValidationResult result;
};

/// Simulates and validates one case with the given validator configuration.
ValidationSample run_validation_case(const ValidationCase& c, const ValidationStudyOptions& options,
                                     const ValidatorConfig& config);

/// One ROC operating point: a window passes when IoU > threshold (and, with the dimension check,
/// its dimensions are consistent). True positive = a Tello window passes; false positive = a
/// distractor window passes. Windows not in view are ignored.
struct RocPoint {
  double threshold = 0, tpr = 0, fpr = 0;
};
RocPoint roc_point(const std::vector<ValidationSample>& samples, double threshold, bool dimension_check);
/// The curve over `thresholds`, plus its area (trapezoids, closed at (0,0) and (1,1)).
std::vector<RocPoint> roc_curve(const std::vector<ValidationSample>& samples, const std::vector<double>& thresholds,
                                bool dimension_check);
double roc_auc(std::vector<RocPoint> curve);

}  // namespace mavtrack
