// Livox sensor models: the published data-sheet specification of each model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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
  int lasers = 1;            ///< parallel laser lines, fired round-robin
  double point_rate = 0;     ///< points per second (all lasers together)
  double fov_h_deg = 0;      ///< horizontal field of view (full angle)
  double fov_v_deg = 0;      ///< vertical field of view (full angle)
  double fov_v_min_deg = 0;  ///< lowest elevation (models whose FoV is not centred)
  /// Round field of view around the x axis (prism rosettes: Mid-40/70, Avia, Tele-15): the
  /// deflection off the x axis lies inside an ellipse of full axes fov_h (horizontal) x fov_v.
  bool circular_fov = false;
  bool spinning = false;            ///< 360-degree azimuth (Mid-360)
  double range_at_10pct = 0;        ///< detection range for a 10 % Lambertian target, metres
  double min_range = 0.1;           ///< blind zone, metres
  double beam_div_h_deg = 0;        ///< beam divergence (full angle) along the sensor's y axis
  double beam_div_v_deg = 0;        ///< beam divergence (full angle) along the sensor's z axis
  double range_noise = 0.02;        ///< 1-sigma range error, metres
  double angular_noise_deg = 0.03;  ///< 1-sigma angular error
  /// Rectangular FoVs: radius (deg, in azimuth/elevation) of the rounded corners. The Horizon's
  /// sweep is carried around by a slow circular wander, so its envelope has rounded corners.
  double corner_radius_deg = 0;

  /// Nanoseconds between consecutive points.
  double point_interval_ns() const { return 1e9 / point_rate; }
  /// Solid angle of the field of view, steradians.
  double fov_solid_angle() const;
  /// True when the unit direction `d` (sensor frame) lies inside the field of view.
  bool in_fov(const Eigen::Vector3d& d) const;
};

const SensorSpec& sensor_spec(SensorModel m);

}  // namespace mavtrack
