#include "mavtrack/eval/metrics.hpp"

#include <gtest/gtest.h>

using namespace mavtrack;

namespace {
std::vector<TrackSample> follow(const Trajectory& truth, const Eigen::Vector3d& bias, double t0, double t1, double dt) {
  std::vector<TrackSample> out;
  for (double t = t0; t <= t1; t += dt) out.push_back({s_to_ns(t), truth.position(t) + bias, truth.velocity(t), false});
  return out;
}
}  // namespace

TEST(Metrics, ConstantBiasGivesRmseAndFullPersistence) {
  const Trajectory truth = make_line({0, 0, 1}, {10, 0, 1}, 1.0, 12.0);
  const auto track = follow(truth, {0.03, 0.04, 0}, 0, 12, 0.05);
  const Metrics m = score_track(track, truth, 0, 12);
  EXPECT_NEAR(m.ate_rmse_m, 0.05, 1e-9);
  EXPECT_NEAR(m.max_error_m, 0.05, 1e-9);
  EXPECT_NEAR(m.persistence, 1.0, 1e-9);
  EXPECT_EQ(m.track_losses, 0);
  EXPECT_NEAR(m.gt_duration_s, 12.0, 0.02);
}

TEST(Metrics, LossAndGapsAreAccountedFor) {
  Trajectory truth = make_line({0, 0, 1}, {10, 0, 1}, 1.0, 10.0);
  truth.add_gap(8.0, 9.0);
  auto track = follow(truth, {0, 0, 0}, 0, 10, 0.05);
  // Lost from 4 s to 6 s: positions there are not claims and do not count as on target.
  for (auto& s : track)
    if (s.t > s_to_ns(4.0) && s.t < s_to_ns(6.0)) {
      s.lost = true;
      s.p += Eigen::Vector3d(5, 0, 0);
    }
  const Metrics m = score_track(track, truth, 0, 10);
  EXPECT_NEAR(m.ate_rmse_m, 0.0, 1e-9);  // lost samples excluded from accuracy
  EXPECT_NEAR(m.gt_duration_s, 9.0, 0.03);
  EXPECT_NEAR(m.persistence, 7.0 / 9.0, 0.01);
  EXPECT_EQ(m.track_losses, 1);
  EXPECT_NEAR(m.false_track_s, 0.0, 1e-9);  // declared lost: no false claim
  // A stale track stops counting after max_staleness.
  std::vector<TrackSample> one{{0, truth.position(0), Eigen::Vector3d::Zero(), false}};
  const Metrics s = score_track(one, truth, 0, 10);
  EXPECT_LT(s.persistence, 0.05);
}

TEST(Metrics, FalseTrackTimeCountsConfidentWrongPositions) {
  const Trajectory truth = make_line({0, 0, 1}, {10, 0, 1}, 1.0, 10.0);
  auto track = follow(truth, {0, 0, 0}, 0, 10, 0.05);
  // From 3 s to 5 s the track follows something 1 m away without declaring the loss.
  for (auto& s : track)
    if (s.t >= s_to_ns(3.0) && s.t < s_to_ns(5.0)) s.p += Eigen::Vector3d(0, 1, 0);
  const Metrics m = score_track(track, truth, 0, 10);
  EXPECT_NEAR(m.false_track_s, 2.0, 0.06);
  EXPECT_NEAR(m.persistence, 0.8, 0.01);
}

TEST(Metrics, ReturnBoundExtrapolatesTheTrueStateBetweenReturns) {
  // On a straight line a constant-velocity oracle never leaves the MAV, however long the gap.
  const Trajectory line = make_line({0, 0, 1}, {10, 0, 1}, 1.0, 10.0);
  std::vector<double> times;
  for (double t = 0; t < 10; t += 0.1)
    if (t < 4 || t > 7) times.push_back(t);
  const ReturnBound l = score_returns(times, line, 0, 10);
  EXPECT_EQ(l.returns, static_cast<std::int64_t>(times.size()));
  EXPECT_NEAR(l.oracle_persistence, 1.0, 1e-9);
  EXPECT_NEAR(l.longest_gap_s, 3.2, 0.02);  // 3.9 s to 7.1 s
  // On a circle (2 m radius, 2 m/s: 2 m/s^2 inwards) the extrapolation leaves the 0.3 m match
  // distance after about sqrt(2 * 0.3 / 2) = 0.55 s without a return.
  const Trajectory circle = make_circle({0, 0, 1}, 2.0, 2.0, 1.0);
  const double T = circle.end() - circle.start();
  times.clear();
  for (double t = 0; t < T; t += 0.05)
    if (t < 2 || t > 4) times.push_back(t);
  const ReturnBound c = score_returns(times, circle, 0, T);
  EXPECT_NEAR(c.longest_gap_s, 2.1, 0.02);
  EXPECT_NEAR((1.0 - c.oracle_persistence) * T, 2.1 - 0.55, 0.1);
  // Before the first return the oracle holds the true start state, which on the circle lasts
  // about 0.55 s.
  EXPECT_NEAR(score_returns({}, circle, 0, T).oracle_persistence * T, 0.55, 0.05);
}
