#include "mavtrack/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

using namespace mavtrack;

namespace {

Scenario wall_scenario(double wall_x, double reflectivity, SensorModel model = SensorModel::horizon) {
  Scenario s;
  s.seed = 3;
  s.duration = 0.2;
  s.sensor.model = model;
  s.scene.boxes.push_back(Box{Eigen::Vector3d(wall_x + 0.1, 0, 0), Eigen::Vector3d(0.2, 400, 400), 0, reflectivity});
  s.target.shape = make_tello_shape(0.1);
  s.target.trajectory = make_line({-50, 0, 0}, {-50, 0.1, 0}, 1.0, 1.0);  // far behind the sensor
  return s;
}

std::vector<Point> run(const Scenario& s, SimulatorOptions o = {}) {
  Simulator sim(s, o);
  std::vector<Point> all;
  PointChunk c;
  while (sim.next(c)) all.insert(all.end(), c.points.begin(), c.points.end());
  return all;
}

}  // namespace

TEST(Simulator, SameSeedSameRecordingOtherSeedDiffers) {
  Scenario s = wall_scenario(10, 0.5);
  const auto a = run(s), b = run(s);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  s.seed = 4;
  const auto c = run(s);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < std::min(a.size(), c.size()); ++i) differing += !(a[i] == c[i]);
  EXPECT_GT(differing, a.size() / 2);
}

TEST(Simulator, WallRangeAndNoiseMatchTheModel) {
  const double x = 10.0;
  const auto pts = run(wall_scenario(x, 0.5));
  ASSERT_GT(pts.size(), 40000u);  // 0.2 s at 240 k pts/s
  // The wall is a plane at x = 10: the x coordinate of each return scatters by the range noise
  // projected on x (the ray is within 13 deg of the axis).
  std::vector<double> ex;
  for (const Point& p : pts)
    if (!p.is_no_return()) ex.push_back(p.xyz.x() - x);
  ASSERT_GT(ex.size(), pts.size() * 9 / 10);
  const double mean = std::accumulate(ex.begin(), ex.end(), 0.0) / ex.size();
  double var = 0;
  for (double e : ex) var += (e - mean) * (e - mean);
  const double sd = std::sqrt(var / ex.size());
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.003);
  // Times are the sensor's point interval apart, lines round-robin.
  EXPECT_EQ(pts[6].line, pts[0].line);
  EXPECT_NEAR(static_cast<double>(pts[1000].t - pts[0].t), 1000 * 1e9 / 240000, 1.0);
}

TEST(Simulator, DetectionRangeFollowsReflectivity) {
  // Horizon: 90 / 260 m at 10 / 80 % reflectivity at normal incidence. Count beams within 14 deg
  // of the wall normal (cos >= 0.97), whose limits are within 2 % of the data sheet's.
  auto fraction_seen = [](double x, double reflectivity) {
    const Scenario s = wall_scenario(x, reflectivity);
    const auto pts = run(s);
    const ScanPattern pattern(s.sensor.model, s.seed);
    std::size_t seen = 0, beams = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pattern.direction(static_cast<std::int64_t>(i)).x() < 0.97) continue;
      ++beams;
      seen += !pts[i].is_no_return();
    }
    EXPECT_GT(beams, 1000u);
    return static_cast<double>(seen) / beams;
  };
  EXPECT_GT(fraction_seen(70, 0.1), 0.95);
  EXPECT_LT(fraction_seen(120, 0.1), 0.05);
  EXPECT_GT(fraction_seen(200, 0.8), 0.95);
  EXPECT_LT(fraction_seen(340, 0.8), 0.05);
}

TEST(Simulator, NoReturnsEmittedAsZerosOrDropped) {
  Scenario s = wall_scenario(10, 0.5);
  s.scene.boxes.clear();  // open sky
  s.scene.ground_z = -1.0;
  const auto with = run(s);
  std::size_t zeros = 0;
  for (const Point& p : with) zeros += p.is_no_return();
  EXPECT_GT(zeros, with.size() / 3);  // the upper part of the FoV sees nothing
  s.sensor.emit_no_returns = false;
  const auto without = run(s);
  EXPECT_EQ(without.size(), with.size() - zeros);
  for (const Point& p : without) EXPECT_FALSE(p.is_no_return());
}

