#include "mavtrack/tracker/track_state.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace mavtrack {

double largest_sigma(const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(es.eigenvalues().maxCoeff(), 0.0));
}

Estimate estimate_of(TimeNs t, const KalmanState& s, TrackStatus status, StreamId stream) {
  Estimate e;
  e.t = t;
  e.p = s.p();
  e.v = s.v();
  e.cov_p = s.P.topLeftCorner<3, 3>();
  e.sigma = largest_sigma(e.cov_p);
  e.status = status;
  e.stream = stream;
  return e;
}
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
  return fixed_hz_ > 0 ? std::max(config_->lost_after_s, 3.0 / fixed_hz_) : config_->lost_after_s;
}

double TrackState::coast_after_s() const {
  return fixed_hz_ > 0 ? std::max(config_->coast_after_s, 1.5 / fixed_hz_) : config_->coast_after_s;
}

TrackStatus TrackState::next_status(TimeNs t, const KalmanState& pred) const {
  const double since = since_fix(t);
  // The manoeuvre allowance of the search region (a 3-sigma deviation) also counts here: a
  // prediction coasting through a hard turn is off by far more than its white-noise sigma.
  // A landed MAV can only take off, and its returns then appear above it, inside the gate.
  const double man = landed_ ? 0.0 : manoeuvre(config_->max_accel, since) / gate_sigma_;
  const double sigma = std::sqrt(pred.P.topLeftCorner<3, 3>().trace() / 3.0 + man * man);
  if (since > lost_after_s() || sigma > config_->lost_pos_sigma) return TrackStatus::lost;
  if (since > coast_after_s()) return TrackStatus::coasting;
  return TrackStatus::tracking;
}

bool TrackState::lost_between_fixes(const Eigen::Matrix3d& P, double near_s) const {
  const double man = manoeuvre(config_->max_accel, near_s) / gate_sigma_;
  const double sigma = std::sqrt(P.trace() / 3.0 + man * man);
  return !(sigma <= config_->lost_pos_sigma && near_s <= lost_after_s());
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
