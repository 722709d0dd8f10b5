// The command line on recordings in the formats other tools write (the readers themselves:
// recording_test.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/io/lvx.hpp"
#include "mavtrack/io/pcd.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "support/files.hpp"
#include "support/flight.hpp"
#include "support/points.hpp"

#include "../cli_run.hpp"

using namespace mavtrack;
namespace fs = std::filesystem;

namespace {

class RecordingTest : public test::TempDirTest<> {};

using cli_run::Result;
using cli_run::run;

}  // namespace

// The command line tracks the MAV in a PCD and an LVX recording of a simulated flight and writes
// its outputs; the track follows the simulator's ground truth.
TEST_F(RecordingTest, CliTracksPcdAndLvxRecordings) {
  // The command-line tests' short Horizon flight: a Tello on a line 3 -> 6 m.
  std::ofstream(dir_ / "short.yaml") << test::short_flight_yaml(1.5);
  const Scenario sc = load_scenario(dir_ / "short.yaml");
  const std::vector<Point> pts = test::simulate_all(sc);
  PcdInfo pinfo;
  pinfo.sensor = SensorModel::horizon;
  pinfo.sensor_pose = sc.sensor.pose;
  write_pcd(dir_ / "flight.pcd", pts, PcdEncoding::binary_compressed, pinfo);
  LvxWriterOptions lopt;
  lopt.sensor_pose = sc.sensor.pose;
  {
    LvxWriter w(dir_ / "flight.lvx", lopt);
    w.write(pts);
  }
  for (const char* file : {"flight.pcd", "flight.lvx"}) {
    const fs::path out = dir_ / (std::string(file) + ".out");
    const Result r = run("track " + (dir_ / file).string() + " --init 3,0,1 --out " + out.string());
    ASSERT_EQ(r.code, 0) << file << "\n" << r.output;
    const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    EXPECT_EQ(summary["points_processed"].get<std::size_t>(), pts.size()) << file;
    EXPECT_EQ(summary["sensor"].get<std::string>(), "horizon");
    EXPECT_EQ(summary["error"].get<std::string>(), "");
    std::ifstream tum(out / "trajectory.tum");
    int rows = 0;
    double max_err = 0;
    for (std::string line; std::getline(tum, line);) {
      double t, x, y, z;
      std::istringstream(line) >> t >> x >> y >> z;
      max_err = std::max(max_err, (Eigen::Vector3d(x, y, z) - sc.target.trajectory.position(t)).norm());
      ++rows;
    }
    EXPECT_GT(rows, 30) << file;
    EXPECT_LT(max_err, 0.1) << file;
  }
}
