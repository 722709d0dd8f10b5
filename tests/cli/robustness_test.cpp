// Bad input end to end (docs/RELIABILITY.md, "Bad input"): `mavtrack track`, `simulate` and `eval`
// on damaged recordings, odd point streams and absurd configuration values. Each case checks the
// exit code, that the message names the input and the problem, and that the outputs written
// before the problem are intact.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/pcd.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/trajectory_csv.hpp"

#include "../cli_run.hpp"
#include "support/files.hpp"

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

using cli_run::Result;
using cli_run::run;
using mavtrack::test::lines;
using mavtrack::test::slurp;

// One row of estimates.csv (t, x, y, z, ..., status).
struct Row {
  double t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::string status;
};

// Parses estimates.csv strictly: every line complete, every number finite.
std::vector<Row> estimates(const fs::path& dir) {
  const std::vector<std::string> ls = lines(dir / "estimates.csv");
  EXPECT_FALSE(ls.empty());
  std::vector<Row> rows;
  for (std::size_t i = 1; i < ls.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream ss(ls[i]);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    EXPECT_EQ(cells.size(), 14u) << "estimates.csv line " << i + 1 << ": " << ls[i];
    if (cells.size() != 14) continue;
    Row r;
    r.t = std::stod(cells[0]);
    for (int k = 0; k < 3; ++k) r.p[k] = std::stod(cells[1 + k]);
    for (int k = 0; k < 8; ++k)
      if (k != 7) {
        EXPECT_TRUE(std::isfinite(std::stod(cells[k]))) << ls[i];
      }
    r.status = cells[11];
    rows.push_back(r);
  }
  return rows;
}

// trajectory.tum and trajectory_smoothed.tum: 8 finite numbers per line, times not decreasing;
// the smoothed track holds every time of the online one (and may bridge some of its losses).
std::size_t check_tum(const fs::path& dir) {
  std::array<std::vector<double>, 2> times;
  for (int k = 0; k < 2; ++k) {
    const char* name = k == 0 ? "trajectory.tum" : "trajectory_smoothed.tum";
    double last = -std::numeric_limits<double>::infinity();
    for (const std::string& l : lines(dir / name)) {
      if (l.starts_with('#')) continue;  // a demotion's note
      std::istringstream in(l);
      std::array<double, 8> v{};
      for (double& x : v) EXPECT_TRUE(static_cast<bool>(in >> x)) << name << ": " << l;
      for (double x : v) EXPECT_TRUE(std::isfinite(x)) << name << ": " << l;
      EXPECT_GE(v[0], last) << name << ": " << l;
      last = v[0];
      times[k].push_back(v[0]);
    }
  }
  EXPECT_TRUE(std::includes(times[1].begin(), times[1].end(), times[0].begin(), times[0].end()));
  return times[0].size();
}

constexpr const char* kScenario = R"(seed: 9
duration: 2.5
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 0.8}
)";

// One simulated recording for the whole suite, and its track.
class Robustness : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mavtrack_robustness_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "flight.yaml") << kScenario;
    const Result sim = run("simulate " + (root_ / "flight.yaml").string() + " --out " + (root_ / "sim").string());
    ASSERT_EQ(sim.code, 0) << sim.output;
    const Result tr = run(track_args(recording(), root_ / "full"));
    ASSERT_EQ(tr.code, 0) << tr.output;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }

  static fs::path recording() { return root_ / "sim" / "recording.ply"; }
  static std::string track_args(const fs::path& input, const fs::path& out, const std::string& extra = "") {
    return "track " + input.string() + " --init 3,0,1 --out " + out.string() + " " + extra;
  }
  static Eigen::Vector3d truth(double t) {
    static const mavtrack::Scenario s = mavtrack::parse_scenario(kScenario, ".", "flight.yaml");
    return s.target.trajectory.position(t);
  }
  // Non-lost estimates must follow the flight (the tracker may lose it, never report garbage).
  static void expect_sane(const std::vector<Row>& rows, double tolerance_m = 0.3) {
    for (const Row& r : rows)
      if (r.status != "lost") {
        EXPECT_LT((r.p - truth(r.t)).norm(), tolerance_m) << "t = " << r.t;
      }
  }
  // The recording's points, modified by `edit`, written to `name` (no flush before close).
  static fs::path rewrite(const std::string& name, const std::function<void(std::vector<mavtrack::Point>&)>& edit) {
    mavtrack::PlyRecordingReader reader(recording());
    std::vector<mavtrack::Point> points;
    for (mavtrack::PointChunk c; reader.next(c);) points.insert(points.end(), c.points.begin(), c.points.end());
    edit(points);
    const fs::path out = root_ / name;
    mavtrack::PlyRecordingWriter writer(out, reader.info());
    writer.write(std::span<const mavtrack::Point>(points));
    writer.close();
    return out;
  }

  static inline fs::path root_;
  fs::path dir_;
};

}  // namespace

