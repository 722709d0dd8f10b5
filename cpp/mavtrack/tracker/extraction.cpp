#include "mavtrack/tracker/extraction.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mavtrack {
namespace {
constexpr int kMeanShiftIterations = 4;
constexpr int kYawSamples = 16;
constexpr std::size_t kMinGroundSamples = 12;
// Clusters looked at by one reacquisition search (bounds its cost in clutter).
constexpr int kMaxCandidates = 24;
}  // namespace

bool is_mav_sized(int inside, int within_twice) {
  // An isolated MAV has (almost) nothing in the shell out to twice its cluster radius; a surface
  // of the same point density has three times as many points there as inside.
  return within_twice - inside <= std::max(1, inside / 2);
}

Eigen::Vector3d projected_extent(const Eigen::Vector3d& size, const Eigen::Vector3d& los, double distance,
                                 double footprint_rad) {
  const double cos_e = std::hypot(los.x(), los.y()), sin_e = std::abs(los.z());
  const double diag_h = std::hypot(size.x(), size.y());  // widest horizontal outline over the yaw
  const double foot = distance * footprint_rad;
  return {diag_h * cos_e + size.z() * sin_e + foot, diag_h + foot, size.z() * cos_e + diag_h * sin_e + foot};
}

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

Extractor::Extractor(const ExtractionConfig& config, const Eigen::Vector3d& target_size, double max_count_ratio)
    : config_(&config), size_(target_size), max_count_ratio_(max_count_ratio), cluster_radius_(target_size.norm()) {}

const Extraction& Extractor::extract(std::span<const WorldPoint> points, const ExtractionInput& in) {
  Extraction& r = result_;
  r = Extraction{};
  // Mean shift with the MAV's diagonal plus 3 sigma of point noise: converges onto the
  // MAV's points and ignores clutter farther than one MAV size.
  double radius = cluster_radius_ + 3.0 * in.point_sigma;
  // The uncompensated cloud is smeared along the velocity; the window must hold the streak.
  const double streak = config_->motion_compensation || points.empty()
                            ? 0.0
                            : 0.5 * in.v.norm() * ns_to_s(points.back().t - points.front().t);
  // Points beyond the gate still count for the size test of a cluster near the gate's edge.
  collect_gate(points, in, in.gate_radius + 2.0 * (radius + streak));
  r.gated = static_cast<int>(gated_.size());
  if (gated_.empty()) return r;

  // Without motion compensation the points keep their raw offsets from the prediction at t_ref.
  if (!config_->motion_compensation) {
    for (Gated& g : gated_) g.p += in.v * ns_to_s(g.t - in.t_ref);
    for (Gated& g : shell_) g.p += in.v * ns_to_s(g.t - in.t_ref);
    const TimeNs span = gated_.back().t - gated_.front().t;
    radius += 0.5 * in.v.norm() * ns_to_s(span);
  }
  select_nearest(in, radius * radius);
  return r;
}

void Extractor::collect_gate(std::span<const WorldPoint> points, const ExtractionInput& in, double reach) {
  gated_.clear();
  shell_.clear();
  const double r2 = in.gate_radius * in.gate_radius;
  const double reach2 = reach * reach;
  // Gate: the gate follows the predicted path within the frame, so a fast MAV stays inside a gate
  // sized for the position uncertainty, not for the whole frame's motion.
  for (const WorldPoint& wp : points) {
    const double dt = ns_to_s(wp.t - in.t_ref);
    const Eigen::Vector3d q = wp.p.cast<double>() - in.p_pred - in.v * dt;
    const double q2 = q.squaredNorm();
    if (q2 <= r2 && !wp.background)
      gated_.push_back({q, wp.t, false, wp.mixed, wp.ground_noise});
    else if (q2 <= reach2)
      shell_.push_back({q, wp.t, wp.background});
  }
}

int Extractor::claim(const Eigen::Vector3d& c, double rc2, double outer2) {
  int n_outer = 0;
  for (std::size_t i = 0; i < gated_.size(); ++i) {
    const double q2 = (gated_[i].p - c).squaredNorm();
    if (q2 <= rc2) assigned_[i] = 1;
    if (q2 <= outer2) ++n_outer;
  }
  return n_outer;
}

