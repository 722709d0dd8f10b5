#include "mavtrack/tracker/odometry.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace mavtrack {
namespace {

TEST(Odometry, InterpolatesAndHoldsTheEnds) {
  Odometry odo(10.0);
  EXPECT_DOUBLE_EQ(odo.yaw(123), 0.0);
  odo.add(s_to_ns(1.0), 0.2);
  odo.add(s_to_ns(2.0), 0.4);
  odo.add(s_to_ns(2.0), 9.0);  // not after the last: ignored
  EXPECT_DOUBLE_EQ(odo.yaw(0), 0.2);
  EXPECT_NEAR(odo.yaw(s_to_ns(1.5)), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(odo.yaw(s_to_ns(3.0)), 0.4);
}

TEST(Odometry, TheYawStaysContinuousAcrossPi) {
  Odometry odo(10.0);
  const double pi = std::numbers::pi;
  odo.add(0, pi - 0.1);
  odo.add(s_to_ns(1.0), -pi + 0.1);  // turned 0.2 rad on, across the cut
  EXPECT_NEAR(odo.yaw(s_to_ns(0.5)), pi, 1e-12);
  EXPECT_NEAR(odo.yaw(s_to_ns(1.0)), pi + 0.1, 1e-12);
}

TEST(Odometry, OldSamplesAreDroppedButTheRecentPastInterpolates) {
  Odometry odo(1.0);
  for (int i = 0; i <= 2000; ++i) odo.add(s_to_ns(i * 0.01), i * 0.001);
  EXPECT_NEAR(odo.yaw(s_to_ns(19.505)), 1.9505, 1e-9);
  // Long before the kept span: the oldest kept sample.
  EXPECT_GT(odo.yaw(0), 0.5);
}

}  // namespace
}  // namespace mavtrack
