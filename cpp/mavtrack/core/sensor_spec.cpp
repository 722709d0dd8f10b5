#include "mavtrack/core/sensor_spec.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {

// Data-sheet values (Livox specifications).
const SensorSpec kSpecs[] = {
    // model, lasers, rate, fov_h, fov_v, fov_v_min, circular, spinning, range10, min_range, div_h, div_v
    {SensorModel::horizon, 6, 240000, 81.7, 25.1, -12.55, false, false, 90, 0.5, 0.03, 0.28},
    {SensorModel::avia, 6, 240000, 70.4, 77.2, -38.6, false, false, 190, 1.0, 0.03, 0.28},
    {SensorModel::mid40, 1, 100000, 38.4, 38.4, -19.2, true, false, 90, 1.0, 0.03, 0.28},
    {SensorModel::mid70, 1, 100000, 70.4, 70.4, -35.2, true, false, 90, 0.05, 0.03, 0.28},
    {SensorModel::mid360, 4, 200000, 360, 59, -7, false, true, 40, 0.1, 0.03, 0.28},
    {SensorModel::tele15, 6, 240000, 14.5, 16.2, -8.1, false, false, 320, 2.0, 0.02, 0.12},
};

}  // namespace

const std::vector<SensorModel>& all_sensor_models() {
  static const std::vector<SensorModel> all{SensorModel::horizon, SensorModel::avia,   SensorModel::mid40,
                                            SensorModel::mid70,   SensorModel::mid360, SensorModel::tele15};
  return all;
}

std::string_view to_string(SensorModel m) {
  switch (m) {
    case SensorModel::horizon: return "horizon";
    case SensorModel::avia: return "avia";
    case SensorModel::mid40: return "mid40";
    case SensorModel::mid70: return "mid70";
    case SensorModel::mid360: return "mid360";
    case SensorModel::tele15: return "tele15";
  }
  return "unknown";
}

std::optional<SensorModel> parse_sensor_model(std::string_view name) {
  for (SensorModel m : all_sensor_models())
    if (to_string(m) == name) return m;
  return std::nullopt;
}

const SensorSpec& sensor_spec(SensorModel m) {
  for (const SensorSpec& s : kSpecs)
    if (s.model == m) return s;
  return kSpecs[0];
}

double SensorSpec::fov_solid_angle() const {
  if (spinning) {
    return 2.0 * std::numbers::pi *
           (std::sin(deg_to_rad(fov_v_min_deg + fov_v_deg)) - std::sin(deg_to_rad(fov_v_min_deg)));
  }
  if (circular_fov) return 2.0 * std::numbers::pi * (1.0 - std::cos(deg_to_rad(0.5 * fov_h_deg)));
  // Rectangular in (azimuth, elevation).
  return deg_to_rad(fov_h_deg) *
         (std::sin(deg_to_rad(fov_v_min_deg + fov_v_deg)) - std::sin(deg_to_rad(fov_v_min_deg)));
}

bool SensorSpec::in_fov(const Eigen::Vector3d& d) const {
  const double az = rad_to_deg(std::atan2(d.y(), d.x()));
  const double el = rad_to_deg(std::atan2(d.z(), d.head<2>().norm()));
  if (spinning) return el >= fov_v_min_deg && el <= fov_v_min_deg + fov_v_deg;
  if (circular_fov) return d.x() > 0 && rad_to_deg(std::acos(std::clamp(d.x() / d.norm(), -1.0, 1.0))) <= 0.5 * fov_h_deg;
  return std::abs(az) <= 0.5 * fov_h_deg && el >= fov_v_min_deg && el <= fov_v_min_deg + fov_v_deg;
}

}  // namespace mavtrack
