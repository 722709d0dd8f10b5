#include "mavtrack/tracker/kalman_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace mavtrack {

KalmanFilter::KalmanFilter(double accel_psd, double lag_s) : q_(accel_psd), lag_ns_(s_to_ns(lag_s)) {
  history_.reserve(128);
}

void KalmanFilter::transition(double dt, double q, Matrix6d& F, Matrix6d& Q) {
  F.setIdentity();
  F.topRightCorner<3, 3>().diagonal().setConstant(dt);
  const double a = std::abs(dt);
  Q.setZero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(q * a * a * a / 3.0);
  Q.topRightCorner<3, 3>().diagonal().setConstant(q * a * dt / 2.0);
  Q.bottomLeftCorner<3, 3>().diagonal().setConstant(q * a * dt / 2.0);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(q * a);
}

void KalmanFilter::initialize(TimeNs t, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double pos_sigma,
                              double vel_sigma) {
  if (keep_log_) {
    for (const Entry& e : history_) log_.push_back({false, {}, e.m});
  }
  state_.t = t;
  state_.x << p, v;
  state_.P.setZero();
  state_.P.topLeftCorner<3, 3>().diagonal().setConstant(pos_sigma * pos_sigma);
  state_.P.bottomRightCorner<3, 3>().diagonal().setConstant(vel_sigma * vel_sigma);
  checkpoint_ = state_;
  history_.clear();
  initialized_ = true;
  if (keep_log_) log_.push_back({true, state_, {}});
}

KalmanState KalmanFilter::predict(TimeNs t) const { return propagate(state_, t, q_); }

Innovation KalmanFilter::innovation(const Measurement& m) const {
  const KalmanState at = predict(m.t);
  Innovation in;
  in.y = m.z - at.p();
  in.S = at.P.topLeftCorner<3, 3>() + m.R;
  in.nis = in.y.dot(in.S.ldlt().solve(in.y));
  return in;
}

KalmanState KalmanFilter::propagate(KalmanState s, TimeNs t, double q) {
  if (t == s.t) return s;
  Matrix6d F, Q;
  transition(ns_to_s(t - s.t), q, F, Q);
  s.x = F * s.x;
  // Backwards the uncertainty also grows (a conservative choice for gating).
  s.P = F * s.P * F.transpose() + Q;
  s.t = t;
  return s;
}

void KalmanFilter::apply(KalmanState& s, const Measurement& m, double* nis) const {
  s = propagate(s, m.t, q_);
  correct(s, m, nis);
}

Measurement KalmanFilter::gaussian_equivalent(const KalmanState& prior, const Measurement& m) {
  if (!m.bounded || m.velocity) return m;
  // A variance no update notices: the prior already lies well inside the span.
  constexpr double kNoInformation = 1e4;
  const Eigen::Matrix3d& B = m.basis;
  const Eigen::Vector3d zl = B.transpose() * m.z;
  const Eigen::Vector3d rl = (B.transpose() * m.R * B).diagonal();
  Eigen::Vector3d z_eq = zl, r_eq = rl;
  const auto pdf = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); };
  const auto upper_tail = [](double x) { return 0.5 * std::erfc(x / std::numbers::sqrt2); };
  for (int k = 1; k < 3; ++k) {
    if (!std::isfinite(m.half_span[k - 1])) continue;
    const Eigen::Vector3d b = B.col(k);
    const double mu = b.dot(prior.p());
    const double var = b.dot(prior.P.topLeftCorner<3, 3>() * b);
    const double sd = std::sqrt(var);
    if (!(sd > 0)) continue;
    // The prior truncated to the span: a truncated normal's mean and variance. A prior whose
    // mean lies outside the span contradicts it: the Gaussian R then (a hard bound would pin the
    // track to the span's edge, however unlikely the prior makes it).
    const double lo = (zl[k] - m.half_span[k - 1] - mu) / sd, hi = (zl[k] + m.half_span[k - 1] - mu) / sd;
    if (!(lo <= 0 && hi >= 0)) continue;
    const double mass = 1.0 - upper_tail(-lo) - upper_tail(hi);
    if (!(mass > 1e-12)) continue;
    const double d = (pdf(lo) - pdf(hi)) / mass;
    const double mean = mu + sd * d;
    const double post = var * std::max(1.0 + (lo * pdf(lo) - hi * pdf(hi)) / mass - d * d, 1e-12);
    if (post >= var * (1.0 - 1e-9)) {
      z_eq[k] = mu;
      r_eq[k] = kNoInformation;
      continue;
    }
    // The measurement (z, r) whose Kalman update of N(mu, var) has this mean and variance.
    r_eq[k] = std::min(var * post / (var - post), kNoInformation);
    z_eq[k] = mu + (mean - mu) * (var + r_eq[k]) / var;
  }
  Measurement g = m;
  g.bounded = false;
  g.z = B * z_eq;
  g.R = B * r_eq.asDiagonal() * B.transpose();
  return g;
}

