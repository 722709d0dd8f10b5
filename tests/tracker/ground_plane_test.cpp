#include "mavtrack/tracker/ground_plane.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mavtrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Returns of a sensor 1.5 m above a plane tilted by `tilt_deg` about the y axis (a robot on a
// slope seen in its own level frame), with a crate, a wall and a MAV standing on the plane, and
// 2 cm of range noise along each ray.
std::vector<Eigen::Vector3f> scene(double tilt_deg, bool with_ground, std::mt19937& rng) {
  const double slope = std::tan(tilt_deg * kPi / 180.0);
  const auto ground = [&](double x, double /*y*/) { return -1.5 + slope * x; };
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3f> pts;
  const auto add = [&](const Eigen::Vector3d& p) { pts.push_back((p + noise(rng) * p.normalized()).cast<float>()); };
  for (int i = 0; i < 20000; ++i) {
    const double x = 2 + 25 * u(rng), y = -10 + 20 * u(rng);
    double z = ground(x, y);
    if (!with_ground) continue;
    // A 2 x 2 x 1 m crate at (8, 3): its top hides the ground under it.
    if (std::abs(x - 8) < 1 && std::abs(y - 3) < 1) z += 1.0;
    add({x, y, z});
  }
  // A wall at x = 27, 3 m high.
  for (int i = 0; i < 3000; ++i) {
    const double y = -10 + 20 * u(rng), h = 3 * u(rng);
    add({27, y, ground(27, y) + h});
  }
  // A Tello resting on the ground at 15 m: a few dozen returns up to 4 cm above it.
  for (int i = 0; i < 40; ++i) {
    const double x = 15 + 0.1 * u(rng), y = 0.1 * u(rng);
    add({x, y, ground(x, y) + 0.041 * u(rng)});
  }
  return pts;
}

TEST(GroundSurvey, FitsATiltedGroundUnderObjectsAndAMav) {
  for (const double tilt : {0.0, 2.0, -5.0}) {
    std::mt19937 rng(5);
    GroundSurvey survey({}, Eigen::Vector3d::Zero(), 0.02, 0.05 * kPi / 180.0);
    for (const Eigen::Vector3f& p : scene(tilt, true, rng)) survey.add(p);
    const std::optional<GroundPlane> g = survey.estimate();
    ASSERT_TRUE(g.has_value()) << tilt;
    EXPECT_NEAR(g->height, -1.5, 0.01) << tilt;
    EXPECT_NEAR(std::atan(g->slope_x) * 180 / kPi, tilt, 0.05) << tilt;
    EXPECT_NEAR(g->slope_y, 0.0, 0.002) << tilt;
    // Under the MAV at 15 m, within 1 cm.
    EXPECT_NEAR(g->at(15, 0), -1.5 + std::tan(tilt * kPi / 180) * 15, 0.01) << tilt;
    EXPECT_GT(g->inliers, 18000) << tilt;
    EXPECT_LT(g->rms_m, 0.03);
  }
}

TEST(GroundSurvey, NoGroundInViewGivesNoPlane) {
  std::mt19937 rng(5);
  GroundSurvey survey({}, Eigen::Vector3d::Zero(), 0.02, 0.05 * kPi / 180.0);
  // Only a wall (and the MAV): its foot is no extended surface.
  for (const Eigen::Vector3f& p : scene(0.0, false, rng)) survey.add(p);
  EXPECT_FALSE(survey.estimate().has_value());
  // Nothing at all.
  EXPECT_FALSE(GroundSurvey({}, Eigen::Vector3d::Zero(), 0.02, 0.001).estimate().has_value());
}

TEST(GroundSurvey, ReturnsLookingUpAreNoCandidates) {
  GroundSurvey survey({}, Eigen::Vector3d(0, 0, 1.0), 0.02, 0.001);
  survey.add(Eigen::Vector3f(10, 0, 1.5));   // above the sensor
  survey.add(Eigen::Vector3f(10, 0, 0.95));  // 0.3 deg below the horizon: a wall, not the ground
  survey.add(Eigen::Vector3f(0.2, 0, 0.0));  // inside the minimum distance
  EXPECT_EQ(survey.size(), 0u);
  survey.add(Eigen::Vector3f(10, 0, 0.0));
  EXPECT_EQ(survey.size(), 1u);
}

}  // namespace
}  // namespace mavtrack
