// The LF stream: the fused states of the last windows, validated against the point cloud about
// once per lf_period_s (TrajectoryValidator); its verdicts set the track's confidence and count
// the rejections that demote a false track.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/tracker_config.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

class LfValidation {
 public:
  LfValidation(const TrackerConfig& config, const DensityModel& density);

  /// A new track: confidence back to its prior, no rejections.
  void start();
  /// A fused state of the track.
  void record(const StateSample& s) { history_.push_back(s); }
  /// Forgets the states: a track found again is judged on its own states only.
  void clear_states() { history_.clear(); }
  /// Forgets states too old for any later window.
  void trim(TimeNs t);

  /// Validates the states of [t_end - lf_window_s, t_end) against `points` (the window's cloud)
  /// seen from `origin`; none with too few states.
  std::optional<ValidationResult> validate(TimeNs t_end, std::span<const WorldPoint> points,
                                           const Eigen::Vector3d& origin);
  /// Enough rejections in a row (validator.demote_after) to demote the track.
  bool demote_now() const;
  /// The rejections are acted on: the run starts anew.
  void reset_rejections() { failed_ = 0; }

  double confidence() const { return confidence_; }
  /// Oversized rejections in a row since the last pass, and the start of the first one's window.
  int failed() const { return failed_; }
  TimeNs failing_since() const { return failing_since_; }

 private:
  const TrackerConfig* config_;
  TrajectoryValidator validator_;
  std::vector<StateSample> history_;
  double confidence_ = 0.5;
  int failed_ = 0;
  TimeNs failing_since_ = 0;
};

}  // namespace mavtrack
