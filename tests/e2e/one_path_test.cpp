// `eval` measures what a user runs: its estimates are those of `mavtrack simulate` then
// `mavtrack track` on the recording, and the tracker's output depends on the points alone, not on
// how they are cut into chunks or messages. Every shipped scenario (the real-flight replays in
// their three draws where the reference data is present), over its first kSeconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "mavtrack/eval/run.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"
#include "support/output_digest.hpp"

namespace mavtrack {
namespace {

namespace fs = std::filesystem;

// Long enough for the ground survey, several validations and, on several scenarios, losses and
// restarts of the track. The chunking test runs longer: before the prefilter's slices lay on a
// fixed grid, the earliest divergence between chunkings came 5.4 s into a flight
// (mid360_HolybroStdn01); over whole flights (MAVTRACK_E2E_SECONDS=100) 10 of the 87 runs
// differed.
constexpr double kSeconds = 4.0, kChunkingSeconds = 6.0;

struct Case {
  fs::path file;
  std::uint64_t seed;
};

std::vector<Case> shipped_cases() {
  const fs::path root = fs::path(MAVTRACK_SOURCE_DIR) / "config/scenarios";
  std::vector<Case> cases;
  for (const fs::path& dir : {root, root / "adversity", root / "real"}) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      if (dir == root / "real") {
        // The replays read their flights from the reference data.
        if (!fs::is_directory(fs::path(MAVTRACK_SHARED_DIR) / "data/trajectories")) continue;
        for (std::uint64_t seed : {1, 2, 3}) cases.push_back({f, seed});
      } else {
        cases.push_back({f, 0});
      }
    }
  }
  return cases;
}

// The first `seconds` of the case's scenario (MAVTRACK_E2E_SECONDS overrides).
Scenario load_case(const Case& c, double seconds) {
  Scenario sc = load_scenario(c.file);
  if (c.seed) sc.seed = c.seed;
  if (const char* env = std::getenv("MAVTRACK_E2E_SECONDS")) seconds = std::atof(env);
  sc.duration = std::min(sc.duration, seconds);
  return sc;
}

std::string label(const Case& c) { return c.file.stem().string() + (c.seed ? " seed " + std::to_string(c.seed) : ""); }

/// The points of `chunks` again, cut into chunks of the sizes `next_size` draws.
class Rechunked : public PointSource {
 public:
  Rechunked(std::span<const Point> points, std::function<std::size_t()> next_size)
      : points_(points), next_size_(std::move(next_size)) {}
  bool next(PointChunk& chunk) override {
    if (at_ >= points_.size()) return false;
    const std::size_t n = std::min(std::max<std::size_t>(next_size_(), 1), points_.size() - at_);
    chunk.points.assign(points_.begin() + static_cast<std::ptrdiff_t>(at_),
                        points_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
    at_ += n;
    return true;
  }

 private:
  std::span<const Point> points_;
  std::function<std::size_t()> next_size_;
  std::size_t at_ = 0;
};

std::vector<Estimate> track(PointSource& source, const TrackerConfig& config, const TrackStart& start) {
  Tracker tracker(config);
  std::vector<Estimate> out;
  TrackSink sink;
  sink.estimate = [&](const Estimate& e) { out.push_back(e); };
  run_tracker(source, tracker, sink, start);
  return out;
}

// Identical to the bit: time, state, covariance, status and provenance of every estimate.
::testing::AssertionResult same(const std::vector<Estimate>& a, const std::vector<Estimate>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const Estimate &x = a[i], &y = b[i];
    if (x.t != y.t || x.p != y.p || x.v != y.v || x.cov_p != y.cov_p || x.status != y.status || x.stream != y.stream ||
        x.points != y.points || x.integration_s != y.integration_s || x.confidence != y.confidence ||
        x.failed_validations != y.failed_validations)
      return ::testing::AssertionFailure() << "estimate " << i << " at " << ns_to_s(x.t) << " s differs: ("
                                           << x.p.transpose() << ") vs (" << y.p.transpose() << ")";
  }
  if (a.size() != b.size()) return ::testing::AssertionFailure() << a.size() << " vs " << b.size() << " estimates";
  return ::testing::AssertionSuccess();
}

