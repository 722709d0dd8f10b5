#include "mavtrack/tracker/extraction.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mavtrack/tracker/density_model.hpp"

namespace mavtrack {
namespace {

// Points on the near (sensor-facing, -x) faces of a Tello-sized box at `c`, over [t0, t1).
void add_mav(std::vector<WorldPoint>& out, const Eigen::Vector3d& c, int n, TimeNs t0, TimeNs t1,
             const Eigen::Vector3d& v = Eigen::Vector3d::Zero(), std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int k = 0; k < n; ++k) {
    const TimeNs t = t0 + (t1 - t0) * k / n;
    const Eigen::Vector3d face(-0.049, 0.0925 * u(rng), 0.041 * u(rng));
    out.push_back({(c + face + v * ns_to_s(t - t0)).cast<float>(), t});
  }
}

TEST(Extraction, GateRejectsClutterOutsideAndPicksTheClusterNearestThePrediction) {
  TrackerConfig cfg;
  cfg.extraction.surface_bias_correction = false;
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  std::vector<WorldPoint> pts;
  const Eigen::Vector3d mav(5, 0, 1);
  add_mav(pts, mav, 12, 0, 50'000'000);
  add_mav(pts, mav + Eigen::Vector3d(0, 0.4, 0), 30, 0, 50'000'000, Eigen::Vector3d::Zero(), 2);   // inside gate
  add_mav(pts, mav + Eigen::Vector3d(0, 0, 0.8), 100, 0, 50'000'000, Eigen::Vector3d::Zero(), 3);  // outside
  std::sort(pts.begin(), pts.end(), [](const WorldPoint& a, const WorldPoint& b) { return a.t < b.t; });
  ExtractionInput in;
  in.p_pred = mav + Eigen::Vector3d(0.0, -0.03, 0.0);
  in.t_ref = 25'000'000;
  in.gate_radius = 0.5;
  in.point_sigma = 0.01;
  const Extraction& r = ex.extract(pts, in);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.gated, 42);   // the 100 points 0.8 m above are outside the gate
  EXPECT_EQ(r.points, 12);  // the bigger cluster 40 cm away is not the MAV nearest the prediction
  EXPECT_NEAR((r.centroid - (mav + Eigen::Vector3d(-0.049, 0, 0))).norm(), 0.0, 0.02);
  // A gate too small to hold anything finds nothing.
  in.p_pred = mav + Eigen::Vector3d(0, 0, -0.5);
  in.gate_radius = 0.2;
  EXPECT_FALSE(ex.extract(pts, in).found);
}

// A wall patch: points on the plane x = x0 over a square of side `side` centred at (y, z).
void add_wall(std::vector<WorldPoint>& out, double x0, double y, double z, double side, int n, TimeNs t0, TimeNs t1,
              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int k = 0; k < n; ++k)
    out.push_back({Eigen::Vector3f(x0, y + side * u(rng), z + side * u(rng)), t0 + (t1 - t0) * k / n});
}

TEST(Extraction, AClusterContinuingBeyondTheMavIsNeverTheMav) {
  TrackerConfig cfg;
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  ExtractionInput in;
  in.t_ref = 25'000'000;
  in.gate_radius = 0.6;
  in.point_sigma = 0.01;
  // Only a wall in the gate (a grown gate that reaches it): 50 points of a wall patch nearest the
  // prediction are no MAV, however many they are.
  std::vector<WorldPoint> wall;
  add_wall(wall, 6.2, 0, 1.3, 1.2, 400, 0, 50'000'000, 4);
  in.p_pred = Eigen::Vector3d(5.8, 0, 1.3);
  const Extraction& w = ex.extract(wall, in);
  EXPECT_FALSE(w.found);
  EXPECT_GT(w.oversized, 0);
  // Two returns of the MAV in an otherwise empty neighbourhood 0.7 m in front of the wall: the MAV,
  // also when the wall patch is nearer the prediction than the MAV is.
  std::vector<WorldPoint> pts = wall;
  const Eigen::Vector3d mav(5.5, 0, 1.3);
  add_mav(pts, mav, 2, 0, 50'000'000);
  std::sort(pts.begin(), pts.end(), [](const WorldPoint& a, const WorldPoint& b) { return a.t < b.t; });
  in.p_pred = Eigen::Vector3d(5.9, 0, 1.3);
  const Extraction& r = ex.extract(pts, in);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.points, 2);
  EXPECT_LT((r.centroid - mav).norm(), 0.08);
  EXPECT_GT(r.oversized, 0);
}

