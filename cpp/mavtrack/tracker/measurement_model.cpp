#include "mavtrack/tracker/measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mavtrack {
namespace {
// The clutter density is averaged over this long (s): several frames of every stream.
constexpr double kClutterAverageS = 1.0;
}  // namespace

MeasurementModel::MeasurementModel(const TrackerConfig& config, const SensorNoise& noise, const DensityModel& density)
    : config_(&config), noise_(noise), density_(&density) {}

double MeasurementModel::gate_radius(const KalmanState& pred, double integration_s, const TrackState& track) const {
  const TrackerConfig& cfg = *config_;
  // sqrt(trace) bounds the largest sigma from above and is cheap.
  const double sp = std::sqrt(pred.P.topLeftCorner<3, 3>().trace());
  const double sv = std::sqrt(pred.P.bottomRightCorner<3, 3>().trace());
  const double r = cfg.extraction.gate_sigma * (sp + 0.5 * integration_s * sv) + 0.5 * cfg.target.size.norm() +
                   cfg.extraction.gate_margin;
  if (track.status() == TrackStatus::tracking) return std::min(r, cfg.extraction.gate_max_radius);
  // Coasting or lost: the white-noise covariance underrates a sustained manoeuvre over a long
  // gap, so the region also holds any deviation from the prediction by an acceleration up to
  // max_accel; it cannot have flown farther than its top speed allows since the last fix.
  const double since = std::max(0.0, track.since_fix(pred.t)) + integration_s;
  return std::min(r + manoeuvre(cfg.track.max_accel, since), track.fix_gate() + cfg.track.max_speed * since);
}

ExtractionInput MeasurementModel::gate(const KalmanState& pred, double duration, double distance, double speed,
                                       int min_points, const Eigen::Vector3d& origin, const TrackState& track) const {
  ExtractionInput in;
  in.p_pred = pred.p();
  in.v = pred.v();
  in.t_ref = pred.t;
  in.gate_radius = gate_radius(pred, duration, track);
  in.sensor_origin = origin;
  in.point_sigma = noise_.point_sigma(distance);
  // The MAV's outline across the line of sight, plus 6 sigma of angular noise and the smear a
  // 1-sigma velocity error leaves over the frame: a wider cluster is not the MAV alone.
  const Eigen::Vector3d W = projected_extent((pred.p() - origin).normalized(), distance);
  const double slack =
      6.0 * distance * noise_.angular_sigma + std::sqrt(pred.P.bottomRightCorner<3, 3>().trace()) * duration;
  in.max_extent = Eigen::Vector2d(W[1] + slack, W[2] + slack);
  // Twice the lost search's count bound (Extractor::reacquire).
  const double expected = density_->expected_points(distance, duration, speed);
  const double bound = 2.0 * config_->acquisition.max_count_ratio * std::max(expected, double(min_points));
  // Unbounded (also NaN) at a prediction on the sensor itself: no bound then.
  in.max_points = bound < std::numeric_limits<int>::max() ? static_cast<int>(bound) : std::numeric_limits<int>::max();
  return in;
}

ReacquireInput MeasurementModel::search_region(const KalmanState& pred, const Eigen::Vector3d& center,
                                               const std::optional<double>& ground, double integration_s,
                                               double distance, int min_points, const Eigen::Vector3d& origin,
                                               const TrackState& track) const {
  const TrackerConfig& cfg = *config_;
  // Every MAV-sized cluster of the region is a candidate. A single point in a region this large
  // is too often clutter: at least two.
  ReacquireInput rq;
  rq.center = center;
  rq.radius = gate_radius(pred, integration_s, track);
  // The manoeuvre allowance counts as a 3-sigma spread in the candidates' Mahalanobis test.
  const double man = manoeuvre(cfg.track.max_accel, std::max(0.0, track.since_fix(pred.t))) / cfg.extraction.gate_sigma;
  rq.cov = pred.P.topLeftCorner<3, 3>() + man * man * Eigen::Matrix3d::Identity();
  rq.sensor_origin = origin;
  rq.point_sigma = noise_.point_sigma(distance);
  rq.min_points = 2;
  rq.stream_min_points = min_points;
  rq.density = density_;
  rq.integration_s = integration_s;
  rq.max_mahalanobis = cfg.extraction.nis_gate;
  if (ground) rq.min_z = *ground + 0.5 * cfg.target.size.z();
  // The size test across the line of sight of the tracking gate, with the MAV's top speed for its
  // unknown velocity over a slice of the shortest HF frame.
  rq.footprint_rad = noise_.footprint_rad;
  rq.noise_rad = 6.0 * noise_.angular_sigma;
  rq.max_speed = cfg.track.max_speed;
  rq.slice_s = cfg.streams.hf.min_integration_s;
  return rq;
}

Eigen::Vector3d MeasurementModel::projected_extent(const Eigen::Vector3d& los, double distance) const {
  return mavtrack::projected_extent(config_->target.size, los, distance, noise_.footprint_rad);
}

