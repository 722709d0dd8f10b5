#include "mavtrack/core/sensor_spec.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {

// Data-sheet values (Livox specifications). Beam divergence is quoted as vertical x horizontal
// (Horizon, Avia, Mid-40/70: 0.28 x 0.03 deg; Tele-15: 0.12 x 0.02 deg); range noise is the
// 1-sigma random range error (2 cm at 20 m). Avia and Tele-15 scan a round "non-repetitive
// circular" FoV whose quoted width x height is the ellipse around it.
const SensorSpec kSpecs[] = {
    // model, lasers, rate, fov_h, fov_v, fov_v_min, circular, spinning, range10, min_range, div_h, div_v,
    // range noise, angular noise, corner radius
    {SensorModel::horizon, 6, 240000, 81.7, 25.1, -12.55, false, false, 90, 0.5, 0.03, 0.28, 0.02, 0.03, 12.0},
    {SensorModel::avia, 6, 240000, 70.4, 77.2, -38.6, true, false, 190, 1.0, 0.03, 0.28, 0.02, 0.03},
    {SensorModel::mid40, 1, 100000, 38.4, 38.4, -19.2, true, false, 90, 1.0, 0.03, 0.28, 0.02, 0.05},
    {SensorModel::mid70, 1, 100000, 70.4, 70.4, -35.2, true, false, 90, 0.05, 0.03, 0.28, 0.02, 0.05},
    {SensorModel::mid360, 4, 200000, 360, 59, -7, false, true, 40, 0.1, 0.03, 0.28, 0.02, 0.08},
    {SensorModel::tele15, 6, 240000, 14.5, 16.2, -8.1, true, false, 320, 2.0, 0.02, 0.12, 0.02, 0.02},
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

namespace {

// Half-angle (radians) of an elliptical FoV of full axes h x v (degrees) in the direction psi
// around the x axis (psi = 0: +y, psi = pi/2: +z).
double ellipse_half_angle(double h_deg, double v_deg, double psi) {
  const double a = deg_to_rad(0.5 * h_deg), b = deg_to_rad(0.5 * v_deg);
  return a * b / std::hypot(b * std::cos(psi), a * std::sin(psi));
}

}  // namespace

double SensorSpec::fov_solid_angle() const {
  if (spinning) {
    return 2.0 * std::numbers::pi *
           (std::sin(deg_to_rad(fov_v_min_deg + fov_v_deg)) - std::sin(deg_to_rad(fov_v_min_deg)));
  }
  if (circular_fov) {
    // Solid angle of the cone theta <= theta_max(psi): integral of (1 - cos theta_max) dpsi.
    constexpr int kSteps = 720;
    double sum = 0;
    for (int k = 0; k < kSteps; ++k) {
      const double psi = 2.0 * std::numbers::pi * (k + 0.5) / kSteps;
      sum += 1.0 - std::cos(ellipse_half_angle(fov_h_deg, fov_v_deg, psi));
    }
    return sum * 2.0 * std::numbers::pi / kSteps;
  }
  // Rectangular in (azimuth, elevation), minus the rounded corners: integral of the azimuth
  // width of each elevation row times cos(elevation).
  constexpr int kSteps = 2000;
  const double rc = std::min({corner_radius_deg, 0.5 * fov_h_deg, 0.5 * fov_v_deg});
  const double el_mid = fov_v_min_deg + 0.5 * fov_v_deg;
  double sum = 0;
  for (int k = 0; k < kSteps; ++k) {
    const double el = fov_v_min_deg + fov_v_deg * (k + 0.5) / kSteps;
    const double over = std::max(0.0, std::abs(el - el_mid) - (0.5 * fov_v_deg - rc));
    const double width = fov_h_deg - 2.0 * (rc - std::sqrt(std::max(0.0, rc * rc - over * over)));
    sum += deg_to_rad(width) * std::cos(deg_to_rad(el));
  }
  return sum * deg_to_rad(fov_v_deg) / kSteps;
}

bool SensorSpec::in_fov(const Eigen::Vector3d& d) const {
  const double az = rad_to_deg(std::atan2(d.y(), d.x()));
  const double el = rad_to_deg(std::atan2(d.z(), d.head<2>().norm()));
  if (spinning) return el >= fov_v_min_deg && el <= fov_v_min_deg + fov_v_deg;
  if (circular_fov) {
    const double theta = std::atan2(d.tail<2>().norm(), d.x());
    return theta <= ellipse_half_angle(fov_h_deg, fov_v_deg, std::atan2(d.z(), d.y()));
  }
  if (std::abs(az) > 0.5 * fov_h_deg || el < fov_v_min_deg || el > fov_v_min_deg + fov_v_deg) return false;
  const double rc = std::min({corner_radius_deg, 0.5 * fov_h_deg, 0.5 * fov_v_deg});
  const double da = std::abs(az) - (0.5 * fov_h_deg - rc);
  const double de = std::abs(el - (fov_v_min_deg + 0.5 * fov_v_deg)) - (0.5 * fov_v_deg - rc);
  return da <= 0 || de <= 0 || da * da + de * de <= rc * rc;
}

}  // namespace mavtrack
