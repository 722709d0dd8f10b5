// Expected number of lidar returns on the target, N(distance, integration time, speed): the
// model every stream's integration policy and the trajectory validator rely on.
#pragma once

#include <Eigen/Core>

#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

/// Analytic model: point rate / FoV solid angle x target cross-section / d^2, times the sensor's
/// FoV coverage for that integration time; calibrated online from observed counts.
class DensityModel {
 public:
  /// `reflectivity` (Lambertian, 0..1) only matters near the detection limit; `fill` is the solid
  /// fraction of the bounding box's side view (1 for a box).
  DensityModel(const SensorSpec& sensor, const Eigen::Vector3d& target_size, double reflectivity = 0.3,
               double fill = 1.0);

  /// Expected returns on the target at `distance` (m) over `integration_s` seconds while it moves
  /// at `speed` (m/s).
  double expected_points(double distance, double integration_s, double speed) const;
  /// Shortest integration time in [min_s, max_s] whose expected count reaches `min_points`
  /// (max_s when none does).
  double integration_for(double min_points, double distance, double speed, double min_s, double max_s) const;
  /// Feeds one observed count back (online calibration of the model's gain).
  void observe(double distance, double integration_s, double speed, double observed_points);
  /// Current calibration gain (1 = analytic model).
  double gain() const { return gain_; }
  /// Cross-section (m^2) the beams see at `distance`: the yaw-averaged side view of the box grown
  /// by the beam footprint (a beam grazing the MAV still returns from it).
  double effective_area(double distance) const;
  /// Probability that a beam hitting the MAV at `distance` returns (data-sheet range model).
  double detection_probability(double distance) const;

  const SensorSpec& sensor() const { return *sensor_; }
  const Eigen::Vector3d& target_size() const { return size_; }

 private:
  const SensorSpec* sensor_;
  Eigen::Vector3d size_;
  double reflectivity_;
  double fill_;
  double fov_solid_angle_;  // cached: the model is evaluated per frame and per validated sample
  double gain_ = 1.0;
  double gain_weight_ = 0.0;
};

}  // namespace mavtrack
