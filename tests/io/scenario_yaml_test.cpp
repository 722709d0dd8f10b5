#include "mavtrack/io/scenario_yaml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mavtrack/core/error.hpp"
#include "support/files.hpp"

using namespace mavtrack;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

namespace fs = std::filesystem;

const std::string kValid = R"(seed: 7
sensor:
  model: avia
  position: [0, 0, 0.5]
  rpy: [0, 15, 50]
  range_noise: 0.01
  emit_no_returns: false
  return_mode: strongest
scene:
  ground_z: -0.1
  ground_reflectivity: 0.3
  boxes:
    - {center: [8, 6, 1.5], size: [0.4, 0.4, 3.0], yaw: 90, reflectivity: 0.5}
target:
  model: tello
  reflectivity: 0.15
  yaw: 30
trajectory:
  type: circle
  center: [4, 4, 1.5]
  radius: 1.5
  speed: 1.0
  revolutions: 2
  offset: [1, 0, 0]
  start_time: 3
distractors:
  - {model: person, height: 1.7, reflectivity: 0.4, trajectory: {type: line, from: [2, 0, 0.85], to: [2, 5, 0.85], speed: 1.2}}
)";

/// Replaces the first occurrence of `from` in the valid scenario.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

std::string error_of(const std::string& yaml, const fs::path& base = fs::temp_directory_path()) {
  try {
    parse_scenario(yaml, base, "test.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return "";
}

}  // namespace

TEST(ScenarioYaml, ParsesEveryField) {
  const Scenario sc = parse_scenario(kValid, fs::temp_directory_path(), "test.yaml");
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_EQ(sc.sensor.model, SensorModel::avia);
  EXPECT_TRUE(sc.sensor.pose.position.isApprox(Eigen::Vector3d(0, 0, 0.5)));
  EXPECT_NEAR(sc.sensor.pose.pitch, deg_to_rad(15), 1e-12);
  EXPECT_NEAR(sc.sensor.pose.yaw, deg_to_rad(50), 1e-12);
  ASSERT_TRUE(sc.sensor.range_noise);
  EXPECT_DOUBLE_EQ(*sc.sensor.range_noise, 0.01);
  EXPECT_FALSE(sc.sensor.emit_no_returns);
  EXPECT_EQ(sc.sensor.return_mode, ReturnMode::strongest);
  ASSERT_TRUE(sc.scene.ground_z);
  EXPECT_DOUBLE_EQ(*sc.scene.ground_z, -0.1);
  EXPECT_DOUBLE_EQ(sc.scene.ground_reflectivity, 0.3);
  ASSERT_EQ(sc.scene.boxes.size(), 1u);
  EXPECT_NEAR(sc.scene.boxes[0].yaw, deg_to_rad(90), 1e-12);
  EXPECT_EQ(sc.target.model, "tello");
  ASSERT_TRUE(sc.target.fixed_yaw);
  EXPECT_NEAR(*sc.target.fixed_yaw, deg_to_rad(30), 1e-12);
  // The Tello is 98 x 92.5 x 41 mm.
  EXPECT_NEAR(sc.target.shape.extents().z(), 0.041, 0.005);

  // Circle of radius 1.5 around (4,4,1.5) shifted by the offset, starting after 3 s of hovering;
  // the duration defaults to the end of the flight.
  const double lap = 2 * std::numbers::pi * 1.5;
  EXPECT_NEAR(sc.duration, 3 + 2 * lap / 1.0, 0.02);
  const Trajectory& tr = sc.target.trajectory;
  EXPECT_NEAR(tr.start(), 0.0, 1e-12);
  EXPECT_TRUE(tr.position(0.0).isApprox(Eigen::Vector3d(6.5, 4, 1.5), 1e-6));
  EXPECT_TRUE(tr.position(2.0).isApprox(Eigen::Vector3d(6.5, 4, 1.5), 1e-6));
  EXPECT_TRUE(tr.available(1.0));
  for (double t = 3.0; t < sc.duration; t += 0.7)
    EXPECT_NEAR((tr.position(t) - Eigen::Vector3d(5, 4, 1.5)).norm(), 1.5, 2e-3) << t;

  ASSERT_EQ(sc.distractors.size(), 1u);
  EXPECT_EQ(sc.distractors[0].model, "person");
  EXPECT_NEAR(sc.distractors[0].shape.extents().z(), 1.7, 0.05);
  // The person walks 5 m at 1.2 m/s and then stands at the end until the recording ends.
  EXPECT_TRUE(sc.distractors[0].trajectory.position(sc.duration).isApprox(Eigen::Vector3d(2, 5, 0.85), 1e-3));
  EXPECT_TRUE(sc.distractors[0].trajectory.available(sc.duration - 0.1));
}

TEST(ScenarioYaml, OtherTrajectoryTypes) {
  const std::string head = "sensor: {model: horizon}\ntarget: {model: box, size: [0.3, 0.3, 0.1]}\n";
  const Scenario line = parse_scenario(
      head + "duration: 20\ntrajectory: {type: line, from: [1, 0, 1], to: [5, 0, 1], speed: 2}\n", ".", "t");
  EXPECT_DOUBLE_EQ(line.duration, 20.0);
  EXPECT_TRUE(line.target.trajectory.position(19.0).isApprox(Eigen::Vector3d(5, 0, 1), 1e-3));
  EXPECT_NEAR(line.target.shape.extents().x(), 0.3, 1e-9);

  const Scenario fig = parse_scenario(
      head + "trajectory: {type: figure8, center: [4, 0, 1], radius: 2, speed: 1, revolutions: 1}\n", ".", "t");
  double max_dx = 0;
  for (double t = 0; t < fig.duration; t += 0.05)
    max_dx = std::max(max_dx, std::abs(fig.target.trajectory.position(t).x() - 4));
  EXPECT_NEAR(max_dx, 2.0, 0.01);

  const Scenario wp = parse_scenario(
      head + "trajectory: {type: waypoints, points: [[0, 0, 1], [4, 0, 1], [4, 3, 1]], speed: [1, 3]}\n", ".", "t");
  EXPECT_TRUE(wp.target.trajectory.position(wp.duration).isApprox(Eigen::Vector3d(4, 3, 1), 1e-3));
  // 4 m at 1 m/s plus 3 m at 3 m/s, plus the acceleration ramps.
  EXPECT_GT(wp.duration, 5.0);
  EXPECT_LT(wp.duration, 7.0);
}

TEST(ScenarioYaml, CsvTrajectoryRelativeToScenarioFile) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  fs::create_directories(dir / "traj");
  {
    std::ofstream f(dir / "traj" / "f.csv");
    f << "t,x,y,z\n";
    for (int i = 0; i <= 500; ++i) f << 10 + i * 0.01 << "," << 1 + i * 0.002 << ",2,1\n";
  }
  {
    std::ofstream f(dir / "s.yaml");
    f << "sensor: {model: mid70}\ntarget: {model: tello}\n"
         "trajectory: {type: csv, file: traj/f.csv, offset: [0, 0, 0.5], cleaning: {max_gap: 0.3}}\n";
  }
  const Scenario sc = load_scenario(dir / "s.yaml");
  EXPECT_NEAR(sc.duration, 5.0, 1e-6);  // the CSV's span
  EXPECT_TRUE(sc.target.trajectory.position(0).isApprox(Eigen::Vector3d(1, 2, 1.5), 1e-3));
  EXPECT_TRUE(sc.target.trajectory.position(5).isApprox(Eigen::Vector3d(2, 2, 1.5), 1e-3));
}