TEST(OnePath, EvalGivesWhatSimulateThenTrackGive) {
  const test::TempDir tmp;
  const fs::path& dir = tmp.path();
  const std::vector<Case> cases = shipped_cases();
  ASSERT_GE(cases.size(), 15u);
  for (const Case& c : cases) {
    const Scenario sc = load_case(c, kSeconds);
    const EvalResult ref = test::recorded(evaluate(sc, TrackerConfig{}));
    // `mavtrack simulate SCENARIO --out DIR`, then `mavtrack track DIR/recording.ply` with a
    // configuration that gives the MAV's size and the true start position as --init.
    {
      Simulator sim(sc);
      PlyRecordingWriter writer(dir / "recording.ply", PlyRecordingInfo{0, sc.sensor.model, sc.sensor.pose});
      PointChunk chunk;
      while (sim.next(chunk)) writer.write(chunk);
      writer.close();
    }
    Recording rec = open_recording(dir / "recording.ply");
    TrackerConfig user;
    user.target.size = sc.target.shape.extents();
    const TrackerConfig cfg = config_for_recording(user, rec.info.sensor, rec.info.sensor_pose);
    const std::vector<Estimate> tracked = track(*rec.source, cfg, start_for_scenario(sc, false));
    ASSERT_GT(ref.estimates.size(), 20u) << label(c);
    EXPECT_TRUE(same(tracked, ref.estimates)) << label(c);
  }
}

TEST(OnePath, ChunkingChangesNothing) {
  for (const Case& c : shipped_cases()) {
    const Scenario sc = load_case(c, kChunkingSeconds);
    std::vector<Point> points;
    std::vector<std::size_t> messages;  // the simulator's own packets
    {
      Simulator sim(sc);
      PointChunk chunk;
      while (sim.next(chunk)) {
        points.insert(points.end(), chunk.points.begin(), chunk.points.end());
        messages.push_back(chunk.points.size());
      }
    }
    const TrackerConfig cfg = config_for_scenario(sc, TrackerConfig{});
    const TrackStart start = start_for_scenario(sc, false);
    std::size_t m = 0;
    Rechunked per_message(points, [&] { return messages[m++]; });
    const std::vector<Estimate> ref = track(per_message, cfg, start);
    ASSERT_GT(ref.size(), 20u) << label(c);

    Rechunked one(points, [] { return 1; });
    EXPECT_TRUE(same(track(one, cfg, start), ref)) << label(c) << ", 1-point chunks";
    Rechunked hundred(points, [] { return 100; });
    EXPECT_TRUE(same(track(hundred, cfg, start), ref)) << label(c) << ", 100-point chunks";
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::size_t> size(1, 5000);
    Rechunked random(points, [&] { return size(rng); });
    EXPECT_TRUE(same(track(random, cfg, start), ref)) << label(c) << ", random chunks";
  }
}

// Real tracks are not demoted: every Horizon replay, whole, in its three draws (closed loop, as
// the replays' robots turn to keep the MAV in view).
TEST(OnePath, RealTracksAreNotDemoted) {
  const fs::path dir = fs::path(MAVTRACK_SOURCE_DIR) / "config/scenarios/real";
  if (!fs::is_directory(fs::path(MAVTRACK_SHARED_DIR) / "data/trajectories"))
    GTEST_SKIP() << "reference flights not found at " << MAVTRACK_SHARED_DIR;
  EvalOptions closed_loop;
  closed_loop.keep_in_fov = true;
  int runs = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("horizon_", 0) != 0) continue;
    for (const std::uint64_t seed : {1, 2, 3}) {
      Scenario sc = load_scenario(e.path());
      sc.seed = seed;
      const EvalResult r = test::recorded(evaluate(sc, TrackerConfig{}, closed_loop));
      EXPECT_TRUE(r.demotions.empty()) << e.path().stem() << " seed " << seed << ": demoted at "
                                       << ns_to_s(r.demotions.front().t) << " s";
      ++runs;
    }
  }
  EXPECT_EQ(runs, 24);
}

}  // namespace
}  // namespace mavtrack
