#include "mavtrack/io/tracker_config_yaml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

void expect_same(const StreamLimits& a, const StreamLimits& b) {
  EXPECT_EQ(a.min_integration_s, b.min_integration_s);
  EXPECT_EQ(a.max_integration_s, b.max_integration_s);
  EXPECT_EQ(a.min_points, b.min_points);
}

// config/tracker.yaml documents the defaults: loading it must give exactly the built-in config.
TEST(TrackerConfigYaml, ShippedFileHoldsTheDefaults) {
  const TrackerConfig f = load_tracker_config(std::string(MAVTRACK_SOURCE_DIR) + "/config/tracker.yaml");
  const TrackerConfig d;
  EXPECT_EQ(f.target_size, d.target_size);
  EXPECT_EQ(f.target_reflectivity, d.target_reflectivity);
  EXPECT_EQ(f.target_fill, d.target_fill);
  EXPECT_EQ(f.sensor, d.sensor);
  EXPECT_EQ(f.sensor_pose.position, d.sensor_pose.position);
  EXPECT_EQ(f.sensor_pose.roll, d.sensor_pose.roll);
  EXPECT_EQ(f.sensor_pose.pitch, d.sensor_pose.pitch);
  EXPECT_EQ(f.sensor_pose.yaw, d.sensor_pose.yaw);
  EXPECT_EQ(f.range_noise, d.range_noise);
  EXPECT_EQ(f.ground_z, d.ground_z);
  EXPECT_EQ(f.ground_survey_s, d.ground_survey_s);
  EXPECT_EQ(f.mode, d.mode);
  EXPECT_EQ(f.fixed_hz, d.fixed_hz);
  expect_same(f.hf, d.hf);
  expect_same(f.mf, d.mf);
  EXPECT_EQ(f.lf_window_s, d.lf_window_s);
  EXPECT_EQ(f.lf_period_s, d.lf_period_s);
  EXPECT_EQ(f.density_safety, d.density_safety);
  EXPECT_EQ(f.blur_fraction, d.blur_fraction);
  EXPECT_EQ(f.gate_sigma, d.gate_sigma);
  EXPECT_EQ(f.gate_margin, d.gate_margin);
  EXPECT_EQ(f.gate_max_radius, d.gate_max_radius);
  EXPECT_EQ(f.min_cluster_points, d.min_cluster_points);
  EXPECT_EQ(f.nis_gate, d.nis_gate);
  EXPECT_EQ(f.max_speed, d.max_speed);
  EXPECT_EQ(f.max_accel, d.max_accel);
  EXPECT_EQ(f.motion_compensation, d.motion_compensation);
  EXPECT_EQ(f.surface_bias_correction, d.surface_bias_correction);
  EXPECT_EQ(f.ground_margin_sigma, d.ground_margin_sigma);
  EXPECT_EQ(f.accel_psd, d.accel_psd);
  EXPECT_EQ(f.measurement_floor, d.measurement_floor);
  EXPECT_EQ(f.flat_coverage, d.flat_coverage);
  EXPECT_EQ(f.fixed_lag_s, d.fixed_lag_s);
  EXPECT_EQ(f.initial_pos_sigma, d.initial_pos_sigma);
  EXPECT_EQ(f.initial_vel_sigma, d.initial_vel_sigma);
  EXPECT_EQ(f.coast_after_s, d.coast_after_s);
  EXPECT_EQ(f.lost_after_s, d.lost_after_s);
  EXPECT_EQ(f.lost_pos_sigma, d.lost_pos_sigma);
  EXPECT_EQ(f.background.enabled, d.background.enabled);
  EXPECT_EQ(f.background.cell_deg, d.background.cell_deg);
  EXPECT_EQ(f.background.min_el_deg, d.background.min_el_deg);
  EXPECT_EQ(f.background.max_el_deg, d.background.max_el_deg);
  EXPECT_EQ(f.background.learn_margin, d.background.learn_margin);
  EXPECT_EQ(f.background.exclusion, d.background.exclusion);
  EXPECT_EQ(f.background.forget_s, d.background.forget_s);
  EXPECT_EQ(f.background.min_static_s, d.background.min_static_s);
  EXPECT_EQ(f.background.range_tolerance, d.background.range_tolerance);
  EXPECT_EQ(f.background.mixed_depth, d.background.mixed_depth);
  EXPECT_EQ(f.background.mixed_correction, d.background.mixed_correction);
  EXPECT_EQ(f.acquisition.window_s, d.acquisition.window_s);
  EXPECT_EQ(f.acquisition.max_range, d.acquisition.max_range);
  EXPECT_EQ(f.acquisition.min_points, d.acquisition.min_points);
  EXPECT_EQ(f.acquisition.size_tolerance, d.acquisition.size_tolerance);
  EXPECT_EQ(f.acquisition.max_count_ratio, d.acquisition.max_count_ratio);
  EXPECT_EQ(f.acquisition.confirm_detections, d.acquisition.confirm_detections);
  EXPECT_EQ(f.acquisition.min_travel, d.acquisition.min_travel);
  EXPECT_EQ(f.acquisition.max_residual, d.acquisition.max_residual);
  EXPECT_EQ(f.acquisition.max_gap_s, d.acquisition.max_gap_s);
  EXPECT_EQ(f.validator.voxel_size, d.validator.voxel_size);
  EXPECT_EQ(f.validator.demote_after, d.validator.demote_after);
  EXPECT_EQ(f.validator.corridor_margin, d.validator.corridor_margin);
  EXPECT_EQ(f.validator.iou_threshold, d.validator.iou_threshold);
  EXPECT_EQ(f.validator.dimension_tolerance, d.validator.dimension_tolerance);
  EXPECT_EQ(f.validator.min_states, d.validator.min_states);
  EXPECT_EQ(f.validator.min_expected, d.validator.min_expected);
  EXPECT_EQ(f.validator.min_dimension_points, d.validator.min_dimension_points);
  EXPECT_EQ(f.fov.enabled, d.fov.enabled);
  EXPECT_EQ(f.fov.max_rate, d.fov.max_rate);
  EXPECT_EQ(f.fov.max_accel, d.fov.max_accel);
  EXPECT_EQ(f.fov.margin_deg, d.fov.margin_deg);
  EXPECT_EQ(f.fov.gain, d.fov.gain);
  EXPECT_EQ(f.fov.lookahead_s, d.fov.lookahead_s);
  EXPECT_EQ(f.fov.deadband_deg, d.fov.deadband_deg);
}