void Extractor::select_nearest(const ExtractionInput& in, double rc2) {
  Extraction& r = result_;
  const double outer2 = 4.0 * rc2;
  // While tracking, the gate is small and the filter rejects stray returns: background points do
  // not count against a cluster (the MAV brushing past a column stays MAV-sized).
  const double depth_tol = -1.0;
  assigned_.assign(gated_.size(), 0);
  // After the nearest acceptable cluster the search goes on only to count the gate's other
  // MAV-sized clusters (Extraction::rivals).
  bool found = false;
  for (int k = 0; k < kMaxCandidates; ++k) {
    const std::size_t seed = take_nearest_unassigned();
    if (seed == gated_.size()) break;
    Eigen::Vector3d c = gated_[seed].p;
    const int n = mean_shift(c, rc2);
    if (n == 0) continue;
    int n_outer = claim(c, rc2, outer2);
    n_outer += shell_count(c, (in.p_pred + c - in.sensor_origin).normalized(), outer2, depth_tol);
    // The same size test as reacquisition: a patch of a wall or a person has points all around
    // it, a MAV (even a single return of one) has an (almost) empty neighbourhood.
    if (!is_mav_sized(n, n_outer) || n > in.max_points) {
      if (!found) ++r.oversized;
      continue;
    }
    if (!in.accept_ground_noise && only_ground_noise(c, rc2)) continue;
    if (found) {
      ++r.rivals;
      continue;
    }
    finalize(c, rc2, in.p_pred, in.v, in.t_ref, config_->motion_compensation, in.sensor_origin, in.point_sigma);
    if (r.extent[1] > in.max_extent.x() || r.extent[2] > in.max_extent.y()) {
      r.found = false;
      ++r.oversized;
      continue;
    }
    found = true;
  }
}

int Extractor::shell_count(const Eigen::Vector3d& c, const Eigen::Vector3d& los, double outer2,
                           double depth_tol) const {
  int n = 0;
  for (const Gated& g : shell_) {
    const Eigen::Vector3d d = g.p - c;
    if (d.squaredNorm() <= outer2 && (!g.background || std::abs(d.dot(los)) <= depth_tol)) ++n;
  }
  return n;
}

std::size_t Extractor::take_nearest_unassigned() {
  std::size_t seed = gated_.size();
  double d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < gated_.size(); ++i)
    if (!assigned_[i] && gated_[i].p.squaredNorm() < d2) {
      d2 = gated_[i].p.squaredNorm();
      seed = i;
    }
  if (seed < gated_.size()) assigned_[seed] = 1;
  return seed;
}

bool Extractor::only_ground_noise(const Eigen::Vector3d& c, double rc2) const {
  for (const Gated& g : gated_)
    if (!g.ground_noise && (g.p - c).squaredNorm() <= rc2) return false;
  return true;
}

int Extractor::mean_shift(Eigen::Vector3d& c, double rc2) const {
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
  return n;
}

