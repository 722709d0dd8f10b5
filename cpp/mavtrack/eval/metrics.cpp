#include "mavtrack/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavtrack {

Metrics score_track(const std::vector<TrackSample>& track, const Trajectory& truth, double t_begin, double t_end,
                    const MetricsOptions& opt) {
  Metrics m;
  if (truth.empty() || t_end <= t_begin) return m;
  // Accuracy: every non-lost estimate where the truth is known.
  double se = 0, sum = 0;
  for (const TrackSample& s : track) {
    const double t = ns_to_s(s.t);
    if (s.lost || t < t_begin || t > t_end || !truth.available(t)) continue;
    const double e = (s.p - truth.position(t)).norm();
    se += e * e;
    sum += e;
    m.max_error_m = std::max(m.max_error_m, e);
    ++m.estimates;
  }
  if (m.estimates > 0) {
    m.ate_rmse_m = std::sqrt(se / m.estimates);
    m.mean_error_m = sum / m.estimates;
  }
  // Persistence: on a fine grid, the latest estimate (extrapolated with its velocity) must be
  // fresh, not lost and within match_distance of the truth.
  std::size_t j = 0;
  int on = 0, total = 0, wrong = 0;
  bool was_on = false;
  for (double t = t_begin; t <= t_end + 1e-9; t += opt.grid_step) {
    if (!truth.available(t)) continue;
    ++total;
    while (j < track.size() && ns_to_s(track[j].t) <= t) ++j;
    bool is_on = false;
    if (j > 0) {
      const TrackSample& s = track[j - 1];
      const double age = t - ns_to_s(s.t);
      if (!s.lost && age <= opt.max_staleness) {
        is_on = (s.p + age * s.v - truth.position(t)).norm() <= opt.match_distance;
        if (!is_on) ++wrong;
      }
    }
    if (is_on) {
      ++on;
      if (m.first_lock_s < 0) m.first_lock_s = t;
    }
    if (was_on && !is_on) ++m.track_losses;
    was_on = is_on;
  }
  m.gt_duration_s = total * opt.grid_step;
  m.persistence = total > 0 ? static_cast<double>(on) / total : 0.0;
  m.false_track_s = wrong * opt.grid_step;
  return m;
}

ReturnBound score_returns(const std::vector<double>& return_times, const Trajectory& truth, double t_begin,
                          double t_end, const MetricsOptions& options) {
  ReturnBound b;
  b.returns = static_cast<std::int64_t>(return_times.size());
  std::vector<TrackSample> oracle;
  oracle.reserve(return_times.size() + 1);
  // It starts at the true start state (where a tracker given the start begins).
  if (truth.available(t_begin))
    oracle.push_back({s_to_ns(t_begin), truth.position(t_begin), truth.velocity(t_begin), false});
  for (const double t : return_times)
    if (truth.available(t)) oracle.push_back({s_to_ns(t), truth.position(t), truth.velocity(t), false});
  MetricsOptions unlimited = options;
  unlimited.max_staleness = std::numeric_limits<double>::infinity();
  b.oracle_persistence = score_track(oracle, truth, t_begin, t_end, unlimited).persistence;
  // Longest time since the last return, over the scored ground-truth time only.
  std::size_t j = 0;
  double last = t_begin, age = 0;
  for (double t = t_begin; t <= t_end + 1e-9; t += options.grid_step) {
    while (j < return_times.size() && return_times[j] <= t) last = return_times[j++];
    if (!truth.available(t)) continue;
    age = std::max(age, t - last);
  }
  b.longest_gap_s = age;
  return b;
}

}  // namespace mavtrack
