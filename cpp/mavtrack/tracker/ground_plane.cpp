#include "mavtrack/tracker/ground_plane.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace mavtrack {
namespace {

// Tukey's biweight: 95 % efficiency at Gaussian residuals, zero weight beyond c scale.
constexpr double kTukeyC = 4.685;
// The cell quantile that stands for the ground under a cell: low, as objects stand on the ground,
// but not the minimum, which the range noise pulls down.
constexpr double kCellQuantile = 0.2;
// Refinement: returns within this many sigma of their height noise of the plane.
constexpr double kInlierSigmas = 3.0;

// Weighted least squares of z = c + a x + b y; the previous plane where the system is singular.
template <class Get>
GroundSurvey::Plane fit(std::size_t n, const Get& get, const GroundSurvey::Plane& previous) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const auto [x, y, z, w] = get(i);
    if (w <= 0) continue;
    const Eigen::Vector3d u(1.0, x, y);
    A.noalias() += w * u * u.transpose();
    rhs += w * z * u;
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
  if (ldlt.info() != Eigen::Success || !(std::abs(ldlt.vectorD().minCoeff()) > 1e-9 * A.trace())) return previous;
  const Eigen::Vector3d s = ldlt.solve(rhs);
  if (!s.allFinite()) return previous;
  return {s[0], s[1], s[2]};
}

double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// A cell of the horizontal grid: its returns' mean position and low height quantile.
struct SurveyCell {
  double x, y, z;
};

// The cells with at least min_points returns, in a fixed order (the result must not depend on
// hashing).
std::vector<SurveyCell> survey_cells(const std::vector<Eigen::Vector3f>& points, double cell_size, int min_points) {
  std::vector<std::pair<std::int64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(points[i].x() / cell_size));
    const auto iy = static_cast<std::int64_t>(std::floor(points[i].y() / cell_size));
    keyed.emplace_back((ix << 32) + (iy & 0xffffffff), i);
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<SurveyCell> cells;
  std::vector<double> zs;
  for (std::size_t b = 0; b < keyed.size();) {
    std::size_t e = b;
    double sx = 0, sy = 0;
    zs.clear();
    for (; e < keyed.size() && keyed[e].first == keyed[b].first; ++e) {
      const Eigen::Vector3f& p = points[keyed[e].second];
      sx += p.x();
      sy += p.y();
      zs.push_back(p.z());
    }
    const auto n = static_cast<double>(e - b);
    if (static_cast<int>(e - b) >= min_points) cells.push_back({sx / n, sy / n, quantile(zs, kCellQuantile)});
    b = e;
  }
  return cells;
}

// A robust plane through the cells' low quantiles (objects are outliers above it), from the lower
// quartile of the cells as a level start; `w` receives the cells' final weights.
GroundSurvey::Plane robust_plane(const std::vector<SurveyCell>& cells, std::vector<double>& w) {
  std::vector<double> cz;
  for (const SurveyCell& c : cells) cz.push_back(c.z);
  GroundSurvey::Plane plane{quantile(cz, 0.25), 0, 0};
  w.assign(cells.size(), 0.0);
  std::vector<double> r(cells.size());
  for (int iter = 0; iter < 30; ++iter) {
    for (std::size_t i = 0; i < cells.size(); ++i) r[i] = std::abs(cells[i].z - plane.at(cells[i].x, cells[i].y));
    const double scale = kTukeyC * std::max(1.4826 * quantile(r, 0.5), 0.02);
    for (std::size_t i = 0; i < cells.size(); ++i)
      w[i] = r[i] < scale ? std::pow(1.0 - std::pow(r[i] / scale, 2), 2) : 0.0;
    plane = fit(
        cells.size(),
        [&](std::size_t i) {
          return std::array{cells[i].x, cells[i].y, cells[i].z, w[i]};
        },
        plane);
  }
  return plane;
}

// Whether the cells the plane rests on (weight > 0.5) cover an area, not a line: their span
// across the narrowest direction of their spread (10-90 %, so that a stray cell does not make one).
bool spans_an_area(const std::vector<SurveyCell>& cells, const std::vector<double>& w, int min_cells, double min_span) {
  std::vector<Eigen::Vector2d> on;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (w[i] > 0.5) {
      on.emplace_back(cells[i].x, cells[i].y);
      m += on.back();
    }
  if (static_cast<int>(on.size()) < min_cells) return false;
  m /= static_cast<double>(on.size());
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& q : on) c += (q - m) * (q - m).transpose();
  // The narrowest direction: the eigenvector of the smaller eigenvalue.
  const double angle = 0.5 * std::atan2(2.0 * c(0, 1), c(0, 0) - c(1, 1)) + 0.5 * std::numbers::pi;
  const Eigen::Vector2d narrow(std::cos(angle), std::sin(angle));
  std::vector<double> across;
  for (const Eigen::Vector2d& q : on) across.push_back(narrow.dot(q));
  return quantile(across, 0.9) - quantile(across, 0.1) >= min_span;
}

}  // namespace

