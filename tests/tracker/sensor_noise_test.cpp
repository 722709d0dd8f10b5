#include "mavtrack/tracker/sensor_noise.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

TEST(SensorNoise, FromTheDataSheetOrTheConfiguredRangeNoise) {
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  const SensorNoise sheet(spec, std::nullopt), given(spec, 0.05);
  EXPECT_DOUBLE_EQ(sheet.range_sigma, spec.range_noise);
  EXPECT_DOUBLE_EQ(given.range_sigma, 0.05);
  EXPECT_DOUBLE_EQ(sheet.point_sigma(0.0), spec.range_noise);
  const double d = 20.0, sa = d * deg_to_rad(spec.angular_noise_deg);
  EXPECT_DOUBLE_EQ(sheet.point_sigma(d), std::sqrt(spec.range_noise * spec.range_noise + sa * sa));
  EXPECT_DOUBLE_EQ(sheet.footprint_rad, deg_to_rad(std::max(spec.beam_div_h_deg, spec.beam_div_v_deg)));
}

TEST(SensorNoise, GrazingGroundReturnsHaveLittleHeightNoise) {
  const SensorNoise n(sensor_spec(SensorModel::horizon), std::nullopt);
  EXPECT_DOUBLE_EQ(n.ground_z_sigma(1.0, 1.0), n.range_sigma);  // straight down: all range noise
  EXPECT_NEAR(n.ground_z_sigma(30.0, 0.0), 30.0 * n.angular_sigma, 1e-12);
  EXPECT_LT(n.ground_z_sigma(30.0, 1.0), n.point_sigma(30.0));
}

}  // namespace
}  // namespace mavtrack