TEST(ScenarioYaml, RejectsUnknownKey) {
  const std::string e = error_of(edit("  radius: 1.5", "  radius: 1.5\n  raduis: 2"));
  EXPECT_THAT(e, AllOf(HasSubstr("test.yaml:22"), HasSubstr("trajectory.raduis"), HasSubstr("unknown key")));
  EXPECT_THAT(error_of(edit("seed: 7", "seed: 7\nsensr: {}")), AllOf(HasSubstr("test.yaml:2"), HasSubstr("sensr")));
  // A key valid for another trajectory type is still rejected.
  EXPECT_THAT(error_of(edit("  radius: 1.5", "  radius: 1.5\n  from: [0, 0, 0]")),
              AllOf(HasSubstr("trajectory.from"), HasSubstr("type circle")));
}

TEST(ScenarioYaml, RejectsWrongTypes) {
  EXPECT_THAT(error_of(edit("radius: 1.5", "radius: big")),
              AllOf(HasSubstr("test.yaml:21"), HasSubstr("trajectory.radius"), HasSubstr("expected a number")));
  EXPECT_THAT(error_of(edit("radius: 1.5", "radius: [1.5]")), AllOf(HasSubstr("trajectory.radius"), HasSubstr("list")));
  EXPECT_THAT(error_of(edit("radius: 1.5", "radius: '1.5'")), HasSubstr("trajectory.radius"));
  EXPECT_THAT(error_of(edit("emit_no_returns: false", "emit_no_returns: 3")), HasSubstr("sensor.emit_no_returns"));
  EXPECT_THAT(error_of(edit("return_mode: strongest", "return_mode: last")),
              AllOf(HasSubstr("sensor.return_mode"), HasSubstr("unknown return mode 'last'")));
  EXPECT_THAT(error_of(edit("seed: 7", "seed: -7")), AllOf(HasSubstr("seed"), HasSubstr("non-negative integer")));
  EXPECT_THAT(
      error_of(
          "sensor: 4\ntarget: {model: tello}\ntrajectory: {type: line, from: [0, 0, 0], to: [1, 0, 0], speed: 1}\n"),
      AllOf(HasSubstr("test.yaml:1"), HasSubstr("sensor: expected a mapping")));
}

