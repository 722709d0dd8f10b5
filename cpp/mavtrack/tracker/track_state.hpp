// The track's state machine: tracking, coasting or lost by the time since the last fix and the
// position uncertainty; the stale restart of a long-lost track; and the ground states of a MAV
// that lands, rests and takes off.
#pragma once

#include <optional>

#include "mavtrack/tracker/kalman_filter.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

struct TrackConfig {
  /// tracking -> coasting when no measurement for this long (one longest MF frame + margin; in
  /// fixed mode at least 1.5 frame periods).
  double coast_after_s = 0.25;
  /// coasting -> lost when no measurement for this long (fixed mode: at least 3 frame periods) ...
  double lost_after_s = 1.0;
  /// ... or when the position sigma exceeds this (the gate, capped at gate_max_radius = 1 m,
  /// would no longer hold 3 sigma).
  double lost_pos_sigma = 0.33;
  /// Fastest the MAV can fly (m/s; DJI Tello: 8 m/s). Bounds the search region of a lost track:
  /// the gate at the last fix grown by this speed times the time since.
  double max_speed = 8.0;
  /// Hardest sustained acceleration of the MAV (m/s^2; about half a g for a small quadcopter: the
  /// real Tello flights reach 2-5 m/s^2 in 2 s windows).
  /// While coasting or lost the search region also holds 0.5 max_accel t^2 around the prediction.
  double max_accel = 5.0;
  friend bool operator==(const TrackConfig&, const TrackConfig&) = default;
};

/// Airborne; on the ground after a slow touchdown (or from the start); or on the ground after
/// arriving fast or by a restart of the search, which is not held as resting.
enum class GroundState { airborne, resting, captured };

/// m/s: a MAV touches down slower than this.
constexpr double kTouchdownSpeed = 1.0;

/// Deviation (m) from a constant-velocity prediction by an acceleration up to max_accel over
/// `since` seconds: the allowance of a search region that white process noise underrates.
inline double manoeuvre(double max_accel, double since) { return 0.5 * max_accel * since * since; }

/// Whether a track at height z rests on the ground `ground` (none: no ground known): its centre
/// no higher than half the MAV's height above it plus `margin` (the ground cut removes the MAV's
/// lowest returns).
inline bool on_ground(double z, const std::optional<double>& ground, double half_height, double margin) {
  return ground && z - *ground <= half_height + margin;
}

/// sqrt of the largest eigenvalue of a position covariance (m).
double largest_sigma(const Eigen::Matrix3d& cov);
/// The state `s` as an output estimate at time t.
Estimate estimate_of(TimeNs t, const KalmanState& s, TrackStatus status, StreamId stream);

class TrackState {
 public:
  /// `gate_sigma`: the gate's width in sigmas (ExtractionConfig); in fixed mode the times scale
  /// with the frame period 1 / fixed_hz.
  TrackState(const TrackConfig& config, double gate_sigma, TrackerMode mode, double fixed_hz)
      : config_(&config), gate_sigma_(gate_sigma), fixed_hz_(mode == TrackerMode::fixed ? fixed_hz : 0.0) {}

  /// A track started at t with a gate of `fix_gate` (m) around its start.
  void start(TimeNs t, double fix_gate);
  /// A search without a track.
  void lose() { status_ = TrackStatus::lost; }
  /// A measurement at t was fused; the gate just after it is `fix_gate` (m).
  void fixed(TimeNs t, double fix_gate);

  /// The status at t for the prediction `pred` (the lost rule's position sigma includes the
  /// manoeuvre allowance since the last fix).
  TrackStatus next_status(TimeNs t, const KalmanState& pred) const;
  /// Lost for so long (twice the lost time) that the velocity predicts nothing: the filter
  /// restarts without it, once.
  bool needs_stale_restart(TrackStatus next, TimeNs t) const {
    return next == TrackStatus::lost && !stale_ && since_fix(t) > 2.0 * lost_after_s();
  }
  void set_status(TrackStatus s) { status_ = s; }
  /// The lost rule for a state known from both sides (smoothed): position covariance P, the
  /// nearer measurement `near_s` away.
  bool lost_between_fixes(const Eigen::Matrix3d& P, double near_s) const;
  void set_stale(bool stale) { stale_ = stale; }

  /// The ground state after a frame whose prediction is `on_ground_now` at `speed`; returns
  /// whether the MAV rests there (its velocity is then measured as zero).
  bool update_ground(bool on_ground_now, double speed);
  void set_captured() { ground_ = GroundState::captured; }

  TrackStatus status() const { return status_; }
  bool stale() const { return stale_; }
  bool landed() const { return landed_; }
  TimeNs last_fix() const { return last_fix_; }
  double since_fix(TimeNs t) const { return ns_to_s(t - last_fix_); }
  double fix_gate() const { return fix_gate_; }
  /// lost_after_s, scaled with a fixed mode's frame period (one measurement per frame at best).
  double lost_after_s() const;
  double coast_after_s() const;

 private:
  const TrackConfig* config_;
  double gate_sigma_;
  double fixed_hz_;  // 0: adaptive
  TrackStatus status_ = TrackStatus::lost;
  bool stale_ = false;   // lost for so long that the filter was restarted without velocity
  bool landed_ = false;  // resting on the ground at the latest frame
  GroundState ground_ = GroundState::airborne;
  TimeNs last_fix_ = 0;
  double fix_gate_ = 1.0;  // gate radius just after the last fused measurement (m)
};

}  // namespace mavtrack
