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

namespace mavtrack {

/// One estimated state of the track (world frame).
struct StateSample {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// A world-frame point of the low-frequency window.
struct WorldPoint {
  Eigen::Vector3f p;
  TimeNs t;
};

struct ValidatorConfig {
  double voxel_size = 0.05;        ///< m
  double corridor_margin = 0.25;   ///< observed points within target half-size + margin of the path count
  double iou_threshold = 0.3;      ///< verdict threshold (chosen from the ROC, docs/TRACKER.md)
  double dimension_tolerance = 2.0;  ///< observed cross-track extent may exceed the target's by this factor
  int min_states = 5;
};

struct ValidationResult {
  TimeNs t_begin = 0, t_end = 0;
  double iou = 0;
  bool dimensions_ok = false;
  bool valid = false;
  int observed_voxels = 0, expected_voxels = 0;
  Eigen::Vector3d observed_extent = Eigen::Vector3d::Zero();  ///< cross-track extent of the cloud (m)
};

class TrajectoryValidator {
 public:
  TrajectoryValidator(ValidatorConfig config, const DensityModel& density);

  /// Validates the states of one low-frequency window against the points observed in it.
  /// `sensor_origin` is the sensor position (world) used for distances in the density model.
  ValidationResult validate(std::span<const StateSample> states, std::span<const WorldPoint> points,
                            const Eigen::Vector3d& sensor_origin) const;

  const ValidatorConfig& config() const { return config_; }

 private:
  ValidatorConfig config_;
  const DensityModel* density_;
};

}  // namespace mavtrack