Eigen::Matrix3d MeasurementModel::covariance(const Extraction& ex, double distance) const {
  // In the line-of-sight frame (depth, across horizontally, across upwards). Per axis: the larger
  // of the cluster's own spread and the spread of points uniformly covering the MAV's projected
  // extent (a few points cannot estimate their own spread), plus per-point noise, over n. Across
  // the line of sight a short frame of a Livox pattern may cover only part of the MAV: the centre
  // then lies anywhere within the uncovered part, uniformly: (W - covered)^2 / 12. One point has
  // the whole MAV as its uncertainty.
  const Eigen::Vector3d W = projected_extent(ex.los_basis.col(0), distance);
  const double n = ex.points;
  const double sp = noise_.point_sigma(distance);
  Eigen::Vector3d var;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = ex.los_basis.col(k);
    const double spread = e.dot(ex.spread * e);
    var[k] = (std::max(spread, W[k] * W[k] / 12.0) + sp * sp) / n;
    // n uniform samples of a width W span W (n - 1) / (n + 1) on average, a shortfall the first
    // term already holds; only coverage missing beyond it is the pattern's.
    if (k > 0) var[k] += std::pow(std::max(W[k] * (n - 1) / (n + 1) - ex.extent[k], 0.0), 2) / 12.0;
  }
  // Returns just in front of a learned surface may be mixed with it: their depth lies anywhere up
  // to the pulse length behind the MAV, a bias shared by all of them (not reduced by n).
  const double mixed = static_cast<double>(ex.mixed) / n;
  var[0] += mixed * config_->background.mixed_depth * config_->background.mixed_depth / 12.0;
  return ex.los_basis * var.asDiagonal() * ex.los_basis.transpose() +
         config_->fusion.measurement_floor * config_->fusion.measurement_floor * Eigen::Matrix3d::Identity();
}

Measurement MeasurementModel::measure(const Extraction& ex, double distance, double integration_s, int min_points,
                                      const KalmanState& pred) const {
  Measurement m;
  m.t = ex.t_mean;
  m.z = ex.centroid;
  m.R = covariance(ex, distance);
  if (!config_->fusion.flat_coverage ||
      !(density_->expected_points(distance, integration_s, pred.v().norm()) >= min_points))
    return m;
  // A dense frame (the pattern puts the stream's count on the MAV or more) whose span across the
  // line of sight is shorter than the MAV's narrowest outline covers it along the few scan lines
  // that crossed it, and a rosette's next frames cross the same part of a large MAV again: their
  // errors across the line of sight are shared, frame after frame. A Gaussian about each frame's
  // span would pull the track to that part; a flat likelihood only keeps the centre where the
  // MAV's outline (its widest, the yaw being unknown) still fits around the span. The span's ends
  // are blurred by the points' angular noise and by the smear a 1-sigma velocity error leaves
  // over the frame. Sparse frames are independent samples of the MAV and a frame spanning its
  // outline locates it: the Gaussian holds.
  const Eigen::Vector3d W = projected_extent(ex.los_basis.col(0), distance);
  const Eigen::Vector3d& sz = config_->target.size;
  const double sin_e = std::abs(ex.los_basis(2, 0)), cos_e = std::sqrt(std::max(0.0, 1.0 - sin_e * sin_e));
  const double side = std::min(sz.x(), sz.y());
  const Eigen::Vector2d narrowest(side, sz.z() * cos_e + side * sin_e);
  const double edge =
      2.0 * distance * noise_.angular_sigma + 0.5 * std::sqrt(pred.P.bottomRightCorner<3, 3>().trace()) * integration_s;
  m.basis = ex.los_basis;
  for (int k = 0; k < 2; ++k) {
    const double covered = ex.extent[k + 1];
    m.half_span[k] =
        covered < narrowest[k] ? 0.5 * (W[k + 1] - covered) + edge : std::numeric_limits<double>::infinity();
    m.bounded = m.bounded || covered < narrowest[k];
  }
  return m;
}

void MeasurementModel::observe_clutter(int rivals, double gate, double integration_s) {
  if (!(gate > 0)) return;
  const double volume = 4.0 / 3.0 * std::numbers::pi * gate * gate * gate;
  const double alpha = std::min(1.0, integration_s / kClutterAverageS);
  clutter_density_ += alpha * (rivals / (volume * integration_s) - clutter_density_);
}

bool MeasurementModel::likelier_mav(const Innovation& in, double distance, double integration_s, double speed) const {
  // The MAV's detection probability times the innovation's density against the density of the
  // other MAV-sized clusters the gate holds. Lone returns of a wall the background model has not
  // learned yet lie as alone as a far MAV's; among many of them only one near the prediction
  // counts. Without such rivals (open space) the test passes whatever the innovation.
  if (!(clutter_density_ > 0)) return true;
  const double expected = density_->expected_points(distance, integration_s, speed);
  const double p_detect = std::max(1.0 - std::exp(-expected), 1e-3);
  const double mav_density =
      p_detect * std::exp(-0.5 * in.nis) / std::sqrt(std::pow(2.0 * std::numbers::pi, 3) * in.S.determinant());
  return mav_density > clutter_density_ * integration_s;
}

}  // namespace mavtrack