TEST(Extraction, VisibleSurfaceCorrectionRemovesTheNearSideBias) {
  TrackerConfig cfg;
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  std::vector<WorldPoint> pts;
  const Eigen::Vector3d mav(5, 0, 0);
  add_mav(pts, mav, 40, 0, 50'000'000);
  ExtractionInput in;
  in.p_pred = mav;
  in.t_ref = 25'000'000;
  in.gate_radius = 0.3;
  const Extraction& r = ex.extract(pts, in);
  ASSERT_TRUE(r.found);
  // Face-on the visible face sits 49 mm in front; the yaw-averaged correction is a bit smaller.
  EXPECT_GT(r.surface_offset, 0.03);
  EXPECT_LT(r.surface_offset, 0.049);
  EXPECT_LT(std::abs(r.centroid.x() - mav.x()), 0.015);
  cfg.extraction.surface_bias_correction = false;
  Extractor raw(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  EXPECT_GT(std::abs(raw.extract(pts, in).centroid.x() - mav.x()), 0.04);
}

TEST(Extraction, VisibleSurfaceOffsetGeometry) {
  const Eigen::Vector3d cube(0.1, 0.1, 0.1);
  // Looking straight down at a cube: the top face, half the size above the centre.
  EXPECT_NEAR(visible_surface_offset(cube, Eigen::Vector3d(0, 0, -1)), 0.05, 1e-9);
  // Horizontal view of a cube averaged over yaw lies between face-on (s/2) and 45 deg (s/(2 sqrt 2)).
  const double h = visible_surface_offset(cube, Eigen::Vector3d(1, 0, 0));
  EXPECT_GT(h, 0.05 / std::sqrt(2.0));
  EXPECT_LT(h, 0.05);
}

TEST(Extraction, MotionCompensationStampsAtTheMeanTime) {
  TrackerConfig cfg;
  cfg.extraction.surface_bias_correction = false;
  const Eigen::Vector3d v(0, 3.0, 0);  // 3 m/s across the line of sight: 15 cm within 50 ms
  std::vector<WorldPoint> pts;
  const Eigen::Vector3d mav0(5, 0, 0);
  add_mav(pts, mav0, 30, 0, 50'000'000, v);
  ExtractionInput in;
  in.p_pred = mav0 + v * 0.025;
  in.v = v;
  in.t_ref = 25'000'000;
  in.gate_radius = 0.3;
  for (bool comp : {true, false}) {
    cfg.extraction.motion_compensation = comp;
    Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
    const Extraction& r = ex.extract(pts, in);
    ASSERT_TRUE(r.found) << comp;
    EXPECT_EQ(r.points, 30) << comp;
    // Either way the centroid is the MAV's position at the points' mean time...
    const Eigen::Vector3d truth = mav0 + Eigen::Vector3d(-0.049, 0, 0) + v * ns_to_s(r.t_mean);
    EXPECT_LT((r.centroid - truth).norm(), 0.01) << comp;
    // ... but only the compensated cloud keeps the MAV's own extent.
    if (comp) {
      EXPECT_LT(std::sqrt(r.spread(1, 1)), 0.03);
    } else {
      EXPECT_GT(std::sqrt(r.spread(1, 1)), 0.04);
    }
  }
}

// The lost search takes a MAV-sized cluster with about the count the density model expects at its
// range, not one with many times more: a compact part of a larger object (a person's legs).
TEST(Extraction, ReacquisitionPassesOverAClusterWithFarMoreReturnsThanTheMav) {
  TrackerConfig cfg;
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  const DensityModel density(spec, cfg.target.size);
  const Eigen::Vector3d mav(5, 0, 1);
  ReacquireInput in;
  in.center = mav + Eigen::Vector3d(0, 0.2, 0);
  in.radius = 1.0;
  in.cov = 0.2 * 0.2 * Eigen::Matrix3d::Identity();
  in.density = &density;
  in.integration_s = 0.05;
  const double expected = density.expected_points(5.0, in.integration_s, 0.0);
  ASSERT_GT(expected, 4.0);
  for (const double ratio : {1.0, 3.0, 8.0}) {
    std::vector<WorldPoint> pts;
    add_mav(pts, mav, static_cast<int>(std::lround(ratio * expected)), 0, 50'000'000);
    const Extraction& r = ex.reacquire(pts, in);
    EXPECT_EQ(r.found, ratio <= cfg.acquisition.max_count_ratio) << ratio;
  }
  // A short frame of a pattern's dense part: 8 returns where the field-of-view average expects
  // about one are still the MAV (the bound starts from the stream's minimum count, 4).
  in.integration_s = 0.01;
  ASSERT_LT(cfg.acquisition.max_count_ratio * density.expected_points(5.0, in.integration_s, 0.0), 8.0);
  std::vector<WorldPoint> pts;
  add_mav(pts, mav, 8, 0, 10'000'000);
  EXPECT_TRUE(ex.reacquire(pts, in).found);
}

// While tracking, a MAV-sized cluster with far more returns than the MAV gives (the count bound
// the tracker sets from the density model) is a part of a larger object: the gate's next cluster
// is taken instead.
TEST(Extraction, AClusterWithFarMoreReturnsThanTheMavGivesIsPassedOver) {
  TrackerConfig cfg;
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  std::vector<WorldPoint> pts;
  const Eigen::Vector3d mav(5, 0, 1), part = mav + Eigen::Vector3d(0, 0.45, 0);
  add_mav(pts, mav, 12, 0, 50'000'000);
  add_mav(pts, part, 60, 0, 50'000'000, Eigen::Vector3d::Zero(), 2);
  std::sort(pts.begin(), pts.end(), [](const WorldPoint& a, const WorldPoint& b) { return a.t < b.t; });
  ExtractionInput in;
  in.p_pred = part;
  in.t_ref = 25'000'000;
  in.gate_radius = 0.7;
  in.point_sigma = 0.01;
  ASSERT_TRUE(ex.extract(pts, in).found);
  EXPECT_EQ(ex.extract(pts, in).points, 60);  // nearest the prediction
  in.max_points = 40;
  const Extraction& r = ex.extract(pts, in);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.points, 12);
  EXPECT_EQ(r.oversized, 1);
}