void Extractor::finalize(const Eigen::Vector3d& c, double rc2, const Eigen::Vector3d& base, const Eigen::Vector3d& v,
                         TimeNs t_ref, bool compensated, const Eigen::Vector3d& sensor_origin, double point_sigma) {
  Extraction& r = result_;
  // Final cluster statistics around the converged centre.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double t_sum = 0;
  int n = 0;
  const TimeNs t0 = gated_.front().t;
  for (const Gated& g : gated_)
    if ((g.p - c).squaredNorm() <= rc2) {
      mean += g.p;
      second += g.p * g.p.transpose();
      r.mixed += g.mixed;
      t_sum += static_cast<double>(g.t - t0);
      ++n;
    }
  if (n == 0) return;
  mean /= n;
  r.points = n;
  r.spread = second / n - mean * mean.transpose();
  r.t_mean = t0 + static_cast<TimeNs>(std::llround(t_sum / n));
  // Back to world coordinates at the cluster's mean time (compensated points sit on the
  // prediction's path; the path at t_mean is the reference for the whole cluster).
  const double dt_mean = ns_to_s(r.t_mean - t_ref);
  r.centroid = base + mean + (compensated ? Eigen::Vector3d(v * dt_mean) : Eigen::Vector3d::Zero());
  // Line-of-sight frame: a short frame of a Livox pattern may cover only part of a large MAV, so
  // the tracker needs the covered extent across the line of sight to know how far off the
  // centroid of the covered part may be.
  const Eigen::Vector3d los = (r.centroid - sensor_origin).normalized();
  // Depth from the near side only: a beam partly on the MAV and partly on a surface behind it
  // returns a mixed point between the two, never in front, and those points would pull the
  // centroid towards a wall (the paper's failure case). Points deeper than the nearest one by
  // more than the MAV's own depth extent plus noise are not the MAV's surface.
  {
    const Eigen::Vector3d& sz = size_;
    const double sin_e = std::abs(los.z()), cos_e = std::sqrt(std::max(0.0, 1.0 - sin_e * sin_e));
    const double depth_window = std::hypot(sz.x(), sz.y()) * cos_e + sz.z() * sin_e + 3.0 * point_sigma;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Gated& g : gated_)
      if ((g.p - c).squaredNorm() <= rc2) nearest = std::min(nearest, g.p.dot(los));
    double near_sum = 0;
    int near_n = 0;
    for (const Gated& g : gated_)
      if ((g.p - c).squaredNorm() <= rc2 && g.p.dot(los) <= nearest + depth_window) {
        near_sum += g.p.dot(los);
        ++near_n;
      }
    const double shift = near_sum / near_n - mean.dot(los);
    mean += shift * los;
    r.centroid += shift * los;
  }
  Eigen::Vector3d h = Eigen::Vector3d::UnitZ().cross(los);
  h = h.norm() > 1e-6 ? Eigen::Vector3d(h.normalized()) : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = los.cross(h);
  r.los_basis.col(0) = los;
  r.los_basis.col(1) = h;
  r.los_basis.col(2) = u;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Gated& g : gated_)
    if ((g.p - c).squaredNorm() <= rc2) {
      const Eigen::Vector3d q = r.los_basis.transpose() * g.p;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  r.extent = hi - lo;
  // Across the line of sight the MAV's centre is the middle of the covered span, not the
  // centroid: a Livox rosette samples a large MAV unevenly even over 0.2 s (the centroid of a
  // 0.5 m box wanders by +-0.15 m), while the span's ends are its edges whenever it is covered.
  // Only for a motion-compensated cloud: otherwise the span's ends are the smear's.
  if (compensated) {
    Eigen::Vector3d q = r.los_basis.transpose() * mean;
    q.tail<2>() = 0.5 * (lo + hi).tail<2>();
    r.centroid += r.los_basis * q - mean;
  }
  if (config_->surface_bias_correction) {
    r.surface_offset = visible_surface_offset(size_, los);
    r.centroid += r.surface_offset * los;
  }
  r.found = true;
}

const Extraction& Extractor::reacquire(std::span<const WorldPoint> points, const ReacquireInput& in) {
  Extraction& r = result_;
  r = Extraction{};
  gated_.clear();
  const double r2 = in.radius * in.radius;
  shell_.clear();
  for (const WorldPoint& wp : points) {
    const Eigen::Vector3d q = wp.p.cast<double>() - in.center;
    if (q.squaredNorm() <= r2)
      (wp.background ? shell_ : gated_).push_back({q, wp.t, wp.background, wp.mixed, wp.ground_noise});
  }
  r.gated = static_cast<int>(gated_.size());
  if (gated_.empty()) return r;
  assigned_.assign(gated_.size(), 0);
  const double rc = cluster_radius_ + 3.0 * in.point_sigma;
  const double rc2 = rc * rc, outer2 = 4.0 * rc2;
  const double depth_tol = rc;
  // The prediction's uncertainty plus the spread of the MAV's own points about its centre.
  const double half_diag = 0.5 * cluster_radius_;
  const Eigen::Matrix3d S = in.cov + (half_diag * half_diag / 3.0) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S_inv = S.inverse();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_c = Eigen::Vector3d::Zero();
  int candidates = 0;
  for (int k = 0; k < kMaxCandidates; ++k) {
    const std::size_t seed = take_nearest_unassigned();
    if (seed == gated_.size()) break;
    Eigen::Vector3d c = gated_[seed].p;
    const int n = mean_shift(c, rc2);
    int n_outer = claim(c, rc2, outer2);
    n_outer += shell_count(c, (in.center + c - in.sensor_origin).normalized(), outer2, depth_tol);
    if (!is_candidate(in, c, n, is_mav_sized(n, n_outer), rc2)) continue;
    ++candidates;
    const double m = c.dot(S_inv * c);
    if (m > in.max_mahalanobis) continue;  // the motion model cannot explain it
    if (m < best) {
      best = m;
      best_c = c;
    }
  }
  r.candidates = candidates;
  if (candidates == 0) return r;
  finalize(best_c, rc2, in.center, Eigen::Vector3d::Zero(), 0, false, in.sensor_origin, in.point_sigma);
  return r;
}

