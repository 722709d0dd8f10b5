// The command line's outputs and messages (docs/RELIABILITY.md): a reused --out holds only the new
// run's files, a failed write names its file, trajectory.tum has one state per time, a bad
// output directory or value is bad input (exit 2), and messages name the real problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "../../apps/mavtrack/progress.hpp"
#include "../cli_run.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

using cli_run::Result;
using cli_run::run;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

constexpr const char* kScenario = R"(seed: 9
duration: 1.5
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 0.8}
)";

class Outputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("mavtrack_outputs_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "flight.yaml") << kScenario;
    const Result sim = run("simulate " + (root_ / "flight.yaml").string() + " --out " + (root_ / "sim").string());
    ASSERT_EQ(sim.code, 0) << sim.output;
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
  static inline fs::path root_;
  fs::path dir_;
};

}  // namespace

TEST_F(Outputs, AReusedOutputDirectoryHoldsOnlyTheNewRunsFiles) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run(track(recording(), out)).code, 0);
  ASSERT_TRUE(fs::exists(out / "trajectory_smoothed.tum"));
  std::ofstream(out / "notes.txt") << "mine\n";
  const Result r = run(track(recording(), out, "--no-smooth"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "trajectory_smoothed.tum"));  // the previous run's
  EXPECT_TRUE(fs::exists(out / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));  // not an output: left alone
  // eval --out likewise.
  const fs::path eval_out = dir_ / "eval";
  fs::create_directories(eval_out);
  std::ofstream(eval_out / "summary.json") << "{}";
  std::ofstream(eval_out / "trajectory_smoothed.tum") << "stale\n";
  const Result e = run("eval " + (root_ / "flight.yaml").string() + " --json " + (dir_ / "m.json").string() +
                       " --out " + eval_out.string());
  ASSERT_EQ(e.code, 0) << e.output;
  EXPECT_THAT(slurp(eval_out / "trajectory_smoothed.tum"), Not(HasSubstr("stale")));
}

TEST_F(Outputs, AFailedWriteNamesItsFileAndStopsTheRun) {
  // Files may grow to 4 KiB (RLIMIT_FSIZE, with SIGXFSZ ignored writes fail with EFBIG): a full
  // disk as the writers see it. estimates.csv reaches the limit first.
  const fs::path out = dir_ / "out";
  const std::string cmd = std::string("bash -c \"trap '' XFSZ; ulimit -f 4; exec ") + MAVTRACK_CLI + " " +
                          track(recording(), out) + "\" 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string output;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) output += buf;
  const int status = p ? pclose(p) : -1;
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;
  EXPECT_THAT(output, HasSubstr((out / "estimates.csv").string() + ": write failed"));
  EXPECT_THAT(output, Not(HasSubstr("summary.json")));
  EXPECT_LE(fs::file_size(out / "estimates.csv"), 4096u);
  // Every line written before the failure is complete.
  const std::vector<std::string> ls = lines(out / "estimates.csv");
  ASSERT_GT(ls.size(), 2u);
  const std::string text = slurp(out / "estimates.csv");
  EXPECT_EQ(text.back(), '\n');
}

TEST_F(Outputs, TrajectoryTumHasOneStatePerTime) {
  // (tests/io/tum_test.cpp writes repeated times on purpose; here the tracker's own.)
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run(track(recording(), out)).code, 0);
  for (const char* name : {"trajectory.tum", "trajectory_smoothed.tum"}) {
    double last = -1;
    std::size_t n = 0;
    for (const std::string& l : lines(out / name)) {
      if (l.starts_with('#')) continue;
      const double t = std::stod(l);
      EXPECT_GT(t, last) << name << ": " << l;
      last = t;
      ++n;
    }
    EXPECT_GT(n, 20u) << name;
  }
  // estimates.csv keeps every estimate: HF and MF frames that end at the same time both.
  std::set<std::string> times;
  std::size_t rows = 0, not_lost = 0;
  for (const std::string& l : lines(out / "estimates.csv")) {
    if (l.starts_with("t,")) continue;
    ++rows;
    if (l.find(",lost,") == std::string::npos) {
      ++not_lost;
      times.insert(l.substr(0, l.find(',')));
    }
  }
  EXPECT_GE(not_lost, times.size());
  std::size_t tum = 0;
  for (const std::string& l : lines(out / "trajectory.tum")) tum += !l.starts_with('#');
  EXPECT_EQ(tum, times.size());
}

TEST_F(Outputs, BadOutputDirectoriesAndSizesAreBadInput) {
  // An output directory that cannot be written (root may write anywhere but in /proc).
  fs::path blocked = dir_ / "blocked";
  fs::create_directories(blocked);
  fs::permissions(blocked, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() == 0) blocked = "/proc/self";
  const Result r = run("simulate " + (root_ / "flight.yaml").string() + " --out " + blocked.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(blocked.string()));
  EXPECT_THAT(r.output, Not(HasSubstr("internal error")));
  fs::permissions(dir_ / "blocked", fs::perms::owner_all);
  // A scenario lasting 1e12 s is refused like a trajectory of more than an hour.
  std::string text = kScenario;
  text.replace(text.find("duration: 1.5"), 13, "duration: 1e12");
  std::ofstream(dir_ / "long.yaml") << text;
  const Result l = run("simulate " + (dir_ / "long.yaml").string() + " --out " + (dir_ / "long").string());
  EXPECT_EQ(l.code, 2) << l.output;
  EXPECT_THAT(l.output, HasSubstr("long.yaml:2: duration: longer than one hour"));
  // An hour fits the schema, but not in a small file system: refused before simulating.
  const fs::space_info shm = fs::space("/dev/shm");
  if (fs::is_directory("/dev/shm") && shm.available < 20'000'000'000u) {
    text.replace(text.find("duration: 1e12"), 14, "duration: 3600");
    std::ofstream(dir_ / "hour.yaml") << text;
    const fs::path target = fs::path("/dev/shm") / ("mavtrack_hour_" + std::to_string(::getpid()));
    const Result h = run("simulate " + (dir_ / "hour.yaml").string() + " --out " + target.string());
    fs::remove_all(target);
    EXPECT_EQ(h.code, 2) << h.output;
    EXPECT_THAT(h.output, HasSubstr("the recording needs about 22.46 GB"));
  }
}

