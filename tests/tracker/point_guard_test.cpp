// The input checks in front of the tracker (tracker/point_guard.hpp): which points pass, in what
// order, which are rejected and why, and where the clock resets, for the stream faults of
// docs/RELIABILITY.md ("Point times").
#include "mavtrack/tracker/point_guard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace mavtrack {
namespace {

constexpr TimeNs kStep = 4167;  // a Horizon's point interval (ns)

// n points from t0, kStep apart, each with a distinct x so that the order can be checked.
std::vector<Point> stream(std::size_t n, TimeNs t0 = 0) {
  std::vector<Point> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].t = t0 + static_cast<TimeNs>(i) * kStep;
    out[i].xyz = {5.f + 1e-6f * static_cast<float>(i), 0.f, 0.f};
  }
  return out;
}

struct Result {
  std::vector<Point> passed;
  std::vector<std::size_t> reset_at;  // index into `passed` of each reset's first point
  std::vector<ClockReset> resets;
  InputCounts counts;
};

// The points pushed in chunks of `chunk` points (no messages), then finish().
Result run(const std::vector<Point>& points, std::size_t chunk = 1000, InputConfig cfg = {}) {
  Result r;
  PointGuard guard(cfg, {[&](std::span<const Point> p) { r.passed.insert(r.passed.end(), p.begin(), p.end()); },
                         [&](const ClockReset& c) {
                           r.reset_at.push_back(r.passed.size());
                           r.resets.push_back(c);
                         }});
  for (std::size_t i = 0; i < points.size(); i += chunk) {
    PointChunk c;
    c.points.assign(points.begin() + static_cast<std::ptrdiff_t>(i),
                    points.begin() + static_cast<std::ptrdiff_t>(std::min(points.size(), i + chunk)));
    guard.push(c);
  }
  guard.finish();
  EXPECT_EQ(guard.held(), 0);
  r.counts = guard.counts();
  return r;
}

// The points as messages of `per_message` points, each stamped with its first point's time (or
// `stamps` when given).
Result run_messages(const std::vector<std::vector<Point>>& messages, const std::vector<TimeNs>& stamps = {},
                    InputConfig cfg = {}) {
  Result r;
  PointGuard guard(cfg, {[&](std::span<const Point> p) { r.passed.insert(r.passed.end(), p.begin(), p.end()); },
                         [&](const ClockReset& c) {
                           r.reset_at.push_back(r.passed.size());
                           r.resets.push_back(c);
                         }});
  for (std::size_t k = 0; k < messages.size(); ++k) {
    PointChunk c;
    c.points = messages[k];
    c.message_start = stamps.empty() ? messages[k].front().t : stamps[k];
    guard.push(c);
  }
  guard.finish();
  EXPECT_EQ(guard.held(), 0);
  r.counts = guard.counts();
  return r;
}

std::vector<std::vector<Point>> split(const std::vector<Point>& points, std::size_t per_message) {
  std::vector<std::vector<Point>> out;
  for (std::size_t i = 0; i < points.size(); i += per_message)
    out.emplace_back(points.begin() + static_cast<std::ptrdiff_t>(i),
                     points.begin() + static_cast<std::ptrdiff_t>(std::min(points.size(), i + per_message)));
  return out;
}

bool time_ordered(const std::vector<Point>& p, std::size_t from = 0, std::size_t to = SIZE_MAX) {
  to = std::min(to, p.size());
  for (std::size_t i = from + 1; i < to; ++i)
    if (p[i].t < p[i - 1].t) return false;
  return true;
}

void expect_accounted(const InputCounts& c) { EXPECT_EQ(c.read, c.passed + c.rejected_total()); }

TEST(PointGuard, CleanStreamPassesUnchangedWhateverTheChunks) {
  const std::vector<Point> pts = stream(20000);
  for (std::size_t chunk : {1, 7, 100, 1000, 20000}) {
    const Result r = run(pts, chunk);
    EXPECT_EQ(r.passed, pts) << chunk;
    EXPECT_TRUE(r.resets.empty());
    EXPECT_EQ(r.counts.read, 20000);
    EXPECT_EQ(r.counts.passed, 20000);
    EXPECT_EQ(r.counts.reordered, 0);
    EXPECT_EQ(r.counts.rejected_total(), 0);
  }
}

