#include "mavtrack/tracker/measurement_model.hpp"

#include <gtest/gtest.h>

namespace mavtrack {
namespace {

struct Model : ::testing::Test {
  TrackerConfig cfg;
  SensorNoise noise{sensor_spec(cfg.sensor.model), cfg.sensor.range_noise};
  DensityModel density{sensor_spec(cfg.sensor.model), cfg.target.size, cfg.target.reflectivity, cfg.target.fill};
  MeasurementModel model{cfg, noise, density};
  TrackState track{cfg.track, cfg.extraction.gate_sigma, cfg.mode, cfg.fixed_hz};

  KalmanState pred(double pos_var, TimeNs t = 0) const {
    KalmanState s;
    s.t = t;
    s.x.head<3>() = Eigen::Vector3d(6, 0, 0);
    s.P = pos_var * Matrix6d::Identity();
    return s;
  }
};

TEST_F(Model, TheGateIsCappedWhileTrackingAndGrowsBoundedWhenLost) {
  track.start(0, 0.2);
  EXPECT_DOUBLE_EQ(model.gate_radius(pred(10.0), 0.05, track), cfg.extraction.gate_max_radius);
  const double small = model.gate_radius(pred(1e-6), 0.05, track);
  EXPECT_NEAR(small, 0.5 * cfg.target.size.norm() + cfg.extraction.gate_margin, 0.01);
  track.lose();
  // Lost 2 s after the last fix: bounded by the top speed from the last fix's gate.
  const double lost = model.gate_radius(pred(10.0, s_to_ns(2.0)), 0.05, track);
  EXPECT_DOUBLE_EQ(lost, 0.2 + cfg.track.max_speed * 2.05);
  // ... and by the manoeuvre allowance around a certain prediction.
  const double certain = model.gate_radius(pred(1e-8, s_to_ns(0.2)), 0.05, track);
  EXPECT_NEAR(certain, small + 0.5 * cfg.track.max_accel * 0.25 * 0.25, 0.01);
}

TEST_F(Model, OnePointSpansTheWholeMav) {
  Extraction ex;
  ex.points = 1;
  ex.los_basis = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d W = model.projected_extent(Eigen::Vector3d::UnitX(), 6.0);
  const Eigen::Matrix3d R = model.covariance(ex, 6.0);
  for (int k = 0; k < 3; ++k) EXPECT_GE(R(k, k), W[k] * W[k] / 12.0);
  // Twenty points covering the outline: far less.
  ex.points = 20;
  ex.extent = W;
  EXPECT_LT(model.covariance(ex, 6.0)(1, 1), R(1, 1) / 10.0);
}

TEST_F(Model, ADenseFrameCoveringAStripIsBoundedAcrossTheLineOfSight) {
  Extraction ex;
  ex.found = true;
  ex.points = 40;
  ex.los_basis = Eigen::Matrix3d::Identity();
  ex.centroid = {6, 0, 0};
  ex.extent = {0.02, 0.01, 0.05};  // a 1 cm wide strip across
  const double close = 2.0;        // a dense frame: many points expected
  ASSERT_GE(density.expected_points(close, 0.1, 0.0), cfg.streams.mf.min_points);
  const Measurement m = model.measure(ex, close, 0.1, cfg.streams.mf.min_points, pred(1e-4));
  EXPECT_TRUE(m.bounded);
  EXPECT_GT(m.half_span[0], 0.02);
  EXPECT_TRUE(std::isinf(m.half_span[1]));  // the strip spans the MAV's height
  cfg.fusion.flat_coverage = false;
  EXPECT_FALSE(model.measure(ex, close, 0.1, cfg.streams.mf.min_points, pred(1e-4)).bounded);
}

TEST_F(Model, AWeakClusterAmongRivalsMustBeNearThePrediction) {
  Innovation near, far;
  near.S = far.S = 1e-3 * Eigen::Matrix3d::Identity();
  near.nis = 0.5;
  far.nis = 15.0;
  EXPECT_TRUE(model.likelier_mav(far, 12.0, 0.05, 0.0));  // no clutter seen yet
  for (int i = 0; i < 50; ++i) model.observe_clutter(20, 0.5, 0.05);
  EXPECT_GT(model.clutter_density(), 0.0);
  EXPECT_TRUE(model.likelier_mav(near, 12.0, 0.05, 0.0));
  EXPECT_FALSE(model.likelier_mav(far, 12.0, 0.05, 0.0));
}

}  // namespace
}  // namespace mavtrack
