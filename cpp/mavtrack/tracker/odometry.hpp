// The robot's yaw over time (odometry), interpolated for each point's own time.
#pragma once

#include <utility>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

class Odometry {
 public:
  /// Samples older than `keep_s` before the newest are dropped (never needed again).
  explicit Odometry(double keep_s) : keep_ns_(s_to_ns(keep_s)) {}

  /// Robot yaw (rad) about the sensor's vertical axis at t; samples not after the last are
  /// ignored. The yaw is kept continuous, so interpolation never crosses the +-pi cut.
  void add(TimeNs t, double yaw);
  /// Linear interpolation, held constant before the first and after the last sample; 0 without
  /// any.
  double yaw(TimeNs t) const;

 private:
  TimeNs keep_ns_;
  std::vector<std::pair<TimeNs, double>> samples_;
};

}  // namespace mavtrack
