#include "mavtrack/tracker/extraction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mavtrack {
namespace {
constexpr int kMeanShiftIterations = 4;
constexpr int kYawSamples = 16;
constexpr std::size_t kMinGroundSamples = 12;
}  // namespace

double visible_surface_offset(const Eigen::Vector3d& size, const Eigen::Vector3d& los) {
  // Each visible face i contributes its projected area A_i |u_i| and sits (s_i / 2)|u_i| nearer
  // than the centre along the line of sight u; the visible points' centroid is the area-weighted
  // mean. The yaw is unknown (a quadcopter's heading is free), so average over it.
  const double h = std::hypot(los.x(), los.y()), uz = std::abs(los.z());
  double sum = 0;
  for (int k = 0; k < kYawSamples; ++k) {
    const double a = (k + 0.5) * 0.5 * std::numbers::pi / kYawSamples;  // a quarter turn is enough by symmetry
    const Eigen::Vector3d u(h * std::cos(a), h * std::sin(a), uz);
    const Eigen::Vector3d area(size.y() * size.z() * u.x(), size.x() * size.z() * u.y(), size.x() * size.y() * u.z());
    const double total = area.sum();
    if (total <= 0) continue;
    sum += (area.array() * 0.5 * size.array() * u.array()).sum() / total;
  }
  return sum / kYawSamples;
}

Extractor::Extractor(const TrackerConfig& config)
    : config_(&config), cluster_radius_(0.5 * config.target_size.norm()) {}

const Extraction& Extractor::extract(std::span<const WorldPoint> points, const ExtractionInput& in) {
  Extraction& r = result_;
  r = Extraction{};
  gated_.clear();
  const double r2 = in.gate_radius * in.gate_radius;
  // Gate: the gate follows the predicted path within the frame, so a fast MAV stays inside a gate
  // sized for the position uncertainty, not for the whole frame's motion.
  for (const WorldPoint& wp : points) {
    const double dt = ns_to_s(wp.t - in.t_ref);
    const Eigen::Vector3d q = wp.p.cast<double>() - in.p_pred - in.v * dt;
    if (q.squaredNorm() > r2) continue;
    gated_.push_back({q, wp.t});
  }
  r.gated = static_cast<int>(gated_.size());
  if (gated_.empty()) return r;

  // Without motion compensation the points keep their raw offsets from the prediction at t_ref.
  if (!config_->motion_compensation)
    for (Gated& g : gated_) g.p += in.v * ns_to_s(g.t - in.t_ref);

  // Seed: the gated point nearest the prediction (the paper's nearest neighbour).
  const Gated* seed = &gated_.front();
  for (const Gated& g : gated_)
    if (g.p.squaredNorm() < seed->p.squaredNorm()) seed = &g;

  // Mean shift with the MAV's half diagonal plus 3 sigma of point noise: converges onto the
  // MAV's points and ignores clutter farther than one MAV size.
  double radius = cluster_radius_ + 3.0 * in.point_sigma;
  if (!config_->motion_compensation) {
    // The uncompensated cloud is smeared along the velocity; the window must hold the streak.
    const TimeNs span = gated_.back().t - gated_.front().t;
    radius += 0.5 * in.v.norm() * ns_to_s(span);
  }
  const double rc2 = radius * radius;
  Eigen::Vector3d c = seed->p;
  int n = 0;
  for (int it = 0; it < kMeanShiftIterations; ++it) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    n = 0;
    for (const Gated& g : gated_)
      if ((g.p - c).squaredNorm() <= rc2) {
        sum += g.p;
        ++n;
      }
    if (n == 0) break;
    const Eigen::Vector3d next = sum / n;
    const bool converged = (next - c).squaredNorm() < 1e-8;
    c = next;
    if (converged) break;
  }
  if (n == 0) return r;

  // Final cluster statistics around the converged centre.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double t_sum = 0;
  n = 0;
  const TimeNs t0 = gated_.front().t;
  for (const Gated& g : gated_)
    if ((g.p - c).squaredNorm() <= rc2) {
      mean += g.p;
      second += g.p * g.p.transpose();
      t_sum += static_cast<double>(g.t - t0);
      ++n;
    }
  mean /= n;
  r.points = n;
  r.spread = second / n - mean * mean.transpose();
  r.t_mean = t0 + static_cast<TimeNs>(std::llround(t_sum / n));
  // Back to world coordinates at the cluster's mean time (compensated points sit on the
  // prediction's path; the path at t_mean is the reference for the whole cluster).
  const double dt_mean = ns_to_s(r.t_mean - in.t_ref);
  r.centroid =
      in.p_pred + mean + (config_->motion_compensation ? Eigen::Vector3d(in.v * dt_mean) : Eigen::Vector3d::Zero());
  if (config_->surface_bias_correction) {
    const Eigen::Vector3d los = (r.centroid - in.sensor_origin).normalized();
    r.surface_offset = visible_surface_offset(config_->target_size, los);
    r.centroid += r.surface_offset * los;
  }
  r.found = true;
  return r;
}

GroundModel::GroundModel(std::size_t capacity) : ring_(capacity) { scratch_.reserve(capacity); }

std::optional<double> GroundModel::update(TimeNs t, double window_s, double noise_sigma) {
  const TimeNs from = t - s_to_ns(window_s);
  scratch_.clear();
  for (std::size_t k = 0; k < size_; ++k) {
    const Sample& s = ring_[(head_ + ring_.size() - 1 - k) % ring_.size()];
    if (s.t < from) break;
    scratch_.push_back(s.z);
  }
  if (scratch_.size() < kMinGroundSamples) return height_;
  // Lowest dense layer: the 10th percentile marks its bottom; the median of the samples within
  // a few noise sigmas above it is the layer's height (walls and objects only add higher points).
  const auto q = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 10);
  std::nth_element(scratch_.begin(), q, scratch_.end());
  const float low = *q;
  const float top = low + static_cast<float>(4.0 * noise_sigma + 0.01);
  const auto end = std::partition(scratch_.begin(), scratch_.end(), [&](float z) { return z <= top; });
  const auto mid = scratch_.begin() + (end - scratch_.begin()) / 2;
  std::nth_element(scratch_.begin(), mid, end);
  height_ = *mid;
  return height_;
}

}  // namespace mavtrack