TEST(ScenarioYaml, RejectsImpossibleValues) {
  EXPECT_THAT(error_of(edit("radius: 1.5", "radius: -1.5")),
              AllOf(HasSubstr("test.yaml:21"), HasSubstr("trajectory.radius"), HasSubstr("positive")));
  EXPECT_THAT(error_of(edit("speed: 1.0", "speed: 0")), AllOf(HasSubstr("trajectory.speed"), HasSubstr("positive")));
  EXPECT_THAT(error_of(edit("seed: 7", "seed: 7\nduration: -4")), AllOf(HasSubstr("duration"), HasSubstr("positive")));
  EXPECT_THAT(error_of(edit("range_noise: 0.01", "range_noise: -0.01")), HasSubstr("sensor.range_noise"));
  EXPECT_THAT(error_of(edit("  reflectivity: 0.15", "  reflectivity: 1.5")),
              AllOf(HasSubstr("target.reflectivity"), HasSubstr("0..1")));
  EXPECT_THAT(error_of(edit("yaw: 90, reflectivity: 0.5", "reflectivity: -0.1")),
              AllOf(HasSubstr("scene.boxes[0].reflectivity"), HasSubstr("test.yaml:13")));
  EXPECT_THAT(error_of(edit("size: [0.4, 0.4, 3.0]", "size: [0.4, 0.4]")),
              AllOf(HasSubstr("scene.boxes[0].size"), HasSubstr("3 numbers")));
  EXPECT_THAT(error_of(edit("size: [0.4, 0.4, 3.0]", "size: [0.4, 0, 3]")), HasSubstr("scene.boxes[0].size"));
  EXPECT_THAT(error_of(edit("rpy: [0, 15, 50]", "rpy: [0, 15, 50, 1]")), HasSubstr("sensor.rpy"));
  EXPECT_THAT(error_of(edit("start_time: 3", "start_time: -3")), HasSubstr("trajectory.start_time"));
  EXPECT_THAT(error_of(edit("height: 1.7", "height: -1.7")), HasSubstr("distractors[0].height"));
  EXPECT_THAT(error_of(edit("speed: 1.2", "speed: -1.2")), HasSubstr("distractors[0].trajectory.speed"));
  EXPECT_THAT(error_of(edit("ground_z: -0.1", "ground_z: 0.6")),
              AllOf(HasSubstr("sensor.position"), HasSubstr("above the ground")));
  // Absurd magnitudes: an error, not a trajectory of 1e99 samples.
  EXPECT_THAT(error_of(edit("size: [0.4, 0.4, 3.0]", "size: [0.4, 0.4, 3e99]")),
              AllOf(HasSubstr("scene.boxes[0].size[2]"), HasSubstr("beyond 1e6 m")));
  EXPECT_THAT(error_of(edit("radius: 1.5", "radius: 1.5e5")),
              AllOf(HasSubstr("trajectory"), HasSubstr("longer than one hour")));
}

