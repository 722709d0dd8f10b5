// Low-frequency trajectory validation (the paper's Algorithm 2): a velocity-constrained cubic
// Hermite spline through the estimated states, the point cloud the known MAV would leave along it
// (density model + shape), and the voxel IoU with the observed low-frequency cloud near the path,
// plus a dimension check.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

struct ValidatorConfig {
  /// m; about the Tello's size, so the few returns per voxel a far MAV leaves still meet the
  /// expected cloud (at 5 cm most of them fall in voxels expected to hold < 0.5 returns).
  double voxel_size = 0.1;
  double corridor_margin = 0.25;  ///< observed points within target half-size + margin of the path count
  /// Verdict threshold: the middle of the gap between the IoU of mistaken tracks and of real
  /// Tello flights in the ROC (tests/tracker/validator_test.cpp; docs/TRACKER.md,
  /// "Choice of the defaults (measured)").
  double iou_threshold = 0.25;
  double dimension_tolerance = 2.0;  ///< observed cross-track extent may exceed the target's by this factor
  int min_states = 5;
  /// Expected voxels with fewer expected returns than this are "don't care": neither counted as
  /// missed when empty nor as clutter when hit, so sparse far segments do not sink the IoU.
  double min_expected = 0.5;
  int min_dimension_points = 10;  ///< fewer observed points cannot confirm the dimensions
  /// A track rejected as oversized by this many validations in a row (lf_period_s apart; windows
  /// that fail for too few points neither count nor break the run, a valid one breaks it) is
  /// demoted: lost, and searched for anew as at an automatic start (Tracker::demote). 0: never.
  /// True tracks had at most one such verdict in a row over the shipped scenarios, a false one
  /// ten (docs/TRACKER.md, track states).
  int demote_after = 3;
  friend bool operator==(const ValidatorConfig&, const ValidatorConfig&) = default;
};

struct ValidationResult {
  TimeNs t_begin = 0, t_end = 0;
  double iou = 0;
  bool dimensions_ok = false;
  /// The observed cloud is wider than the MAV can be on an axis with enough points to tell: the
  /// track follows something larger (a wall, a column, a person, the ground). A window that fails
  /// for too few points proves nothing of the kind.
  bool oversized = false;
  bool valid = false;
  int observed_voxels = 0, expected_voxels = 0;
  /// 5-95 % spread of the observed cloud around the path: x = horizontal cross-track, y = vertical,
  /// z = unused (0). Metres.
  Eigen::Vector3d observed_extent = Eigen::Vector3d::Zero();
  /// Largest spreads the dimension check accepts (target size x tolerance + sensor blur), same axes.
  Eigen::Vector3d allowed_extent = Eigen::Vector3d::Zero();
  int observed_points = 0;     ///< window points inside the corridor
  double expected_points = 0;  ///< returns the density model predicts along the path
};

class TrajectoryValidator {
 public:
  TrajectoryValidator(ValidatorConfig config, const DensityModel& density);

  /// Validates the states of one low-frequency window against the points observed in it.
  /// `sensor_origin` is the sensor position (world) used for distances in the density model.
  ValidationResult validate(std::span<const StateSample> states, std::span<const WorldPoint> points,
                            const Eigen::Vector3d& sensor_origin) const;

 private:
  ValidatorConfig config_;
  const DensityModel* density_;
};

}  // namespace mavtrack
