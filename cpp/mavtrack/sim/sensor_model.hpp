// Livox sensor models: the published specifications and a physically motivated scan pattern
// (direction of each point as a function of its index/time) for each model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

enum class SensorModel { horizon, avia, mid40, mid70, mid360, tele15 };

/// All models, in a stable order (for listings and tests).
const std::vector<SensorModel>& all_sensor_models();
std::string_view to_string(SensorModel m);
/// Parses a model name ("horizon", "mid360", ...); nullopt when unknown.
std::optional<SensorModel> parse_sensor_model(std::string_view name);

/// Published specification of one sensor model (Livox data sheets).
struct SensorSpec {
  SensorModel model;
  int lasers = 1;                  ///< parallel laser lines, fired round-robin
  double point_rate = 0;           ///< points per second (all lasers together)
  double fov_h_deg = 0;            ///< horizontal field of view (full angle)
  double fov_v_deg = 0;            ///< vertical field of view (full angle)
  double fov_v_min_deg = 0;        ///< lowest elevation (models whose FoV is not centred)
  bool circular_fov = false;       ///< circular field of view (Mid-40/70): fov_h = diameter
  bool spinning = false;           ///< 360-degree azimuth (Mid-360)
  double range_at_10pct = 0;       ///< detection range for a 10 % Lambertian target, metres
  double min_range = 0.1;          ///< blind zone, metres
  double beam_div_h_deg = 0;       ///< beam divergence (full angle) along the sensor's y axis
  double beam_div_v_deg = 0;       ///< beam divergence (full angle) along the sensor's z axis
  double range_noise = 0.02;       ///< 1-sigma range error, metres
  double angular_noise_deg = 0.03; ///< 1-sigma angular error

  /// Nanoseconds between consecutive points.
  double point_interval_ns() const { return 1e9 / point_rate; }
  /// Solid angle of the field of view, steradians.
  double fov_solid_angle() const;
  /// True when the unit direction `d` (sensor frame) lies inside the field of view.
  bool in_fov(const Eigen::Vector3d& d) const;
};

const SensorSpec& sensor_spec(SensorModel m);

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
