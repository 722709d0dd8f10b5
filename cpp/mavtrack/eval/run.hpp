// Runs the tracker on a point source (a recording, or the simulator in closed loop with the
// keep-in-FoV yaw command applied) and collects what it emits.
#pragma once

#include <functional>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/sim/scenario.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

/// Receives the tracker's output as it is produced (so writers can flush incrementally).
struct TrackSink {
  std::function<void(const Estimate&)> estimate;
  std::function<void(const ValidationResult&)> validation;
  std::function<void(const IntegrationDecision&)> decision;
  /// Called about every `progress_period_s` of sensor time with the current sensor time.
  std::function<void(TimeNs)> progress;
  double progress_period_s = 1.0;
};

struct RunStats {
  std::int64_t points_processed = 0;
  double processing_s = 0;  ///< wall time spent inside the tracker
  double total_s = 0;       ///< wall time of the whole run (reading/simulating included)
  TimeNs first_t = 0, last_t = 0;
};

/// Feeds every chunk of `source` to `tracker`, forwarding the outputs to `sink`.
/// `before_chunk` runs before each chunk is processed (odometry, yaw commands).
RunStats run_tracker(PointSource& source, Tracker& tracker, const TrackSink& sink,
                     const std::function<void(const PointChunk&)>& before_chunk = {});

/// Everything an evaluation of one scenario produces.
struct EvalResult {
  std::vector<Estimate> estimates;
  std::vector<ValidationResult> validations;
  std::vector<IntegrationDecision> decisions;
  Metrics metrics;
  /// The estimates smoothed over the whole run (Tracker::smoothed: offline, each state given the
  /// measurements after it too) and their metrics.
  std::vector<Estimate> smoothed;
  Metrics smoothed_metrics;
  RunStats stats;
  double validated_fraction = 0;  ///< fraction of validation windows that passed
  ReturnBound return_bound;       ///< what the scan pattern delivered on the MAV
};

struct EvalOptions {
  bool keep_in_fov = true;  ///< apply the tracker's yaw-rate command to the simulated robot
  /// Start without the true start state (Tracker::start_search) instead of with it.
  bool auto_init = false;
  MetricsOptions metrics;
  std::function<void(TimeNs)> progress;
};

/// Tracker configuration for a scenario: the scenario's target size, sensor, mounting and ground
/// height over `base` (the user's configuration).
TrackerConfig config_for_scenario(const Scenario& scenario, TrackerConfig base);

/// Simulates `scenario`, tracks it (initialised with the true start position and velocity, as the
/// paper assumes, or searching for the MAV with auto_init) and scores the track against the
/// ground truth.
EvalResult evaluate(const Scenario& scenario, const TrackerConfig& config, const EvalOptions& options = {});

/// Converts estimates to the samples the metrics score.
std::vector<TrackSample> track_samples(const std::vector<Estimate>& estimates);

}  // namespace mavtrack
