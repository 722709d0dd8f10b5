// End-to-end tests of the mavtrack command line: exit codes, error messages, output files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../cli_run.hpp"
#include "support/files.hpp"
#include "support/flight.hpp"

namespace fs = std::filesystem;

namespace {

using cli_run::Result;
using cli_run::run;
using mavtrack::test::lines;
using mavtrack::test::slurp;

class Cli : public mavtrack::test::TempDirTest<> {
 protected:
  // A short Horizon flight: a Tello on a line 3 -> 6 m.
  void SetUp() override { std::ofstream(dir_ / "short.yaml") << mavtrack::test::short_flight_yaml(); }
};

}  // namespace

TEST_F(Cli, UsageErrorsExitWithOne) {
  EXPECT_EQ(run("").code, 1);
  EXPECT_EQ(run("no-such-command").code, 1);
  EXPECT_EQ(run("--help").code, 0);
}

TEST_F(Cli, BadInputNamesTheFileAndExitsWithTwo) {
  const Result r = run("eval " + (dir_ / "missing.yaml").string() + " --json " + (dir_ / "m.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.yaml"), std::string::npos) << r.output;

  std::ofstream(dir_ / "bad.yaml") << "seed: 1\nsensor: {model: nosuchlidar}\n";
  const Result b = run("eval " + (dir_ / "bad.yaml").string() + " --json " + (dir_ / "m.json").string());
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.output.find("bad.yaml"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("nosuchlidar"), std::string::npos) << b.output;

  const Result m =
      run("eval " + (dir_ / "short.yaml").string() + " --mode fixed:abc --json " + (dir_ / "m.json").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.output.find("--mode"), std::string::npos) << m.output;
}

