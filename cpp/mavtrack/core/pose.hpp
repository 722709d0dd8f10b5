// Rigid poses. World frame: z up. Sensor frame: x forward, y left, z up (Livox convention).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace mavtrack {

constexpr double deg_to_rad(double d) { return d * std::numbers::pi / 180.0; }
constexpr double rad_to_deg(double r) { return r * 180.0 / std::numbers::pi; }

/// Rotation from roll, pitch, yaw in radians (applied as R = Rz(yaw) Ry(-pitch) Rx(roll), so
/// that a positive pitch tilts the sensor's x axis upwards).
inline Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// Sensor mounting on the ground robot plus the robot's own yaw about the world z axis.
struct SensorPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world frame, metres
  double roll = 0, pitch = 0, yaw = 0;                 ///< radians, pitch > 0 looks up

  /// Sensor-to-world transform when the robot has turned by `robot_yaw` about the sensor's
  /// vertical axis through its position.
  Eigen::Isometry3d to_world(double robot_yaw = 0.0) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotation_from_rpy(roll, pitch, yaw + robot_yaw);
    T.translation() = position;
    return T;
  }
  friend bool operator==(const SensorPose&, const SensorPose&) = default;
};

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace mavtrack
