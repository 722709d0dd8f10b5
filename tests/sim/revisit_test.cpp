#include "mavtrack/sim/revisit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {

Eigen::Vector3d dir(double az_deg, double el_deg) {
  const double a = deg_to_rad(az_deg), e = deg_to_rad(el_deg);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

TEST(Revisit, HitTimingOfKnownHits) {
  // Two passes in a 1 s window: three hits around 10 ms, two around 300 ms.
  const HitTiming h = hit_timing({0.010, 0.011, 0.0115, 0.300, 0.301}, 1.0, 0.002, 0.1);
  EXPECT_EQ(h.hits, 5);
  EXPECT_EQ(h.passes, 2);
  ASSERT_EQ(h.intervals.size(), 5u);
  EXPECT_NEAR(h.intervals[2], 0.2885, 1e-12);
  EXPECT_NEAR(h.intervals[4], 1.0 - 0.301 + 0.010, 1e-12);  // wraps around the window
  EXPECT_NEAR(h.worst_gap_s, 0.709, 1e-12);
  EXPECT_EQ(h.frames, 10);
  EXPECT_EQ(h.empty_frames, 8);
  // Length-weighted: a random moment falls into the 0.709 s interval with probability 0.709.
  EXPECT_NEAR(time_weighted_quantile(h.intervals, 0.5), 0.709, 1e-12);
  EXPECT_NEAR(time_weighted_quantile(h.intervals, 0.25), 0.2885, 1e-12);

  const HitTiming none = hit_timing({}, 2.0);
  EXPECT_EQ(none.passes, 0);
  EXPECT_EQ(none.worst_gap_s, 2.0);
  EXPECT_EQ(none.empty_frames, 20);
  // One pass that wraps around the window's end counts once.
  EXPECT_EQ(hit_timing({0.0, 0.001, 0.999}, 1.0).passes, 1);
}

TEST(Revisit, StatisticsOfAKnownTablePattern) {
  // A Mid-40 (100 000 points/s) driven by a 1000-shot table (10 ms, wrapping): shots 0..9 at A,
  // the rest at B. A target at A sees a pass of 10 hits 10 us apart every 10 ms.
  auto table = std::make_shared<ScanPattern::Table>(1000, dir(5, 0));
  for (int i = 0; i < 10; ++i) (*table)[static_cast<std::size_t>(i)] = dir(0, 0);
  const ScanPattern p(SensorModel::mid40, table);
  RevisitOptions opt;
  opt.duration_s = 1.0;
  opt.target_deg = {0.5};
  const std::vector<TargetRevisit> r = revisit_statistics(p, opt, {dir(0.1, 0.0)});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].hits_per_s, 1000, 1e-9);
  EXPECT_NEAR(r[0].passes_per_s, 100, 1e-9);
  EXPECT_NEAR(r[0].gap_median_s, 0.01 - 9e-5, 1e-9);
  EXPECT_NEAR(r[0].gap_p95_s, 0.01 - 9e-5, 1e-9);
  EXPECT_NEAR(r[0].worst_gap_median_s, 0.01 - 9e-5, 1e-9);
  EXPECT_EQ(r[0].empty_frame_fraction, 0.0);

  // With a second target at A and a third that is never hit (0.3 deg from A: outside the 0.25 deg
  // radius), the means drop by a third and the worst gap's 95th percentile is the whole window.
  const std::vector<TargetRevisit> r3 = revisit_statistics(p, opt, {dir(0.0, 0.0), dir(0.1, 0.0), dir(0.0, 0.3)});
  EXPECT_NEAR(r3[0].hits_per_s, 2000.0 / 3, 1e-9);
  EXPECT_NEAR(r3[0].passes_per_s, 200.0 / 3, 1e-9);
  EXPECT_NEAR(r3[0].worst_gap_median_s, 0.01 - 9e-5, 1e-9);
  EXPECT_NEAR(r3[0].worst_gap_p95_s, 1.0, 1e-9);
  EXPECT_NEAR(r3[0].empty_frame_fraction, 1.0 / 3, 1e-12);
  // Time-weighted: a third of all time is the unhit target's 1 s interval, the rest the 9.91 ms
  // gaps (and 10 us steps within the passes).
  EXPECT_NEAR(r3[0].gap_median_s, 0.01 - 9e-5, 1e-9);
  EXPECT_NEAR(r3[0].gap_p95_s, 1.0, 1e-9);
}

TEST(Revisit, RandomDirectionsFillTheFovUniformly) {
  for (SensorModel m : {SensorModel::mid360, SensorModel::tele15, SensorModel::avia}) {
    const SensorSpec& s = sensor_spec(m);
    const std::vector<Eigen::Vector3d> d = random_fov_directions(s, 4000, 3);
    ASSERT_EQ(d.size(), 4000u);
    int upper = 0;
    for (const Eigen::Vector3d& v : d) {
      EXPECT_TRUE(s.in_fov(v));
      upper += v.z() > std::sin(deg_to_rad(s.fov_v_min_deg + 0.5 * s.fov_v_deg)) ? 1 : 0;
    }
    // Equal solid angle: the upper half of the Mid-360's band holds less area (cos el), the
    // symmetric FoVs split evenly.
    const double expect = s.spinning ? (std::sin(deg_to_rad(52.0)) - std::sin(deg_to_rad(22.5))) /
                                           (std::sin(deg_to_rad(52.0)) - std::sin(deg_to_rad(-7.0)))
                                     : 0.5;
    EXPECT_NEAR(upper / 4000.0, expect, 0.03) << to_string(m);
  }
}

}  // namespace
}  // namespace mavtrack
