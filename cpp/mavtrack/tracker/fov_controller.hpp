// Keep-in-FoV control: a yaw-rate command for the ground robot that keeps the tracked MAV inside
// the horizontal field of view of a non-spinning Livox sensor.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

struct FovControllerConfig {
  double max_rate = 0.8;     ///< rad/s, bound of the command
  double max_accel = 1.5;    ///< rad/s^2, bound of the command's change
  double margin_deg = 10;    ///< the MAV is kept this far inside the FoV edge
  double gain = 2.0;         ///< 1/s, proportional gain on the azimuth outside the dead band
  double lookahead_s = 0.3;  ///< the MAV's azimuth is predicted this far ahead
  bool enabled = true;
  /// Half-width of the dead band around the FoV centre (degrees): no proportional action inside,
  /// so estimate noise near the centre does not make the robot jitter.
  double deadband_deg = 5;
  friend bool operator==(const FovControllerConfig&, const FovControllerConfig&) = default;
};

class FovController {
 public:
  FovController(FovControllerConfig config, const SensorSpec& spec, const SensorPose& mount);

  /// Yaw-rate command (rad/s, positive = counter-clockwise seen from above) at time t for the MAV
  /// at `target_world` moving at `target_vel_world`, the robot having turned by `robot_yaw`.
  /// Bounded by max_rate and changing by at most max_accel per second between calls; 0 for
  /// 360-degree sensors or when disabled.
  double command(TimeNs t, const Eigen::Vector3d& target_world, const Eigen::Vector3d& target_vel_world,
                 double robot_yaw);

  /// Azimuth (radians, sensor frame) of a world point for the robot yaw `robot_yaw`.
  double azimuth(const Eigen::Vector3d& world, double robot_yaw) const;
  /// Forgets the previous command (the next call starts from rest).
  void reset() {
    last_t_.reset();
    last_u_ = 0;
  }

 private:
  FovControllerConfig config_;
  const SensorSpec* spec_;
  SensorPose mount_;
  double allowed_ = 0;
  std::optional<TimeNs> last_t_;
  double last_u_ = 0;
};

}  // namespace mavtrack
