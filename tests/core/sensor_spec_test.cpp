#include "mavtrack/core/sensor_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/random.hpp"

namespace mavtrack {
namespace {

Eigen::Vector3d from_az_el(double az_deg, double el_deg) {
  const double az = deg_to_rad(az_deg), el = deg_to_rad(el_deg);
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

TEST(SensorSpec, NamesRoundTrip) {
  EXPECT_EQ(all_sensor_models().size(), 6u);
  for (SensorModel m : all_sensor_models()) {
    EXPECT_EQ(parse_sensor_model(to_string(m)), m);
    EXPECT_EQ(sensor_spec(m).model, m);
  }
  EXPECT_FALSE(parse_sensor_model("velodyne").has_value());
  EXPECT_FALSE(parse_sensor_model("").has_value());
}

// Livox data sheets.
TEST(SensorSpec, DataSheetValues) {
  const SensorSpec& h = sensor_spec(SensorModel::horizon);
  EXPECT_EQ(h.lasers, 6);
  EXPECT_DOUBLE_EQ(h.point_rate, 240000);
  EXPECT_NEAR(h.point_interval_ns(), 4166.67, 0.01);
  EXPECT_DOUBLE_EQ(h.fov_h_deg, 81.7);
  EXPECT_DOUBLE_EQ(h.fov_v_deg, 25.1);
  EXPECT_DOUBLE_EQ(h.fov_v_min_deg, -12.55);
  EXPECT_DOUBLE_EQ(h.range_at_10pct, 90);
  EXPECT_DOUBLE_EQ(h.beam_div_v_deg, 0.28);
  EXPECT_DOUBLE_EQ(h.beam_div_h_deg, 0.03);
  EXPECT_DOUBLE_EQ(h.range_noise, 0.02);

  const SensorSpec& a = sensor_spec(SensorModel::avia);
  EXPECT_EQ(a.lasers, 6);
  EXPECT_DOUBLE_EQ(a.point_rate, 240000);
  EXPECT_DOUBLE_EQ(a.fov_h_deg, 70.4);
  EXPECT_DOUBLE_EQ(a.fov_v_deg, 77.2);
  EXPECT_TRUE(a.circular_fov);
  EXPECT_DOUBLE_EQ(a.range_at_10pct, 190);

  const SensorSpec& m40 = sensor_spec(SensorModel::mid40);
  EXPECT_EQ(m40.lasers, 1);
  EXPECT_DOUBLE_EQ(m40.point_rate, 100000);
  EXPECT_NEAR(m40.point_interval_ns(), 10000, 1e-9);
  EXPECT_DOUBLE_EQ(m40.fov_h_deg, 38.4);
  EXPECT_TRUE(m40.circular_fov);

  const SensorSpec& m70 = sensor_spec(SensorModel::mid70);
  EXPECT_EQ(m70.lasers, 1);
  EXPECT_DOUBLE_EQ(m70.fov_h_deg, 70.4);
  EXPECT_DOUBLE_EQ(m70.min_range, 0.05);

  const SensorSpec& m360 = sensor_spec(SensorModel::mid360);
  EXPECT_EQ(m360.lasers, 4);
  EXPECT_DOUBLE_EQ(m360.point_rate, 200000);
  EXPECT_NEAR(m360.point_interval_ns(), 5000, 1e-9);
  EXPECT_TRUE(m360.spinning);
  EXPECT_DOUBLE_EQ(m360.fov_v_min_deg, -7);
  EXPECT_DOUBLE_EQ(m360.fov_v_min_deg + m360.fov_v_deg, 52);
  EXPECT_DOUBLE_EQ(m360.range_at_10pct, 40);

  const SensorSpec& t = sensor_spec(SensorModel::tele15);
  EXPECT_DOUBLE_EQ(t.fov_h_deg, 14.5);
  EXPECT_DOUBLE_EQ(t.fov_v_deg, 16.2);
  EXPECT_DOUBLE_EQ(t.point_rate, 240000);
}

TEST(SensorSpec, InFovRectangularWithRoundedCorners) {
  const SensorSpec& h = sensor_spec(SensorModel::horizon);
  EXPECT_TRUE(h.in_fov(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(h.in_fov(from_az_el(40.0, 0.0)));
  EXPECT_TRUE(h.in_fov(from_az_el(-40.0, 0.0)));
  EXPECT_FALSE(h.in_fov(from_az_el(41.5, 0.0)));
  EXPECT_TRUE(h.in_fov(from_az_el(0.0, 12.4)));
  EXPECT_FALSE(h.in_fov(from_az_el(0.0, 12.7)));
  EXPECT_FALSE(h.in_fov(from_az_el(0.0, -12.7)));
  EXPECT_FALSE(h.in_fov(-Eigen::Vector3d::UnitX()));
  // The extreme corner is cut off by the rounding, a point well inside it is not.
  EXPECT_FALSE(h.in_fov(from_az_el(40.5, 12.4)));
  EXPECT_TRUE(h.in_fov(from_az_el(28.0, 12.4)));
}

TEST(SensorSpec, InFovCircularAndElliptical) {
  const SensorSpec& m = sensor_spec(SensorModel::mid40);
  EXPECT_TRUE(m.in_fov(from_az_el(19.0, 0.0)));
  EXPECT_FALSE(m.in_fov(from_az_el(19.4, 0.0)));
  EXPECT_TRUE(m.in_fov(from_az_el(0.0, -19.0)));
  EXPECT_FALSE(m.in_fov(from_az_el(14.0, 14.0)));  // 19.7 deg off axis on the diagonal
  const SensorSpec& a = sensor_spec(SensorModel::avia);
  EXPECT_TRUE(a.in_fov(from_az_el(0.0, 38.0)));   // taller than wide
  EXPECT_FALSE(a.in_fov(from_az_el(36.0, 0.0)));  // 35.2 deg half width
  EXPECT_TRUE(a.in_fov(from_az_el(34.5, 0.0)));
}

TEST(SensorSpec, InFovSpinning) {
  const SensorSpec& m = sensor_spec(SensorModel::mid360);
  EXPECT_TRUE(m.in_fov(from_az_el(180.0, 0.0)));
  EXPECT_TRUE(m.in_fov(from_az_el(-90.0, 51.0)));
  EXPECT_FALSE(m.in_fov(from_az_el(10.0, 53.0)));
  EXPECT_FALSE(m.in_fov(from_az_el(10.0, -8.0)));
}

// The solid angle agrees with a Monte Carlo estimate of in_fov over the sphere.
TEST(SensorSpec, SolidAngleMatchesInFov) {
  for (SensorModel model : all_sensor_models()) {
    const SensorSpec& s = sensor_spec(model);
    constexpr int kSamples = 400000;
    int in = 0;
    for (int k = 0; k < kSamples; ++k) {
      // Uniform on the sphere.
      const double z = 2.0 * uniform01(11, static_cast<std::uint64_t>(k), 0) - 1.0;
      const double phi = 2.0 * std::numbers::pi * uniform01(11, static_cast<std::uint64_t>(k), 1);
      const double r = std::sqrt(1.0 - z * z);
      in += s.in_fov(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)) ? 1 : 0;
    }
    const double mc = 4.0 * std::numbers::pi * in / kSamples;
    EXPECT_NEAR(s.fov_solid_angle(), mc, 0.02 * mc + 0.003) << to_string(model);
  }
}

}  // namespace
}  // namespace mavtrack