TEST(PointGuard, WithoutAWindowEveryChunkPassesAtOnce) {
  // evaluate()'s setting for the simulator, whose points come in time order: the closed loop's
  // yaw command sees every point of the chunks so far.
  InputConfig cfg;
  cfg.reorder_window_s = 0;
  std::vector<Point> out;
  PointGuard guard(cfg, {[&](std::span<const Point> p) { out.insert(out.end(), p.begin(), p.end()); }, {}});
  const std::vector<Point> pts = stream(1000);
  for (std::size_t i = 0; i < pts.size(); i += 100) {
    PointChunk c;
    c.points.assign(pts.begin() + static_cast<std::ptrdiff_t>(i), pts.begin() + static_cast<std::ptrdiff_t>(i + 100));
    guard.push(c);
    EXPECT_EQ(guard.held(), 0) << i;
    EXPECT_EQ(out.size(), i + 100);
  }
}

TEST(PointGuard, NonFinitePointsAreRejectedAndNeverMoveTheClock) {
  std::vector<Point> pts = stream(10000);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  pts[3000].xyz.x() = nan;
  pts[3000].t += 100'000'000'000;  // NaN and a time 100 s ahead
  pts[5000].xyz.y() = inf;
  pts[5001].xyz.z() = -inf;
  const Result r = run(pts);
  EXPECT_EQ(r.counts.of(RejectReason::non_finite), 3);
  EXPECT_EQ(r.counts.rejected_total(), 3);
  EXPECT_EQ(r.passed.size(), 9997u);
  EXPECT_TRUE(time_ordered(r.passed));
  EXPECT_EQ(r.passed.back().t, pts.back().t);
  expect_accounted(r.counts);
}

TEST(PointGuard, ASpikeAheadIsRejectedAndTheStreamGoesOn) {
  // One point stamped 100 s into a recording of 40 ms (the PLY case of docs/RELIABILITY.md).
  std::vector<Point> pts = stream(10000);
  pts[4000].t = 100'000'000'000;
  const Result r = run(pts);
  EXPECT_EQ(r.counts.of(RejectReason::ahead), 1);
  EXPECT_EQ(r.counts.rejected_total(), 1);
  std::vector<Point> expected = pts;
  expected.erase(expected.begin() + 4000);
  EXPECT_EQ(r.passed, expected);
  EXPECT_TRUE(r.resets.empty());
  // Also as the first and as the last point of the stream.
  for (std::size_t at : {std::size_t{0}, pts.size() - 1}) {
    std::vector<Point> q = stream(10000);
    q[at].t = 100'000'000'000;
    const Result s = run(q);
    EXPECT_EQ(s.counts.of(RejectReason::ahead), 1) << at;
    EXPECT_EQ(s.passed.size(), 9999u) << at;
    EXPECT_TRUE(time_ordered(s.passed));
  }
}

TEST(PointGuard, SpikesOfFewerThanConfirmPointsAreRejected) {
  InputConfig cfg;
  std::vector<Point> pts = stream(10000);
  // 63 points 2 s ahead, consistent among themselves: one short of the confirmation.
  for (int k = 0; k < cfg.confirm_points - 1; ++k) pts[5000 + k].t += 2'000'000'000;
  const Result r = run(pts, 1000, cfg);
  EXPECT_EQ(r.counts.of(RejectReason::ahead), cfg.confirm_points - 1);
  EXPECT_TRUE(r.resets.empty());
  EXPECT_TRUE(time_ordered(r.passed));
}

TEST(PointGuard, APointFarBehindIsLate) {
  std::vector<Point> pts = stream(20000);
  pts[10000].t -= 50'000'000;  // 50 ms back, the window is 10 ms
  const Result r = run(pts);
  EXPECT_EQ(r.counts.of(RejectReason::late), 1);
  EXPECT_EQ(r.counts.rejected_total(), 1);
  EXPECT_EQ(r.passed.size(), 19999u);
  EXPECT_TRUE(time_ordered(r.passed));
  EXPECT_TRUE(r.resets.empty());
}

TEST(PointGuard, DisorderWithinTheWindowIsPutBackInOrder) {
  // Shuffled within blocks of 5 ms: every point of the clean stream passes, in time order.
  std::vector<Point> pts = stream(50000);
  std::mt19937 rng(7);
  const TimeNs block = 5'000'000;
  std::size_t b = 0;
  for (std::size_t i = 1; i <= pts.size(); ++i)
    if (i == pts.size() || pts[i].t / block != pts[b].t / block) {
      std::shuffle(pts.begin() + static_cast<std::ptrdiff_t>(b), pts.begin() + static_cast<std::ptrdiff_t>(i), rng);
      b = i;
    }
  for (std::size_t chunk : {1, 333, 1000}) {
    const Result r = run(pts, chunk);
    EXPECT_EQ(r.counts.rejected_total(), 0) << chunk;
    EXPECT_EQ(r.passed, stream(50000)) << chunk;
    EXPECT_GT(r.counts.reordered, 20000);
  }
  // Beyond the window the same shuffle loses points, counted as late.
  InputConfig narrow;
  narrow.reorder_window_s = 0.001;
  const Result n = run(pts, 1000, narrow);
  EXPECT_GT(n.counts.of(RejectReason::late), 0);
  EXPECT_TRUE(n.resets.empty());
  EXPECT_TRUE(time_ordered(n.passed));
  expect_accounted(n.counts);
}