TEST(TrackerConfigYaml, OverridesOnlyTheGivenKeys) {
  const TrackerConfig c = parse_tracker_config(
      "mode: fixed\nfixed_hz: 5\nsensor: {model: avia, pitch_deg: 10, ground_z: -1.2}\n"
      "streams: {mf: {min_points: 12}}\nextraction: {motion_compensation: false}\nfusion: {flat_coverage: false}\n",
      "test.yaml");
  EXPECT_EQ(c.mode, TrackerMode::fixed);
  EXPECT_EQ(c.fixed_hz, 5.0);
  EXPECT_EQ(c.sensor, SensorModel::avia);
  EXPECT_NEAR(c.sensor_pose.pitch, deg_to_rad(10), 1e-12);
  ASSERT_TRUE(c.ground_z.has_value());
  EXPECT_EQ(*c.ground_z, -1.2);
  EXPECT_EQ(c.mf.min_points, 12);
  EXPECT_EQ(c.mf.max_integration_s, TrackerConfig{}.mf.max_integration_s);
  EXPECT_FALSE(c.motion_compensation);
  EXPECT_TRUE(c.surface_bias_correction);
  EXPECT_FALSE(c.flat_coverage);
}

void expect_error(const std::string& text, const std::string& key, const std::string& problem) {
  try {
    parse_tracker_config(text, "cfg.yaml");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("cfg.yaml"), HasSubstr(key), HasSubstr(problem))) << text;
  }
}

TEST(TrackerConfigYaml, RejectsUnknownKeysAndBadValues) {
  expect_error("streams: {hf: {min_pionts: 4}}", "streams.hf.min_pionts", "unknown key");
  expect_error("trackk: {}", "trackk", "unknown key");
  expect_error("streams: {hf: {min_points: 2.5}}", "streams.hf.min_points", "integer");
  expect_error("streams: {hf: {min_integration_s: 0.08}}", "streams.hf", "exceeds");
  expect_error("streams: {lf_window_s: 8}", "streams.lf_window_s", "1..5");
  expect_error("sensor: {model: velodyne}", "sensor.model", "unknown sensor model");
  expect_error("mode: sometimes", "mode", "adaptive or fixed");
  expect_error("fusion: {accel_psd: -1}", "fusion.accel_psd", "positive");
  expect_error("extraction: {motion_compensation: maybe}", "extraction.motion_compensation", "true or false");
  expect_error("target: {size: [0.1, 0.1]}", "target.size", "3 numbers");
  expect_error("target: {size: [0.1, 0.1, 40]}", "target.size", "larger than 10 m");
  expect_error("target: {size: [0.1, 0.1, 2e255]}", "target.size[2]", "beyond 1e6 m");
  expect_error("track: {coast_after_s: 2, lost_after_s: 1}", "track", "coast_after_s");
  expect_error("fixed_hz: .nan", "fixed_hz", "finite");
  expect_error("sensor: {ground_survey_s: 60}", "sensor.ground_survey_s", "survey time");
  expect_error("validator: {demote_after: 2.5}", "validator.demote_after", "whole number");
  expect_error("validator: {demote_after: -1}", "validator.demote_after", "count");
  expect_error("a: [", "cfg.yaml", "YAML syntax error");
}

TEST(TrackerConfigYaml, MissingFileNamesIt) {
  try {
    load_tracker_config("/nonexistent/tracker.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/tracker.yaml"));
  }
}

}  // namespace
}  // namespace mavtrack
