// Cubic Hermite segment between (p0, v0) at s = 0 and (p1, v1) at s = 1 over a duration h:
// the one interpolation both the ground-truth trajectories and the validator's spline use.
#pragma once

#include <Eigen/Core>

namespace mavtrack {

/// Position at normalised time s in [0, 1].
inline Eigen::Vector3d hermite_position(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                                        const Eigen::Vector3d& v1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1;
}

/// Velocity (d/dt) at normalised time s in [0, 1].
inline Eigen::Vector3d hermite_velocity(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                                        const Eigen::Vector3d& v1, double h, double s) {
  const double s2 = s * s;
  return (6 * s2 - 6 * s) * (p0 - p1) / h + (3 * s2 - 4 * s + 1) * v0 + (3 * s2 - 2 * s) * v1;
}

}  // namespace mavtrack
