#include "baseline.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <limits>

namespace mavtrack::bench {
namespace {

std::span<const Point> slice(std::span<const Point> points, TimeNs from, TimeNs to) {
  const auto lo = std::partition_point(points.begin(), points.end(), [&](const Point& p) { return p.t < from; });
  const auto hi = std::partition_point(lo, points.end(), [&](const Point& p) { return p.t < to; });
  return points.subspan(static_cast<std::size_t>(lo - points.begin()), static_cast<std::size_t>(hi - lo));
}

class OnePass : public Pipeline {
 public:
  explicit OnePass(const BaselineConfig& c)
      : T_(c.sensor_pose.to_world(0.0).cast<float>()), min_range_(static_cast<float>(c.min_range)) {}
  FrameResult extract(std::span<const Point> frame, const Eigen::Vector3d& centre, double radius, double z_lo,
                      double z_hi) override {
    // The same float arithmetic as the PCL pipeline: transform, height limits, squared distance.
    const Eigen::Vector3f c = centre.cast<float>();
    const float r2 = static_cast<float>(radius * radius), lo = static_cast<float>(z_lo), hi = static_cast<float>(z_hi);
    const Eigen::Matrix3f R = T_.linear();
    const Eigen::Vector3f t = T_.translation();
    FrameResult out;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Point& p : frame) {
      if (!(p.xyz.x() >= min_range_)) continue;
      const Eigen::Vector3f w = R * p.xyz + t;
      if (!(w.z() >= lo && w.z() <= hi)) continue;
      ++out.filtered;
      if ((w - c).squaredNorm() <= r2) {
        sum += w.cast<double>();
        ++out.neighbours;
      }
    }
    out.found = out.neighbours > 0;
    if (out.found) out.centroid = sum / out.neighbours;
    return out;
  }

 private:
  Eigen::Isometry3f T_;
  float min_range_;
};

}  // namespace

std::unique_ptr<Pipeline> make_one_pass_pipeline(const BaselineConfig& config) {
  return std::make_unique<OnePass>(config);
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

BaselineRun run_baseline(std::span<const Point> points, std::span<const Frame> frames, const BaselineConfig& config,
                         TimeNs t0, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, Pipeline& pipe) {
  BaselineRun run;
  run.frames.reserve(frames.size());
  run.track.reserve(frames.size());
  const double cpu0 = thread_cpu_s();
  const double half_diag = 0.5 * config.target_size.norm();
  // State: position p at time tp, velocity v; velocity from fixes at least kVelocityBaseS apart.
  constexpr double kVelocityBaseS = 0.1, kLostAfterS = 1.0;
  Eigen::Vector3d p = p0, v = v0, anchor = p0;
  TimeNs tp = t0, t_anchor = t0, last_fix = t0;
  for (const Frame& f : frames) {
    BaselineFrame bf;
    bf.frame = f;
    const TimeNs t_mid = f.from + (f.to - f.from) / 2;
    const double integration_s = ns_to_s(f.to - f.from);
    bf.centre = p + v * ns_to_s(t_mid - tp);
    bf.radius = half_diag + 0.5 * v.norm() * integration_s + config.radius_margin;
    // The ground is removed; everything above it goes into the search (walls, columns, people).
    bf.z_lo = config.ground_z + config.ground_margin;
    bf.z_hi = std::numeric_limits<float>::max();
    const double c0 = thread_cpu_s();
    const auto w0 = std::chrono::steady_clock::now();
    const std::span<const Point> frame = slice(points, f.from, f.to);
    bf.frame_points = frame.size();
    bf.result = pipe.extract(frame, bf.centre, bf.radius, bf.z_lo, bf.z_hi);
    bf.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    bf.cpu_s = thread_cpu_s() - c0;
    // A fix older than the state (an MF frame's centre lies behind the last HF fix) adds nothing.
    if (bf.result.found && t_mid > tp) {
      p = bf.result.centroid;
      tp = t_mid;
      last_fix = t_mid;
      if (ns_to_s(t_mid - t_anchor) >= kVelocityBaseS) {
        v = (p - anchor) / ns_to_s(t_mid - t_anchor);
        anchor = p;
        t_anchor = t_mid;
      }
    }
    run.track.push_back({f.to, p + v * ns_to_s(f.to - tp), v, ns_to_s(f.to - last_fix) > kLostAfterS});
    run.frames.push_back(bf);
  }
  run.cpu_s = thread_cpu_s() - cpu0;
  return run;
}

Agreement compare(std::span<const Point> points, const BaselineRun& run, Pipeline& pipe) {
  Agreement a;
  for (const BaselineFrame& bf : run.frames) {
    const FrameResult r =
        pipe.extract(slice(points, bf.frame.from, bf.frame.to), bf.centre, bf.radius, bf.z_lo, bf.z_hi);
    ++a.compared;
    if (r.found != bf.result.found || r.neighbours != bf.result.neighbours) ++a.mismatched;
    if (r.found && bf.result.found) a.max_diff_m = std::max(a.max_diff_m, (r.centroid - bf.result.centroid).norm());
  }
  return a;
}

}  // namespace mavtrack::bench