TEST(PointGuard, EqualTimesKeepTheirArrivalOrder) {
  std::vector<Point> pts = stream(3000);
  for (std::size_t i = 1; i < pts.size(); i += 2) pts[i].t = pts[i - 1].t;  // pairs of equal times
  std::swap(pts[1000], pts[1002]);                                          // and some disorder
  const Result r = run(pts, 100);
  std::vector<Point> expected = pts;
  std::stable_sort(expected.begin(), expected.end(), [](const Point& a, const Point& b) { return a.t < b.t; });
  EXPECT_EQ(r.passed, expected);
}

TEST(PointGuard, AJumpBackIsAClockResetAndTheRestPasses) {
  // A PTP/GPS resync half-way: the clock jumps 10 s back, and the stream goes on from there.
  std::vector<Point> pts = stream(20000, 20'000'000'000);
  for (std::size_t i = 10000; i < pts.size(); ++i) pts[i].t -= 10'000'000'000;
  for (std::size_t chunk : {1, 1000}) {
    const Result r = run(pts, chunk);
    EXPECT_EQ(r.passed, pts) << chunk;
    EXPECT_EQ(r.counts.rejected_total(), 0);
    ASSERT_EQ(r.resets.size(), 1u);
    EXPECT_EQ(r.resets[0].last_t, pts[9999].t);
    EXPECT_EQ(r.resets[0].first_t, pts[10000].t);
    EXPECT_EQ(r.reset_at, std::vector<std::size_t>{10000});
  }
}

TEST(PointGuard, ALoopedRecordingIsOneResetPerLoop) {
  std::vector<Point> pts = stream(10000);
  const std::vector<Point> once = pts;
  pts.insert(pts.end(), once.begin(), once.end());
  pts.insert(pts.end(), once.begin(), once.end());
  const Result r = run(pts);
  EXPECT_EQ(r.passed, pts);
  EXPECT_EQ(r.resets.size(), 2u);
  EXPECT_EQ(r.reset_at, (std::vector<std::size_t>{10000, 20000}));
}

TEST(PointGuard, AGapForwardIsBelieved) {
  std::vector<Point> pts = stream(20000);
  for (std::size_t i = 10000; i < pts.size(); ++i) pts[i].t += 1'200'000'000;  // 1.2 s without points
  const Result r = run(pts);
  EXPECT_EQ(r.passed, pts);
  EXPECT_EQ(r.counts.rejected_total(), 0);
  EXPECT_TRUE(r.resets.empty());
}

TEST(PointGuard, MessagesInOrderPassUnchanged) {
  const std::vector<Point> pts = stream(24000);
  const Result r = run_messages(split(pts, 2400));
  EXPECT_EQ(r.passed, pts);
  EXPECT_EQ(r.counts.rejected_total(), 0);
  // Clouds without per-point times (every point at its message's stamp) too.
  std::vector<std::vector<Point>> stamped = split(pts, 2400);
  for (auto& m : stamped)
    for (Point& p : m) p.t = m.front().t;
  std::vector<Point> flat;
  for (const auto& m : stamped) flat.insert(flat.end(), m.begin(), m.end());
  const Result s = run_messages(stamped);
  EXPECT_EQ(s.passed, flat);
  EXPECT_EQ(s.counts.rejected_total(), 0);
}

TEST(PointGuard, AMessageAheadOfTheNextMessagesStartIsRejected) {
  // Message 4 of 10 stamped (with all its points) 1 s late: the next message starts before it.
  std::vector<std::vector<Point>> msgs = split(stream(24000), 2400);
  for (Point& p : msgs[4]) p.t += 1'000'000'000;
  const Result r = run_messages(msgs);
  EXPECT_EQ(r.counts.of(RejectReason::ahead), 2400);
  EXPECT_EQ(r.counts.rejected_total(), 2400);
  EXPECT_TRUE(r.resets.empty());
  EXPECT_EQ(r.passed.size(), 21600u);
  EXPECT_TRUE(time_ordered(r.passed));
  // A point far beyond its message (a corrupt offset): ahead of the next message too.
  std::vector<std::vector<Point>> one = split(stream(24000), 2400);
  one[3][100].t += 4'294'967'295;  // offset_time 0xFFFFFFFF
  const Result s = run_messages(one);
  EXPECT_EQ(s.counts.of(RejectReason::ahead), 1);
  EXPECT_EQ(s.passed.size(), 23999u);
}

TEST(PointGuard, MessagesOutOfOrderAreRejectedAndAResetAtAMessageIsAReset) {
  // Messages of 100 ms (24 000 points). Message 6 arrives before message 5: when 5 arrives, 6 lies
  // ahead of the next message's start.
  std::vector<std::vector<Point>> swapped = split(stream(240000), 24000);
  std::swap(swapped[5], swapped[6]);
  const Result a = run_messages(swapped);
  EXPECT_EQ(a.counts.of(RejectReason::ahead), 24000);
  EXPECT_EQ(a.counts.rejected_total(), 24000);
  EXPECT_TRUE(a.resets.empty());
  EXPECT_TRUE(time_ordered(a.passed));
  // Message 5 arrives after message 7: the stream had gone on, 5 is late.
  std::vector<std::vector<Point>> msgs = split(stream(240000), 24000);
  std::rotate(msgs.begin() + 5, msgs.begin() + 6, msgs.begin() + 8);  // 4, 6, 7, 5, 8
  const Result r = run_messages(msgs);
  EXPECT_EQ(r.counts.of(RejectReason::late), 24000);
  EXPECT_EQ(r.counts.rejected_total(), 24000);
  EXPECT_TRUE(r.resets.empty());
  EXPECT_TRUE(time_ordered(r.passed));
  // From message 5 on the clock runs 60 s earlier.
  std::vector<std::vector<Point>> reset = split(stream(240000, 100'000'000'000), 24000);
  for (std::size_t k = 5; k < reset.size(); ++k)
    for (Point& p : reset[k]) p.t -= 60'000'000'000;
  const Result s = run_messages(reset);
  EXPECT_EQ(s.counts.rejected_total(), 0);
  ASSERT_EQ(s.resets.size(), 1u);
  EXPECT_EQ(s.reset_at, std::vector<std::size_t>{120000});
  EXPECT_EQ(s.resets[0].first_t, reset[5].front().t);
  EXPECT_EQ(s.resets[0].last_t, reset[4].back().t);
}

TEST(PointGuard, CorruptTimesAllAddUp) {
  // Random garbage times in a tenth of the points: every point is either passed in time order or
  // rejected, whatever the chunks.
  std::vector<Point> pts = stream(30000);
  std::mt19937_64 rng(3);
  for (std::size_t i = 0; i < pts.size(); i += 10) pts[i].t = static_cast<TimeNs>(rng());
  for (std::size_t chunk : {1, 17, 1000}) {
    const Result r = run(pts, chunk);
    expect_accounted(r.counts);
    EXPECT_EQ(r.counts.rejected_total(), 3000) << chunk;
    EXPECT_TRUE(time_ordered(r.passed));
    EXPECT_TRUE(r.resets.empty());
  }
}

TEST(PointGuard, AStreamWhoseTimeStandsStillIsNotHeldWhole) {
  // Two million points of one time: the window would hold them all; at most 2^20 are held.
  std::int64_t passed = 0, most = 0;
  PointGuard guard(InputConfig{},
                   {[&](std::span<const Point> p) { passed += static_cast<std::int64_t>(p.size()); }, {}});
  PointChunk c;
  c.points.assign(10000, Point{{5.f, 0.f, 0.f}, 1'000'000});
  for (int k = 0; k < 200; ++k) {
    guard.push(c);
    most = std::max(most, guard.held());
  }
  guard.finish();
  EXPECT_LE(most, std::int64_t{1} << 20);
  EXPECT_EQ(passed, 2'000'000);
  EXPECT_EQ(guard.counts().rejected_total(), 0);
}

TEST(PointGuard, TimesAtTheEndsOfTheRangeAddUp) {
  constexpr TimeNs lo = std::numeric_limits<TimeNs>::min(), hi = std::numeric_limits<TimeNs>::max();
  std::vector<Point> pts = stream(3000, lo);
  for (std::size_t i = 0; i < pts.size(); i += 7) pts[i].t = i % 2 ? hi - static_cast<TimeNs>(i) : lo;
  const Result r = run(pts, 100);
  expect_accounted(r.counts);
  EXPECT_TRUE(time_ordered(r.passed));
  const Result s = run(stream(3000, hi - 3000 * kStep), 100);
  EXPECT_EQ(s.counts.passed, 3000);
}

}  // namespace
}  // namespace mavtrack
