#include "mavtrack/tracker/integration_policy.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

struct Policy : ::testing::Test {
  TrackerConfig cfg;
  DensityModel density{sensor_spec(SensorModel::horizon), cfg.target.size, cfg.target.reflectivity, cfg.target.fill};
  IntegrationPolicy policy{cfg.streams, cfg.target.size, density};
};

TEST_F(Policy, CloseAndSlowUsesTheShortestTimes) {
  const auto hf = policy.hf(1.5, 0.0);
  EXPECT_DOUBLE_EQ(hf.integration_s, cfg.streams.hf.min_integration_s);
  EXPECT_TRUE(hf.density_reached);
  const auto mf = policy.mf(1.5, 0.0);
  EXPECT_DOUBLE_EQ(mf.integration_s, cfg.streams.mf.min_integration_s);
}

TEST_F(Policy, IntegrationGrowsWithDistanceAndReachesTheCount) {
  double last = 0;
  for (double d : {2.0, 4.0, 6.0, 8.0}) {
    const auto mf = policy.mf(d, 0.0);
    EXPECT_GE(mf.integration_s, last);
    last = mf.integration_s;
    if (mf.density_reached) {
      EXPECT_GE(mf.expected_points, cfg.streams.mf.min_points * cfg.streams.density_safety - 1e-6);
      // Shortest: a little less would miss the count (unless at the lower limit).
      if (mf.integration_s > cfg.streams.mf.min_integration_s) {
        EXPECT_LT(density.expected_points(d, 0.98 * mf.integration_s, 0),
                  cfg.streams.mf.min_points * cfg.streams.density_safety);
      }
    }
  }
  EXPECT_GT(last, cfg.streams.mf.min_integration_s);
}

TEST_F(Policy, UnreachableUsesTheMaximum) {
  const auto hf = policy.hf(14.0, 0.0);
  EXPECT_DOUBLE_EQ(hf.integration_s, cfg.streams.hf.max_integration_s);
  EXPECT_FALSE(hf.density_reached);
  const auto mf = policy.mf(30.0, 0.0);
  EXPECT_DOUBLE_EQ(mf.integration_s, cfg.streams.mf.max_integration_s);
  EXPECT_FALSE(mf.density_reached);
}

TEST_F(Policy, HighFrequencyBlurBound) {
  // At 3 m/s the blur bound 0.5 x 92.5 mm / 3 m/s = 15.4 ms caps HF although the count would
  // need more at 8 m.
  const auto hf = policy.hf(8.0, 3.0);
  EXPECT_NEAR(hf.integration_s, 0.5 * 0.0925 / 3.0, 1e-9);
  EXPECT_TRUE(hf.blur_limited);
  EXPECT_LE(3.0 * hf.integration_s, cfg.streams.blur_fraction * 0.0925 + 1e-12);
  // MF has no blur bound.
  EXPECT_GT(policy.mf(8.0, 3.0).integration_s, hf.integration_s);
  // Slow: the same distance gets the density-driven time.
  EXPECT_GT(policy.hf(8.0, 0.2).integration_s, hf.integration_s);
}

}  // namespace
}  // namespace mavtrack