TEST(ScenarioYaml, RejectsUnknownModelsAndTypes) {
  EXPECT_THAT(error_of(edit("model: avia", "model: avai")),
              AllOf(HasSubstr("test.yaml:3"), HasSubstr("sensor.model"), HasSubstr("avai"), HasSubstr("horizon")));
  EXPECT_THAT(error_of(edit("model: tello", "model: person")), AllOf(HasSubstr("target.model"), HasSubstr("person")));
  EXPECT_THAT(error_of(edit("model: person", "model: dog")), HasSubstr("distractors[0].model"));
  EXPECT_THAT(error_of(edit("type: circle", "type: spiral")), AllOf(HasSubstr("trajectory.type"), HasSubstr("spiral")));
  EXPECT_THAT(error_of(edit("  reflectivity: 0.15", "  size: [1, 1, 1]")),
              AllOf(HasSubstr("target.size"), HasSubstr("only a box")));
  EXPECT_THAT(error_of(edit("model: tello", "model: box")), AllOf(HasSubstr("target.size"), HasSubstr("missing")));
}

TEST(ScenarioYaml, RejectsMissingAndDuplicateKeys) {
  EXPECT_THAT(error_of(edit("  radius: 1.5\n", "")), AllOf(HasSubstr("trajectory.radius"), HasSubstr("missing")));
  EXPECT_THAT(error_of(edit("seed: 7", "seed: 7\nseed: 8")), AllOf(HasSubstr("seed"), HasSubstr("duplicate")));
  EXPECT_THAT(error_of("sensor: {model: avia}\ntarget: {model: tello}\n"), HasSubstr("trajectory"));
  EXPECT_THAT(error_of("sensor: [model: avia\n"), AllOf(HasSubstr("test.yaml"), HasSubstr("syntax")));
  EXPECT_THAT(error_of("- 1\n- 2\n"), HasSubstr("mapping"));
}

TEST(ScenarioYaml, RejectsMissingFile) {
  const std::string yaml =
      "sensor: {model: avia}\ntarget: {model: tello}\ntrajectory:\n  type: csv\n  file: nope/none.csv\n";
  const std::string e = error_of(yaml, "/tmp/mavtrack_base");
  EXPECT_THAT(e, AllOf(HasSubstr("test.yaml:5"), HasSubstr("trajectory.file"),
                       HasSubstr("/tmp/mavtrack_base/nope/none.csv"), HasSubstr("not found")));
  try {
    load_scenario("/nonexistent/dir/s.yaml");
    FAIL();
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), HasSubstr("/nonexistent/dir/s.yaml"));
  }
}

TEST(ScenarioYaml, ReportsCsvErrorsWithBothFiles) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  std::ofstream(dir / "bad.csv") << "t,x,y,z\n0,1,2,3\n0.01,1,oops,3\n";
  const std::string e =
      error_of("sensor: {model: avia}\ntarget: {model: tello}\ntrajectory: {type: csv, file: bad.csv}\n", dir);
  EXPECT_THAT(e,
              AllOf(HasSubstr("test.yaml:3"), HasSubstr("trajectory.file"), HasSubstr("bad.csv:3"), HasSubstr("oops")));
}
