#include "mavtrack/io/tracker_config_yaml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// config/tracker.yaml documents the defaults: loading it must give exactly the built-in config,
// and every key it changes is noticed.
TEST(TrackerConfigYaml, ShippedFileHoldsTheDefaults) {
  const TrackerConfig f = load_tracker_config(std::string(MAVTRACK_SOURCE_DIR) + "/config/tracker.yaml");
  EXPECT_TRUE(f == TrackerConfig{});
  EXPECT_TRUE(validate(f).empty());
  TrackerConfig g = f;
  g.acquisition.max_gap_s += 0.1;
  EXPECT_FALSE(g == f);
  g = f;
  g.sensor.pose.yaw = 0.1;
  EXPECT_FALSE(g == f);
}

TEST(TrackerConfigYaml, OverridesOnlyTheGivenKeys) {
  const TrackerConfig c = parse_tracker_config(
      "mode: fixed\nfixed_hz: 5\nsensor: {model: avia, pitch_deg: 10, ground_z: -1.2}\n"
      "streams: {mf: {min_points: 12}}\nextraction: {motion_compensation: false}\nfusion: {flat_coverage: false}\n",
      "test.yaml");
  EXPECT_EQ(c.mode, TrackerMode::fixed);
  EXPECT_EQ(c.fixed_hz, 5.0);
  EXPECT_EQ(c.sensor.model, SensorModel::avia);
  EXPECT_NEAR(c.sensor.pose.pitch, deg_to_rad(10), 1e-12);
  ASSERT_TRUE(c.sensor.ground_z.has_value());
  EXPECT_EQ(*c.sensor.ground_z, -1.2);
  EXPECT_EQ(c.streams.mf.min_points, 12);
  EXPECT_EQ(c.streams.mf.max_integration_s, TrackerConfig{}.streams.mf.max_integration_s);
  EXPECT_FALSE(c.extraction.motion_compensation);
  EXPECT_TRUE(c.extraction.surface_bias_correction);
  EXPECT_FALSE(c.fusion.flat_coverage);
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

TEST(TrackerConfigYaml, EveryViolationIsReportedWithItsLine) {
  try {
    parse_tracker_config("fusion:\n  accel_psd: -1\ntrack:\n  max_speed: 0\n", "cfg.yaml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cfg.yaml:2: fusion.accel_psd: must be positive"));
    EXPECT_THAT(e.what(), HasSubstr("cfg.yaml:4: track.max_speed: must be positive"));
  }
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
