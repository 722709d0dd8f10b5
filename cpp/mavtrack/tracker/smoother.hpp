// Fixed-interval smoothing of a recorded track: the constant-velocity filter's inputs are fused
// forwards again and a Rauch-Tung-Striebel pass runs backwards, so every state uses the
// measurements after it as well as those before. Offline only (recordings, evaluation): the
// online track cannot wait for the future. Across a restart of the filter nothing is carried.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "mavtrack/tracker/kalman_filter.hpp"
#include "mavtrack/tracker/track_state.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

/// A smoothed state and how far it lies from the measurements that pin it.
struct SmoothedState {
  KalmanState state;
  /// Time (s) since the segment's previous measurement (or its start), and until its next one
  /// (infinite after the last).
  double since_s = 0, until_s = std::numeric_limits<double>::infinity();
};

/// The smoothed state at each of `times` (ascending) given every event of `log`
/// (KalmanFilter::log()); nullopt for a time before the first start. Each time belongs to the
/// segment of the latest start at or before it. `accel_psd` must be the filter's.
std::vector<std::optional<SmoothedState>> smooth(const std::vector<FilterEvent>& log, const std::vector<TimeNs>& times,
                                                 double accel_psd);

/// `estimates` (time-ordered or not) with position, velocity and covariance replaced by the
/// smoothed state of `log`; status and the rest are kept, except that a lost estimate the
/// smoothed state pins from both sides (`track`'s lost rule) becomes coasting.
std::vector<Estimate> smooth_estimates(const std::vector<FilterEvent>& log, std::vector<Estimate> estimates,
                                       double accel_psd, const TrackState& track);

}  // namespace mavtrack
