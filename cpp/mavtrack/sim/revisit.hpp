// Revisit statistics of a scan pattern: how often, and in what rhythm, beams fall on a small
// target at a fixed direction of the field of view (docs/SIMULATOR.md, "Revisit statistics").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mavtrack/sim/scan_pattern.hpp"

namespace mavtrack {

/// Timing of the hits on one fixed target, from the sorted times (seconds) of the beams that fell
/// on it during [0, duration).
///
/// A *pass* is a run of hits whose consecutive times differ by less than `pass_gap_s`. The
/// *intervals* are the times between consecutive hits, plus one wrap-around interval from the
/// last hit to the first one one window later (duration - last + first), so that the intervals
/// tile the window; a target never hit has one interval of the whole window. A *gap* is an
/// interval of at least `pass_gap_s` (the time between two passes).
struct HitTiming {
  int hits = 0;
  int passes = 0;
  std::vector<double> intervals;  ///< every interval, seconds (they sum to the window)
  double worst_gap_s = 0;         ///< the longest interval
  int frames = 0;                 ///< whole frames of `frame_s` in the window
  int empty_frames = 0;           ///< frames without a hit
};
HitTiming hit_timing(const std::vector<double>& hit_times, double duration_s, double pass_gap_s = 0.002,
                     double frame_s = 0.1);

/// Length-weighted quantile of intervals: the interval that contains a moment drawn uniformly
/// from the window has length <= the returned value with probability q.
double time_weighted_quantile(std::vector<double> intervals, double q);

struct RevisitOptions {
  double duration_s = 4.0;                   ///< window of the target statistics
  std::vector<double> target_deg{0.5, 1.0};  ///< target diameters (angular, beams as points)
  int directions = 300;                      ///< random target directions in the FoV
  std::uint64_t seed = 1;                    ///< of the directions
  double pass_gap_s = 0.002;
  double frame_s = 0.1;
};

/// Statistics of one target size over all directions.
struct TargetRevisit {
  double target_deg = 0;
  double hits_per_s = 0, passes_per_s = 0;             ///< means over the directions
  double gap_median_s = 0, gap_p95_s = 0;              ///< time-weighted, over all directions' intervals
  double worst_gap_median_s = 0, worst_gap_p95_s = 0;  ///< of the longest interval per direction
  double empty_frame_fraction = 0;                     ///< frames without a hit, over directions and frames
};

/// Target directions drawn uniformly (in solid angle) from the FoV of `spec`.
std::vector<Eigen::Vector3d> random_fov_directions(const SensorSpec& spec, int n, std::uint64_t seed);

/// Revisit statistics of `pattern` for every target size of `opt`, at `opt.directions` random
/// directions of the FoV.
std::vector<TargetRevisit> revisit_statistics(const ScanPattern& pattern, const RevisitOptions& opt);
/// The same at the given target directions (unit vectors, sensor frame).
std::vector<TargetRevisit> revisit_statistics(const ScanPattern& pattern, const RevisitOptions& opt,
                                              const std::vector<Eigen::Vector3d>& directions);

}  // namespace mavtrack
