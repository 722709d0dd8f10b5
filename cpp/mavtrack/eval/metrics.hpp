// Scores a track against simulator ground truth.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/trajectory.hpp"

namespace mavtrack {

/// One reported track position, as the metrics see it.
struct TrackSample {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  bool lost = false;  ///< the tracker declared the track lost: the position is not a claim
};

struct MetricsOptions {
  double match_distance = 0.3;  ///< a track within this of the truth counts as "on target" (m)
  double max_staleness = 0.25;  ///< an estimate older than this no longer covers a time (s)
  double grid_step = 0.01;      ///< time step of the persistence integral (s)
};

struct Metrics {
  double ate_rmse_m = 0;  ///< RMSE of non-lost estimates vs truth (gaps excluded)
  double max_error_m = 0;
  double mean_error_m = 0;
  double persistence = 0;    ///< fraction of ground-truth time with a non-lost track within match_distance
  int track_losses = 0;      ///< times the track went from on target to off target / lost
  double gt_duration_s = 0;  ///< ground-truth time scored (gaps excluded)
  int estimates = 0;         ///< non-lost estimates scored
  double first_lock_s = -1;  ///< first time (s) on target; -1 when never
  /// Ground-truth time (s) during which a fresh, non-lost track claimed a position off target:
  /// a false position (following clutter or a distractor, or coasting through an occlusion).
  double false_track_s = 0;
};

/// What the sensor delivered on the MAV, whatever tracks it.
struct ReturnBound {
  std::int64_t returns = 0;  ///< returns on the MAV
  /// Longest time (s) since the last return on the MAV, over the scored ground-truth times.
  double longest_gap_s = 0;
  /// Persistence of an oracle that starts at the true state, knows the true position and velocity
  /// at each return on the MAV and extrapolates them at constant velocity until the next one (no
  /// staleness limit). A tracker holds at best the true state after a return and predicts with a
  /// motion model in between, so this is what the scan pattern leaves a constant-velocity tracker
  /// to reach; a tracker exceeds it only where a smoothed velocity happens to extrapolate better
  /// than the true one.
  double oracle_persistence = 0;
};

/// The return bound of the times (s, ascending) of the returns on the MAV over [t_begin, t_end]
/// (`returns` is their count).
ReturnBound score_returns(const std::vector<double>& return_times, const Trajectory& truth, double t_begin,
                          double t_end, const MetricsOptions& options = {});

/// Scores `track` (time-ordered) against `truth` over [t_begin, t_end] seconds.
Metrics score_track(const std::vector<TrackSample>& track, const Trajectory& truth, double t_begin, double t_end,
                    const MetricsOptions& options = {});

}  // namespace mavtrack
