// The tracker behind the input checks (tracker/guarded_tracker.hpp): on a clean stream it gives
// the tracker's own outputs bit for bit; after a clock reset it tracks on from the last state,
// with every output on the sensor's clock and a smoother that keeps the segments apart.
#include "mavtrack/tracker/guarded_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mavtrack/sim/simulator.hpp"
#include "support/output_digest.hpp"

namespace mavtrack {
namespace {

// A Horizon at the origin, the ground 1 m below it, a Tello flying a line at 3-5 m.
Scenario flight(double duration = 3.0) {
  Scenario sc;
  sc.seed = 4;
  sc.sensor.model = SensorModel::horizon;
  sc.scene.ground_z = -1.0;
  sc.target.shape = make_tello_shape(0.5);
  sc.target.trajectory = make_line({3, 0.3, 0}, {5, -0.2, 0.3}, 1.0, 0.0);
  sc.duration = duration;
  return sc;
}

std::vector<PointChunk> record(const Scenario& sc) {
  Simulator sim(sc);
  std::vector<PointChunk> chunks;
  for (PointChunk c; sim.next(c);) chunks.push_back(c);
  return chunks;
}

struct Outputs {
  std::vector<Estimate> estimates;
  std::vector<IntegrationDecision> decisions;
  std::vector<ValidationResult> validations;
};

template <class T>
void drain(T& t, Outputs& o) {
  for (const Estimate& e : t.take_estimates()) o.estimates.push_back(e);
  for (const auto& d : t.take_decisions()) o.decisions.push_back(d);
  for (const auto& v : t.take_validations()) o.validations.push_back(v);
}

TrackerConfig config() {
  TrackerConfig cfg;
  cfg.sensor.ground_z = -1.0;
  return cfg;
}

TEST(GuardedTracker, CleanStreamGivesTheTrackersOwnOutputs) {
  const Scenario sc = flight();
  const std::vector<PointChunk> chunks = record(sc);
  const Eigen::Vector3d start = sc.target.trajectory.position(0.0);

  Outputs direct;
  {
    Tracker tracker(config());
    tracker.initialize(chunks.front().begin(), start);
    for (const PointChunk& c : chunks) {
      tracker.process(c.points);
      drain(tracker, direct);
    }
    tracker.finish();
    drain(tracker, direct);
  }
  for (double window : {0.0, 0.01, 0.1}) {
    Tracker tracker(config());
    InputConfig in;
    in.reorder_window_s = window;
    GuardedTracker guarded(tracker, in, start);
    Outputs out;
    for (const PointChunk& c : chunks) {
      guarded.process(c);
      drain(guarded, out);
    }
    guarded.finish();
    drain(guarded, out);
    EXPECT_EQ(test::digest_of(out.estimates, out.decisions, out.validations),
              test::digest_of(direct.estimates, direct.decisions, direct.validations))
        << "window " << window;
    EXPECT_EQ(out.estimates.size(), direct.estimates.size());
    const InputReport& r = guarded.report();
    EXPECT_EQ(r.counts.passed, r.counts.read);
    EXPECT_EQ(r.segments.size(), 1u);
    EXPECT_TRUE(r.resets.empty());
  }
}

TEST(GuardedTracker, AfterAClockResetTheTrackGoesOnFromItsLastState) {
  // The sensor clock jumps 30 s back at 1.5 s (a PTP resync): the flight itself goes on.
  const Scenario sc = flight(3.0);
  std::vector<PointChunk> chunks = record(sc);
  const TimeNs jump = 30'000'000'000, at = 1'500'000'000;
  for (PointChunk& c : chunks)
    for (Point& p : c.points)
      if (p.t >= at) p.t -= jump;
  const Trajectory& gt = sc.target.trajectory;
  Tracker tracker(config());
  tracker.keep_filter_log();
  GuardedTracker guarded(tracker, InputConfig{}, gt.position(0.0));
  Outputs out;
  for (const PointChunk& c : chunks) {
    guarded.process(c);
    drain(guarded, out);
  }
  guarded.finish();
  drain(guarded, out);
  const InputReport& r = guarded.report();
  EXPECT_EQ(r.counts.passed, r.counts.read);
  ASSERT_EQ(r.resets.size(), 1u);
  EXPECT_LT(r.resets[0].last_t, at);
  EXPECT_GE(r.resets[0].first_t, at - jump);
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_FALSE(r.segments[1].searched);
  EXPECT_EQ(r.segments[1].first_t, r.resets[0].first_t);

  // Every estimate on the sensor clock, and on the flight: before the jump at its own time,
  // after it at its time + 30 s. The track is never lost.
  std::size_t after = 0;
  for (std::size_t i = 0; i < out.estimates.size(); ++i) {
    const Estimate& e = out.estimates[i];
    const bool second = i >= r.segments[1].first_estimate;
    const double t = ns_to_s(e.t + (second ? jump : 0));
    EXPECT_LT(e.t, second ? at - jump + 2'000'000'000 : at + 1'000'000'000) << i;
    EXPECT_NE(e.status, TrackStatus::lost) << t;
    EXPECT_LT((e.p - gt.position(t)).norm(), 0.08) << "t = " << t << (second ? " (after the reset)" : "");
    after += second;
  }
  EXPECT_GT(after, 20u);
  // The smoother keeps the segments apart: every smoothed state is finite, at its estimate's time,
  // and on the flight.
  const std::vector<Estimate> s = smoothed(tracker, out.estimates, r);
  ASSERT_EQ(s.size(), out.estimates.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s[i].t, out.estimates[i].t);
    ASSERT_TRUE(s[i].p.allFinite());
    const double t = ns_to_s(s[i].t + (i >= r.segments[1].first_estimate ? jump : 0));
    EXPECT_LT((s[i].p - gt.position(t)).norm(), 0.08) << "smoothed, t = " << t;
  }
  // Validations and decisions on the sensor clock too.
  for (const ValidationResult& v : out.validations) EXPECT_LT(v.t_end, at + 1'000'000'000);
  for (const IntegrationDecision& d : out.decisions) EXPECT_LT(d.t, at + 1'000'000'000);
}

TEST(GuardedTracker, WithoutAPositionItSearches) {
  const Scenario sc = flight(3.0);
  const std::vector<PointChunk> chunks = record(sc);
  Tracker tracker(config());
  GuardedTracker guarded(tracker, InputConfig{}, std::nullopt);
  for (const PointChunk& c : chunks) guarded.process(c);
  guarded.finish();
  EXPECT_TRUE(guarded.report().segments.front().searched);
  EXPECT_TRUE(tracker.initialized());
}

}  // namespace
}  // namespace mavtrack
