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
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/ros/bag_recording.hpp"
#include "mavtrack/ros/bridge.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"

#include "../cli_run.hpp"
#include "../support/fault_cases.hpp"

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

namespace {

using mavtrack::rosbridge::RawMessage;

// Byte offset of a CustomMsg's timebase and of its first point.
std::size_t timebase_at(const RawMessage& m) {
  std::uint32_t frame_len = 0;
  std::memcpy(&frame_len, m.bytes.data() + 12, 4);
  return 16 + frame_len;
}
std::size_t first_point_at(const RawMessage& m) { return timebase_at(m) + 20; }

void shift_timebase(RawMessage& m, std::int64_t ns) {
  std::uint64_t base = 0;
  std::memcpy(&base, m.bytes.data() + timebase_at(m), 8);
  base += static_cast<std::uint64_t>(ns);
  std::memcpy(m.bytes.data() + timebase_at(m), &base, 8);
}

}  // namespace

// The fault-class table of docs/RELIABILITY.md for bags: corrupt bytes in messages, messages out
// of order, repeated or with a wrong time base, a clock reset, a cut file. Each case is sorted by
// tests/support/fault_cases.hpp; the table is printed, and no case may end in a silent wrong
// result or a crash (build/tests/ros/ros_test --gtest_filter='FaultClasses.*').
TEST(FaultClasses, PointTimesInABag) {
  const fs::path root = fs::temp_directory_path() / ("mavtrack_bag_fault_classes_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  std::ofstream(root / "short.yaml") << R"(seed: 5
duration: 4
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  const fs::path clean = root / "clean.bag";
  ASSERT_EQ(run("simulate " + (root / "short.yaml").string() + " --out " + clean.string() + " --format custommsg").code,
            0);
  const std::string track = " --init 3,0,1 --out ";
  ASSERT_EQ(run("track " + clean.string() + track + (root / "clean").string()).code, 0);
  std::vector<RawMessage> messages;
  std::vector<std::string> info;
  {
    mavtrack::rosbridge::BagReader in(clean.string());
    info = in.strings(mavtrack::kRecordingInfoTopic);
    in.select("/livox/lidar");
    for (RawMessage m; in.next(m);) messages.push_back(m);
  }
  ASSERT_EQ(messages.size(), 40u);
  const mavtrack::rosbridge::TypeInfo type{std::string(mavtrack::kCustomMsgType),
                                           std::string(mavtrack::custom_msg_md5()),
                                           std::string(mavtrack::custom_msg_definition())};
  mavtrack::test::FaultTable table;
  int k = 0;
  auto run_case = [&](mavtrack::test::FaultCase c, const std::function<void(std::vector<RawMessage>&)>& edit,
                      double end_t = 3.85, double cut = 1.0) {
    std::vector<RawMessage> ms = messages;
    edit(ms);
    c.input = root / ("case" + std::to_string(k) + ".bag");
    const fs::path out = root / ("out" + std::to_string(k++));
    {
      mavtrack::rosbridge::BagWriter w(c.input.string());
      for (const std::string& s : info) w.write_string(mavtrack::kRecordingInfoTopic, 0, s, true);
      for (const RawMessage& m : ms) w.write_raw("/livox/lidar", m.time_ns, type, m.bytes);
      w.close();
    }
    if (cut < 1.0)
      fs::resize_file(c.input, static_cast<std::uintmax_t>(cut * static_cast<double>(fs::file_size(c.input))));
    c.end_t = end_t;
    const Result r = run("track " + c.input.string() + track + out.string());
    table.add(c, mavtrack::test::classify(c, r, out, root / "clean"));
    fs::remove(c.input);
  };
  using mavtrack::test::fault;

  std::mt19937 rng(17);
  for (std::size_t m : {1, 15, 38})
    run_case(fault("corrupt bytes in a message", "64 x 0xFF at a point, message " + std::to_string(m)),
             [&](std::vector<RawMessage>& ms) {
               std::memset(ms[m].bytes.data() + first_point_at(ms[m]) + 19 * 5000, 0xFF, 64);
             });
  for (int i = 0; i < 5; ++i) {
    const std::size_t m = 1 + rng() % 38;
    const std::size_t at =
        first_point_at(messages[m]) + rng() % (messages[m].bytes.size() - first_point_at(messages[m]) - 64);
    run_case(fault("corrupt bytes in a message",
                   "64 x 0xFF at byte " + std::to_string(at) + " of message " + std::to_string(m)),
             [&](std::vector<RawMessage>& ms) { std::memset(ms[m].bytes.data() + at, 0xFF, 64); });
  }
  run_case(fault("corrupt message header", "header stamp 0xFF"),
           [&](std::vector<RawMessage>& ms) { std::memset(ms[15].bytes.data() + 4, 0xFF, 8); });
  run_case(
      fault("corrupt message header", "timebase 0xFF"),
      [&](std::vector<RawMessage>& ms) { std::memset(ms[15].bytes.data() + timebase_at(ms[15]), 0xFF, 8); }, 1.4);
  run_case(fault("message time base wrong", "+1 s in message 15"),
           [&](std::vector<RawMessage>& ms) { shift_timebase(ms[15], 1'000'000'000); });
  run_case(fault("message time base wrong", "-1 s in message 15"),
           [&](std::vector<RawMessage>& ms) { shift_timebase(ms[15], -1'000'000'000); });
  run_case(fault("messages out of order", "messages 15 and 16 swapped"),
           [&](std::vector<RawMessage>& ms) { std::swap(ms[15], ms[16]); });
  run_case(fault("messages out of order", "message 15 after 17"),
           [&](std::vector<RawMessage>& ms) { std::rotate(ms.begin() + 15, ms.begin() + 16, ms.begin() + 18); });
  run_case(fault("messages out of order", "message 15 twice"),
           [&](std::vector<RawMessage>& ms) { ms.insert(ms.begin() + 16, ms[15]); });
  run_case(
      fault("messages out of order", "all in reverse order"),
      [&](std::vector<RawMessage>& ms) { std::reverse(ms.begin(), ms.end()); }, -1e9);
  // A clock reset: messages 0-19 stamped 10 s later, the rest keeps the clean times.
  run_case(fault("clock reset", "back by 10 s at message 20", 0, 1.7, 10.0, true), [&](std::vector<RawMessage>& ms) {
    for (std::size_t m = 0; m < 20; ++m) shift_timebase(ms[m], 10'000'000'000);
  });
  run_case(fault("clock reset", "the bag twice", 0, 3.5, 0, true),
           [&](std::vector<RawMessage>& ms) { ms.insert(ms.end(), messages.begin(), messages.end()); });
  run_case(
      fault("cut recording", "the file cut at 60 %"), [](std::vector<RawMessage>&) {}, 2.0, 0.6);
  table.print();
  fs::remove_all(root);
}

TEST(BagMessages, ABagCutBeforeItsFirstMessageSaysWhereItEnds) {
  // It used to say "no point-cloud topics; choose one with --topic".
  const fs::path dir = fs::temp_directory_path() / ("mavtrack_bag_cut_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.yaml") << R"(seed: 5
duration: 1
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  ASSERT_EQ(run("simulate " + (dir / "s.yaml").string() + " --out " + (dir / "a.bag").string()).code, 0);
  fs::resize_file(dir / "a.bag", 9000);
  const Result r = run("track " + (dir / "a.bag").string() + " --init 3,0,1 --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr((dir / "a.bag").string() + ": truncated record at byte"));
  EXPECT_THAT(r.output, HasSubstr("no point-cloud message is complete before it"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("--topic")));
  fs::remove_all(dir);
}

TEST(BagMessages, TheLengthOfABagIsKnown) {
  // The progress of `mavtrack track` needs it: from the bag times of the first and last message.
  const fs::path dir = fs::temp_directory_path() / ("mavtrack_bag_length_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.yaml") << R"(seed: 5
duration: 2
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  ASSERT_EQ(run("simulate " + (dir / "s.yaml").string() + " --out " + (dir / "a.bag").string()).code, 0);
  const mavtrack::Recording r = mavtrack::open_bag_recording(dir / "a.bag");
  EXPECT_NEAR(r.info.duration_s, 1.9, 0.01);  // bag times 0.1 s ... 2.0 s (each message's last point)
  fs::remove_all(dir);
}
