#include "mavtrack/tracker/density_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {
// Online calibration: each observation moves log(gain) by this fraction of its (clamped)
// log-ratio, so ~50 frames are needed to move the gain by e^(0.5); one outlier frame cannot.
constexpr double kGainRate = 0.02;
constexpr double kMaxLogStep = 0.5;
constexpr double kMinGain = 0.25, kMaxGain = 4.0;
// Observations whose prediction is this small carry too little information (Poisson).
constexpr double kMinExpected = 2.0;
}  // namespace

DensityModel::DensityModel(const SensorSpec& sensor, const Eigen::Vector3d& target_size, double reflectivity,
                           double fill)
    : sensor_(&sensor),
      size_(target_size),
      reflectivity_(reflectivity),
      fill_(fill),
      fov_solid_angle_(sensor.fov_solid_angle()) {}

double DensityModel::effective_area(double distance) const {
  // Seen from the side at an unknown yaw the box is (2/pi)(sx + sy) wide on average and sz tall.
  const double width = 2.0 / std::numbers::pi * (size_.x() + size_.y());
  const double height = size_.z();
  const double d = std::max(distance, 0.0);
  // The footprint grows the outline; the holes of a non-solid side view (fill < 1) stay holes as
  // long as they are larger than the footprint, which holds at the ranges that matter.
  const double grown =
      (width + d * deg_to_rad(sensor_->beam_div_h_deg)) * (height + d * deg_to_rad(sensor_->beam_div_v_deg));
  return grown - (1.0 - fill_) * width * height;
}

double DensityModel::detection_probability(double distance) const {
  // The data sheet's range for a 10 % target fixes the energy threshold; the returned energy
  // falls with reflectivity / r^2. A logistic in log-energy models the soft detection limit.
  const double d = std::max(distance, sensor_->min_range);
  const double threshold = 0.1 / (sensor_->range_at_10pct * sensor_->range_at_10pct);
  const double energy = reflectivity_ / (d * d);
  return 1.0 / (1.0 + std::exp(-std::log(energy / threshold) / 0.1));
}

double DensityModel::expected_points(double distance, double integration_s, double /*speed*/) const {
  // The count does not depend on speed: a moving target smears its points but crosses the same
  // number of beams per unit time (the scan pattern is dense compared with the target's motion).
  if (distance < sensor_->min_range || integration_s <= 0) return 0.0;
  const double solid_angle = effective_area(distance) / (distance * distance);
  return gain_ * sensor_->point_rate * integration_s * solid_angle / fov_solid_angle_ * detection_probability(distance);
}

double DensityModel::integration_for(double min_points, double distance, double speed, double min_s,
                                     double max_s) const {
  // The count is linear in the integration time.
  const double per_second = expected_points(distance, 1.0, speed);
  if (per_second <= 0) return max_s;
  const double needed = min_points / per_second;
  if (needed > max_s) return max_s;
  return std::max(needed, min_s);
}

void DensityModel::observe(double distance, double integration_s, double speed, double observed_points) {
  const double expected = expected_points(distance, integration_s, speed);
  if (expected < kMinExpected || !std::isfinite(observed_points)) return;
  // Robust: the log-ratio is clamped (a frame with clutter or a partial occlusion moves the gain
  // by a bounded step), the rate is slow and the gain is bounded.
  const double step = std::clamp(std::log(std::max(observed_points, 0.5) / expected), -kMaxLogStep, kMaxLogStep);
  gain_ = std::clamp(gain_ * std::exp(kGainRate * step), kMinGain, kMaxGain);
  gain_weight_ += 1.0;
}

}  // namespace mavtrack
