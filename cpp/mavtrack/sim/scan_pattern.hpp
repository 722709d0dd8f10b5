// Scan patterns: the beam direction of every point of a Livox sensor as a function of its
// index (time), from a physically motivated model of the sensor's optics.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

/// Scan pattern of one sensor: the beam direction of every point. `seed` sets the prism phases
/// at power-on, so two seeds give different, statistically equal patterns.
class ScanPattern {
 public:
  ScanPattern(SensorModel model, std::uint64_t seed);

  const SensorSpec& spec() const { return *spec_; }
  /// Unit beam direction (sensor frame: x forward, y left, z up) of point `index`, fired at
  /// time index * point_interval.
  Eigen::Vector3d direction(std::int64_t index) const;
  /// Laser line of point `index`.
  int line(std::int64_t index) const { return static_cast<int>(index % spec_->lasers); }
  /// Time of point `index` since the start of scanning.
  TimeNs time(std::int64_t index) const;
  /// Index of the first point fired at or after `t`.
  std::int64_t first_index_at(TimeNs t) const;

 private:
  const SensorSpec* spec_;
  std::array<double, 4> phase_{};      // prism phases (radians), from the seed
  std::vector<Eigen::Vector2d> laser_offset_;  // per-laser (azimuth, elevation) offsets, radians
};

/// Fraction of the field of view covered by the points fired in [0, duration): the FoV is cut
/// into `cell_deg` x `cell_deg` cells in (azimuth, elevation) and a cell counts once a beam
/// centre falls into it.
double fov_coverage(const ScanPattern& pattern, double duration_s, double cell_deg = 0.28);

}  // namespace mavtrack
