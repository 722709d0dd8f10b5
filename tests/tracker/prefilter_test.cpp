// The prefilter's rules on hand-placed returns: region, ground cut, blind zone, order, search.
#include "mavtrack/tracker/prefilter.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace mavtrack {
namespace {

struct PrefilterTest : ::testing::Test {
  TrackerConfig cfg = [] {
    TrackerConfig c;
    c.sensor.pose.position = {0, 0, 1.0};
    c.background.enabled = false;
    return c;
  }();
  SensorNoise noise{sensor_spec(cfg.sensor.model), cfg.sensor.range_noise};
  std::optional<GroundPlane> plane = GroundPlane{};  // z = 0
  PointWindow out;

  // A region at `p` (world), radius 0.5 m, standing still.
  Prefilter make(const Eigen::Vector3d& p) {
    Prefilter f(cfg, noise);
    KalmanState pred;
    pred.x.head<3>() = p;
    pred.P = 1e-4 * Matrix6d::Identity();
    f.follow(pred, p, 0.5, 0.0, plane);
    return f;
  }
  // A return at world position w (the sensor does not turn: sensor frame = world - mount).
  static Point at(const Eigen::Vector3d& w, TimeNs t) { return {(w - Eigen::Vector3d(0, 0, 1.0)).cast<float>(), t}; }
};

TEST_F(PrefilterTest, KeepsTheRegionAndCutsTheGround) {
  Prefilter f = make({5, 0, 0.5});
  const std::vector<Point> pts = {
      at({5.1, 0, 0.5}, 1),    // in the region
      at({5, 3, 0.5}, 2),      // 3 m away
      at({5, 0.2, 0.001}, 3),  // on the ground, inside the region
      {},                      // a no-return
      at({5, -0.1, 0.6}, 4),   // in the region
  };
  f.insert(pts, 0, 4'999'999, plane, out);
  const auto kept = out.between(0, 10);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].t, 1);
  EXPECT_EQ(kept[1].t, 4);
  EXPECT_NEAR(kept[0].p.x(), 5.1f, 1e-5f);
  EXPECT_EQ(f.clock(), 4);
  EXPECT_GT(f.region().ground_margin, 0.0);
}

TEST_F(PrefilterTest, ALateReturnIsDroppedAndCounted) {
  Prefilter f = make({5, 0, 0.5});
  std::vector<Point> pts;
  for (int i = 0; i < 20; ++i) pts.push_back(at({5, 0, 0.5}, 100 + i));
  pts[10].t = 50;  // earlier than those before it
  f.insert(pts, 0, 4'999'999, plane, out);
  EXPECT_EQ(out.size(), 19u);
  EXPECT_EQ(f.late(), 1);
  EXPECT_EQ(f.clock(), 119);
}

TEST_F(PrefilterTest, BlindZoneAndNonFiniteReturnsNeverPass) {
  Prefilter f = make({0.05, 0, 1.0});  // a region around the sensor itself
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Point> pts = {at({0.05, 0, 1.0}, 1), {Eigen::Vector3f(nan, 0, 0), 2}};
  f.insert(pts, 0, 4'999'999, plane, out);
  EXPECT_EQ(out.size(), 0u);
}

TEST_F(PrefilterTest, TheSearchCollectsAfterTheStaticSceneIsLearned) {
  Prefilter f(cfg, noise);
  std::vector<Point> pts = {at({4, 0, 1}, 10), at({4, 0, 1}, 20), at({4, 0, 0.0}, 30), at({90, 0, 1}, 40)};
  f.insert_search(pts, 0, 4'999'999, /*collect_from=*/15, plane, out);
  // Before collect_from: only learned; the ground return is cut; 90 m is beyond the search range.
  const auto kept = out.between(0, 100);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].t, 20);
}

TEST_F(PrefilterTest, ATurningRobotRotatesEachReturnByItsOwnYaw) {
  Prefilter f = make({0, 5, 0.5});  // 5 m to the left of the robot's start heading
  f.odometry().add(0, 0.0);
  f.odometry().add(4'000'000, 0.4);
  // At t = 4 ms the robot has turned 0.4 rad: a return straight ahead in the sensor frame lies at
  // yaw 0.4 in the world.
  const Point p{Eigen::Vector3f(5, 0, 0), 4'000'000};
  const Eigen::Matrix3d R = f.rotation_at(4'000'000);
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.4, 1e-12);
  std::vector<Point> pts = {p};
  f.insert_search(pts, 0, 4'999'999, 0, plane, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out.between(0, 5'000'000)[0].p.y(), 5 * std::sin(0.4), 1e-4);
}

}  // namespace
}  // namespace mavtrack