TEST(Simulator, TargetPointsLieOnTheMavAndMixedPixelsAppearNearAWall) {
  // A Tello hovering 5 m ahead; a wall behind it at `gap` metres.
  auto mav_points = [](double gap, int& between) {
    Scenario s = wall_scenario(5.0 + gap, 0.5);
    s.duration = 0.5;
    s.target.trajectory = make_line({5, 0, 0}, {5, 0.001, 0}, 0.1, 1.0);
    s.target.fixed_yaw = 0;
    s.sensor.range_noise = 0.0;
    const auto pts = run(s);
    int on = 0;
    between = 0;
    for (const Point& p : pts) {
      if (p.is_no_return()) continue;
      const Eigen::Vector3d q = p.xyz.cast<double>();
      if (std::abs(q.y()) > 0.1 || std::abs(q.z()) > 0.1) continue;
      if (std::abs(q.x() - 5.0) < 0.051)
        ++on;
      else if (q.x() > 5.06 && q.x() < 5.0 + gap - 0.01)
        ++between;
    }
    return on;
  };
  int between_near = 0, between_far = 0;
  const int on_near = mav_points(0.3, between_near);
  const int on_far = mav_points(2.0, between_far);
  // 0.5 s of a Horizon on a Tello at 5 m, at the FoV centre where the sweep is fastest and the
  // pattern sparsest (docs/SIMULATOR.md): ~11 and ~8 points.
  EXPECT_GT(on_far, 5);
  EXPECT_GT(on_near, 4);
  EXPECT_EQ(between_far, 0);   // separate echoes: one of them is reported, nothing in between
  EXPECT_GT(between_near, 0);  // merged echoes: points between the MAV and the wall
}

TEST(Simulator, FirstReturnKeepsADarkMavInFrontOfABrightWall) {
  // A 10 % Tello hovering 12 m ahead, a 90 % wall 6 m behind it: beams that only partly cover the
  // Tello carry more energy from the wall. First-return mode reports the Tello, strongest-return
  // mode mostly the wall.
  auto on_mav = [](ReturnMode mode) {
    Scenario s = wall_scenario(18.0, 0.9);
    s.duration = 2.0;
    s.target.trajectory = make_line({12, 0, 0}, {12, 0.001, 0}, 0.1, 1.0);
    s.target.fixed_yaw = 0;
    s.sensor.return_mode = mode;
    int on = 0;
    for (const Point& p : run(s))
      if (!p.is_no_return() && (p.xyz.cast<double>() - Eigen::Vector3d(12, 0, 0)).norm() < 0.12) ++on;
    return on;
  };
  const int first = on_mav(ReturnMode::first), strongest = on_mav(ReturnMode::strongest);
  EXPECT_GT(first, 10);
  EXPECT_GT(first, 2 * strongest);
}

TEST(Simulator, RobotYawRotatesTheScene) {
  // A wall to the left (y = +6); the sensor looks along x. After the robot turns +90 deg the wall
  // is straight ahead.
  Scenario s;
  s.duration = 3.0;
  s.sensor.model = SensorModel::horizon;
  s.scene.boxes.push_back(Box{Eigen::Vector3d(0, 6.1, 0), Eigen::Vector3d(400, 0.2, 400), 0, 0.5});
  s.target.shape = make_tello_shape(0.1);
  s.target.trajectory = make_line({-50, 0, 0}, {-50, 0.1, 0}, 1.0, 1.0);
  Simulator sim(s);
  PointChunk c;
  sim.command_yaw_rate(std::numbers::pi / 2 / 2.0);  // 90 deg in 2 s
  std::vector<Point> late;
  while (sim.next(c)) {
    if (sim.now() >= s_to_ns(2.0) && sim.robot_yaw(sim.now()) > 1.5) sim.command_yaw_rate(0.0);
    if (c.begin() > s_to_ns(2.5)) late.insert(late.end(), c.points.begin(), c.points.end());
  }
  EXPECT_NEAR(sim.robot_yaw(s_to_ns(2.9)), std::numbers::pi / 2, 0.01);
  std::vector<double> xs;
  for (const Point& p : late)
    if (!p.is_no_return() && std::abs(p.xyz.y()) < 0.5 && std::abs(p.xyz.z()) < 0.5) xs.push_back(p.xyz.x());
  ASSERT_GT(xs.size(), 100u);
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  EXPECT_NEAR(xs[xs.size() / 2], 6.0, 0.05);
}
