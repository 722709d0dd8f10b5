#include "mavtrack/tracker/acquisition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/tracker/extraction.hpp"

namespace mavtrack {
namespace {
// Detections kept per candidate (the path test uses the newest confirm_detections).
constexpr std::size_t kMaxDetections = 16;
// Voxel coordinates are packed 21 bits per axis: +-1 million voxels covers any range searched.
constexpr std::int64_t kOffset = 1 << 20;

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kOffset) << 42) | (static_cast<std::uint64_t>(y + kOffset) << 21) |
         static_cast<std::uint64_t>(z + kOffset);
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}
}  // namespace

Acquirer::Acquirer(const AcquisitionConfig& config, const Eigen::Vector3d& target_size, double max_speed,
                   double max_accel, const SensorNoise& noise)
    : config_(config),
      size_(target_size),
      half_diag_(0.5 * target_size.norm()),
      // Points of one MAV always link (26-neighbour voxels): a voxel of its half diagonal joins
      // any two returns less than that apart, and never bridges more than ~3.5 of them.
      voxel_(std::max(0.05, half_diag_)),
      max_speed_(max_speed),
      max_accel_(max_accel),
      noise_(noise) {}

double Acquirer::point_sigma(double distance) const {
  return std::hypot(noise_.range_sigma, distance * noise_.angular_sigma);
}

void Acquirer::cluster(std::span<const WorldPoint> points, const Eigen::Vector3d& sensor_origin) {
  clusters_.clear();
  keyed_.clear();
  const double r2 = config_.max_range * config_.max_range;
  const double inv = 1.0 / voxel_;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].p.cast<double>();
    if (points[i].background || (p - sensor_origin).squaredNorm() > r2) continue;
    keyed_.emplace_back(
        pack(static_cast<std::int64_t>(std::floor(p.x() * inv)), static_cast<std::int64_t>(std::floor(p.y() * inv)),
             static_cast<std::int64_t>(std::floor(p.z() * inv))),
        i);
  }
  if (keyed_.empty()) return;
  std::sort(keyed_.begin(), keyed_.end());
  // Occupied voxels (runs of equal keys), joined with their 26 neighbours by union-find.
  std::vector<std::size_t> run_start;
  for (std::size_t i = 0; i < keyed_.size(); ++i)
    if (i == 0 || keyed_[i].first != keyed_[i - 1].first) run_start.push_back(i);
  const std::size_t voxels = run_start.size();
  std::vector<int> parent(voxels);
  std::iota(parent.begin(), parent.end(), 0);
  auto voxel_of = [&](std::uint64_t key) -> std::ptrdiff_t {
    const auto it = std::lower_bound(run_start.begin(), run_start.end(), key,
                                     [&](std::size_t s, std::uint64_t k) { return keyed_[s].first < k; });
    return it != run_start.end() && keyed_[*it].first == key ? it - run_start.begin() : -1;
  };
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
  for (std::size_t v = 0; v < voxels; ++v) {
    const std::uint64_t key = keyed_[run_start[v]].first;
    const auto x = static_cast<std::int64_t>(key >> 42) - kOffset,
               y = static_cast<std::int64_t>((key >> 21) & kMask) - kOffset,
               z = static_cast<std::int64_t>(key & kMask) - kOffset;
    // Half the neighbourhood suffices: the other half finds this voxel.
    for (int dx = 0; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0))) continue;
          const std::ptrdiff_t u = voxel_of(pack(x + dx, y + dy, z + dz));
          if (u < 0) continue;
          const int a = find_root(parent, static_cast<int>(v)), b = find_root(parent, static_cast<int>(u));
          if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
  }
  label_.assign(voxels, -1);
  for (std::size_t v = 0; v < voxels; ++v) {
    const int root = find_root(parent, static_cast<int>(v));
    int& l = label_[static_cast<std::size_t>(root)];
    if (l < 0) {
      l = static_cast<int>(clusters_.size());
      clusters_.emplace_back();
    }
    Cluster& c = clusters_[static_cast<std::size_t>(l)];
    const std::size_t end = v + 1 < voxels ? run_start[v + 1] : keyed_.size();
    for (std::size_t i = run_start[v]; i < end; ++i) c.members.push_back(keyed_[i].second);
  }
  for (Cluster& c : clusters_) {
    std::sort(c.members.begin(), c.members.end());  // time order
    double t = 0;
    for (std::size_t i : c.members) {
      c.c += points[i].p.cast<double>();
      t += static_cast<double>(points[i].t - points[c.members.front()].t);
    }
    c.n = static_cast<int>(c.members.size());
    c.c /= c.n;
    c.t = points[c.members.front()].t + static_cast<TimeNs>(t / c.n);
  }
}

double Acquirer::radius(const Cluster& c, std::span<const WorldPoint> points, const Eigen::Vector3d& v) const {
  double r2 = 0;
  for (std::size_t i : c.members) {
    const Eigen::Vector3d q = points[i].p.cast<double>() - v * ns_to_s(points[i].t - c.t) - c.c;
    r2 = std::max(r2, q.squaredNorm());
  }
  return std::sqrt(r2);
}

Acquirer::Fit Acquirer::fit(const Candidate& k, TimeNs t) {
  Fit f;
  const std::size_t n = k.dets.size();
  double tm = 0;
  Eigen::Vector3d pm = Eigen::Vector3d::Zero();
  for (const Detection& d : k.dets) {
    tm += ns_to_s(d.t - t);
    pm += d.p;
  }
  tm /= static_cast<double>(n);
  pm /= static_cast<double>(n);
  double stt = 0;
  Eigen::Vector3d spt = Eigen::Vector3d::Zero();
  for (const Detection& d : k.dets) {
    const double dt = ns_to_s(d.t - t) - tm;
    stt += dt * dt;
    spt += dt * (d.p - pm);
  }
  if (stt > 1e-9) f.v = spt / stt;
  f.p = pm - f.v * tm;
  double sse = 0;
  for (const Detection& d : k.dets) sse += (d.p - (f.p + f.v * ns_to_s(d.t - t))).squaredNorm();
  f.rms = std::sqrt(sse / static_cast<double>(n));
  return f;
}

