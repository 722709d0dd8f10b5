// The sensor's measurement noise as the tracker models it: range and angular sigma, beam
// footprint and blind zone, from the data sheet (core/sensor_spec.hpp) or a configured range
// noise.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

struct SensorNoise {
  SensorNoise(const SensorSpec& spec, std::optional<double> range_noise)
      : range_sigma(range_noise.value_or(spec.range_noise)),
        angular_sigma(deg_to_rad(spec.angular_noise_deg)),
        footprint_rad(deg_to_rad(std::max(spec.beam_div_h_deg, spec.beam_div_v_deg))),
        min_range(spec.min_range) {}

  double range_sigma;    ///< 1 sigma along the ray (m)
  double angular_sigma;  ///< 1 sigma across the ray (rad)
  double footprint_rad;  ///< the beam's divergence, its larger axis (rad)
  double min_range;      ///< blind zone (m): nothing nearer is a measurement

  /// 1-sigma 3D noise of one return at `distance` (m).
  double point_sigma(double distance) const {
    const double sa = distance * angular_sigma;
    return std::sqrt(range_sigma * range_sigma + sa * sa);
  }
  /// 1-sigma height noise of a ground return at `range` from a sensor `drop` metres above the
  /// ground: range noise projects onto z with the sine of the ray's elevation, angular noise with
  /// its cosine (grazing rays see the ground with little z noise).
  double ground_z_sigma(double range, double drop) const {
    range = std::max(range, 1e-3);
    const double sin_e = std::clamp(drop / range, 0.0, 1.0), cos_e = std::sqrt(1.0 - sin_e * sin_e);
    return std::hypot(range_sigma * sin_e, range * angular_sigma * cos_e);
  }
};

}  // namespace mavtrack
