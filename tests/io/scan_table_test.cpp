#include "mavtrack/io/scan_table.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"

using namespace mavtrack;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    parse_scan_table(in, "mid360.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

// A small table: 37 shots whose azimuth and zenith vary independently, all looking below the
// horizon (zenith 95..175 deg), so that every beam of a sensor above the ground returns.
struct Shot {
  double az, zen;
};
std::vector<Shot> make_shots() {
  std::vector<Shot> s;
  for (int i = 0; i < 37; ++i)
    s.push_back({std::fmod(359.5 - 9.7 * i + 720.0, 360.0), 95.0 + 80.0 * ((i * 7) % 37) / 36.0});
  return s;
}
std::string table_text(const std::vector<Shot>& shots) {
  std::string t = "Time/s,Azimuth/deg,Zenith/deg\r\n";
  for (std::size_t i = 0; i < shots.size(); ++i)
    t += fmt::format("{},{:.4f},{:.4f}\r\n", i + 1, shots[i].az, shots[i].zen);
  return t;
}
Eigen::Vector3d expected(const Shot& s) {
  const double a = deg_to_rad(s.az), e = deg_to_rad(90.0 - s.zen);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

}  // namespace

TEST(ScanTable, ReadsLivoxFormat) {
  std::istringstream in("Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,90,0\n\n3, 180.5 ,135\n4,360,180\n");
  const ScanPattern::Table t = parse_scan_table(in, "t.csv");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_LT((t[0] - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((t[1] - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // zenith 0: straight up
  const double c = std::cos(deg_to_rad(180.5)), s = std::sin(deg_to_rad(180.5)), h = std::sqrt(0.5);
  EXPECT_LT((t[2] - Eigen::Vector3d(h * c, h * s, -h)).norm(), 1e-12);  // elevation 90 - 135 = -45
  EXPECT_LT((t[3] + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(ScanTable, RejectsBadTablesNamingFileAndLine) {
  EXPECT_THAT(error_of("Time,Azimuth,Zenith\n1,0,90\n"),
              AllOf(HasSubstr("mid360.csv:1:"), HasSubstr("expected the header 'Time/s,Azimuth/deg,Zenith/deg'")));
  EXPECT_THAT(error_of("\nx,y\n"), HasSubstr("mid360.csv:2: not a Livox scan table"));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,abc,90\n"),
              AllOf(HasSubstr("mid360.csv:3:"), HasSubstr("column 'Azimuth/deg': not a number: 'abc'")));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,0,90x\n"),
              AllOf(HasSubstr("mid360.csv:2:"), HasSubstr("column 'Zenith/deg': not a number: '90x'")));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,10\n"),
              AllOf(HasSubstr("mid360.csv:3:"), HasSubstr("expected 3 values")));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,361,90\n"),
              AllOf(HasSubstr("mid360.csv:3:"), HasSubstr("azimuth 361 deg out of range (0..360)")));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,-0.5,90\n"), HasSubstr("mid360.csv:2: azimuth -0.5 deg"));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n1,0,180.1\n"),
              AllOf(HasSubstr("mid360.csv:2:"), HasSubstr("zenith 180.1 deg out of range (0..180)")));
  EXPECT_THAT(error_of("Time/s,Azimuth/deg,Zenith/deg\n\n"),
              AllOf(HasSubstr("mid360.csv:"), HasSubstr("scan table without shots")));
  EXPECT_THAT(error_of(""), AllOf(HasSubstr("mid360.csv: empty file")));
  EXPECT_THROW(load_scan_table("/nonexistent/mid360.csv"), InputError);
}

// A scenario whose sensor is driven by a table (relative to the scenario's folder): the simulated
// points lie along the table's directions shot for shot, at the model's point rate, wrapping.
TEST(ScanTable, DrivesTheSimulatorFromAScenario) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  fs::create_directories(dir / "tables");
  const std::vector<Shot> shots = make_shots();
  std::ofstream(dir / "tables" / "small.csv") << table_text(shots);
  std::ofstream(dir / "scenario.yaml") << R"(duration: 0.001
sensor: {model: mid360, pattern: tables/small.csv, position: [0, 0, 1.5], range_noise: 0}
scene: {ground_z: 0, ground_reflectivity: 0.8}
target: {model: tello}
trajectory: {type: line, from: [20, 0, 1], to: [21, 0, 1], speed: 1}
)";
  const Scenario sc = load_scenario(dir / "scenario.yaml");
  ASSERT_TRUE(sc.sensor.pattern_table);
  EXPECT_EQ(sc.sensor.pattern_table->size(), shots.size());
  Simulator sim(sc);
  PointChunk chunk;
  std::int64_t i = 0;
  while (sim.next(chunk))
    for (const Point& p : chunk.points) {
      const Shot& s = shots[static_cast<std::size_t>(i % static_cast<std::int64_t>(shots.size()))];
      ASSERT_FALSE(p.is_no_return()) << "shot " << i;
      const Eigen::Vector3d d = p.xyz.cast<double>().normalized();
      EXPECT_LT(rad_to_deg(std::acos(std::clamp(d.dot(expected(s)), -1.0, 1.0))), 0.01) << "shot " << i;
      EXPECT_EQ(p.line, i % 4);
      EXPECT_EQ(p.t, sim.pattern().time(i));
      ++i;
    }
  EXPECT_EQ(i, 200);  // 1 ms at 200 000 points/s: the table wraps five times
  EXPECT_EQ(sim.pattern().direction(37), sim.pattern().direction(0));

  // A bad table is reported at the scenario key, with the table's own file and line.
  std::ofstream(dir / "tables" / "bad.csv") << "Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,0,200\n";
  std::string bad = test::slurp(dir / "scenario.yaml");
  bad.replace(bad.find("small.csv"), 9, "bad.csv");
  try {
    parse_scenario(bad, dir, "scenario.yaml");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("sensor.pattern"), HasSubstr("bad.csv:3: zenith 200 deg out of range")));
  }
  bad.replace(bad.find("bad.csv"), 7, "missing.csv");
  EXPECT_THROW(parse_scenario(bad, dir, "scenario.yaml"), InputError);
}