double GroundPlane::tilt_deg() const { return std::atan(std::hypot(slope_x, slope_y)) * 180.0 / std::numbers::pi; }

GroundSurvey::GroundSurvey(GroundSurveyConfig config, const Eigen::Vector3d& sensor_origin, double range_sigma,
                           double angular_sigma_rad)
    : config_(config),
      origin_(sensor_origin),
      sr_(range_sigma),
      sa_(angular_sigma_rad),
      tan_min_(std::tan(config.min_depression_deg * std::numbers::pi / 180.0)) {}

void GroundSurvey::add(const Eigen::Vector3f& world) {
  const Eigen::Vector3f rel = world - origin_.cast<float>();
  const double d = std::hypot(double(rel.x()), double(rel.y()));
  if (!(d >= config_.min_distance && d <= config_.max_distance) || !(-rel.z() >= tan_min_ * d)) return;
  points_.push_back(rel);
}

double GroundSurvey::z_sigma(const Eigen::Vector3d& rel) const {
  const double range = std::max(rel.norm(), 1e-3);
  const double sin_e = std::clamp(-rel.z() / range, 0.0, 1.0), cos_e = std::sqrt(1.0 - sin_e * sin_e);
  return std::hypot(sr_ * sin_e, range * sa_ * cos_e);
}

std::optional<GroundPlane> GroundSurvey::estimate() const {
  if (points_.size() < static_cast<std::size_t>(config_.min_inliers)) return std::nullopt;
  const std::vector<SurveyCell> cells = survey_cells(points_, config_.cell_size, config_.min_cell_points);
  if (static_cast<int>(cells.size()) < config_.min_cells) return std::nullopt;
  std::vector<double> w;
  const Plane plane = robust_plane(cells, w);
  if (!spans_an_area(cells, w, config_.min_cells, config_.min_span)) return std::nullopt;
  return refine(plane);
}

std::optional<GroundPlane> GroundSurvey::refine(Plane plane) const {
  // Least squares on the returns within a few sigma of the plane, each weighted by its noise.
  std::vector<double> sigma(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) sigma[i] = std::max(z_sigma(points_[i].cast<double>()), 1e-3);
  const auto inlier = [&](std::size_t i) {
    const Eigen::Vector3f& p = points_[i];
    return std::abs(p.z() - plane.at(p.x(), p.y())) < kInlierSigmas * sigma[i] + 0.01;
  };
  for (int iter = 0; iter < 3; ++iter) {
    plane = fit(
        points_.size(),
        [&](std::size_t i) {
          const Eigen::Vector3f& p = points_[i];
          return std::array{double(p.x()), double(p.y()), double(p.z()), inlier(i) ? 1.0 / (sigma[i] * sigma[i]) : 0.0};
        },
        plane);
  }
  GroundPlane g;
  double ss = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!inlier(i)) continue;
    const Eigen::Vector3f& p = points_[i];
    const double d = p.z() - plane.at(p.x(), p.y());
    ss += d * d;
    ++g.inliers;
    g.extent_m = std::max(g.extent_m, std::hypot(double(p.x()), double(p.y())));
  }
  g.height = origin_.z() + plane.c;
  g.slope_x = plane.a;
  g.slope_y = plane.b;
  g.x0 = origin_.x();
  g.y0 = origin_.y();
  g.rms_m = g.inliers > 0 ? std::sqrt(ss / g.inliers) : 0.0;
  if (g.inliers < config_.min_inliers || !(g.tilt_deg() <= config_.max_tilt_deg)) return std::nullopt;
  return g;
}

void StartupSurvey::begin(TimeNs t, double duration_s, const std::optional<Eigen::Vector3d>& mav,
                          const Eigen::Vector3d& origin, double range_sigma, double angular_sigma_rad, double exclusion,
                          double min_range) {
  mav_ = mav;
  if (survey_) return;
  survey_.emplace(GroundSurveyConfig{}, origin, range_sigma, angular_sigma_rad);
  end_ = t + s_to_ns(duration_s);
  origin_ = origin;
  exclusion_ = exclusion;
  blind2_ = static_cast<float>(min_range * min_range);
  held_.clear();
}

std::optional<GroundPlane> StartupSurvey::end(std::vector<Point>& held) {
  const std::optional<GroundPlane> plane = survey_->estimate();
  survey_.reset();
  held.clear();
  held.swap(held_);
  return plane;
}

}  // namespace mavtrack
