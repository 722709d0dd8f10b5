// Adaptive choice of each stream's next integration time from the expected point density.
#pragma once

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {

/// One choice of an integration time, as reported by Tracker::take_decisions().
struct IntegrationDecision {
  TimeNs t = 0;  ///< start of the frame the choice applies to
  StreamId stream = StreamId::hf;
  double integration_s = 0;
  double expected_points = 0;  ///< density model's count for that integration time
  double distance = 0, speed = 0;
  bool density_reached = false;  ///< expected count >= min_points x safety within the limits
  bool blur_limited = false;     ///< the HF blur bound capped the integration time
};

class IntegrationPolicy {
 public:
  IntegrationPolicy(const TrackerConfig& config, const DensityModel& density);

  /// HF: the shortest I in [hf.min, hf.max] whose expected count reaches hf.min_points x safety,
  /// while speed x I stays below blur_fraction x the MAV's smallest horizontal size. When the
  /// count is unreachable, the largest I allowed.
  IntegrationDecision hf(double distance, double speed) const;
  /// MF: the shortest I in [mf.min, mf.max] reaching mf.min_points x safety, else mf.max.
  IntegrationDecision mf(double distance, double speed) const;

 private:
  IntegrationDecision choose(StreamId id, const StreamLimits& lim, double max_s, double distance, double speed) const;

  const TrackerConfig* config_;
  const DensityModel* density_;
};

}  // namespace mavtrack
