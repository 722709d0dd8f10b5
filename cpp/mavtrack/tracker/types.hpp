// What the tracker takes in and emits: world points, track states, estimates and demotions.
#pragma once

#include <Eigen/Core>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

enum class TrackerMode { adaptive, fixed };
enum class TrackStatus { tracking, coasting, lost };
enum class StreamId { hf, mf, lf };

/// A prefiltered return in the world frame, as the streams' windows hold it.
struct WorldPoint {
  Eigen::Vector3f p;
  TimeNs t;
  /// At a learned static surface (BackgroundModel): never part of the MAV, but still evidence
  /// that a cluster continues beyond the MAV's size.
  bool background = false;
  /// In front of a learned static surface by less than the pulse length: possibly a mixed return
  /// of a beam partly on the MAV and partly on that surface, with a depth anywhere in between.
  bool mixed = false;
  /// Above the ground cut by less than its margin again: a return of the ground's noise tail as
  /// likely as of a MAV (docs/TRACKER.md, ground removal).
  bool ground_noise = false;
};

/// One fused state of the track (world frame), as the LF validation reads the path.
struct StateSample {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// One output state of the track (world frame).
struct Estimate {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p = Eigen::Matrix3d::Identity();
  double sigma = 0;  ///< sqrt of the largest eigenvalue of cov_p (m)
  TrackStatus status = TrackStatus::lost;
  StreamId stream = StreamId::hf;  ///< the stream whose frame produced this estimate
  int points = 0;                  ///< points of that frame's MAV cluster (0: no measurement)
  double integration_s = 0;        ///< that frame's integration time
  double confidence = 0;           ///< 0..1: track state and LF validation verdicts
  /// LF validations that rejected this track as oversized in a row, since the last that passed
  /// (validator.demote_after of them demote it): > 0 marks an estimate as suspect.
  int failed_validations = 0;
};

/// A track the LF validation kept rejecting, demoted to lost (Tracker::demote).
struct Demotion {
  TimeNs t = 0;                                 ///< when
  TimeNs since = 0;                             ///< start of the first failed validation window of the run
  int failed = 0;                               ///< validations in a row that rejected the track as oversized
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< where the demoted track was
};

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

}  // namespace mavtrack
