#include "mavtrack/sim/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/random.hpp"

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

ScanPattern::ScanPattern(SensorModel model, std::uint64_t seed) : spec_(&sensor_spec(model)) {
  for (std::size_t k = 0; k < phase_.size(); ++k)
    phase_[k] = 2.0 * std::numbers::pi * uniform01(seed, 0x5ca9ULL, k);
  laser_offset_.assign(spec_->lasers, Eigen::Vector2d::Zero());
}

TimeNs ScanPattern::time(std::int64_t index) const {
  return static_cast<TimeNs>(std::llround(static_cast<double>(index) * spec_->point_interval_ns()));
}

std::int64_t ScanPattern::first_index_at(TimeNs t) const {
  auto i = static_cast<std::int64_t>(std::floor(static_cast<double>(t) / spec_->point_interval_ns()));
  while (time(i) < t) ++i;
  while (i > 0 && time(i - 1) >= t) --i;
  return std::max<std::int64_t>(i, 0);
}

Eigen::Vector3d ScanPattern::direction(std::int64_t index) const {
  // Placeholder two-prism pattern; see docs/SIMULATOR.md.
  const double t = static_cast<double>(index) / spec_->point_rate;
  const double a = 2 * std::numbers::pi * 114.0 * t + phase_[0];
  const double b = 2 * std::numbers::pi * 10.3 * t + phase_[1];
  const double az = deg_to_rad(0.5 * spec_->fov_h_deg) * (0.75 * std::cos(a) + 0.25 * std::cos(b));
  const double el = deg_to_rad(spec_->fov_v_min_deg + 0.5 * spec_->fov_v_deg) +
                    deg_to_rad(0.5 * spec_->fov_v_deg) * (0.05 * std::sin(a) + 0.8 * std::sin(b));
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

double fov_coverage(const ScanPattern& pattern, double duration_s, double cell_deg) {
  const SensorSpec& s = pattern.spec();
  std::unordered_set<std::int64_t> cells;
  const auto n = static_cast<std::int64_t>(duration_s * s.point_rate);
  for (std::int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = pattern.direction(i);
    const double az = rad_to_deg(std::atan2(d.y(), d.x()));
    const double el = rad_to_deg(std::asin(std::clamp(d.z(), -1.0, 1.0)));
    const auto ia = static_cast<std::int64_t>(std::floor(az / cell_deg));
    const auto ie = static_cast<std::int64_t>(std::floor(el / cell_deg));
    cells.insert(ia * 100000 + ie);
  }
  const double total = rad_to_deg(rad_to_deg(s.fov_solid_angle())) / (cell_deg * cell_deg);
  return std::min(1.0, static_cast<double>(cells.size()) / total);
}

}  // namespace mavtrack