TEST_F(Robustness, TruncatedPlyKeepsEveryEstimateBeforeTheCut) {
  // Cut in the middle of a point record, 60 % into the data.
  const std::string full = slurp(recording());
  const std::size_t header = full.find("end_header\n") + 11;
  const std::size_t cut = header + (full.size() - header) * 6 / 10 / 26 * 26 + 13;
  const fs::path input = dir_ / "cut.ply";
  std::ofstream(input, std::ios::binary) << full.substr(0, cut);

  const Result r = run(track_args(input, dir_ / "out"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cut.ply"));
  EXPECT_THAT(r.output, HasSubstr("truncated"));
  const nlohmann::json summary = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_THAT(summary["error"].get<std::string>(), HasSubstr("cut.ply"));
  EXPECT_THAT(summary["error"].get<std::string>(), HasSubstr("truncated"));
  EXPECT_FALSE(summary["interrupted"].get<bool>());

  // The estimates are those of the full recording up to the cut (the last few may differ: the
  // stream ended there), and the cut came after 60 % of the 2.5 s.
  const std::vector<std::string> got = lines(dir_ / "out" / "estimates.csv");
  const std::vector<std::string> ref = lines(root_ / "full" / "estimates.csv");
  ASSERT_GT(got.size(), 10u);
  ASSERT_LT(got.size(), ref.size());
  for (std::size_t i = 0; i + 3 < got.size(); ++i) EXPECT_EQ(got[i], ref[i]) << "line " << i + 1;
  const std::vector<Row> rows = estimates(dir_ / "out");
  EXPECT_GT(rows.back().t, 1.2);
  EXPECT_LT(rows.back().t, 1.6);
  expect_sane(rows);
  EXPECT_GT(check_tum(dir_ / "out"), 10u);
}

// Deterministic: estimates.csv is a pipe of one page that the test stops reading after the first
// estimates. The track's output is longer, so the process blocks writing it, mid-recording and with
// its handler installed (it writes estimates only once tracking), until the signal is sent.
TEST_F(Robustness, SigtermDuringTrackLeavesCompleteOutputs) {
  const fs::path out = dir_ / "out", log = dir_ / "log.txt";
  fs::create_directories(out);
  ASSERT_EQ(::mkfifo((out / "estimates.csv").c_str(), 0644), 0);
  const int pipe_fd = ::open((out / "estimates.csv").c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(pipe_fd, 0);
  // The process cannot finish before the test has read all but `capacity` bytes of its output.
  const int capacity = ::fcntl(pipe_fd, F_SETPIPE_SZ, 4096);
  ASSERT_GT(capacity, 0);
  ASSERT_GT(fs::file_size(root_ / "full" / "estimates.csv"), static_cast<std::uintmax_t>(capacity) + 2048);
  ASSERT_EQ(::fcntl(pipe_fd, F_SETFL, 0), 0);  // blocking reads from here on
  std::string csv;
  // Appends what the pipe delivers to `csv` until it holds `n` lines or the writer is gone (a
  // minute without output: the process is stuck, the checks below fail).
  const auto read_lines = [&](std::size_t n) {
    while (static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) < n) {
      pollfd p{pipe_fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, 60'000);
      if (ready == 0) return;
      if (ready < 0) continue;  // EINTR
      std::array<char, 256> buf;
      const ssize_t got = ::read(pipe_fd, buf.data(), buf.size());
      if (got <= 0) return;  // end of the output
      csv.append(buf.data(), static_cast<std::size_t>(got));
    }
  };

  std::vector<std::string> args = {MAVTRACK_CLI, "track", recording().string(), "--init",
                                   "3,0,1",      "--out", out.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, MAVTRACK_CLI, &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);

  // The header and four estimates: the track is under way, then held by the full pipe.
  read_lines(5);
  ASSERT_GE(std::count(csv.begin(), csv.end(), '\n'), 5) << slurp(log);
  ::kill(pid, SIGTERM);
  read_lines(std::numeric_limits<std::size_t>::max());
  ::close(pipe_fd);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  // What went through the pipe, as the file the rest of the checks read.
  fs::remove(out / "estimates.csv");
  std::ofstream(out / "estimates.csv", std::ios::binary) << csv;

  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(WEXITSTATUS(status), 2) << slurp(log);
  EXPECT_THAT(slurp(log), HasSubstr("interrupted"));
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  const nlohmann::json full = nlohmann::json::parse(slurp(root_ / "full" / "summary.json"));
  EXPECT_LT(summary["points_processed"].get<double>(), full["points_processed"].get<double>());
  const std::vector<Row> rows = estimates(out);
  EXPECT_EQ(static_cast<double>(rows.size()), summary["estimates"].get<double>());
  expect_sane(rows);
  check_tum(out);
}

TEST_F(Robustness, NonFiniteAndNoReturnPointsAreSkipped) {
  const fs::path input = rewrite("odd_points.ply", [](std::vector<mavtrack::Point>& pts) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (std::size_t i = 0; i < pts.size(); i += 7) {
      switch (i / 7 % 4) {
        case 0: pts[i].xyz = Eigen::Vector3f::Zero(); break;
        case 1: pts[i].xyz.x() = nan; break;
        case 2: pts[i].xyz.y() = inf; break;
        default: pts[i].xyz.z() = -inf; break;
      }
    }
  });
  // Three in 28 points are rejected: more than input.max_rejected_fraction allows by default
  // (tests/cli/point_times_test.cpp), so this run allows a fifth.
  std::ofstream(dir_ / "lenient.yaml") << "input: {max_rejected_fraction: 0.2}\n";
  const Result r = run(track_args(input, dir_ / "out", "--config " + (dir_ / "lenient.yaml").string()));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<Row> rows = estimates(dir_ / "out");
  EXPECT_GT(rows.size(), 50u);
  for (const Row& row : rows) EXPECT_NE(row.status, "lost") << row.t;
  expect_sane(rows);
  check_tum(dir_ / "out");
}

TEST_F(Robustness, BackwardsAndDuplicatedTimesStillTrack) {
  const fs::path input = rewrite("odd_times.ply", [](std::vector<mavtrack::Point>& pts) {
    for (std::size_t i = 1000; i + 1 < pts.size(); i += 5000) std::swap(pts[i].t, pts[i + 1].t);  // backwards
    for (std::size_t i = 3000; i + 1 < pts.size(); i += 5000) pts[i + 1].t = pts[i].t;            // duplicated
    // One jump 50 ms back in time, half-way.
    pts[pts.size() / 2].t -= 50'000'000;
  });
  const Result r = run(track_args(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<Row> rows = estimates(dir_ / "out");
  EXPECT_GT(rows.size(), 50u);
  expect_sane(rows);
  check_tum(dir_ / "out");
}

TEST_F(Robustness, GapOfSecondsCoastsLosesAndReacquires) {
  const fs::path input = rewrite("gap.ply", [](std::vector<mavtrack::Point>& pts) {
    std::erase_if(pts, [](const mavtrack::Point& p) { return p.t >= 800'000'000 && p.t < 2'000'000'000; });
  });
  const Result r = run(track_args(input, dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<Row> rows = estimates(dir_ / "out");
  // Inside the 1.2 s gap the track coasts on its prediction, then is declared lost: 0.3 s after
  // the last point it no longer claims to be tracking, and no estimate strays from the flight.
  int in_gap = 0;
  for (const Row& row : rows)
    if (row.t > 1.1 && row.t < 2.0) {
      ++in_gap;
      EXPECT_NE(row.status, "tracking") << row.t;
    }
  EXPECT_GT(in_gap, 0);
  // When the points return, the lost track is picked up again.
  EXPECT_TRUE(std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.t > 2.1 && r.status == "tracking"; }));
  expect_sane(rows, 0.5);
  check_tum(dir_ / "out");
}

TEST_F(Robustness, EmptyRecordings) {
  // No points at all: an empty track, not an error.
  const fs::path empty = rewrite("empty.ply", [](std::vector<mavtrack::Point>& pts) { pts.clear(); });
  const Result r = run(track_args(empty, dir_ / "out"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"))["estimates"], 0);
  // A zero-byte file and a header that promises 10^7 points and holds 3: named errors.
  std::ofstream(dir_ / "zero.ply");
  const Result z = run(track_args(dir_ / "zero.ply", dir_ / "out_zero"));
  EXPECT_EQ(z.code, 2) << z.output;
  EXPECT_THAT(z.output, HasSubstr("zero.ply"));
  std::ofstream(dir_ / "claims.ply") << "ply\nformat ascii 1.0\nelement vertex 10000000\nproperty float x\n"
                                        "property float y\nproperty float z\nend_header\n3 0 1\n3 0 1\n3 0 1\n";
  const Result c = run(track_args(dir_ / "claims.ply", dir_ / "out_claims"));
  EXPECT_EQ(c.code, 2) << c.output;
  EXPECT_THAT(c.output, HasSubstr("claims.ply"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "out_claims" / "summary.json"))["points_processed"], 3);
}

TEST_F(Robustness, AbsurdConfigValuesAreNamedErrors) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"streams: {hf: {min_points: 0}}\n", "streams.hf.min_points"},
      {"streams: {mf: {min_integration_s: -0.05}}\n", "streams.mf.min_integration_s"},
      {"fixed_hz: 0\n", "fixed_hz"},
      {"mode: fixed\nfixed_hz: -10\n", "fixed_hz"},
      {"fusion: {accel_psd: .nan}\n", "fusion.accel_psd"},
      {"streams: {lf_window_s: -1}\n", "streams.lf_window_s"},
      {"extraction: {gate_max_radius: 0}\n", "extraction.gate_max_radius"},
  };
  for (const auto& [text, key] : cases) {
    std::ofstream(dir_ / "bad.yaml") << text;
    const Result r = run(track_args(recording(), dir_ / "out", "--config " + (dir_ / "bad.yaml").string()));
    EXPECT_EQ(r.code, 2) << text << r.output;
    EXPECT_THAT(r.output, HasSubstr("bad.yaml:")) << text;
    EXPECT_THAT(r.output, HasSubstr(key)) << text;
  }
  const Result mode = run(track_args(recording(), dir_ / "out", "--mode fixed:-3"));
  EXPECT_EQ(mode.code, 2) << mode.output;
  EXPECT_THAT(mode.output, HasSubstr("--mode"));
}

TEST_F(Robustness, AbsurdScenarioValuesAreNamedErrors) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"duration: -4", "duration"},
      {"duration: 0", "duration"},
      {"duration: .inf", "duration"},
      {"seed: -1", "seed"},
  };
  std::string base = kScenario;
  base = base.substr(base.find('\n') + 1);  // without the seed line
  base = base.substr(base.find('\n') + 1);  // without the duration line
  for (const auto& [line, key] : cases) {
    const std::string text = line + (key == "seed" ? "\nduration: 1\n" : "\nseed: 1\n") + base;
    std::ofstream(dir_ / "bad.yaml") << text;
    for (const std::string& cmd : {"simulate " + (dir_ / "bad.yaml").string() + " --out " + (dir_ / "sim").string(),
                                   "eval " + (dir_ / "bad.yaml").string() + " --json " + (dir_ / "m.json").string()}) {
      const Result r = run(cmd);
      EXPECT_EQ(r.code, 2) << line << ": " << r.output;
      EXPECT_THAT(r.output, HasSubstr("bad.yaml:1")) << line;
      EXPECT_THAT(r.output, HasSubstr(key)) << line;
    }
  }
}

TEST(RobustnessReaders, RosbagRowWithoutItsSeqCellIsAShortRow) {
  // Found by fuzz/trajectory_csv_fuzz: the seq column lay beyond the columns the row-length check
  // counted, and the error message then read past the row's cells.
  std::istringstream in("rosbagTimestamp,x,y,z,seq\n1700000000000000000,1,2,3,7\n1700000000010000000,1,2,3\n");
  try {
    mavtrack::parse_trajectory_csv(in, "flight.csv");
    FAIL() << "no error";
  } catch (const mavtrack::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("flight.csv:3"));
    EXPECT_THAT(e.what(), HasSubstr("expected at least 5 cells, got 4"));
  }
}

