// Point-time faults in a bag (docs/RELIABILITY.md, "Point times"): 64 bytes of 0xFF in the middle
// of a CustomMsg give points with offset_time 0xFFFFFFFF and NaN coordinates. `mavtrack track`
// rejects and counts exactly those points, and tracks the whole recording as the clean bag.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/ros/bag_recording.hpp"
#include "mavtrack/ros/bridge.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"

#include "../cli_run.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using cli_run::Result;
using cli_run::run;

struct Row {
  std::string t, stream;
  double time = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

std::map<std::pair<std::string, std::string>, Row> estimates(const fs::path& dir) {
  std::ifstream in(dir / "estimates.csv");
  std::map<std::pair<std::string, std::string>, Row> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (c.size() < 12) continue;
    Row r{c[0], c[8], std::stod(c[0]), {std::stod(c[1]), std::stod(c[2]), std::stod(c[3])}};
    rows[{r.t, r.stream}] = r;
  }
  return rows;
}

TEST(BagPointTimes, CorruptBytesInACustomMsgAreRejectedAndCountedExactly) {
  const fs::path dir = fs::temp_directory_path() / ("mavtrack_bag_point_times_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "short.yaml") << R"(seed: 5
duration: 4
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  const fs::path clean = dir / "clean.bag", damaged = dir / "damaged.bag";
  ASSERT_EQ(run("simulate " + (dir / "short.yaml").string() + " --out " + clean.string() + " --format custommsg").code,
            0);

  // The same bag with 64 bytes of 0xFF in the point data of message 15 (1.5 s), from a point's
  // first byte: three points lose their coordinates (NaN) and time, the fourth its time.
  std::int64_t expect_non_finite = 0, expect_ahead = 0, points = 0;
  {
    mavtrack::rosbridge::BagReader in(clean.string());
    mavtrack::rosbridge::BagWriter out(damaged.string());
    for (const std::string& s : in.strings(mavtrack::kRecordingInfoTopic))
      out.write_string(mavtrack::kRecordingInfoTopic, 0, s, true);
    const mavtrack::rosbridge::TypeInfo type{std::string(mavtrack::kCustomMsgType),
                                             std::string(mavtrack::custom_msg_md5()),
                                             std::string(mavtrack::custom_msg_definition())};
    in.select("/livox/lidar");
    mavtrack::rosbridge::RawMessage m;
    for (int k = 0; in.next(m); ++k) {
      std::vector<mavtrack::Point> before, after;
      mavtrack::decode_custom_msg(m.bytes, before, "clean");
      points += static_cast<std::int64_t>(before.size());
      if (k == 15) {
        std::uint32_t frame_len = 0;
        std::memcpy(&frame_len, m.bytes.data() + 12, 4);
        const std::size_t first_point = 36 + frame_len, at = first_point + 19 * (before.size() / 2);
        ASSERT_LT(at + 64, m.bytes.size());
        std::memset(m.bytes.data() + at, 0xFF, 64);
        mavtrack::decode_custom_msg(m.bytes, after, "damaged");
        ASSERT_EQ(after.size(), before.size());
        for (std::size_t i = 0; i < after.size(); ++i) {
          if (!after[i].xyz.allFinite())
            ++expect_non_finite;
          else if (std::abs(after[i].t - before[i].t) > 10'000'000)
            ++expect_ahead;  // far beyond its message
        }
      }
      out.write_raw("/livox/lidar", m.time_ns, type, m.bytes);
    }
    out.close();
  }
  EXPECT_EQ(expect_non_finite, 3);
  EXPECT_EQ(expect_ahead, 1);

  const Result a = run("track " + clean.string() + " --init 3,0,1 --out " + (dir / "a").string());
  ASSERT_EQ(a.code, 0) << a.output;
  const Result b = run("track " + damaged.string() + " --init 3,0,1 --out " + (dir / "b").string());
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_THAT(b.output, HasSubstr("4 of " + std::to_string(points) + " points rejected (non_finite 3, ahead 1)"));
  std::ifstream in(dir / "b" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["points_read"], points);
  EXPECT_EQ(s["points_processed"], points - 4);
  EXPECT_EQ(s["points_rejected"]["non_finite"], expect_non_finite);
  EXPECT_EQ(s["points_rejected"]["ahead"], expect_ahead);
  EXPECT_EQ(s["points_rejected"]["late"], 0);
  EXPECT_EQ(s["clock_resets"], 0);
  // The track goes on to the end, as the clean bag's: every estimate within 1 cm.
  const auto ra = estimates(dir / "a"), rb = estimates(dir / "b");
  ASSERT_GT(ra.size(), 100u);
  double worst = 0, last = 0;
  for (const auto& [key, row] : ra) {
    const auto it = rb.find(key);
    ASSERT_NE(it, rb.end()) << "no estimate at " << key.first;
    worst = std::max(worst, (it->second.p - row.p).norm());
  }
  for (const auto& [key, row] : rb) last = std::max(last, row.time);
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(last, 3.9);
  EXPECT_EQ(ra.size(), rb.size());
  fs::remove_all(dir);
}

}  // namespace
