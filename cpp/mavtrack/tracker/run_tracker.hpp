// Runs the tracker on a point source (a recording, a bag, the simulator) and forwards what it
// emits: the loop `mavtrack track`, the bag tracking and the evaluation share.
#pragma once

#include <functional>
#include <optional>

#include "mavtrack/core/point.hpp"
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

}  // namespace mavtrack
