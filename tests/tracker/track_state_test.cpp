// The track-state rules on synthetic timelines: no simulator, no points.
#include "mavtrack/tracker/track_state.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

TrackState make(const TrackerConfig& cfg) {
  return TrackState(cfg.track, cfg.extraction.gate_sigma, cfg.mode, cfg.fixed_hz);
}

KalmanState certain_at(TimeNs t) {
  KalmanState s;
  s.t = t;
  s.P = 1e-6 * Matrix6d::Identity();
  return s;
}

TEST(TrackState, TrackingThenCoastingThenLostWithoutFixes) {
  TrackerConfig cfg;
  TrackState track = make(cfg);
  track.start(0, 0.2);
  EXPECT_EQ(track.status(), TrackStatus::tracking);
  const auto at = [&](double s) { return track.next_status(s_to_ns(s), certain_at(s_to_ns(s))); };
  EXPECT_EQ(at(0.9 * cfg.track.coast_after_s), TrackStatus::tracking);
  EXPECT_EQ(at(1.1 * cfg.track.coast_after_s), TrackStatus::coasting);
  // The manoeuvre allowance grows the sigma: 0.5 max_accel t^2 / gate_sigma passes lost_pos_sigma
  // before lost_after_s with the default limits.
  const double t_sigma = std::sqrt(2.0 * cfg.track.lost_pos_sigma * cfg.extraction.gate_sigma / cfg.track.max_accel);
  ASSERT_LT(t_sigma, cfg.track.lost_after_s);
  EXPECT_EQ(at(0.99 * t_sigma), TrackStatus::coasting);
  EXPECT_EQ(at(1.01 * t_sigma), TrackStatus::lost);
}

TEST(TrackState, AFixKeepsItTrackingAndTheLostTimeScalesInFixedMode) {
  TrackerConfig cfg;
  TrackState track = make(cfg);
  track.start(0, 0.2);
  track.fixed(s_to_ns(0.5), 0.15);
  EXPECT_EQ(track.last_fix(), s_to_ns(0.5));
  EXPECT_DOUBLE_EQ(track.fix_gate(), 0.15);
  track.fixed(s_to_ns(0.4), 0.1);  // an out-of-order frame never moves the last fix back
  EXPECT_EQ(track.last_fix(), s_to_ns(0.5));
  EXPECT_EQ(track.next_status(s_to_ns(0.6), certain_at(s_to_ns(0.6))), TrackStatus::tracking);

  cfg.mode = TrackerMode::fixed;
  cfg.fixed_hz = 1.0;
  const TrackState fixed = make(cfg);
  EXPECT_DOUBLE_EQ(fixed.lost_after_s(), 3.0);
  EXPECT_DOUBLE_EQ(fixed.coast_after_s(), 1.5);
}

TEST(TrackState, AStaleRestartComesOnceAfterTwiceTheLostTime) {
  TrackerConfig cfg;
  TrackState track = make(cfg);
  track.start(0, 0.2);
  const TimeNs late = s_to_ns(2.0 * cfg.track.lost_after_s + 0.01);
  EXPECT_FALSE(track.needs_stale_restart(TrackStatus::lost, s_to_ns(2.0 * cfg.track.lost_after_s - 0.01)));
  EXPECT_TRUE(track.needs_stale_restart(TrackStatus::lost, late));
  EXPECT_FALSE(track.needs_stale_restart(TrackStatus::coasting, late));
  track.set_stale(true);
  EXPECT_FALSE(track.needs_stale_restart(TrackStatus::lost, late));
}

TEST(TrackState, OnlyASlowTouchdownRests) {
  TrackerConfig cfg;
  TrackState slow = make(cfg), fast = make(cfg);
  slow.start(0, 0.2);
  fast.start(0, 0.2);
  EXPECT_TRUE(slow.update_ground(true, 0.5 * kTouchdownSpeed));
  EXPECT_FALSE(fast.update_ground(true, 2.0 * kTouchdownSpeed));
  // Held while on the ground, whatever the speed now; airborne again on take-off.
  EXPECT_TRUE(slow.update_ground(true, 3.0));
  EXPECT_FALSE(fast.update_ground(true, 0.0));  // captured: still not resting
  EXPECT_FALSE(slow.update_ground(false, 0.0));
  // A lost track claims no position: it never rests.
  TrackState lost = make(cfg);
  lost.start(0, 0.2);
  lost.lose();
  EXPECT_FALSE(lost.update_ground(true, 0.0));
}

TEST(TrackState, OnTheGroundWithinHalfTheHeightAndTheMargin) {
  EXPECT_TRUE(on_ground(0.03, 0.0, 0.02, 0.011));
  EXPECT_FALSE(on_ground(0.032, 0.0, 0.02, 0.011));
  EXPECT_FALSE(on_ground(-5.0, std::nullopt, 0.02, 0.01));
}

TEST(TrackState, ASmoothedStatePinnedFromBothSidesIsNotLost) {
  TrackerConfig cfg;
  const TrackState track = make(cfg);
  const Eigen::Matrix3d small = 1e-4 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(track.lost_between_fixes(small, 0.1));
  EXPECT_TRUE(track.lost_between_fixes(small, cfg.track.lost_after_s + 0.01));
  EXPECT_TRUE(track.lost_between_fixes(Eigen::Matrix3d::Identity(), 0.1));
}

}  // namespace
}  // namespace mavtrack
