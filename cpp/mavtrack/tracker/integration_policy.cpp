#include "mavtrack/tracker/integration_policy.hpp"

#include <algorithm>

namespace mavtrack {

IntegrationPolicy::IntegrationPolicy(const StreamsConfig& config, const Eigen::Vector3d& target_size,
                                     const DensityModel& density)
    : config_(&config), size_(target_size), density_(&density) {}

IntegrationDecision IntegrationPolicy::choose(StreamId id, const StreamLimits& lim, double max_s, double distance,
                                              double speed) const {
  IntegrationDecision d;
  d.stream = id;
  d.distance = distance;
  d.speed = speed;
  const double needed = lim.min_points * config_->density_safety;
  d.integration_s = density_->integration_for(needed, distance, speed, lim.min_integration_s, max_s);
  d.expected_points = density_->expected_points(distance, d.integration_s, speed);
  d.density_reached = d.expected_points >= needed * (1.0 - 1e-9);
  return d;
}

IntegrationDecision IntegrationPolicy::hf(double distance, double speed) const {
  const StreamLimits& lim = config_->hf;
  // Blur bound: beyond it the HF frame smears the MAV over more than a fraction of its size and
  // loses its advantage in accuracy over MF.
  const double size = std::min(size_.x(), size_.y());
  double max_s = lim.max_integration_s;
  bool blur = false;
  if (speed > 0) {
    const double blur_s = config_->blur_fraction * size / speed;
    if (blur_s < max_s) {
      max_s = std::max(blur_s, lim.min_integration_s);
      blur = true;
    }
  }
  IntegrationDecision d = choose(StreamId::hf, lim, max_s, distance, speed);
  d.blur_limited = blur && !d.density_reached;
  return d;
}

IntegrationDecision IntegrationPolicy::mf(double distance, double speed) const {
  return choose(StreamId::mf, config_->mf, config_->mf.max_integration_s, distance, speed);
}

IntegrationDecision IntegrationPolicy::fixed(StreamId id, double integration_s, int min_points, double distance,
                                             double speed) const {
  IntegrationDecision d;
  d.stream = id;
  d.integration_s = integration_s;
  d.distance = distance;
  d.speed = speed;
  d.expected_points = density_->expected_points(distance, d.integration_s, speed);
  d.density_reached = d.expected_points >= min_points * config_->density_safety;
  return d;
}

}  // namespace mavtrack