TEST_F(Outputs, MessagesNameTheRealProblem) {
  // A directory as the input.
  const Result d = run(track(dir_, dir_ / "o1"));
  EXPECT_EQ(d.code, 2);
  EXPECT_THAT(d.output, HasSubstr(dir_.string() + ": is a directory"));
  // An empty .bag.
  std::ofstream(dir_ / "empty.bag");
  const Result b = run(track(dir_ / "empty.bag", dir_ / "o2"));
  EXPECT_EQ(b.code, 2);
  EXPECT_THAT(b.output, HasSubstr("empty.bag: not a ROS bag 2.0 (the file is empty)"));
  // An unknown format lists the bags among the supported ones.
  std::ofstream(dir_ / "notes.txt") << "hello\n";
  const Result u = run(track(dir_ / "notes.txt", dir_ / "o3"));
  EXPECT_EQ(u.code, 2);
  EXPECT_THAT(u.output, HasSubstr("ROS 1 bags (.bag"));
  // A PCD of garbage: the message shows no raw bytes.
  std::string garbage = "# .PCD v0.7\n";
  for (int i = 0; i < 64; ++i) garbage += static_cast<char>(i % 3 == 0 ? 0x1b : 0x80 + i);
  garbage += "\n";
  std::ofstream(dir_ / "garbage.pcd", std::ios::binary) << garbage;
  const Result g = run(track(dir_ / "garbage.pcd", dir_ / "o4"));
  EXPECT_EQ(g.code, 2);
  EXPECT_THAT(g.output, HasSubstr("garbage.pcd: header line 2: unknown keyword '\\x1b"));
  for (char c : g.output) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7f)) << static_cast<int>(c);
}

TEST_F(Outputs, OptionValuesAndExitCodes) {
  // Syntax (CLI11): exit 1. Values the program checks: exit 2 (bad input).
  EXPECT_EQ(run("track").code, 1);
  EXPECT_EQ(run("track " + recording().string() + " --no-such-option --out x --init 1,2,3").code, 1);
  const std::string eval = "eval " + (root_ / "flight.yaml").string() + " --json " + (dir_ / "m.json").string();
  const Result seed = run(eval + " --seed -1");
  EXPECT_EQ(seed.code, 2) << seed.output;
  EXPECT_THAT(seed.output, HasSubstr("--seed -1"));
  const Result jobs = run("experiment density --quick --out " + (dir_ / "x").string() + " --jobs -3");
  EXPECT_EQ(jobs.code, 2) << jobs.output;
  EXPECT_THAT(jobs.output, HasSubstr("--jobs -3"));
  EXPECT_EQ(run(track(recording(), dir_ / "m", "--mode fixed:-3")).code, 2);
  // "X, Y, Z" with spaces is the same start as "X,Y,Z".
  const Result spaced = run("track " + recording().string() + " --init \"3, 0, 1\" --out " + (dir_ / "s").string());
  EXPECT_EQ(spaced.code, 0) << spaced.output;
  ASSERT_EQ(run(track(recording(), dir_ / "c")).code, 0);
  EXPECT_EQ(slurp(dir_ / "s" / "estimates.csv"), slurp(dir_ / "c" / "estimates.csv"));
  const Result bad = run("track " + recording().string() + " --init \"3, zero, 1\" --out " + (dir_ / "b").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--init"));
}

TEST(Progress, ShowsTheTotalOrTheRate) {
  // Not a terminal (a pipe under ctest): one line per second of wall time.
  testing::internal::CaptureStdout();
  {
    mavtrack::cli::Progress known("track", 2.5);
    std::this_thread::sleep_for(std::chrono::milliseconds(1050));
    known.update(1.0);
    mavtrack::cli::Progress unknown("track", 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1050));
    unknown.update(3.0);
  }
  const std::string out = testing::internal::GetCapturedStdout();
  if (isatty(STDOUT_FILENO)) GTEST_SKIP() << "stdout is a terminal";
  EXPECT_THAT(out, HasSubstr("track: 1.0 / 2.5 s\n"));
  EXPECT_THAT(out, ::testing::ContainsRegex("track: 3.0 s \\([0-9.]+ s/s\\)\n"));
}

TEST_F(Outputs, TrackKnowsTheLengthOfAPlyRecording) {
  // The progress total: a PLY recording's length from its first and last stored times.
  const Result r = run(track(recording(), dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_NEAR(s["recording_duration_s"].get<double>(), 1.5, 0.001);
}
