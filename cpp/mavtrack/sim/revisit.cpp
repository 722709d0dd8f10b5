#include "mavtrack/sim/revisit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/random.hpp"

namespace mavtrack {

HitTiming hit_timing(const std::vector<double>& hit_times, double duration_s, double pass_gap_s, double frame_s) {
  HitTiming h;
  h.hits = static_cast<int>(hit_times.size());
  h.frames = std::max(0, static_cast<int>(std::floor(duration_s / frame_s + 1e-9)));
  std::vector<char> frame_hit(static_cast<std::size_t>(h.frames), 0);
  for (double t : hit_times) {
    const auto f = static_cast<std::size_t>(std::floor(t / frame_s + 1e-9));  // 0.3 / 0.1 is 2.99...
    if (f < frame_hit.size()) frame_hit[f] = 1;
  }
  h.empty_frames = h.frames - static_cast<int>(std::count(frame_hit.begin(), frame_hit.end(), 1));
  if (hit_times.empty()) {
    h.intervals.push_back(duration_s);
    h.worst_gap_s = duration_s;
    return h;
  }
  for (std::size_t i = 1; i < hit_times.size(); ++i) h.intervals.push_back(hit_times[i] - hit_times[i - 1]);
  h.intervals.push_back(duration_s - hit_times.back() + hit_times.front());
  // Passes: runs of hits closer than pass_gap_s; the wrap-around interval joins the last run to
  // the first when it is short, so a pass is never counted twice.
  int gaps = 0;
  for (double iv : h.intervals)
    if (iv >= pass_gap_s) ++gaps;
  h.passes = std::max(gaps, 1);
  h.worst_gap_s = *std::max_element(h.intervals.begin(), h.intervals.end());
  return h;
}

double time_weighted_quantile(std::vector<double> intervals, double q) {
  if (intervals.empty()) return 0.0;
  std::sort(intervals.begin(), intervals.end());
  const double total = std::accumulate(intervals.begin(), intervals.end(), 0.0);
  double acc = 0;
  for (double iv : intervals) {
    acc += iv;
    if (acc >= q * total) return iv;
  }
  return intervals.back();
}

std::vector<Eigen::Vector3d> random_fov_directions(const SensorSpec& spec, int n, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> out;
  const double el_lo = deg_to_rad(spec.fov_v_min_deg), el_hi = deg_to_rad(spec.fov_v_min_deg + spec.fov_v_deg);
  // Proposal: the elevation band (spinning) or a cap around +x that holds the whole FoV;
  // directions outside the FoV are rejected.
  const double max_el = std::max(std::abs(el_lo), std::abs(el_hi));
  const double cap =
      std::min(std::numbers::pi / 2, std::acos(std::cos(deg_to_rad(0.5 * spec.fov_h_deg)) * std::cos(max_el)) + 0.02);
  for (std::uint64_t k = 0; static_cast<int>(out.size()) < n; ++k) {
    const double u = uniform01(seed, k, 0x7e51ULL), w = uniform01(seed, k, 0x7e52ULL);
    Eigen::Vector3d d;
    if (spec.spinning) {
      const double z = std::sin(el_lo) + u * (std::sin(el_hi) - std::sin(el_lo));
      const double az = 2.0 * std::numbers::pi * w, r = std::sqrt(1.0 - z * z);
      d = {r * std::cos(az), r * std::sin(az), z};
    } else {
      const double c = 1.0 - u * (1.0 - std::cos(cap)), s = std::sqrt(1.0 - c * c);
      const double psi = 2.0 * std::numbers::pi * w;
      d = {c, s * std::cos(psi), s * std::sin(psi)};
    }
    if (spec.in_fov(d)) out.push_back(d);
  }
  return out;
}

std::vector<TargetRevisit> revisit_statistics(const ScanPattern& pattern, const RevisitOptions& opt) {
  return revisit_statistics(pattern, opt, random_fov_directions(pattern.spec(), opt.directions, opt.seed));
}

std::vector<TargetRevisit> revisit_statistics(const ScanPattern& pattern, const RevisitOptions& opt,
                                              const std::vector<Eigen::Vector3d>& dirs) {
  const SensorSpec& spec = pattern.spec();
  const std::size_t nd = dirs.size(), ns = opt.target_deg.size();
  std::vector<double> cx(nd), cy(nd), cz(nd);
  for (std::size_t j = 0; j < nd; ++j) {
    cx[j] = dirs[j].x();
    cy[j] = dirs[j].y();
    cz[j] = dirs[j].z();
  }
  // A beam hits a target of diameter D when it lies within D / 2 of the target's centre.
  std::vector<double> cos_r(ns);
  for (std::size_t k = 0; k < ns; ++k) cos_r[k] = std::cos(deg_to_rad(0.5 * opt.target_deg[k]));
  const double cos_any = *std::min_element(cos_r.begin(), cos_r.end());
  std::vector<std::vector<std::vector<double>>> hits(ns, std::vector<std::vector<double>>(nd));
  const auto n = static_cast<std::int64_t>(std::llround(opt.duration_s * spec.point_rate));
  std::vector<double> dot(nd);
  for (std::int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = pattern.direction(i);
    const double x = d.x(), y = d.y(), z = d.z();
    bool any = false;
    for (std::size_t j = 0; j < nd; ++j) {
      dot[j] = x * cx[j] + y * cy[j] + z * cz[j];
      any |= dot[j] >= cos_any;
    }
    if (!any) continue;
    const double t = static_cast<double>(i) / spec.point_rate;
    for (std::size_t j = 0; j < nd; ++j)
      for (std::size_t k = 0; k < ns; ++k)
        if (dot[j] >= cos_r[k]) hits[k][j].push_back(t);
  }
  std::vector<TargetRevisit> out;
  for (std::size_t k = 0; k < ns; ++k) {
    TargetRevisit r;
    r.target_deg = opt.target_deg[k];
    std::vector<double> intervals, worst;
    long frames = 0, empty = 0;
    double hit_sum = 0, pass_sum = 0;
    for (std::size_t j = 0; j < nd; ++j) {
      const HitTiming h = hit_timing(hits[k][j], opt.duration_s, opt.pass_gap_s, opt.frame_s);
      hit_sum += h.hits;
      pass_sum += h.passes;
      frames += h.frames;
      empty += h.empty_frames;
      intervals.insert(intervals.end(), h.intervals.begin(), h.intervals.end());
      worst.push_back(h.worst_gap_s);
    }
    const double dn = std::max<double>(1.0, static_cast<double>(nd));
    r.hits_per_s = hit_sum / dn / opt.duration_s;
    r.passes_per_s = pass_sum / dn / opt.duration_s;
    r.gap_median_s = time_weighted_quantile(intervals, 0.5);
    r.gap_p95_s = time_weighted_quantile(intervals, 0.95);
    std::sort(worst.begin(), worst.end());
    if (!worst.empty()) {
      // Nearest rank.
      auto q = [&](double f) {
        return worst[static_cast<std::size_t>(std::lround(f * static_cast<double>(worst.size() - 1)))];
      };
      r.worst_gap_median_s = q(0.5);
      r.worst_gap_p95_s = q(0.95);
    }
    r.empty_frame_fraction = frames > 0 ? static_cast<double>(empty) / static_cast<double>(frames) : 0.0;
    out.push_back(r);
  }
  return out;
}

}  // namespace mavtrack
