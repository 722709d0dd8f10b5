#include "mavtrack/tracker/background_model.hpp"

#include <gtest/gtest.h>

using namespace mavtrack;

namespace {
// A return at `range` along the direction (azimuth, elevation) in degrees, relative to the sensor.
Eigen::Vector3f at(double az_deg, double el_deg, double range) {
  const double a = az_deg * 3.14159265358979 / 180, e = el_deg * 3.14159265358979 / 180;
  return (range * Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e))).cast<float>();
}
}  // namespace

TEST(BackgroundModel, StaticSurfaceBecomesBackgroundAfterMinStatic) {
  BackgroundModel bg(BackgroundConfig{});
  bg.learn(at(10, 2, 8.0), 0);
  EXPECT_FALSE(bg.is_background(at(10, 2, 8.0), 0.02f));  // seen once: could be anything passing
  bg.learn(at(10, 2, 8.01), s_to_ns(1.2));
  EXPECT_TRUE(bg.is_background(at(10, 2, 8.0), 0.02f));
  // In front of the surface (the MAV 0.3 m before a wall) and well beyond it: foreground.
  EXPECT_FALSE(bg.is_background(at(10, 2, 7.7), 0.02f));
  EXPECT_FALSE(bg.is_background(at(10, 2, 9.0), 0.02f));
  // Another direction has learned nothing.
  EXPECT_FALSE(bg.is_background(at(-20, 2, 8.0), 0.02f));
}

TEST(BackgroundModel, GapToTheSurfaceBehindWithinThePulseLength) {
  BackgroundModel bg(BackgroundConfig{});
  bg.learn(at(10, 2, 8.0), 0);
  EXPECT_FLOAT_EQ(bg.gap_to_surface(at(10, 2, 7.8)), 0.f);  // the surface is not static yet
  bg.learn(at(10, 2, 8.0), s_to_ns(1.2));
  EXPECT_NEAR(bg.gap_to_surface(at(10, 2, 7.8)), 0.2f, 1e-4f);  // may be an echo mixed with it
  EXPECT_NEAR(bg.gap_to_surface(at(10, 2, 7.6)), 0.4f, 1e-4f);
  EXPECT_FLOAT_EQ(bg.gap_to_surface(at(10, 2, 7.5)), 0.f);   // beyond the pulse length (0.45 m)
  EXPECT_FLOAT_EQ(bg.gap_to_surface(at(10, 2, 8.05)), 0.f);  // behind it
  EXPECT_FLOAT_EQ(bg.gap_to_surface(at(-20, 2, 7.8)), 0.f);  // nothing learned there
}

TEST(BackgroundModel, EdgeCellHoldsTwoSurfacesAndAPassingObjectIsIgnored) {
  BackgroundModel bg(BackgroundConfig{});
  // A column edge: the cell sees the column at 4 m and the wall behind at 14 m, alternately.
  for (int k = 0; k <= 20; ++k) bg.learn(at(0, 5, k % 2 ? 4.0 : 14.0), s_to_ns(0.1 * k));
  EXPECT_TRUE(bg.is_background(at(0, 5, 4.0), 0.02f));
  EXPECT_TRUE(bg.is_background(at(0, 5, 14.0), 0.02f));
  // Something passes at 8 m for a moment: both slots hold live surfaces, so it is not learned.
  bg.learn(at(0, 5, 8.0), s_to_ns(2.05));
  bg.learn(at(0, 5, 8.0), s_to_ns(3.5));
  EXPECT_FALSE(bg.is_background(at(0, 5, 8.0), 0.02f));
}

TEST(BackgroundModel, ObjectThatStaysBecomesBackgroundAfterTheOldSurfaceIsForgotten) {
  BackgroundConfig cfg;
  BackgroundModel bg(cfg);
  for (int k = 0; k <= 10; ++k) bg.learn(at(30, 0, 10.0), s_to_ns(0.2 * k));
  for (int k = 0; k <= 10; ++k) bg.learn(at(30, 0, 12.0), s_to_ns(0.2 * k));
  // A crate is put down at 6 m and stays: once both old surfaces are forgotten, it is background.
  const double t0 = 2.0 + cfg.forget_s + 0.1;
  for (int k = 0; k <= 10; ++k) bg.learn(at(30, 0, 6.0), s_to_ns(t0 + 0.2 * k));
  EXPECT_TRUE(bg.is_background(at(30, 0, 6.0), 0.02f));
}

TEST(BackgroundModel, DisabledModelClassifiesNothing) {
  BackgroundConfig cfg;
  cfg.enabled = false;
  BackgroundModel bg(cfg);
  bg.learn(at(0, 0, 5), 0);
  bg.learn(at(0, 0, 5), s_to_ns(2.0));
  EXPECT_FALSE(bg.is_background(at(0, 0, 5), 0.1f));
}
