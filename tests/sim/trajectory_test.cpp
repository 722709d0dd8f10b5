#include "mavtrack/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace mavtrack;

namespace {
double max_speed(const Trajectory& tr) {
  double v = 0;
  for (double t = tr.start(); t <= tr.end(); t += 0.005) v = std::max(v, tr.velocity(t).norm());
  return v;
}
}  // namespace

TEST(Trajectory, LineReachesTargetWithRampsAndHovers) {
  const Eigen::Vector3d a(2, 0, 1), b(12, 0, 1);
  const Trajectory tr = make_line(a, b, 2.0, 10.0, 2.0);
  EXPECT_NEAR(tr.duration(), 10.0, 0.011);
  EXPECT_NEAR((tr.position(0) - a).norm(), 0, 1e-12);
  // 10 m at 2 m/s with 1 s ramps: arrival at 6 s.
  EXPECT_NEAR((tr.position(6.0) - b).norm(), 0, 1e-3);
  EXPECT_NEAR((tr.position(9.0) - b).norm(), 0, 1e-6);
  EXPECT_NEAR(tr.velocity(3.0).x(), 2.0, 1e-6);
  EXPECT_NEAR(max_speed(tr), 2.0, 1e-6);
  // Position is the integral of velocity (Hermite interpolation consistent).
  EXPECT_NEAR(tr.position(0.5).x(), 2 + 0.5 * 2.0 * 0.25, 1e-4);
}

TEST(Trajectory, CircleConstantSpeedAndRadius) {
  const Eigen::Vector3d c(5, 1, 1.5);
  const Trajectory tr = make_circle(c, 1.5, 1.0, 4);
  EXPECT_NEAR(tr.duration(), 4 * 2 * std::numbers::pi * 1.5, 0.02);
  for (double t = 0; t < tr.duration(); t += 0.137) {
    EXPECT_NEAR((tr.position(t) - c).norm(), 1.5, 2e-5) << t;
    EXPECT_NEAR(tr.velocity(t).norm(), 1.0, 2e-3) << t;
    EXPECT_NEAR(tr.position(t).z(), 1.5, 1e-12);
  }
  // Heading follows the flight direction (tangent, counter-clockwise).
  const double t = 1.0;
  const Eigen::Vector3d r = tr.position(t) - c;
  EXPECT_NEAR(std::cos(tr.yaw(t)), -r.y() / 1.5, 1e-3);
}

TEST(Trajectory, Figure8CrossesCentreAndKeepsSpeed) {
  const Eigen::Vector3d c(6, 0, 2);
  const Trajectory tr = make_figure8(c, 2.0, 1.5, 1);
  EXPECT_NEAR((tr.position(0) - c).norm(), 0, 1e-9);
  EXPECT_NEAR((tr.position(tr.duration() / 2) - c).norm(), 0, 1e-3);
  for (double t = 0.05; t < tr.duration(); t += 0.31) EXPECT_NEAR(tr.velocity(t).norm(), 1.5, 5e-3);
}

TEST(Trajectory, WaypointsBoundedAccelerationAndSpeeds) {
  const std::vector<Eigen::Vector3d> pts{{2, 0, 1}, {6, 0, 1}, {6, 4, 1}, {12, 4, 2}};
  const Trajectory tr = make_waypoints(pts, {1.0, 0.5, 2.0}, 2.0);
  EXPECT_NEAR((tr.position(0) - pts[0]).norm(), 0, 1e-12);
  EXPECT_NEAR((tr.position(tr.end()) - pts[3]).norm(), 0, 1e-3);
  EXPECT_NEAR(max_speed(tr), 2.0, 1e-3);
  for (double t = 0.01; t < tr.end() - 0.01; t += 0.01) {
    const double acc = (tr.velocity(t + 0.005) - tr.velocity(t - 0.005)).norm() / 0.01;
    EXPECT_LE(acc, 2.0 * 1.05 + 1e-6) << t;
  }
  // Mid-segment the speed is the segment's.
  EXPECT_NEAR(tr.velocity(2.0).norm(), 1.0, 1e-6);
  EXPECT_THROW(make_waypoints({{0, 0, 0}}, {1.0}), std::invalid_argument);
  EXPECT_THROW(make_waypoints(pts, {1.0, 2.0}), std::invalid_argument);
}

TEST(Trajectory, MocapGlitchesDroppedGapsMarkedJitterSmoothed) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  // 1 m/s along x at ~100 Hz with bunched time stamps, a 1.2 s hole, and a glitch sample.
  for (int i = 0; i < 600; ++i) {
    const double ti = 100.0 + i * 0.01;
    if (ti > 102.0 && ti < 103.2) continue;
    const double jitter = (i % 2 == 0) ? 0.004 : -0.004;
    t.push_back(ti + jitter);
    p.emplace_back(ti - 100.0, 0.0, 1.0);
    if (i == 150) {
      t.push_back(ti + 0.001);
      p.emplace_back(50.0, 0.0, 1.0);  // a 45 m jump within 1 ms
    }
  }
  const Trajectory tr = make_from_mocap(t, p);
  EXPECT_NEAR(tr.start(), 0.0, 1e-12);
  ASSERT_EQ(tr.gaps().size(), 1u);
  EXPECT_FALSE(tr.available(2.5));
  EXPECT_TRUE(tr.available(1.0));
  EXPECT_TRUE(tr.available(4.0));
  for (double s = 0.2; s < tr.end() - 0.2; s += 0.05) {
    if (!tr.available(s)) continue;
    EXPECT_LT(tr.velocity(s).norm(), 1.2) << s;
  }
  // The glitch is gone; positions follow x = t despite the time-stamp jitter.
  // (trajectory time 0 is the first stamp, 100.004 s, where x = 0.004 m)
  for (double s : {0.5, 1.0, 1.5, 1.51, 3.5, 5.0}) EXPECT_NEAR(tr.position(s).x(), s + 0.004, 0.004) << s;
}

TEST(Trajectory, MocapHoleEdgeVelocityIgnoresAStaleSample) {
  // 1 m/s along x at 100 Hz, a 1.4 s stall of the recorder, and a first sample after it that is
  // stamped 0.1 s late (its position is 0.1 m behind): the segment across the hole must keep a
  // plausible speed instead of shooting to the ~5 m/s the stale sample implies.
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 500; ++i) {
    const double ti = i * 0.01;
    if (ti > 1.5 && ti < 2.9) continue;
    t.push_back(ti);
    p.emplace_back(ti, 0.0, 1.0);
  }
  const auto first_after = std::find_if(t.begin(), t.end(), [](double ti) { return ti >= 2.9; }) - t.begin();
  p[static_cast<std::size_t>(first_after)].x() -= 0.1;
  const Trajectory tr = make_from_mocap(t, p);
  ASSERT_EQ(tr.gaps().size(), 1u);
  for (double s = 1.4; s < 3.1; s += 0.01) EXPECT_LT(tr.velocity(s).norm(), 1.6) << s;
}
