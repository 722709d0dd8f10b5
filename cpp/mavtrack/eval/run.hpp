// Runs the tracker on a point source (a recording, or the simulator in closed loop with the
// keep-in-FoV yaw command applied) and collects what it emits.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/sim/scenario.hpp"
#include "mavtrack/tracker/guarded_tracker.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

/// Receives the tracker's output as it is produced (so writers can flush incrementally).
struct TrackSink {
  std::function<void(const Estimate&)> estimate;
  std::function<void(const ValidationResult&)> validation;
  std::function<void(const IntegrationDecision&)> decision;
  std::function<void(const Demotion&)> demotion;
  /// Called about every `progress_period_s` of sensor time with the current sensor time.
  std::function<void(TimeNs)> progress;
  double progress_period_s = 1.0;
};

struct RunStats {
  std::int64_t points_processed = 0;
  double processing_s = 0;  ///< wall time spent inside the tracker
  double total_s = 0;       ///< wall time of the whole run (reading/simulating included)
  TimeNs first_t = 0, last_t = 0;
  InputReport input;  ///< the input checks: points read, rejected by reason, clock resets
};

/// How a track starts at the recording's first point: at a known position (the MAV on its pad, a
/// cue from another sensor) or, without one, by searching the field of view for the MAV
/// (`--init auto`, Tracker::start_search).
struct TrackStart {
  std::optional<Eigen::Vector3d> position;  ///< world frame; none: search
};

/// The configuration a recording is tracked with: the user's, with the sensor model and mounting
/// the recording carries (they win over the configuration's). `mavtrack track` and `evaluate`
/// both use it.
TrackerConfig config_for_recording(TrackerConfig user, std::optional<SensorModel> sensor,
                                   std::optional<SensorPose> pose);

/// Starts `tracker` at the first point of `source` as `start` says, feeds it every chunk through
/// the input checks (GuardedTracker, with the tracker's `input` configuration) and forwards the
/// outputs to `sink`. `before_chunk` runs before each chunk is processed (odometry,
/// yaw commands). The outputs depend on the points alone, not on how `source` cuts them into
/// chunks.
RunStats run_tracker(PointSource& source, Tracker& tracker, const TrackSink& sink, const TrackStart& start,
                     const std::function<void(const PointChunk&)>& before_chunk = {});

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
