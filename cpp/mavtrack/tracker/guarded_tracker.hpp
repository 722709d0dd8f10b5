// A Tracker fed through a PointGuard (tracker/point_guard.hpp): the one way the front ends
// (run_tracker, the ROS node) give points to the tracker. It starts the track at the first point
// that passes the checks, and after a clock reset starts it again at the new segment's first
// point from the track's last state (or searches when the track was lost). Segments lie end to
// end on the tracker's clock, so the tracker and its smoother only ever see time move forwards;
// every output is given back on the sensor's clock. Eigen and std only.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "mavtrack/tracker/point_guard.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {

/// A stretch of the stream between clock resets.
struct InputSegment {
  TimeNs first_t = 0, last_t = 0;  ///< sensor times of its first and last point tracked
  TimeNs offset = 0;               ///< tracker time minus sensor time (0 for the first segment)
  TimeNs tracker_begin = 0;        ///< its start on the tracker's clock
  std::size_t first_estimate = 0;  ///< index of its first estimate among all the run emitted
  bool searched = false;           ///< started by a search (no track, or a lost one, at the reset)
};

/// What the input checks did in a run.
struct InputReport {
  InputCounts counts;
  std::vector<ClockReset> resets;
  std::vector<InputSegment> segments;  ///< one more than the resets once the first point passed
  /// The sensor time of a time on the tracker's clock.
  TimeNs to_sensor(TimeNs tracker_t) const;
  /// Fraction of the points read that were rejected (0 when none was read).
  double rejected_fraction() const;
};

class GuardedTracker {
 public:
  /// `start`: the MAV's world position at the first point (Tracker::initialize); none: search
  /// for it (Tracker::start_search).
  GuardedTracker(Tracker& tracker, const InputConfig& config, std::optional<Eigen::Vector3d> start);
  GuardedTracker(const GuardedTracker&) = delete;
  GuardedTracker& operator=(const GuardedTracker&) = delete;

  void process(const PointChunk& chunk);
  /// Ends the stream: the held points are tracked, then Tracker::finish.
  void finish();

  /// The tracker's outputs since the last call, on the sensor's clock.
  std::vector<Estimate> take_estimates();
  std::vector<ValidationResult> take_validations();
  std::vector<IntegrationDecision> take_decisions();
  std::vector<Demotion> take_demotions();

  bool started() const { return !report_.segments.empty(); }
  std::int64_t points_tracked() const { return guard_.counts().passed; }
  /// The checks' counts, resets and segments so far.
  const InputReport& report();

 private:
  void track(std::span<const Point> points);
  void restart(const ClockReset& reset);
  void pull();

  Tracker& tracker_;
  std::optional<Eigen::Vector3d> start_;
  InputReport report_;
  std::vector<Point> shifted_;
  std::optional<Estimate> last_;  // the latest estimate, on the tracker's clock
  std::size_t estimates_out_ = 0;
  std::vector<Estimate> estimates_;
  std::vector<ValidationResult> validations_;
  std::vector<IntegrationDecision> decisions_;
  std::vector<Demotion> demotions_;
  PointGuard guard_;  // last: its callbacks use the members above
};

/// Tracker::smoothed for the `estimates` of a guarded run (every one it emitted, in that order,
/// on the sensor clock): each segment smoothed on its own.
std::vector<Estimate> smoothed(const Tracker& tracker, std::vector<Estimate> estimates, const InputReport& input);

}  // namespace mavtrack