bool Extractor::is_candidate(const ReacquireInput& in, const Eigen::Vector3d& c, int n, bool mav_sized, double rc2) {
  int needed = in.min_points;
  // A cluster with many more returns than the MAV gives at its range is a larger object (the
  // legs of a person walking past the lost MAV are MAV-sized and compact), as in acquisition.
  // The count is bounded from the larger of the model's count and the stream's minimum: the
  // model is a field-of-view average, and a frame of a pattern's dense part holds several times
  // the average on a small MAV (8 returns of a Tello 6.8 m from a Horizon in 10 ms, ~1 expected).
  bool too_many = false;
  if (in.density) {
    const double d = (in.center + c - in.sensor_origin).norm();
    const double expected = in.density->expected_points(d, in.integration_s, 0.0);
    needed = std::max(in.min_points, static_cast<int>(std::ceil(0.25 * expected)));
    too_many = n > max_count_ratio_ * std::max(expected, static_cast<double>(in.stream_min_points));
  }
  if (n < needed || too_many || !mav_sized || in.center.z() + c.z() < in.min_z ||
      (!in.accept_ground_noise && only_ground_noise(c, rc2)))
    return false;
  if (std::isfinite(in.noise_rad)) {
    const Eigen::Vector3d los = in.center + c - in.sensor_origin;
    const double d = los.norm();
    const Eigen::Vector3d W = projected_extent(size_, los / d, d, in.footprint_rad);
    // Over a slice the smear is small; over the whole frame the span holds all the MAV's
    // returns (a pattern may cover a larger object only in part within a slice).
    Eigen::Vector2d whole, sliced;
    spans_across(c, rc2, in.center, in.sensor_origin, in.slice_s, whole, sliced);
    const auto wider = [&](const Eigen::Vector2d& span, double duration) {
      const double slack = d * in.noise_rad + in.max_speed * duration;
      return span.x() > W.y() + slack || span.y() > W.z() + slack;
    };
    if (wider(whole, in.integration_s) || wider(sliced, in.slice_s)) {
      ++result_.oversized;
      return false;
    }
  }
  return true;
}

void Extractor::spans_across(const Eigen::Vector3d& c, double rc2, const Eigen::Vector3d& base,
                             const Eigen::Vector3d& sensor_origin, double slice_s, Eigen::Vector2d& whole,
                             Eigen::Vector2d& sliced) const {
  const Eigen::Vector3d los = (base + c - sensor_origin).normalized();
  Eigen::Vector3d h = Eigen::Vector3d::UnitZ().cross(los);
  h = h.norm() > 1e-6 ? Eigen::Vector3d(h.normalized()) : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = los.cross(h);
  const TimeNs slice = s_to_ns(slice_s);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d all_lo = Eigen::Vector2d::Constant(kInf), all_hi = -all_lo, lo = all_lo, hi = all_hi;
  sliced.setZero();
  TimeNs slice_end = std::numeric_limits<TimeNs>::min();
  // The gated points are in time order: one pass, a new slice at the first point past the last.
  for (const Gated& g : gated_) {
    if ((g.p - c).squaredNorm() > rc2) continue;
    if (g.t >= slice_end) {
      if (hi.x() >= lo.x()) sliced = sliced.cwiseMax(hi - lo);
      lo.setConstant(kInf);
      hi = -lo;
      slice_end = g.t + slice;
    }
    const Eigen::Vector2d q(g.p.dot(h), g.p.dot(u));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    all_lo = all_lo.cwiseMin(q);
    all_hi = all_hi.cwiseMax(q);
  }
  if (hi.x() >= lo.x()) sliced = sliced.cwiseMax(hi - lo);
  whole = all_hi.x() >= all_lo.x() ? Eigen::Vector2d(all_hi - all_lo) : Eigen::Vector2d::Zero();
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
