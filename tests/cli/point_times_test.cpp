// Point-time faults end to end (docs/RELIABILITY.md, "Point times"): `mavtrack track` on a
// recording with one point stamped far in the future, with times shuffled within 5 ms, with a
// clock reset, played twice in a row, and with many non-finite points. Each case checks the
// exit code, the counts in summary.json and on stderr, and that the track over the part the
// fault does not touch is the clean run's.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"

#include "../cli_run.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using cli_run::Result;
using cli_run::run;
using mavtrack::Point;

constexpr const char* kScenario = R"(seed: 9
duration: 2.5
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 0.8}
)";

struct Row {
  std::string t, stream, status;  // t as written: rows of two runs match by text
  double time = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

std::vector<Row> estimates(const fs::path& dir) {
  std::ifstream in(dir / "estimates.csv");
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (c.size() != 14) {
      ADD_FAILURE() << "estimates.csv: " << line;
      continue;
    }
    Row r;
    r.t = c[0];
    r.time = std::stod(c[0]);
    r.p = {std::stod(c[1]), std::stod(c[2]), std::stod(c[3])};
    r.stream = c[8];
    r.status = c[11];
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

class PointTimes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mavtrack_point_times_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "flight.yaml") << kScenario;
    const Result sim = run("simulate " + (root_ / "flight.yaml").string() + " --out " + (root_ / "sim").string());
    ASSERT_EQ(sim.code, 0) << sim.output;
    const Result tr = run(track(recording(), root_ / "clean"));
    ASSERT_EQ(tr.code, 0) << tr.output;
    EXPECT_THAT(tr.output, ::testing::Not(HasSubstr("warning")));
    mavtrack::PlyRecordingReader reader(recording());
    for (mavtrack::PointChunk c; reader.next(c);) points_.insert(points_.end(), c.points.begin(), c.points.end());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }

  static fs::path recording() { return root_ / "sim" / "recording.ply"; }
  static std::string track(const fs::path& input, const fs::path& out, const std::string& extra = "") {
    return "track " + input.string() + " --init 3,0,1 --out " + out.string() + " " + extra;
  }
  static Eigen::Vector3d truth(double t) {
    static const mavtrack::Scenario s = mavtrack::parse_scenario(kScenario, ".", "flight.yaml");
    return s.target.trajectory.position(t);
  }
  // The recording's points after `edit`, as a PLY file in this test's directory.
  fs::path write(const std::string& name, const std::vector<Point>& points) const {
    mavtrack::PlyRecordingReader reader(recording());
    const fs::path out = dir_ / name;
    mavtrack::PlyRecordingWriter writer(out, reader.info());
    writer.write(std::span<const Point>(points));
    writer.close();
    return out;
  }
  // The largest distance between the clean run's estimates in [from, to] s and this run's
  // estimates at the same time and stream, each shifted by `shift_s`; every clean estimate there
  // must have its match.
  static double max_change(const std::vector<Row>& rows, double from, double to, double shift_s = 0) {
    std::map<std::pair<std::string, std::string>, Eigen::Vector3d> got;
    for (const Row& r : rows) {
      char t[32];
      std::snprintf(t, sizeof t, "%.9f", r.time - shift_s);
      got[{t, r.stream}] = r.p;
    }
    double worst = 0;
    int matched = 0;
    for (const Row& c : estimates(root_ / "clean")) {
      if (c.time < from || c.time > to) continue;
      const auto it = got.find({c.t, c.stream});
      if (it == got.end()) {
        ADD_FAILURE() << "no estimate at " << c.t << " (" << c.stream << ")";
        continue;
      }
      worst = std::max(worst, (it->second - c.p).norm());
      ++matched;
    }
    EXPECT_GT(matched, 20);
    return worst;
  }

  static inline fs::path root_;
  static inline std::vector<Point> points_;
  fs::path dir_;
};

}  // namespace

