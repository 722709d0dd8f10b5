#include "mavtrack/tracker/smoother.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>
#include <optional>

namespace mavtrack {
namespace {

struct Node {
  KalmanState filtered;   // after this node's measurement (if any)
  KalmanState predicted;  // from the previous node, before the measurement
  std::ptrdiff_t query = -1;
  bool anchor = false;  // the start or a measurement
  TimeNs last_anchor = 0;
};

// The backward (Rauch-Tung-Striebel) pass over one segment's filtered nodes; writes the queried
// states.
void smooth_segment(const std::vector<Node>& nodes, double accel_psd, std::vector<std::optional<SmoothedState>>& out) {
  if (nodes.empty()) return;
  KalmanState s = nodes.back().filtered;
  std::optional<TimeNs> next_anchor;
  const auto emit = [&](const Node& n) {
    if (n.anchor) next_anchor = n.filtered.t;
    if (n.query < 0) return;
    SmoothedState& o = out[static_cast<std::size_t>(n.query)].emplace();
    o.state = s;
    o.since_s = ns_to_s(n.filtered.t - n.last_anchor);
    if (next_anchor) o.until_s = ns_to_s(*next_anchor - n.filtered.t);
  };
  emit(nodes.back());
  for (std::size_t k = nodes.size() - 1; k-- > 0;) {
    const Node& next = nodes[k + 1];
    const KalmanState& f = nodes[k].filtered;
    Matrix6d F, Q;
    KalmanFilter::transition(ns_to_s(next.predicted.t - f.t), accel_psd, F, Q);
    // C = Pf F^T Ppred^-1, from Ppred C^T = F Pf (both symmetric).
    const Matrix6d C = next.predicted.P.ldlt().solve(F * f.P).transpose();
    KalmanState sm;
    sm.t = f.t;
    sm.x = f.x + C * (s.x - next.predicted.x);
    sm.P = f.P + C * (s.P - next.predicted.P) * C.transpose();
    sm.P = 0.5 * (sm.P + sm.P.transpose()).eval();
    s = sm;
    emit(nodes[k]);
  }
}

}  // namespace

std::vector<std::optional<SmoothedState>> smooth(const std::vector<FilterEvent>& log, const std::vector<TimeNs>& times,
                                                 double accel_psd) {
  std::vector<std::optional<SmoothedState>> out(times.size());
  std::vector<Node> nodes;
  const auto step = [&](TimeNs t) {
    Node n;
    n.predicted = KalmanFilter::propagate(nodes.back().filtered, t, accel_psd);
    n.filtered = n.predicted;
    n.last_anchor = nodes.back().anchor ? nodes.back().filtered.t : nodes.back().last_anchor;
    nodes.push_back(n);
  };
  std::size_t q = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!log[i].start) continue;  // only before the first start
    // Queries before this start belong to no segment (the first) or were answered.
    while (q < times.size() && times[q] < log[i].start_state.t) ++q;
    std::size_t end = i + 1;
    while (end < log.size() && !log[end].start) ++end;
    const TimeNs until = end < log.size() ? log[end].start_state.t : std::numeric_limits<TimeNs>::max();
    nodes.clear();
    nodes.push_back({log[i].start_state, log[i].start_state, -1, true, log[i].start_state.t});
    // The segment's measurements and queries in time order (a query after a measurement at
    // the same time sees it).
    for (std::size_t k = i + 1; k <= end; ++k) {
      const TimeNs t = k < end ? log[k].m.t : until;
      while (q < times.size() && times[q] < t) {
        step(times[q]);
        nodes.back().query = static_cast<std::ptrdiff_t>(q++);
      }
      if (k == end) break;
      step(t);
      KalmanFilter::correct(nodes.back().filtered, log[k].m);
      nodes.back().anchor = true;
      while (q < times.size() && times[q] == t) {
        step(t);
        nodes.back().query = static_cast<std::ptrdiff_t>(q++);
      }
    }
    smooth_segment(nodes, accel_psd, out);
    i = end - 1;
  }
  return out;
}

std::vector<Estimate> smooth_estimates(const std::vector<FilterEvent>& log, std::vector<Estimate> estimates,
                                       double accel_psd, const TrackState& track) {
  std::vector<std::size_t> order(estimates.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return estimates[a].t < estimates[b].t; });
  std::vector<TimeNs> times;
  times.reserve(order.size());
  for (std::size_t i : order) times.push_back(estimates[i].t);
  const std::vector<std::optional<SmoothedState>> states = smooth(log, times, accel_psd);
  for (std::size_t k = 0; k < order.size(); ++k) {
    // Without a state (before the first start, or no log kept) the online estimate stays, as it
    // does where the backward pass met a singular covariance.
    if (!states[k] || !states[k]->state.x.allFinite() || !states[k]->state.P.allFinite()) continue;
    const KalmanState& s = states[k]->state;
    Estimate& e = estimates[order[k]];
    e.p = s.p();
    e.v = s.v();
    e.cov_p = s.P.topLeftCorner<3, 3>();
    e.sigma = largest_sigma(e.cov_p);
    // The lost rule of the online track with the smoothed uncertainty and the manoeuvre allowance
    // of the nearer measurement, before or after: the smoothed state knows both. A lost stretch
    // the smoother pins from both sides is coasting, no longer lost.
    if (e.status == TrackStatus::lost &&
        !track.lost_between_fixes(e.cov_p, std::min(states[k]->since_s, states[k]->until_s)))
      e.status = TrackStatus::coasting;
  }
  return estimates;
}

}  // namespace mavtrack
