// Automatic start (Tracker::start_search): the MAV is found without a known position, and nothing
// else is taken for it.
#include <gtest/gtest.h>

#include <cstdio>

#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "support/flight.hpp"

namespace mavtrack {
namespace {

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// A Horizon at the origin, the ground 1 m below it, a dark Tello.
Scenario base_scenario(Trajectory target, double duration, std::uint64_t seed) {
  Scenario sc = test::make_scenario(std::move(target), seed, 0.1);
  sc.duration = duration;
  return sc;
}

MovingObject person(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  MovingObject m;
  m.model = "person";
  m.shape = make_person_shape(1.75, 0.4);
  m.trajectory = make_line(from, to, 1.3, 0.0);
  return m;
}

MovingObject larger_drone(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  MovingObject m;
  m.model = "box";
  m.shape = make_box_shape(Eigen::Vector3d(0.5, 0.5, 0.2), 0.3);
  m.trajectory = make_line(from, to, 1.0, 0.0);
  return m;
}

struct SearchRun {
  std::optional<TimeNs> lock;
  std::vector<Estimate> estimates;
  Metrics metrics;
};

SearchRun search(const Scenario& sc, const TrackerConfig& cfg = {}) {
  TrackerConfig c = cfg;
  c.target.size = sc.target.shape.extents();
  c.sensor.ground_z = sc.scene.ground_z;
  Tracker tracker(c);
  tracker.start_search(0);
  Simulator sim(sc);
  SearchRun r;
  PointChunk chunk;
  while (sim.next(chunk)) {
    tracker.process(chunk.points);
    for (const Estimate& e : tracker.take_estimates()) r.estimates.push_back(e);
  }
  tracker.finish();
  for (const Estimate& e : tracker.take_estimates()) r.estimates.push_back(e);
  r.lock = tracker.lock_time();
  std::vector<TrackSample> track;
  for (const Estimate& e : r.estimates) track.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
  r.metrics = score_track(track, sc.target.trajectory, 0.0, sc.duration);
  std::printf("lock %.2f s, persistence %.3f, RMSE %.3f m, false track %.2f s\n", r.lock ? ns_to_s(*r.lock) : -1.0,
              r.metrics.persistence, r.metrics.ate_rmse_m, r.metrics.false_track_s);
  return r;
}

TEST(Acquisition, FindsTheTelloAmongAPersonAndALargerDrone) {
  // The Tello crosses the view at 6 m while a person walks past at 8 m and a 0.5 m drone flies at
  // 7 m, all moving from the start.
  Scenario sc = base_scenario(make_line({6, 1.5, 0}, {6, -1.5, 0.3}, 0.8, 0.0), 4.0, 7);
  sc.distractors.push_back(person({8, -4, -0.125}, {8, 4, -0.125}));
  sc.distractors.push_back(larger_drone({7, 3, 0.5}, {7, -1, 0.8}));
  const SearchRun r = search(sc);
  ASSERT_TRUE(r.lock.has_value());
  // The static scene is learned for background.min_static_s = 1 s, then six detections.
  EXPECT_LT(ns_to_s(*r.lock), 2.5);
  ASSERT_FALSE(r.estimates.empty());
  EXPECT_EQ(r.estimates.front().t, *r.lock) << "no estimate before the lock";
  EXPECT_LT((r.estimates.front().p - sc.target.trajectory.position(ns_to_s(*r.lock))).norm(), 0.15);
  EXPECT_EQ(r.metrics.false_track_s, 0.0);
  EXPECT_LT(r.metrics.ate_rmse_m, 0.05);
  // On target from the lock to the end.
  EXPECT_GT(r.metrics.persistence, 0.97 * (4.0 - ns_to_s(*r.lock)) / 4.0);
}

TEST(Acquisition, NeverLocksOnDistractorsOrAStaticMavSizedBox) {
  // The Tello is behind the sensor (outside the FoV); in view: a person, a larger drone and a
  // Tello-sized box standing on a shelf.
  Scenario sc = base_scenario(make_line({-6, 0, 0}, {-6, 1, 0}, 0.5, 0.0), 5.0, 8);
  sc.distractors.push_back(person({7, -4, -0.125}, {7, 4, -0.125}));
  sc.distractors.push_back(larger_drone({6, 3, 0.5}, {6, -2, 0.2}));
  sc.scene.boxes.push_back({Eigen::Vector3d(5, -1, -0.5), Eigen::Vector3d(0.4, 0.4, 1.0), 0, 0.5});
  sc.scene.boxes.push_back({Eigen::Vector3d(5, -1, 0.05), Eigen::Vector3d(0.1, 0.1, 0.1), 0, 0.3});
  const SearchRun r = search(sc);
  EXPECT_FALSE(r.lock.has_value()) << "locked at " << ns_to_s(*r.lock) << " s";
  EXPECT_TRUE(r.estimates.empty());
}

TEST(Acquisition, TakeOffFromTheGroundIsFoundOnceItMoves) {
  // The Tello stands on the ground at 6 m for 2 s, then climbs at 0.6 m/s.
  const Eigen::Vector3d ground(6, 0, -1 + 0.0205), up(6, 0, 0.2);
  const double climb = (up - ground).norm() / 0.6;
  const Trajectory flight({0.0, 2.0, 2.0 + climb, 6.0}, {ground, ground, up, up},
                          {kZero, Eigen::Vector3d(0, 0, 0.6), Eigen::Vector3d(0, 0, 0.6), kZero});
  const SearchRun r = search(base_scenario(flight, 6.0, 9));
  ASSERT_TRUE(r.lock.has_value());
  EXPECT_GT(ns_to_s(*r.lock), 2.0) << "locked before take-off: nothing moved";
  EXPECT_LT(ns_to_s(*r.lock), 3.5);
  EXPECT_EQ(r.metrics.false_track_s, 0.0);
}

TEST(Acquisition, StartSearchRestartsAndInitializeStillWorks) {
  Scenario sc = base_scenario(make_line({6, 1.5, 0}, {6, -1.5, 0.3}, 0.8, 0.0), 3.0, 7);
  TrackerConfig c;
  c.target.size = sc.target.shape.extents();
  Tracker tracker(c);
  tracker.start_search(0);
  EXPECT_TRUE(tracker.initialized());
  EXPECT_TRUE(tracker.acquiring());
  tracker.initialize(0, sc.target.trajectory.position(0));
  EXPECT_FALSE(tracker.acquiring());
  EXPECT_FALSE(tracker.lock_time().has_value());
  EXPECT_EQ(tracker.take_estimates().size(), 1u);  // the given start is the first estimate
}

}  // namespace
}  // namespace mavtrack
