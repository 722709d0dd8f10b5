#include "mavtrack/tracker/track_state.hpp"

#include <algorithm>
#include <cmath>

namespace mavtrack {
void TrackState::start(TimeNs t, double fix_gate) {
  status_ = TrackStatus::tracking;
  stale_ = false;
  ground_ = GroundState::airborne;
  landed_ = false;
  last_fix_ = t;
  fix_gate_ = fix_gate;
}

void TrackState::fixed(TimeNs t, double fix_gate) {
  last_fix_ = std::max(last_fix_, t);
  status_ = TrackStatus::tracking;
  fix_gate_ = fix_gate;
}

double TrackState::lost_after_s() const {
  return config_->mode == TrackerMode::fixed ? std::max(config_->lost_after_s, 3.0 / config_->fixed_hz)
                                             : config_->lost_after_s;
}

double TrackState::coast_after_s() const {
  return config_->mode == TrackerMode::fixed ? std::max(config_->coast_after_s, 1.5 / config_->fixed_hz)
                                             : config_->coast_after_s;
}

TrackStatus TrackState::next_status(TimeNs t, const KalmanState& pred) const {
  const double since = since_fix(t);
  // The manoeuvre allowance of the search region (a 3-sigma deviation) also counts here: a
  // prediction coasting through a hard turn is off by far more than its white-noise sigma.
  // A landed MAV can only take off, and its returns then appear above it, inside the gate.
  const double man = landed_ ? 0.0 : manoeuvre(config_->max_accel, since) / config_->gate_sigma;
  const double sigma = std::sqrt(pred.P.topLeftCorner<3, 3>().trace() / 3.0 + man * man);
  if (since > lost_after_s() || sigma > config_->lost_pos_sigma) return TrackStatus::lost;
  if (since > coast_after_s()) return TrackStatus::coasting;
  return TrackStatus::tracking;
}

bool TrackState::update_ground(bool on_ground_now, double speed) {
  // Only a track that reached the ground slowly (or started there), as a MAV touches down, is
  // held resting: a track that dives onto ground returns (a coasting gate that caught noise
  // returns of the ground near the sensor) or restarts on them would otherwise be held there for
  // good. And only a track that claims a position (not the lost search).
  if (!on_ground_now)
    ground_ = GroundState::airborne;
  else if (ground_ == GroundState::airborne)
    ground_ = speed <= kTouchdownSpeed ? GroundState::resting : GroundState::captured;
  landed_ = status_ != TrackStatus::lost && ground_ == GroundState::resting;
  return landed_;
}

}  // namespace mavtrack