void KalmanFilter::correct(KalmanState& s, const Measurement& bounded, double* nis) {
  const Measurement m = gaussian_equivalent(s, bounded);
  // H = [I 0] (position) or [0 I] (velocity): the innovation covariance is that block plus R.
  const int at = m.velocity ? 3 : 0;
  const Eigen::Vector3d y = m.z - s.x.segment<3>(at);
  const Eigen::Matrix3d S = s.P.block<3, 3>(at, at) + m.R;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  const Eigen::Matrix<double, 6, 3> PHt = s.P.middleCols<3>(at);
  const Eigen::Matrix<double, 6, 3> K = llt.solve(PHt.transpose()).transpose();
  s.x += K * y;
  // Joseph form keeps P symmetric positive definite under rounding.
  Matrix6d IKH = Matrix6d::Identity();
  IKH.middleCols<3>(at) -= K;
  s.P = IKH * s.P * IKH.transpose();
  s.P += K * m.R * K.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  if (nis) *nis = y.dot(llt.solve(y));
}

bool KalmanFilter::update(const Measurement& m) {
  if (!initialized_ || m.t < checkpoint_.t) return false;
  if (history_.empty() || m.t >= history_.back().m.t) {
    apply(state_, m, m.velocity ? nullptr : &last_nis_);
    history_.push_back({m, state_});
  } else {
    // Out of order: insert and re-filter from the posterior just before it.
    auto it =
        std::upper_bound(history_.begin(), history_.end(), m.t, [](TimeNs t, const Entry& e) { return t < e.m.t; });
    const auto k = it - history_.begin();
    history_.insert(it, {m, KalmanState{}});
    KalmanState s = k == 0 ? checkpoint_ : history_[static_cast<std::size_t>(k - 1)].posterior;
    for (auto j = static_cast<std::size_t>(k); j < history_.size(); ++j) {
      apply(s, history_[j].m, nullptr);
      history_[j].posterior = s;
    }
    state_ = s;
  }
  trim();
  return true;
}

void KalmanFilter::trim() {
  // Measurements older than the lag behind the latest are final: fold them into the checkpoint.
  const TimeNs horizon = history_.back().m.t - lag_ns_;
  std::size_t drop = 0;
  while (drop + 1 < history_.size() && history_[drop].m.t < horizon) ++drop;
  if (drop == 0) return;
  if (keep_log_) {
    for (std::size_t k = 0; k < drop; ++k) log_.push_back({false, {}, history_[k].m});
  }
  checkpoint_ = history_[drop - 1].posterior;
  history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(drop));
}

std::vector<FilterEvent> KalmanFilter::log() const {
  std::vector<FilterEvent> out = log_;
  for (const Entry& e : history_) out.push_back({false, {}, e.m});
  return out;
}

}  // namespace mavtrack
