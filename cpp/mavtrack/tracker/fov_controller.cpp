#include "mavtrack/tracker/fov_controller.hpp"

#include <algorithm>
#include <cmath>

namespace mavtrack {

FovController::FovController(FovControllerConfig config, const SensorSpec& spec, const SensorPose& mount)
    : config_(config), spec_(&spec), mount_(mount) {
  allowed_ = std::max(0.0, deg_to_rad(0.5 * spec.fov_h_deg - config.margin_deg));
}

double FovController::azimuth(const Eigen::Vector3d& world, double robot_yaw) const {
  const Eigen::Vector3d d = mount_.to_world(robot_yaw).inverse() * world;
  return std::atan2(d.y(), d.x());
}

double FovController::command(TimeNs t, const Eigen::Vector3d& target_world, const Eigen::Vector3d& target_vel_world,
                              double robot_yaw) {
  if (!config_.enabled || spec_->spinning) return 0.0;

  // Predicted azimuth: the robot should already be turning for where the MAV will be.
  const Eigen::Vector3d predicted = target_world + config_.lookahead_s * target_vel_world;
  const double az = azimuth(predicted, robot_yaw);

  // Feed-forward: the MAV's own azimuth rate about the vertical axis through the sensor, so a
  // steadily circling MAV needs no tracking error to be followed.
  const Eigen::Vector2d r = (predicted - mount_.position).head<2>();
  const double r2 = r.squaredNorm();
  const double ff = r2 > 1e-4 ? (r.x() * target_vel_world.y() - r.y() * target_vel_world.x()) / r2 : 0.0;

  // Proportional action only outside the dead band (continuous at its edge), and always enough
  // to pull a MAV beyond the allowed azimuth back at full rate.
  const double db = std::min(deg_to_rad(config_.deadband_deg), allowed_);
  const double excess = az - std::clamp(az, -db, db);
  double u = ff + config_.gain * excess;
  if (std::abs(az) > allowed_) u = std::copysign(config_.max_rate, az);
  u = std::clamp(u, -config_.max_rate, config_.max_rate);

  // Acceleration limit between calls (from rest on the first call).
  const double dt = last_t_ ? std::max(0.0, ns_to_s(t - *last_t_)) : 0.0;
  const double du = config_.max_accel * dt;
  u = std::clamp(u, last_u_ - du, last_u_ + du);
  last_t_ = t;
  last_u_ = u;
  return u;
}

}  // namespace mavtrack
