// The command line with ROS bags: simulate to a bag, track it, compare with the in-memory run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mavtrack/ros/bridge.hpp"

#include "../cli_run.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using cli_run::Result;
using cli_run::run;

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class CliBag : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mavtrack_clibag_" + std::to_string(::getpid()) + "_" + GetParam());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "short.yaml") << R"(seed: 5
duration: 4
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_P(CliBag, SimulateToBagThenTrackMatchesTheInMemoryEvaluation) {
  const fs::path bag = dir_ / "sim.bag", trk = dir_ / "trk", ev = dir_ / "ev", out = dir_ / "track.bag";
  Result r = run("simulate " + (dir_ / "short.yaml").string() + " --out " + bag.string() + " --format " + GetParam());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("track " + bag.string() + " --init 3,0,1 --out " + trk.string() + " --bag-out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("eval " + (dir_ / "short.yaml").string() + " --json " + (dir_ / "m.json").string() + " --out " + ev.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = lines(trk / "trajectory.tum"), b = lines(ev / "trajectory.tum");
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a, b);

  mavtrack::rosbridge::BagReader reader(out.string());
  std::uint64_t poses = 0;
  for (const auto& t : reader.topics())
    if (t.topic == "/mavtrack/pose") poses = t.messages;
  EXPECT_EQ(poses, a.size());  // one PoseStamped per trajectory.tum line
}

TEST_P(CliBag, BadOptionsAndTopicsAreNamed) {
  const fs::path bag = dir_ / "sim.bag";
  Result r = run("simulate " + (dir_ / "short.yaml").string() + " --out " + bag.string() + " --format nope");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("--format"));
  ASSERT_EQ(run("simulate " + (dir_ / "short.yaml").string() + " --out " + bag.string() + " --format " + GetParam() +
                " --message-rate 20")
                .code,
            0);
  r = run("track " + bag.string() + " --topic /nope --init 3,0,1 --out " + (dir_ / "t").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("sim.bag"));
  EXPECT_THAT(r.output, HasSubstr("/livox/lidar"));  // the topics it has
}

INSTANTIATE_TEST_SUITE_P(Formats, CliBag, ::testing::Values("driver2", "custommsg"));