TEST(RobustnessReaders, PcdCompressedBlockSizesAreCheckedBeforeAllocating) {
  // Found by fuzz/pcd_fuzz: a block header declaring ~4 GB made the reader allocate it first.
  const fs::path path = fs::temp_directory_path() / ("mavtrack_robustness_" + std::to_string(::getpid()) + ".pcd");
  auto write = [&](std::uint32_t csize, std::uint32_t usize) {
    std::ofstream out(path, std::ios::binary);
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000\nHEIGHT 1\n"
           "POINTS 1000000\nDATA binary_compressed\n";
    const std::uint32_t sizes[2] = {csize, usize};
    out.write(reinterpret_cast<const char*>(sizes), sizeof sizes);
    out << std::string(64, '\0');
  };
  auto error = [&]() -> std::string {
    try {
      mavtrack::PcdReader reader(path);
      for (mavtrack::PointChunk c; reader.next(c);) {
      }
    } catch (const mavtrack::InputError& e) {
      return e.what();
    }
    return "";
  };
  write(0xF0000000u, 12000000u);
  EXPECT_THAT(error(), AllOf(HasSubstr(path.string()), HasSubstr("compressed block declares 4026531840 bytes")));
  write(64u, 12000000u);
  EXPECT_THAT(error(), AllOf(HasSubstr(path.string()), HasSubstr("cannot hold 12000000 bytes")));
  fs::remove(path);
}
