// Adaptive choice of each stream's next integration time from the expected point density.
#pragma once

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

/// Integration-time range and the point count one frame of a stream must reach.
struct StreamLimits {
  double min_integration_s = 0.010;
  double max_integration_s = 0.050;
  int min_points = 4;
  friend bool operator==(const StreamLimits&, const StreamLimits&) = default;
};

struct StreamsConfig {
  StreamLimits hf{0.010, 0.050, 4};   ///< paper: reliable high-speed tracking needs >= 4 points
  StreamLimits mf{0.050, 0.200, 20};  ///< paper: >= 20 points at medium frequency
  double lf_window_s = 2.0;           ///< LF validation window, within the paper's 1-5 s
  double lf_period_s = 1.0;           ///< validation about once per second
  /// Expected count must reach min_points x this factor: Poisson scatter of a count of ~6 is
  /// ~40 %, so 1.5 keeps most frames above the minimum.
  double density_safety = 1.5;
  /// HF motion blur (speed x I) must stay below this fraction of the MAV's smallest horizontal size.
  double blur_fraction = 0.5;
  friend bool operator==(const StreamsConfig&, const StreamsConfig&) = default;
};

class IntegrationPolicy {
 public:
  IntegrationPolicy(const StreamsConfig& config, const Eigen::Vector3d& target_size, const DensityModel& density);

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

  const StreamsConfig* config_;
  Eigen::Vector3d size_;
  const DensityModel* density_;
};

}  // namespace mavtrack
