#include "mavtrack/tracker/trajectory_validator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/tracker/hermite_spline.hpp"

namespace mavtrack {
namespace {

using VoxelKey = std::uint64_t;

VoxelKey voxel_key(const Eigen::Vector3d& p, double inv_size) {
  // 21 bits per axis: +-52 km at 5 cm voxels, far beyond any lidar range. Floor by truncation and
  // correction (std::floor is a library call without SSE4.1; exact for these magnitudes).
  auto axis = [&](double x) {
    const double s = x * inv_size;
    auto i = static_cast<std::int64_t>(s);
    i -= static_cast<double>(i) > s;
    return static_cast<std::uint64_t>(i + (1 << 20)) & 0x1FFFFF;
  };
  return (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
}

// One patch of the target box surface in its body frame.
struct SurfaceSample {
  Eigen::Vector3d p, n;
  double area;
};

// The six faces of a box of full size `size`, each cut into patches at most `spacing` wide.
std::vector<SurfaceSample> box_surface(const Eigen::Vector3d& size, double spacing) {
  std::vector<SurfaceSample> out;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = std::clamp(static_cast<int>(std::ceil(size[a] / spacing)), 1, 24);
    const int nb = std::clamp(static_cast<int>(std::ceil(size[b] / spacing)), 1, 24);
    const double area = size[a] / na * size[b] / nb;
    for (double sign : {-1.0, 1.0})
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
          SurfaceSample s;
          s.p[axis] = 0.5 * sign * size[axis];
          s.p[a] = ((i + 0.5) / na - 0.5) * size[a];
          s.p[b] = ((j + 0.5) / nb - 0.5) * size[b];
          s.n = Eigen::Vector3d::Zero();
          s.n[axis] = sign;
          s.area = area;
          out.push_back(s);
        }
  }
  return out;
}

// 5-95 % spread (nearest rank) of a sample.
double spread_5_95(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)))];
  };
  return at(0.95) - at(0.05);
}

// Range-noise quadrature: offsets in sigmas along the line of sight and their Gaussian weights.
constexpr std::array<double, 5> kNoiseOffset{-2.0, -1.0, 0.0, 1.0, 2.0};
constexpr std::array<double, 5> kNoiseWeight{0.0545, 0.2442, 0.4026, 0.2442, 0.0545};

}  // namespace

TrajectoryValidator::TrajectoryValidator(ValidatorConfig config, const DensityModel& density)
    : config_(config), density_(&density) {}