TEST_F(Cli, EvalWritesTheMetricsContract) {
  const Result r = run("eval " + (dir_ / "short.yaml").string() + " --json " + (dir_ / "m.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(slurp(dir_ / "m.json"));
  for (const char* key : {"ate_rmse_m", "max_error_m", "persistence", "track_losses", "validated_fraction",
                          "gt_duration_s", "points_processed", "processing_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["gt_duration_s"].get<double>(), 4.0, 0.05);
  EXPECT_EQ(j["points_processed"].get<long>(), 4 * 240000);
  EXPECT_LT(j["ate_rmse_m"].get<double>(), 0.05);
  EXPECT_GT(j["persistence"].get<double>(), 0.95);
}

TEST_F(Cli, EvalSeedIsAnotherDrawOfTheSameFlightAndTheReturnBoundIsReported) {
  const auto eval = [&](const std::string& extra, const std::string& name) {
    const Result r = run("eval " + (dir_ / "short.yaml").string() + extra + " --json " + (dir_ / name).string());
    EXPECT_EQ(r.code, 0) << r.output;
    return nlohmann::json::parse(slurp(dir_ / name));
  };
  const auto base = eval("", "a.json"), same = eval(" --seed 5", "b.json"), other = eval(" --seed 6", "c.json");
  // The file's own seed reproduces the run; another seed draws other pattern phases and noise.
  EXPECT_EQ(base["ate_rmse_m"], same["ate_rmse_m"]);
  EXPECT_EQ(base["returns_on_mav"], same["returns_on_mav"]);
  EXPECT_NE(base["returns_on_mav"], other["returns_on_mav"]);
  // A Tello 3-6 m from a Horizon is hit every few tens of milliseconds: the oracle stays on it.
  EXPECT_GT(base["returns_on_mav"].get<long>(), 100);
  EXPECT_GT(base["oracle_persistence"].get<double>(), 0.99);
  EXPECT_GT(base["longest_return_gap_s"].get<double>(), 0.0);
  EXPECT_LT(base["longest_return_gap_s"].get<double>(), 0.5);
  EXPECT_EQ(run("eval " + (dir_ / "short.yaml").string() + " --seed x --json " + (dir_ / "d.json").string()).code, 1);
}

TEST_F(Cli, SimulateThenTrackMatchesTheInMemoryEvaluation) {
  const fs::path sim = dir_ / "sim", trk = dir_ / "trk", ev = dir_ / "ev";
  Result r = run("simulate " + (dir_ / "short.yaml").string() + " --out " + sim.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(sim / "recording.ply"));
  EXPECT_TRUE(fs::exists(sim / "scenario.yaml"));
  const auto gt = lines(sim / "ground_truth.tum");
  EXPECT_NEAR(static_cast<double>(gt.size()), 401, 1);

  r = run("track " + (sim / "recording.ply").string() + " --init 3,0,1 --out " + trk.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("eval " + (dir_ / "short.yaml").string() + " --json " + (dir_ / "m.json").string() + " --out " + ev.string());
  ASSERT_EQ(r.code, 0) << r.output;
  // The recording replays the same points in other chunk sizes: the track must be identical.
  const auto a = lines(trk / "trajectory.tum"), b = lines(ev / "trajectory.tum");
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a, b);
  // The smoothed track: the same from both paths, with at least the online track's poses.
  const auto sa = lines(trk / "trajectory_smoothed.tum"), sb = lines(ev / "trajectory_smoothed.tum");
  EXPECT_GE(sa.size(), a.size());
  EXPECT_EQ(sa, sb);
  EXPECT_NE(sa, a);
  const auto summary_tracked = nlohmann::json::parse(slurp(trk / "summary.json"));
  EXPECT_EQ(static_cast<long>(sa.size()),
            summary_tracked["estimates"].get<long>() - summary_tracked["smoothed_lost_estimates"].get<long>());
  const fs::path plain = dir_ / "plain";
  r = run("track " + (sim / "recording.ply").string() + " --init 3,0,1 --no-smooth --out " + plain.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(lines(plain / "trajectory.tum"), a);
  EXPECT_FALSE(fs::exists(plain / "trajectory_smoothed.tum"));
  const auto csv = lines(trk / "estimates.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv[0], "t,x,y,z,vx,vy,vz,sigma,stream,points,integration_s,status,confidence,failed_validations");
  // Every estimate and validation, to the digit.
  EXPECT_EQ(csv, lines(ev / "estimates.csv"));
  EXPECT_EQ(lines(trk / "validations.csv"), lines(ev / "validations.csv"));
  const auto summary = nlohmann::json::parse(slurp(trk / "summary.json"));
  EXPECT_EQ(summary["points_processed"].get<long>(), 4 * 240000);
  EXPECT_EQ(summary["error"].get<std::string>(), "");
  // The ground plane fitted to the scene (simulated at z = 0), reported; --ground-z gives it.
  EXPECT_EQ(summary["ground"]["source"], "estimated");
  EXPECT_NEAR(summary["ground"]["height_m"].get<double>(), 0.0, 0.01);
  EXPECT_LT(summary["ground"]["tilt_deg"].get<double>(), 0.1);
  EXPECT_EQ(summary["demotions"].get<int>(), 0);
  const fs::path given = dir_ / "given";
  r = run("track " + (sim / "recording.ply").string() + " --init 3,0,1 --ground-z 0 --out " + given.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto given_summary = nlohmann::json::parse(slurp(given / "summary.json"));
  EXPECT_EQ(given_summary["ground"]["source"], "given");
  EXPECT_EQ(given_summary["ground"]["height_m"].get<double>(), 0.0);
  r = run("track " + (sim / "recording.ply").string() + " --init 3,0,1 --ground-z nan --out " + given.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--ground-z"), std::string::npos) << r.output;
}

TEST_F(Cli, TruncatedRecordingKeepsEverythingTrackedBeforeTheError) {
  const fs::path sim = dir_ / "sim", trk = dir_ / "trk";
  ASSERT_EQ(run("simulate " + (dir_ / "short.yaml").string() + " --out " + sim.string()).code, 0);
  const auto size = fs::file_size(sim / "recording.ply");
  fs::resize_file(sim / "recording.ply", size / 2 + 7);  // cut in the middle of a point
  const Result r = run("track " + (sim / "recording.ply").string() + " --init 3,0,1 --out " + trk.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("recording.ply"), std::string::npos) << r.output;
  // About half of the 4 s flight was tracked and written.
  const auto tum = lines(trk / "trajectory.tum");
  ASSERT_GT(tum.size(), 50u);
  double last_t = 0;
  std::istringstream(tum.back()) >> last_t;
  EXPECT_GT(last_t, 1.5);
  EXPECT_LT(last_t, 2.5);
  const auto summary = nlohmann::json::parse(slurp(trk / "summary.json"));
  EXPECT_NE(summary["error"].get<std::string>(), "");
}

TEST_F(Cli, TrackWithAutomaticStartFindsTheMav) {
  const fs::path sim = dir_ / "sim", trk = dir_ / "trk";
  ASSERT_EQ(run("simulate " + (dir_ / "short.yaml").string() + " --out " + sim.string()).code, 0);
  const Result r = run("track " + (sim / "recording.ply").string() + " --init auto --out " + trk.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(slurp(trk / "summary.json"));
  EXPECT_EQ(summary["init"].get<std::string>(), "auto");
  // The static scene is learned for 1 s first; the Tello flies at 1 m/s from the start.
  const double lock = summary["first_lock_s"].get<double>();
  EXPECT_GT(lock, 1.0);
  EXPECT_LT(lock, 2.5);
  // The first estimate is the lock, on the Tello (ground truth every 10 ms).
  const auto tum = lines(trk / "trajectory.tum");
  ASSERT_GT(tum.size(), 20u);
  double t = 0, x = 0, y = 0, z = 0;
  std::istringstream(tum.front()) >> t >> x >> y >> z;
  EXPECT_NEAR(t, lock, 1e-6);
  const auto gt = lines(sim / "ground_truth.tum");
  const auto row = static_cast<std::size_t>(std::lround(t / 0.01));
  ASSERT_LT(row, gt.size());
  double gt_t = 0, gx = 0, gy = 0, gz = 0;
  std::istringstream(gt[row]) >> gt_t >> gx >> gy >> gz;
  EXPECT_NEAR(gt_t, t, 0.006);
  EXPECT_LT(std::hypot(x - gx, y - gy, z - gz), 0.1);

  EXPECT_EQ(run("track " + (sim / "recording.ply").string() + " --init autox --out " + trk.string()).code, 2);
}

// `experiment patterns` with a scan table: the tables name the sensor and the table, a bad table
// names its file and line and exits with 2.
TEST_F(Cli, PatternsExperimentTakesAScanTable) {
  std::ofstream table(dir_ / "scan.csv");
  table << "Time/s,Azimuth/deg,Zenith/deg\n";
  for (int i = 0; i < 1000; ++i) table << i + 1 << "," << (i % 100) * 0.1 << "," << 90.0 - (i / 100) * 0.1 << "\n";
  table.close();
  const Result r = run("experiment patterns --sensor mid40 --pattern " + (dir_ / "scan.csv").string() + " --out " +
                       (dir_ / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<std::string> rev = lines(dir_ / "out" / "revisit.csv");
  ASSERT_EQ(rev.size(), 3u);  // header, 0.5 deg, 1 deg
  EXPECT_EQ(rev[1].rfind("mid40,0.5,", 0), 0u) << rev[1];
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "out" / "patterns.json"));
  EXPECT_NE(j["source"].get<std::string>().find("scan.csv"), std::string::npos);
  ASSERT_EQ(j["sensors"].size(), 1u);

  std::ofstream(dir_ / "bad.csv") << "Time/s,Azimuth/deg,Zenith/deg\n1,0,90\n2,x,90\n";
  const Result b = run("experiment patterns --sensor mid40 --pattern " + (dir_ / "bad.csv").string() + " --out " +
                       (dir_ / "out2").string());
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.output.find("bad.csv:3: column 'Azimuth/deg': not a number: 'x'"), std::string::npos) << b.output;
  EXPECT_EQ(
      run("experiment patterns --pattern " + (dir_ / "scan.csv").string() + " --out " + (dir_ / "o3").string()).code,
      2);  // --pattern needs --sensor

  // eval with the table: the Tello 3-6 m ahead lies above the table's 0.9 deg band, so no return
  // reaches it; a bad table is named.
  const Result e = run("eval " + (dir_ / "short.yaml").string() + " --pattern " + (dir_ / "scan.csv").string() +
                       " --json " + (dir_ / "e.json").string());
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "e.json"))["returns_on_mav"].get<long>(), 0);
  const Result eb = run("eval " + (dir_ / "short.yaml").string() + " --pattern " + (dir_ / "bad.csv").string() +
                        " --json " + (dir_ / "e2.json").string());
  EXPECT_EQ(eb.code, 2);
  EXPECT_NE(eb.output.find("bad.csv:3"), std::string::npos) << eb.output;
  // simulate takes it the same way.
  const Result sb = run("simulate " + (dir_ / "short.yaml").string() + " --pattern " + (dir_ / "bad.csv").string() +
                        " --out " + (dir_ / "s").string());
  EXPECT_EQ(sb.code, 2);
  EXPECT_NE(sb.output.find("bad.csv:3"), std::string::npos) << sb.output;
  const Result sm = run("simulate " + (dir_ / "short.yaml").string() + " --pattern " + (dir_ / "nope.csv").string() +
                        " --out " + (dir_ / "s").string());
  EXPECT_EQ(sm.code, 2);
  EXPECT_NE(sm.output.find("--pattern: file not found"), std::string::npos) << sm.output;
}