std::optional<AcquisitionLock> Acquirer::step(std::span<const WorldPoint> points, TimeNs t_end,
                                              const Eigen::Vector3d& sensor_origin, const DensityModel& density) {
  const double max_gap = config_.max_gap_s;
  std::erase_if(candidates_, [&](const Candidate& k) { return ns_to_s(t_end - k.dets.back().t) > max_gap; });
  cluster(points, sensor_origin);

  // Loose per-cluster tests: enough returns, no bigger than the MAV smeared by its top speed over
  // the window, isolated (the extractor's size test against every foreground return nearby).
  std::vector<std::size_t> mav_like;
  for (std::size_t i = 0; i < clusters_.size(); ++i) {
    const Cluster& c = clusters_[i];
    if (c.n < config_.min_points) continue;
    const double d = (c.c - sensor_origin).norm();
    const double sigma = point_sigma(d);
    const double blur = 0.5 * max_speed_ * config_.window_s;
    if (radius(c, points, Eigen::Vector3d::Zero()) > half_diag_ + config_.size_tolerance + 3 * sigma + blur) continue;
    const double rc = 2 * half_diag_ + 3 * sigma;
    int inside = 0, twice = 0;
    for (const WorldPoint& wp : points) {
      const double q2 = (wp.p.cast<double>() - c.c).squaredNorm();
      inside += !wp.background && q2 <= rc * rc;
      twice += q2 <= 4 * rc * rc;
    }
    if (!is_mav_sized(inside, twice)) continue;
    mav_like.push_back(i);
  }

  // Nearest-first association of clusters with candidates, inside a gate the candidate's motion
  // allows.
  struct Pair {
    double d;
    std::size_t k, c;
  };
  std::vector<Pair> pairs;
  std::vector<Fit> fits(candidates_.size());
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    const Candidate& cand = candidates_[k];
    fits[k] = cand.dets.size() >= 2 ? fit(cand, t_end) : Fit{cand.dets.back().p, Eigen::Vector3d::Zero(), 0};
    for (std::size_t c : mav_like) {
      const Cluster& cl = clusters_[c];
      const double dt = ns_to_s(cl.t - cand.dets.back().t);
      if (dt <= 0) continue;
      const double sigma = point_sigma((cl.c - sensor_origin).norm());
      const Eigen::Vector3d pred = fits[k].p + fits[k].v * ns_to_s(cl.t - t_end);
      const double gate = cand.dets.size() >= 2 ? half_diag_ + 3 * sigma + 0.05 + 0.5 * max_accel_ * dt * dt
                                                : half_diag_ + 3 * sigma + 0.05 + max_speed_ * dt;
      const double dist = (cl.c - pred).norm();
      if (dist <= gate) pairs.push_back({dist, k, c});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  // Tight tests with the candidate's velocity: the MAV's size once its blur is removed, and no more
  // returns than a MAV at this range gives.
  auto fits_mav = [&](const Cluster& cl, const Eigen::Vector3d& v) {
    const double d = (cl.c - sensor_origin).norm();
    const double expected = density.expected_points(d, config_.window_s, 0.0);
    return radius(cl, points, v) <= half_diag_ + config_.size_tolerance + 3 * point_sigma(d) &&
           cl.n <= config_.max_count_ratio * std::max(expected, 1.0);
  };
  std::vector<char> updated(candidates_.size(), 0);
  for (const Pair& pr : pairs) {
    Cluster& cl = clusters_[pr.c];
    if (cl.used || updated[pr.k]) continue;
    cl.used = true;
    updated[pr.k] = 1;
    Candidate& cand = candidates_[pr.k];
    const Eigen::Vector3d v = cand.dets.size() >= 2 ? fits[pr.k].v : Eigen::Vector3d::Zero();
    cand.dets.push_back({cl.t, cl.c, fits_mav(cl, v)});
    if (cand.dets.size() > kMaxDetections) cand.dets.erase(cand.dets.begin());
  }
  for (std::size_t c : mav_like) {
    const Cluster& cl = clusters_[c];
    if (!cl.used) candidates_.push_back({{{cl.t, cl.c, fits_mav(cl, Eigen::Vector3d::Zero())}}});
  }

  // Confirmation: at least confirm_detections detections, all but one in five of the MAV's size,
  // spanning at least min_travel along a constant-velocity path.
  std::optional<AcquisitionLock> best;
  double best_rms = 0;
  for (const Candidate& cand : candidates_) {
    const auto n = static_cast<std::ptrdiff_t>(cand.dets.size());
    if (n < std::max(config_.confirm_detections, 2)) continue;
    const auto fitting = std::count_if(cand.dets.begin(), cand.dets.end(), [](const Detection& d) { return d.fits; });
    if (fitting < n - std::max<std::ptrdiff_t>(1, n / 5)) continue;
    if ((cand.dets.back().p - cand.dets.front().p).norm() < config_.min_travel) continue;
    const Fit f = fit(cand, t_end);
    if (f.rms > config_.max_residual + 0.5 * half_diag_) continue;
    if (!best || f.rms < best_rms) {
      best = AcquisitionLock{t_end, f.p, f.v, static_cast<int>(n)};
      best_rms = f.rms;
    }
  }
  return best;
}

}  // namespace mavtrack