ValidationResult TrajectoryValidator::validate(std::span<const StateSample> states, std::span<const WorldPoint> points,
                                               const Eigen::Vector3d& sensor_origin) const {
  ValidationResult res;
  if (states.empty()) return res;
  res.t_begin = states.front().t;
  res.t_end = states.back().t;

  // Velocity-constrained Hermite spline through the states (time relative to the first state,
  // so double seconds keep sub-microsecond resolution). Repeated time stamps are dropped.
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (const StateSample& s : states) {
    if (!ts.empty() && s.t <= res.t_begin + s_to_ns(ts.back())) continue;
    ts.push_back(ns_to_s(s.t - res.t_begin));
    ps.push_back(s.p);
    vs.push_back(s.v);
  }
  if (static_cast<int>(ts.size()) < std::max(2, config_.min_states)) return res;
  res.t_end = res.t_begin + s_to_ns(ts.back());
  const HermiteSpline spline(std::move(ts), std::move(ps), std::move(vs));
  const double T = spline.end();

  const SensorSpec& spec = density_->sensor();
  const Eigen::Vector3d size = density_->target_size();
  const double voxel = config_.voxel_size, inv_voxel = 1.0 / voxel;
  const double div_h = deg_to_rad(spec.beam_div_h_deg), div_v = deg_to_rad(spec.beam_div_v_deg);
  const double sigma_r = spec.range_noise, sigma_a = deg_to_rad(spec.angular_noise_deg);

  // --- Expected cloud: the target box swept along the spline, its visible faces carrying the
  // density model's returns. The box grows by the beam footprint (a grazing beam still returns
  // from the MAV) and each return spreads along the line of sight by the range noise.
  std::unordered_map<VoxelKey, double> expected;
  const double L = spline.length();
  const int n_steps =
      std::clamp(static_cast<int>(std::max(std::ceil(T / 0.01), std::ceil(L / (0.25 * voxel)))), 1, 4000);
  const double dt = T / n_steps;
  double heading = 0;
  std::vector<SurfaceSample> surface;
  Eigen::Vector3d surface_size = Eigen::Vector3d::Constant(-1.0);
  std::vector<double> w;
  std::vector<Eigen::Vector3d> patch_q, patch_los;  // per patch this step: position, line of sight
  // Each (patch, noise offset) moves by under a quarter voxel per step, so it mostly stays in the
  // voxel of the step before: its weight is summed locally and enters the hash map only when its
  // voxel changes.
  const std::size_t n_offsets = sigma_r < 0.1 * voxel ? 1 : kNoiseOffset.size();
  std::vector<std::pair<VoxelKey, double>> pending;
  auto flush = [&] {
    for (const auto& [key, weight] : pending)
      if (weight > 0) expected[key] += weight;
    pending.clear();
  };
  auto add = [&](std::size_t slot, VoxelKey key, double weight) {
    auto& [k, acc] = pending[slot];
    if (k != key) {
      if (acc > 0) expected[k] += acc;
      k = key;
      acc = 0;
    }
    acc += weight;
  };
  for (int k = 0; k < n_steps; ++k) {
    const double tm = (k + 0.5) * dt;
    const Eigen::Vector3d c = spline.position(tm), v = spline.velocity(tm);
    if (v.head<2>().norm() > 0.1) heading = std::atan2(v.y(), v.x());  // held while hovering
    const double d = (c - sensor_origin).norm();
    // The model's rate over the whole window, spent in proportion to this step's duration.
    const double count = density_->expected_points(d, T, v.norm()) * dt / T;
    if (count <= 0) continue;
    res.expected_points += count;
    const Eigen::Vector3d grown = size + Eigen::Vector3d(d * div_h, d * div_h, d * div_v);
    if ((grown - surface_size).cwiseAbs().maxCoeff() > 1e-3) {  // the footprint grows slowly with distance
      surface = box_surface(grown, 0.5 * voxel);
      surface_size = grown;
      flush();
      pending.assign(surface.size() * n_offsets, {0, 0.0});
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    double wsum = 0;
    w.assign(surface.size(), 0.0);
    patch_q.resize(surface.size());
    patch_los.resize(surface.size());
    for (std::size_t i = 0; i < surface.size(); ++i) {
      const Eigen::Vector3d q = patch_q[i] = c + R * surface[i].p;
      const Eigen::Vector3d to_sensor = (sensor_origin - q).normalized();
      patch_los[i] = -to_sensor;  // exactly (q - sensor_origin).normalized()
      const double facing = (R * surface[i].n).dot(to_sensor);
      if (facing > 0) wsum += (w[i] = surface[i].area * facing);  // projected area: visible side only
    }
    if (wsum <= 0) continue;
    for (std::size_t i = 0; i < surface.size(); ++i) {
      if (w[i] <= 0) continue;
      const Eigen::Vector3d& q = patch_q[i];
      const Eigen::Vector3d& los = patch_los[i];
      const double n_i = count * w[i] / wsum;
      if (n_offsets == 1) {
        add(i, voxel_key(q, inv_voxel), n_i);
        continue;
      }
      for (std::size_t g = 0; g < n_offsets; ++g)
        add(i * n_offsets + g, voxel_key(q + kNoiseOffset[g] * sigma_r * los, inv_voxel), n_i * kNoiseWeight[g]);
    }
  }
  flush();

  // --- Observed cloud: window points inside the corridor around the path.
  const double radius = 0.5 * size.maxCoeff() + config_.corridor_margin;
  const std::vector<HermiteSpline::Sample> path = spline.sample_by_arc_length(std::min(voxel, 0.5 * radius));
  Eigen::Vector3d lo = path.front().p, hi = path.front().p;
  double mean_dist = 0;
  for (const auto& s : path) {
    lo = lo.cwiseMin(s.p);
    hi = hi.cwiseMax(s.p);
    mean_dist += (s.p - sensor_origin).norm();
  }
  mean_dist /= static_cast<double>(path.size());
  lo.array() -= radius;
  hi.array() += radius;

  // Segments of the path polyline by grid cell: each is listed in every cell its bounding box,
  // grown by the corridor radius, touches, so a point's own cell lists every segment within the
  // radius of it (in index order, so that the nearest one found is the same as by a full scan).
  const double cell = 2.0 * radius, inv_cell = 1.0 / cell;
  std::vector<std::pair<VoxelKey, std::uint32_t>> cell_segments;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d a = path[i].p.cwiseMin(path[i + 1].p).array() - radius;
    const Eigen::Vector3d b = path[i].p.cwiseMax(path[i + 1].p).array() + radius;
    const Eigen::Vector3i ca = (a * inv_cell).array().floor().cast<int>(),
                          cb = (b * inv_cell).array().floor().cast<int>();
    for (int x = ca.x(); x <= cb.x(); ++x)
      for (int y = ca.y(); y <= cb.y(); ++y)
        for (int z = ca.z(); z <= cb.z(); ++z)
          cell_segments.emplace_back(
              voxel_key(Eigen::Vector3d((x + 0.5) * cell, (y + 0.5) * cell, (z + 0.5) * cell), inv_cell),
              static_cast<std::uint32_t>(i));
  }
  std::sort(cell_segments.begin(), cell_segments.end());

  std::unordered_set<VoxelKey> observed;
  std::vector<double> cross, vertical;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (const WorldPoint& wp : points) {
    if (wp.background) continue;
    if (wp.t < res.t_begin || wp.t > res.t_end) continue;
    const Eigen::Vector3d q = wp.p.cast<double>();
    if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
    // Nearest point of the path polyline, with its tangent, among the segments of q's cell.
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d nearest = path.front().p, tangent = Eigen::Vector3d::Zero();
    const VoxelKey qk = voxel_key(q, inv_cell);
    const auto first =
        std::lower_bound(cell_segments.begin(), cell_segments.end(), std::make_pair(qk, std::uint32_t{0}));
    for (auto it = first; it != cell_segments.end() && it->first == qk; ++it) {
      const std::size_t i = it->second;
      const Eigen::Vector3d seg = path[i + 1].p - path[i].p;
      const double len2 = seg.squaredNorm();
      const double u = len2 > 0 ? std::clamp((q - path[i].p).dot(seg) / len2, 0.0, 1.0) : 0.0;
      const Eigen::Vector3d x = path[i].p + u * seg;
      const double d2 = (q - x).squaredNorm();
      if (d2 < best) {
        best = d2;
        nearest = x;
        // Segments of a hover (rounding-level lengths) have no meaningful direction.
        tangent = len2 > 1e-8 ? Eigen::Vector3d(seg / std::sqrt(len2)) : Eigen::Vector3d::Zero();
      }
    }
    if (path.size() == 1) best = (q - nearest).squaredNorm();
    if (best > radius * radius) continue;
    ++res.observed_points;
    observed.insert(voxel_key(q, inv_voxel));
    const Eigen::Vector3d off = q - nearest;
    // Horizontal cross-track axis: perpendicular to the flight direction; for a hover or a
    // vertical climb, the lateral axis as seen from the sensor.
    Eigen::Vector3d side = up.cross(tangent);
    if (side.norm() < 0.3) side = up.cross(q - sensor_origin);
    if (side.head<2>().norm() > 1e-9) cross.push_back(off.dot(side.normalized()));
    if (std::abs(tangent.z()) < 0.7) vertical.push_back(off.z());  // steep climbs: vertical is along-track
  }

  // --- IoU with "don't care" voxels excluded from both sides.
  int inter = 0, clutter = 0;
  for (const auto& [key, lambda] : expected)
    if (lambda >= config_.min_expected) ++res.expected_voxels;
  for (const VoxelKey key : observed) {
    const auto it = expected.find(key);
    if (it == expected.end())
      ++clutter;
    else if (it->second >= config_.min_expected)
      ++inter;
  }
  res.observed_voxels = static_cast<int>(observed.size());
  const int uni = res.expected_voxels + clutter;
  res.iou = uni > 0 ? static_cast<double>(inter) / uni : 0.0;

  // --- Dimension check: the cloud's spread across the path against the target's size, widened by
  // the sensor's blur at the mean distance (footprint, angular and range noise; 5-95 % of a
  // Gaussian spans 3.3 sigma, 4 sigma leaves some slack).
  const double el = std::asin(std::clamp((path.front().p - sensor_origin).normalized().z(), -1.0, 1.0));
  const double blur_h = mean_dist * div_h + 4.0 * (sigma_r + mean_dist * sigma_a);
  const double blur_v = mean_dist * div_v + 4.0 * (mean_dist * sigma_a + sigma_r * std::abs(std::sin(el)));
  res.allowed_extent = Eigen::Vector3d(config_.dimension_tolerance * std::max(size.x(), size.y()) + blur_h,
                                       config_.dimension_tolerance * size.z() + blur_v, 0.0);
  const int min_pts = config_.min_dimension_points;
  res.observed_extent = Eigen::Vector3d(spread_5_95(cross), spread_5_95(vertical), 0.0);
  const bool cross_ok = static_cast<int>(cross.size()) >= min_pts && res.observed_extent.x() <= res.allowed_extent.x();
  const bool vert_ok = vertical.empty() || (static_cast<int>(vertical.size()) >= min_pts &&
                                            res.observed_extent.y() <= res.allowed_extent.y());
  res.dimensions_ok = cross_ok && vert_ok;
  res.oversized = (static_cast<int>(cross.size()) >= min_pts && res.observed_extent.x() > res.allowed_extent.x()) ||
                  (static_cast<int>(vertical.size()) >= min_pts && res.observed_extent.y() > res.allowed_extent.y());
  res.valid = res.iou > config_.iou_threshold && res.dimensions_ok;
  return res;
}

}  // namespace mavtrack
