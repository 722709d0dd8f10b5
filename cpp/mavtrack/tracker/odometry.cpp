#include "mavtrack/tracker/odometry.hpp"

#include <algorithm>

#include "mavtrack/core/pose.hpp"

namespace mavtrack {

void Odometry::add(TimeNs t, double yaw) {
  if (!samples_.empty() && t <= samples_.back().first) return;
  if (!samples_.empty()) yaw = samples_.back().second + wrap_angle(yaw - samples_.back().second);
  samples_.emplace_back(t, yaw);
  const TimeNs keep = t - keep_ns_;
  std::size_t drop = 0;
  while (drop + 2 < samples_.size() && samples_[drop + 1].first < keep) ++drop;
  if (drop > 256) samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(drop));
}

double Odometry::yaw(TimeNs t) const {
  if (samples_.empty()) return 0.0;
  if (t <= samples_.front().first) return samples_.front().second;
  if (t >= samples_.back().first) return samples_.back().second;
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](TimeNs x, const std::pair<TimeNs, double>& o) { return x < o.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = static_cast<double>(t - a.first) / static_cast<double>(b.first - a.first);
  return a.second + f * (b.second - a.second);
}

}  // namespace mavtrack
