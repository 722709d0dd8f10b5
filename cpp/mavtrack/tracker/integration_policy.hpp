// Adaptive choice of each stream's next integration time from the expected point density.
#pragma once

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/tracker_config.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

class IntegrationPolicy {
 public:
  IntegrationPolicy(const TrackerConfig& config, const DensityModel& density);

  /// HF: the shortest I in [hf.min, hf.max] whose expected count reaches hf.min_points x safety,
  /// while speed x I stays below blur_fraction x the MAV's smallest horizontal size. When the
  /// count is unreachable, the largest I allowed.
  IntegrationDecision hf(double distance, double speed) const;
  /// MF: the shortest I in [mf.min, mf.max] reaching mf.min_points x safety, else mf.max.
  IntegrationDecision mf(double distance, double speed) const;
  /// Fixed rate (the paper's baseline): the stream's own integration time, with the count the
  /// density model expects for it.
  IntegrationDecision fixed(StreamId id, double integration_s, int min_points, double distance, double speed) const;

 private:
  IntegrationDecision choose(StreamId id, const StreamLimits& lim, double max_s, double distance, double speed) const;

  const TrackerConfig* config_;
  const DensityModel* density_;
};

}  // namespace mavtrack
