// The command line with ROS bags: simulate to a bag, track it, compare with the in-memory run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mavtrack/ros/bridge.hpp"

#include "../cli_run.hpp"
#include "support/files.hpp"
#include "support/flight.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using cli_run::Result;
using cli_run::run;

using mavtrack::test::lines;

class CliBag : public mavtrack::test::TempDirTest<::testing::TestWithParam<std::string>> {
 protected:
  void SetUp() override { std::ofstream(dir_ / "short.yaml") << mavtrack::test::short_flight_yaml(); }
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
