// The tracker on synthetic point streams, without the simulator (the whole simulated flights are
// in tracker_e2e_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {
namespace {

TEST(Tracker, SkipsNoReturnsAndNonFinitePoints) {
  TrackerConfig cfg;
  Tracker tracker(cfg);
  tracker.initialize(0, Eigen::Vector3d(5, 0, 0));
  std::vector<Point> pts;
  for (int k = 0; k < 3000; ++k) {
    Point p;
    p.t = k * 100'000;  // 10 kHz over 0.3 s
    if (k % 3 == 0) p.xyz = Eigen::Vector3f(5.f + 0.01f * static_cast<float>(k % 5), 0.f, 0.f);
    if (k % 3 == 1) p.xyz = Eigen::Vector3f(std::nanf(""), 0.f, 0.f);
    if (k % 7 == 0) p.xyz = Eigen::Vector3f(INFINITY, 0.f, 0.f);
    pts.push_back(p);
  }
  tracker.process(pts);
  tracker.finish();
  const auto est = tracker.take_estimates();
  ASSERT_FALSE(est.empty());
  for (const Estimate& e : est) {
    EXPECT_TRUE(e.p.allFinite());
    EXPECT_NE(e.status, TrackStatus::lost);
  }
}

}  // namespace
}  // namespace mavtrack
