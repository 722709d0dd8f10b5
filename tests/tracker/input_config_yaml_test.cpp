// The `input:` section of the tracker configuration (the checks in front of the tracker).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/tracker_config_yaml.hpp"

namespace mavtrack {
namespace {

using ::testing::HasSubstr;

TEST(InputConfigYaml, ShippedFileHoldsTheDefaults) {
  const TrackerConfig f = load_tracker_config(std::string(MAVTRACK_SOURCE_DIR) + "/config/tracker.yaml");
  const InputConfig d;
  EXPECT_EQ(f.input.reorder_window_s, d.reorder_window_s);
  EXPECT_EQ(f.input.confirm_points, d.confirm_points);
  EXPECT_EQ(f.input.max_rejected_fraction, d.max_rejected_fraction);
}

TEST(InputConfigYaml, ReadsAndChecksItsKeys) {
  const TrackerConfig c =
      parse_tracker_config("input: {reorder_window_s: 0.1, confirm_points: 8, max_rejected_fraction: 0}\n", "a.yaml");
  EXPECT_EQ(c.input.reorder_window_s, 0.1);
  EXPECT_EQ(c.input.confirm_points, 8);
  EXPECT_EQ(c.input.max_rejected_fraction, 0.0);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"input: {reorder_window_s: -0.01}\n", "input.reorder_window_s"},
      {"input: {reorder_window_s: 2}\n", "input.reorder_window_s"},
      {"input: {confirm_points: 0}\n", "input.confirm_points"},
      {"input: {max_rejected_fraction: 1.5}\n", "input.max_rejected_fraction"},
      {"input: {window: 0.1}\n", "input.window"},
  };
  for (const auto& [text, key] : bad) {
    try {
      parse_tracker_config(text, "bad.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.yaml:1")) << text;
      EXPECT_THAT(e.what(), HasSubstr(key)) << text;
    }
  }
}

}  // namespace
}  // namespace mavtrack
