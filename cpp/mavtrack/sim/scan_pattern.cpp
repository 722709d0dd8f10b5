#include "mavtrack/sim/scan_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_set>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/random.hpp"

namespace mavtrack {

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
