#include "mavtrack/sim/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mavtrack/core/pose.hpp"

using namespace mavtrack;

TEST(Scene, BoxHitFromOutsideGivesNearFaceAndIncidence) {
  const Box box{Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(1, 2, 2), 0.0, 0.4};
  const auto hit = intersect(box, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range, 4.5, 1e-12);
  EXPECT_NEAR(hit->cos_incidence, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(hit->reflectivity, 0.4);
  // Oblique ray to the same face: cos(incidence) = cos(10 deg).
  const Eigen::Vector3d d(std::cos(deg_to_rad(10)), std::sin(deg_to_rad(10)), 0);
  const auto oblique = intersect(box, Eigen::Vector3d::Zero(), d);
  ASSERT_TRUE(oblique);
  EXPECT_NEAR(oblique->range, 4.5 / d.x(), 1e-12);
  EXPECT_NEAR(oblique->cos_incidence, d.x(), 1e-12);
}

TEST(Scene, BoxMissesAndBehind) {
  const Box box{Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(1, 2, 2), 0.0, 0.4};
  EXPECT_FALSE(intersect(box, Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(intersect(box, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0.3, 0).normalized()));
  EXPECT_TRUE(intersect(box, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0.19, 0).normalized()));
}

TEST(Scene, YawedBoxCornerIsNearest) {
  // A unit cube turned by 45 deg shows its vertical edge to a ray along x: hit at 5 - sqrt(2)/2.
  const Box box{Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(1, 1, 1), deg_to_rad(45), 0.5};
  const auto hit = intersect(box, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range, 5 - std::sqrt(0.5), 1e-9);
}

TEST(Scene, CylinderSideAndCap) {
  const Cylinder c{Eigen::Vector3d(3, 0, 0), 0.5, 1.0, 0.3};
  const auto side = intersect(c, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->range, 2.5, 1e-12);
  EXPECT_NEAR(side->cos_incidence, 1.0, 1e-12);
  const auto cap = intersect(c, Eigen::Vector3d(3, 0.2, 5), -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(cap);
  EXPECT_NEAR(cap->range, 4.5, 1e-12);
  EXPECT_FALSE(intersect(c, Eigen::Vector3d(0, 0, 0.6), Eigen::Vector3d::UnitX()));
}

TEST(Scene, GroundPlaneAndNearestOfMany) {
  Scene scene;
  scene.ground_z = 0.0;
  scene.boxes.push_back(Box{Eigen::Vector3d(10, 0, 1), Eigen::Vector3d(0.2, 4, 2), 0, 0.6});
  const Eigen::Vector3d o(0, 0, 1);
  // Down-looking ray hits the ground at 1 / sin(el).
  const Eigen::Vector3d down = Eigen::Vector3d(1, 0, -0.2).normalized();
  auto g = scene.intersect(o, down, 100);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->range, 1.0 / 0.2 * std::sqrt(1.04), 1e-9);
  EXPECT_DOUBLE_EQ(g->reflectivity, 0.2);
  // Horizontal ray: the wall at 9.9 m.
  auto w = scene.intersect(o, Eigen::Vector3d::UnitX(), 100);
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->range, 9.9, 1e-9);
  // Beyond max range: nothing.
  EXPECT_FALSE(scene.intersect(o, Eigen::Vector3d::UnitX(), 5));
  EXPECT_FALSE(scene.intersect(o, Eigen::Vector3d(0, 0, 1), 100));
}

TEST(Scene, TelloShapeHasPublishedDimensions) {
  const Shape tello = make_tello_shape(0.1);
  const Eigen::Vector3d e = tello.extents();
  EXPECT_NEAR(e.x(), 0.098, 1e-9);
  EXPECT_NEAR(e.y(), 0.0925, 1e-9);
  EXPECT_NEAR(e.z(), 0.041, 1e-9);
  EXPECT_GE(tello.bounding_radius(), 0.5 * e.maxCoeff());
  EXPECT_LE(tello.bounding_radius(), 0.5 * e.norm());
  // A ray down through a propeller guard hits the guard disc top (z = 0.0165), not the body.
  const auto hit = tello.intersect(Eigen::Vector3d(0.027, 0.02425, 1), -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range, 1 - 0.0165, 1e-9);
  const Shape person = make_person_shape(1.7, 0.4);
  EXPECT_NEAR(person.extents().z(), 1.7, 1e-9);
}