TEST_F(PointTimes, OnePointStampedFarAheadIsRejectedAndCounted) {
  // One point of the 2.5 s recording stamped 100 s: it used to end the track there.
  std::vector<Point> pts = points_;
  pts[pts.size() / 3].t = 100'000'000'000;
  const fs::path input = write("spike.ply", pts);
  const Result r = run(track(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("warning: " + input.string() + ": 1 of " + std::to_string(pts.size()) +
                                  " points rejected (ahead 1)"));
  const nlohmann::json s = summary(dir_ / "out");
  EXPECT_EQ(s["points_read"], pts.size());
  EXPECT_EQ(s["points_processed"], pts.size() - 1);
  EXPECT_EQ(s["points_rejected"]["ahead"], 1);
  EXPECT_EQ(s["points_rejected"]["late"], 0);
  EXPECT_EQ(s["points_rejected"]["non_finite"], 0);
  EXPECT_EQ(s["clock_resets"], 0);
  EXPECT_EQ(s["error"], "");
  const std::vector<Row> rows = estimates(dir_ / "out");
  ASSERT_FALSE(rows.empty());
  EXPECT_LT(rows.back().time, 2.6);  // the track ends with the recording, not at 100 s
  EXPECT_LT(max_change(rows, 0.0, 2.5), 0.01);
  // --strict: any rejection fails the run (exit 2), the outputs are still written.
  const Result strict = run(track(input, dir_ / "strict", "--strict"));
  EXPECT_EQ(strict.code, 2) << strict.output;
  EXPECT_THAT(strict.output, HasSubstr("1 of " + std::to_string(pts.size()) + " points rejected (ahead 1) (--strict)"));
  EXPECT_THAT(summary(dir_ / "strict")["error"].get<std::string>(), HasSubstr("--strict"));
  EXPECT_LT(max_change(estimates(dir_ / "strict"), 0.0, 2.5), 0.01);
}

TEST_F(PointTimes, TimesShuffledWithinFiveMillisecondsChangeTheTrackByLessThanAMillimetre) {
  // The points' order shuffled within 5 ms bins (merged clouds, multi-return packets, drivers
  // that reorder): the reorder window puts them back.
  std::vector<Point> pts = points_;
  std::mt19937 rng(11);
  const mavtrack::TimeNs bin = 5'000'000;
  for (std::size_t b = 0, i = 1; i <= pts.size(); ++i)
    if (i == pts.size() || pts[i].t / bin != pts[b].t / bin) {
      std::shuffle(pts.begin() + static_cast<std::ptrdiff_t>(b), pts.begin() + static_cast<std::ptrdiff_t>(i), rng);
      b = i;
    }
  const fs::path input = write("shuffled.ply", pts);
  const Result r = run(track(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("warning")));
  const nlohmann::json s = summary(dir_ / "out");
  EXPECT_EQ(s["points_processed"], pts.size());
  EXPECT_EQ(s["points_rejected"]["late"], 0);
  EXPECT_GT(s["points_reordered"].get<double>(), 0.5 * static_cast<double>(pts.size()));
  const std::vector<Row> rows = estimates(dir_ / "out");
  EXPECT_EQ(rows.size(), estimates(root_ / "clean").size());
  const double change = max_change(rows, 0.0, 2.5);
  std::printf("shuffled within 5 ms: the track changes by at most %.3g m over %zu estimates\n", change, rows.size());
  EXPECT_LT(change, 0.001);
}

TEST_F(PointTimes, AClockResetStartsASegmentAndTheRestIsTracked) {
  // The sensor clock jumps 10 s back at 1.25 s: the first half is stamped 10 s later.
  std::vector<Point> pts = points_;
  const std::size_t half = pts.size() / 2;
  for (std::size_t i = 0; i < half; ++i) pts[i].t += 10'000'000'000;
  const fs::path input = write("reset.ply", pts);
  const Result r = run(track(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1 clock reset:"));
  const nlohmann::json s = summary(dir_ / "out");
  EXPECT_EQ(s["points_processed"], pts.size());
  EXPECT_EQ(s["clock_resets"], 1);
  EXPECT_DOUBLE_EQ(s["clock_reset_list"][0]["last_t"].get<double>(), mavtrack::ns_to_s(pts[half - 1].t));
  EXPECT_DOUBLE_EQ(s["clock_reset_list"][0]["first_t"].get<double>(), mavtrack::ns_to_s(pts[half].t));
  const std::vector<Row> rows = estimates(dir_ / "out");
  // Before the reset: the clean track, 10 s later (its last frames excepted: the segment ended).
  const double t_reset = mavtrack::ns_to_s(pts[half].t);
  EXPECT_LT(max_change(rows, 0.0, t_reset - 0.3, 10.0), 0.01);
  // After it the track goes on from its last state: it follows the flight to the end.
  int after = 0, tracking = 0;
  for (const Row& row : rows)
    if (row.time < 5.0 && row.time >= t_reset) {
      ++after;
      tracking += row.status == "tracking";
      if (row.status != "lost") {
        EXPECT_LT((row.p - truth(row.time)).norm(), 0.1) << row.t;
      }
    }
  EXPECT_GT(after, 30);
  EXPECT_GT(tracking, after * 9 / 10);
  EXPECT_GT(rows.back().time, 2.4);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "trajectory_smoothed.tum"));
}

TEST_F(PointTimes, ARecordingPlayedTwiceIsTrackedTwice) {
  // A looped bag or recording: the clock jumps back to the start, the MAV is back at its start.
  std::vector<Point> pts = points_;
  pts.insert(pts.end(), points_.begin(), points_.end());
  const fs::path input = write("looped.ply", pts);
  const Result r = run(track(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = summary(dir_ / "out");
  EXPECT_EQ(s["points_processed"], pts.size());
  EXPECT_EQ(s["clock_resets"], 1);
  const std::vector<Row> rows = estimates(dir_ / "out");
  // The first pass is the clean track; in the second the track restarts at the end of the first,
  // finds the MAV again and follows it.
  EXPECT_LT(
      max_change(std::vector<Row>(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(rows.size() / 3)), 0.0, 0.8),
      0.01);
  std::size_t reset_at = 1;
  while (reset_at < rows.size() && rows[reset_at].time >= rows[reset_at - 1].time - 1.0) ++reset_at;
  ASSERT_LT(reset_at, rows.size());
  int found = 0;
  for (std::size_t i = reset_at; i < rows.size(); ++i)
    if (rows[i].status == "tracking" && (rows[i].p - truth(rows[i].time)).norm() < 0.1) ++found;
  std::printf("second pass: %d of %zu estimates tracking within 0.1 m\n", found, rows.size() - reset_at);
  EXPECT_GT(found, 20);
}

TEST_F(PointTimes, ManyRejectedPointsFailTheRun) {
  // A tenth of the points with NaN coordinates, one with NaN and a time far ahead: all rejected,
  // none moves the clock; more than 0.1 % rejected is an error (exit 2) naming the counts.
  std::vector<Point> pts = points_;
  std::int64_t nan = 0;
  for (std::size_t i = 0; i < pts.size(); i += 10, ++nan) pts[i].xyz.y() = std::numeric_limits<float>::quiet_NaN();
  pts[pts.size() / 2 + 5].t = 50'000'000'000;
  pts[pts.size() / 2 + 5].xyz.x() = std::numeric_limits<float>::quiet_NaN();
  ++nan;
  const fs::path input = write("nan.ply", pts);
  const Result r = run(track(input, dir_ / "out"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("error: " + input.string() + ": " + std::to_string(nan) + " of " + std::to_string(pts.size()) +
                        " points rejected (non_finite " + std::to_string(nan) + ")"));
  EXPECT_THAT(r.output, HasSubstr("input.max_rejected_fraction"));
  const nlohmann::json s = summary(dir_ / "out");
  EXPECT_EQ(s["points_rejected"]["non_finite"], nan);
  EXPECT_EQ(s["points_processed"].get<std::int64_t>(), static_cast<std::int64_t>(pts.size()) - nan);
  EXPECT_THAT(s["error"].get<std::string>(), HasSubstr("non_finite"));
  const std::vector<Row> rows = estimates(dir_ / "out");
  EXPECT_LT(rows.back().time, 2.6);
  for (const Row& row : rows)
    if (row.status != "lost") {
      EXPECT_LT((row.p - truth(row.time)).norm(), 0.1) << row.t;
    }
  // The fraction is configurable.
  std::ofstream(dir_ / "lenient.yaml") << "input: {max_rejected_fraction: 0.2}\n";
  const Result lenient = run(track(input, dir_ / "lenient", "--config " + (dir_ / "lenient.yaml").string()));
  EXPECT_EQ(lenient.code, 0) << lenient.output;
  EXPECT_THAT(lenient.output, HasSubstr("warning"));
}
