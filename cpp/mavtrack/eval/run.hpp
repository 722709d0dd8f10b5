// Evaluates a scenario: runs the tracker (run_tracker) on the simulator, in closed loop with the
// keep-in-FoV yaw command applied or not, collects what it emits and scores it.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/sim/scenario.hpp"
#include "mavtrack/tracker/run_tracker.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

/// Everything an evaluation of one scenario produces.
struct EvalResult {
  std::vector<Estimate> estimates;
  std::vector<ValidationResult> validations;
  std::vector<IntegrationDecision> decisions;
  std::vector<Demotion> demotions;
  Metrics metrics;
  /// The estimates smoothed over the whole run (Tracker::smoothed: offline, each state given the
  /// measurements after it too) and their metrics.
  std::vector<Estimate> smoothed;
  Metrics smoothed_metrics;
  RunStats stats;
  double validated_fraction = 0;      ///< fraction of validation windows that passed
  ReturnBound return_bound;           ///< what the scan pattern delivered on the MAV
  std::optional<GroundPlane> ground;  ///< the ground plane the tracker used (Tracker::ground_plane)
};

struct EvalOptions {
  /// Closed loop: apply the tracker's yaw-rate command to the simulated robot (and give the
  /// tracker its odometry), as the ROS node does live. Off, the evaluation is exactly what
  /// `mavtrack simulate` then `mavtrack track` give.
  bool keep_in_fov = false;
  /// Start without the true start state (Tracker::start_search) instead of with it.
  bool auto_init = false;
  MetricsOptions metrics;
  std::function<void(TimeNs)> progress;
};

/// The configuration a user tracking the scenario's recording writes: the known MAV's size over
/// `base`, then the recording's sensor model and mounting (config_for_recording). Nothing else of
/// the scenario (the ground height above all) reaches the tracker.
TrackerConfig config_for_scenario(const Scenario& scenario, TrackerConfig base);

/// Where a user starts the scenario's track: the MAV's true position at the start (as the paper
/// assumes; no velocity, as with `track --init X,Y,Z`) or, with auto_init, nowhere (search).
TrackStart start_for_scenario(const Scenario& scenario, bool auto_init);

/// Simulates `scenario` and tracks it exactly as `mavtrack simulate` then `mavtrack track` would
/// (config_for_scenario, start_for_scenario), or in closed loop with keep_in_fov, and scores the
/// track against the ground truth. `config` is the user's configuration (`--config`).
EvalResult evaluate(const Scenario& scenario, const TrackerConfig& config, const EvalOptions& options = {});

/// Converts estimates to the samples the metrics score.
std::vector<TrackSample> track_samples(const std::vector<Estimate>& estimates);

}  // namespace mavtrack