// The lost search's size test across the line of sight: a compact strip taller than the MAV's
// outline seen from the sensor (what a frame covers of a crate the static-scene model has not
// learned yet) is refused, while a MAV smeared by its own motion at up to the top speed is not.
TEST(Extraction, ReacquisitionPassesOverAClusterTallerThanTheMavSeenFromTheSensor) {
  TrackerConfig cfg;
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  Extractor ex(cfg.extraction, cfg.target.size, cfg.acquisition.max_count_ratio);
  const Eigen::Vector3d mav(5, 0, 1);
  ReacquireInput in;
  in.center = mav + Eigen::Vector3d(0, 0.2, 0);
  in.radius = 1.0;
  in.cov = 0.2 * 0.2 * Eigen::Matrix3d::Identity();
  in.integration_s = 0.05;
  std::vector<WorldPoint> strip;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int k = 0; k < 20; ++k)
    strip.push_back({(mav + Eigen::Vector3d(-0.049, 0.04 * u(rng), 0.25 * u(rng))).cast<float>(), k * 2'500'000});
  EXPECT_TRUE(ex.reacquire(strip, in).found);  // without the test: as compact as the MAV
  in.footprint_rad = deg_to_rad(std::max(spec.beam_div_h_deg, spec.beam_div_v_deg));
  in.noise_rad = 6.0 * deg_to_rad(spec.angular_noise_deg);
  in.max_speed = cfg.track.max_speed;
  in.slice_s = 0.01;
  const Extraction& r = ex.reacquire(strip, in);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.oversized, 1);
  // A Tello crossing the line of sight at 6 m/s spans 0.4 m over the frame, 0.16 m per slice.
  std::vector<WorldPoint> fast;
  add_mav(fast, mav, 20, 0, 50'000'000, Eigen::Vector3d(0, 6.0, 0));
  EXPECT_TRUE(ex.reacquire(fast, in).found);
}

TEST(GroundModel, FindsTheLowestDenseLayerDespiteAWall) {
  GroundModel g;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 300; ++k) {
    const TimeNs t = k * 1'000'000;
    if (k % 3 == 0)
      g.add(t, static_cast<float>(-0.2 + 0.6 * u(rng)));  // a wall from the ground up
    else
      g.add(t, static_cast<float>(-0.2 + 0.004 * n01(rng)));  // the ground at -0.2 m
  }
  const auto h = g.update(300'000'000, 0.5, 0.004);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, -0.2, 0.005);
  // Too few recent samples: the estimate is kept, not replaced.
  EXPECT_NEAR(*g.update(2'000'000'000, 0.5, 0.004), -0.2, 0.005);
  GroundModel empty;
  EXPECT_FALSE(empty.update(0, 0.5, 0.004).has_value());
}

}  // namespace
}  // namespace mavtrack
