// Constant-velocity Kalman filter with white-acceleration process noise and a short fixed-lag
// buffer, so that measurements arriving out of order (an MF frame's mean time is earlier than the
// last HF frame's) are fused as if they had arrived in order.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// A position measurement stamped at the mean time of its points, or (`velocity`) a measurement
/// of the velocity, such as the zero velocity of a MAV resting on the ground.
struct Measurement {
  TimeNs t = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  bool velocity = false;
  /// A position known across the line of sight only to lie within a span: along `basis` columns
  /// 1 and 2 (column 0 is the line of sight) the MAV's centre lies anywhere within +-`half_span`
  /// of z, with equal likelihood (an infinite half span leaves that axis to R). Fused by
  /// matching the posterior's moments under the prior; along the line of sight, and where the
  /// prior's mean lies outside the span, R is used.
  bool bounded = false;
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
  Eigen::Vector2d half_span = Eigen::Vector2d::Zero();
};

/// State (position, velocity) and covariance at a time.
struct KalmanState {
  TimeNs t = 0;
  Vector6d x = Vector6d::Zero();
  Matrix6d P = Matrix6d::Identity();

  Eigen::Vector3d p() const { return x.head<3>(); }
  Eigen::Vector3d v() const { return x.tail<3>(); }
};

/// A position measurement against the filter's prediction at its time.
struct Innovation {
  Eigen::Vector3d y = Eigen::Vector3d::Zero();      ///< measured minus predicted position
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  ///< its covariance: prediction plus R
  double nis = 0;                                   ///< normalised squared innovation y' S^-1 y
};

/// One input of the filter as it was finally fused: a (re)start at `start_state`, or a
/// measurement.
struct FilterEvent {
  bool start = false;
  KalmanState start_state;
  Measurement m;
};

class KalmanFilter {
 public:
  /// `accel_psd`: white-acceleration spectral density (m^2/s^3); `lag_s`: how far back an
  /// out-of-order measurement may reach.
  KalmanFilter(double accel_psd, double lag_s);

  void initialize(TimeNs t, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double pos_sigma, double vel_sigma);
  bool initialized() const { return initialized_; }

  /// Fuses a measurement. In order: one predict + update. Out of order (earlier than the latest
  /// fused one, within the lag): re-filters from the posterior just before it. Returns false
  /// (and ignores it) when older than the lag window or the initial state.
  bool update(const Measurement& m);

  /// Posterior after the latest fused measurement (or the initial state).
  const KalmanState& state() const { return state_; }
  /// The state predicted to time t (t may lie before state().t: extrapolated backwards).
  KalmanState predict(TimeNs t) const;
  /// The innovation of `m` (a position, its Gaussian R) against predict(m.t): the gate test a
  /// measurement passes before update().
  Innovation innovation(const Measurement& m) const;
  /// Normalised innovation squared of the latest in-order position update.
  double last_nis() const { return last_nis_; }

  /// Keeps every start and every measurement fused from now on, for offline smoothing (the log
  /// grows with the recording: off by default).
  void keep_log(bool on) { keep_log_ = on; }
  /// The starts and fused measurements since keep_log(true), in the order the filter finally
  /// fused them (out-of-order arrivals sorted in).
  std::vector<FilterEvent> log() const;

  /// `s` predicted to time t with process noise `q`.
  static KalmanState propagate(KalmanState s, TimeNs t, double q);
  /// The update of `s` (at m.t) with `m`; `nis`, if given, receives the normalised innovation.
  static void correct(KalmanState& s, const Measurement& m, double* nis = nullptr);
  /// The Gaussian measurement whose update of `prior` gives the mean and variance that a bounded
  /// measurement's flat likelihood gives, axis by axis (`m` itself when not bounded).
  static Measurement gaussian_equivalent(const KalmanState& prior, const Measurement& m);

  /// White-acceleration transition and process noise over dt.
  static void transition(double dt, double q, Matrix6d& F, Matrix6d& Q);

 private:
  struct Entry {
    Measurement m;
    KalmanState posterior;  // state after fusing m
  };
  void apply(KalmanState& s, const Measurement& m, double* nis) const;
  void trim();

  double q_;
  TimeNs lag_ns_;
  bool initialized_ = false;
  KalmanState state_;
  KalmanState checkpoint_;      // posterior before the oldest buffered measurement
  std::vector<Entry> history_;  // time-ordered, within the lag of the latest
  double last_nis_ = 0;
  bool keep_log_ = false;
  std::vector<FilterEvent> log_;  // final events (those still in history_ are appended by log())
};

}  // namespace mavtrack
