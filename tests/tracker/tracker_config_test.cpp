// validate() and parse_mode(): the rules a configuration built in code must pass too.
#include "mavtrack/tracker/tracker_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "mavtrack/core/error.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack {
namespace {

using ::testing::HasSubstr;

TEST(TrackerConfig, TheDefaultsAreValid) { EXPECT_TRUE(validate(TrackerConfig{}).empty()); }

TEST(TrackerConfig, EveryViolationIsListedWithItsKeyPath) {
  TrackerConfig c;
  c.streams.hf.min_points = 0;
  c.fusion.accel_psd = -1;
  c.track.coast_after_s = 3.0;  // beyond lost_after_s
  c.target.size.z() = 0;
  c.validator.iou_threshold = 1.5;
  c.sensor.range_noise = 0.0;
  const std::vector<ConfigViolation> v = validate(c);
  std::vector<std::string> keys;
  for (const ConfigViolation& x : v) keys.push_back(x.key);
  EXPECT_THAT(keys, ::testing::UnorderedElementsAre("streams.hf.min_points", "fusion.accel_psd", "track", "target.size",
                                                    "validator.iou_threshold", "sensor.range_noise"));
  EXPECT_THAT(describe(v), HasSubstr("fusion.accel_psd: must be positive, got -1"));
}

TEST(TrackerConfig, NonFiniteValuesAreViolations) {
  TrackerConfig c;
  c.extraction.gate_max_radius = std::numeric_limits<double>::infinity();
  c.background.min_el_deg = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ConfigViolation> v = validate(c);
  ASSERT_GE(v.size(), 2u);
  EXPECT_EQ(v[0].key, "extraction.gate_max_radius");
}

TEST(TrackerConfig, TheTrackerRefusesAnInvalidConfiguration) {
  TrackerConfig c;
  c.streams.mf.min_integration_s = 0.5;  // beyond its maximum
  try {
    Tracker t(c);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("streams.mf"));
    EXPECT_THAT(e.what(), HasSubstr("exceeds"));
  }
}

TEST(TrackerConfig, ModesAreParsedInOnePlace) {
  EXPECT_EQ(parse_mode("adaptive")->first, TrackerMode::adaptive);
  const auto fixed = parse_mode("fixed:12.5");
  ASSERT_TRUE(fixed);
  EXPECT_EQ(fixed->first, TrackerMode::fixed);
  EXPECT_EQ(fixed->second, 12.5);
  for (const char* bad : {"fixed:10abc", "fixed:", "fixed:0", "fixed:-5", "fixed:1001", "fixed:nan", "Adaptive", ""})
    EXPECT_FALSE(parse_mode(bad)) << bad;
}

}  // namespace
}  // namespace mavtrack
