// The fault-class table of docs/RELIABILITY.md for point-time faults in a recording: one point or
// a few ahead of or behind the stream, non-finite coordinates, disorder, clock resets, repeated
// data. Each case runs `mavtrack track` on a faulted copy of a clean PLY recording and is sorted
// by tests/support/fault_cases.hpp; the table is printed (build/tests/cli_test
// --gtest_filter='FaultClasses.*'), and no case may end in a silent wrong result or a crash.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "mavtrack/io/ply_recording.hpp"
#include "support/fault_cases.hpp"

namespace fs = std::filesystem;
using mavtrack::Point;
using mavtrack::TimeNs;
using mavtrack::test::fault;
using mavtrack::test::FaultCase;

namespace {

constexpr const char* kScenario = R"(seed: 9
duration: 2.5
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 0.8}
)";

constexpr TimeNs kSecond = 1'000'000'000;

void shuffle_within(std::vector<Point>& pts, TimeNs bin, unsigned seed) {
  std::mt19937 rng(seed);
  for (std::size_t b = 0, i = 1; i <= pts.size(); ++i)
    if (i == pts.size() || pts[i].t / bin != pts[b].t / bin) {
      std::shuffle(pts.begin() + static_cast<std::ptrdiff_t>(b), pts.begin() + static_cast<std::ptrdiff_t>(i), rng);
      b = i;
    }
}

}  // namespace

TEST(FaultClasses, PointTimesInARecording) {
  const fs::path root = fs::temp_directory_path() / ("mavtrack_fault_classes_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  std::ofstream(root / "flight.yaml") << kScenario;
  ASSERT_EQ(cli_run::run("simulate " + (root / "flight.yaml").string() + " --out " + (root / "sim").string()).code, 0);
  const fs::path recording = root / "sim" / "recording.ply";
  const std::string track = " --init 3,0,1 --out ";
  ASSERT_EQ(cli_run::run("track " + recording.string() + track + (root / "clean").string()).code, 0);
  mavtrack::PlyRecordingReader reader(recording);
  std::vector<Point> clean;
  for (mavtrack::PointChunk c; reader.next(c);) clean.insert(clean.end(), c.points.begin(), c.points.end());
  const std::size_t n = clean.size();
  const double end = mavtrack::ns_to_s(clean.back().t) - 0.1;

  mavtrack::test::FaultTable table;
  int k = 0;
  // Writes the edited points, tracks them and sorts the outcome.
  auto run_case = [&](FaultCase c, const std::function<void(std::vector<Point>&)>& edit) {
    std::vector<Point> pts = clean;
    edit(pts);
    c.input = root / fmt::format("case{}.ply", k);
    const fs::path out = root / fmt::format("out{}", k++);
    mavtrack::PlyRecordingWriter writer(c.input, reader.info());
    writer.write(std::span<const Point>(pts));
    writer.close();
    if (c.end_t == 0) c.end_t = end;
    const cli_run::Result r = cli_run::run("track " + c.input.string() + track + out.string());
    table.add(c, mavtrack::test::classify(c, r, out, root / "clean"));
    fs::remove(c.input);
  };

  const std::vector<std::size_t> at = {0, n / 10, n / 2, n - 1};
  for (std::size_t i : at)
    for (double d : {0.05, 1.0, 100.0, 1e5})
      run_case(fault("one point ahead of the stream", fmt::format("+{} s at point {}", d, i)),
               [&](std::vector<Point>& p) { p[i].t += static_cast<TimeNs>(d * kSecond); });
  for (std::size_t i : at)
    for (double d : {0.05, 1.0, 100.0})
      run_case(fault("one point behind the stream", fmt::format("-{} s at point {}", d, i)),
               [&](std::vector<Point>& p) { p[i].t -= static_cast<TimeNs>(d * kSecond); });
  for (std::size_t m : {2, 10, 63})
    run_case(fault("a few points ahead (a spike)", fmt::format("{} points +1 s", m)), [&](std::vector<Point>& p) {
      for (std::size_t j = 0; j < m; ++j) p[n / 2 + j].t += kSecond;
    });
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  run_case(fault("non-finite coordinates", "one NaN"), [&](std::vector<Point>& p) { p[n / 3].xyz.x() = nan; });
  run_case(fault("non-finite coordinates", "one Inf"), [&](std::vector<Point>& p) { p[n / 3].xyz.z() = inf; });
  run_case(fault("non-finite coordinates", "NaN and a time 100 s ahead"), [&](std::vector<Point>& p) {
    p[n / 3].xyz.y() = nan;
    p[n / 3].t += 100 * kSecond;
  });
  run_case(fault("non-finite coordinates", "0.05 % NaN"), [&](std::vector<Point>& p) {
    for (std::size_t j = 0; j < n; j += 2000) p[j].xyz.x() = nan;
  });
  run_case(fault("non-finite coordinates", "1 % NaN"), [&](std::vector<Point>& p) {
    for (std::size_t j = 0; j < n; j += 100) p[j].xyz.x() = nan;
  });
  for (double ms : {1.0, 4.0, 5.0, 9.0, 30.0})
    run_case(fault("times out of order", fmt::format("shuffled within {} ms", ms)),
             [&](std::vector<Point>& p) { shuffle_within(p, static_cast<TimeNs>(ms * 1e6), 3); });
  run_case(fault("times out of order", "one block of 1000 points twice"), [&](std::vector<Point>& p) {
    p.insert(p.begin() + static_cast<std::ptrdiff_t>(n / 2 + 1000), p.begin() + static_cast<std::ptrdiff_t>(n / 2),
             p.begin() + static_cast<std::ptrdiff_t>(n / 2 + 1000));
  });
  // Clock resets: the first half is stamped D later, so that the rest keeps the clean times.
  const double t_half = mavtrack::ns_to_s(clean[n / 2].t);
  for (double d : {0.5, 10.0, 3600.0}) {
    run_case(fault("clock reset", fmt::format("back by {} s", d), 0, t_half - 0.3, d, true),
             [&](std::vector<Point>& p) {
               for (std::size_t j = 0; j < n / 2; ++j) p[j].t += static_cast<TimeNs>(d * kSecond);
             });
  }
  run_case(fault("clock reset", "the recording twice", 0, end - 0.3, 0, true),
           [&](std::vector<Point>& p) { p.insert(p.end(), clean.begin(), clean.end()); });
  table.print();
  fs::remove_all(root);
}
