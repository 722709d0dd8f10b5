#include "mavtrack/tracker/density_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mavtrack/sim/simulator.hpp"

namespace mavtrack {
namespace {

// Counts the returns inside the MAV's bounding box (grown by 3 sigma of range noise) per window
// of `window_s` while a Tello hovers at (d, y, 0) in front of a Horizon, and returns the mean.
double simulated_mean_count(double d, double y, double window_s, double duration_s) {
  Scenario sc;
  sc.seed = 7;
  sc.duration = duration_s;
  sc.sensor.model = SensorModel::horizon;
  sc.sensor.emit_no_returns = false;
  sc.target.shape = make_tello_shape(0.5);
  const Eigen::Vector3d p(d, y, 0.0);
  sc.target.trajectory = Trajectory({0.0, duration_s}, {p, p}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  sc.target.fixed_yaw = 0.3;
  Simulator sim(sc);
  const Eigen::Vector3d half = 0.5 * Eigen::Vector3d(0.098, 0.0925, 0.041) + Eigen::Vector3d::Constant(0.06);
  const auto windows = static_cast<int>(std::floor(duration_s / window_s + 1e-9));
  std::vector<int> counts(static_cast<std::size_t>(windows), 0);
  PointChunk c;
  while (sim.next(c))
    for (const Point& pt : c.points) {
      if (pt.is_no_return()) continue;
      const Eigen::Vector3d q = pt.xyz.cast<double>() - p;
      if ((q.cwiseAbs() - half).maxCoeff() > 0) continue;
      const auto k = static_cast<int>(ns_to_s(pt.t) / window_s);
      if (k < windows) ++counts[static_cast<std::size_t>(k)];
    }
  double sum = 0;
  for (int n : counts) sum += n;
  return sum / windows;
}

TEST(DensityModel, ScalesWithTimeAndInverseSquareDistance) {
  DensityModel m(sensor_spec(SensorModel::horizon), Eigen::Vector3d(0.098, 0.0925, 0.041));
  EXPECT_NEAR(m.expected_points(5, 0.1, 0) / m.expected_points(5, 0.05, 0), 2.0, 1e-9);
  EXPECT_GT(m.expected_points(3, 0.05, 0), m.expected_points(6, 0.05, 0) * 3.0);
  EXPECT_EQ(m.expected_points(0.2, 0.05, 0), 0.0);  // inside the blind zone
  // Far beyond the data-sheet range nothing returns.
  EXPECT_LT(m.expected_points(400, 1.0, 0), 1e-3);
}

TEST(DensityModel, IntegrationForIsShortestReachingTheCount) {
  DensityModel m(sensor_spec(SensorModel::horizon), Eigen::Vector3d(0.098, 0.0925, 0.041));
  const double i = m.integration_for(6, 5, 0, 0.01, 0.1);
  ASSERT_GT(i, 0.01);
  ASSERT_LT(i, 0.1);
  EXPECT_NEAR(m.expected_points(5, i, 0), 6.0, 1e-6);
  EXPECT_EQ(m.integration_for(6, 1.5, 0, 0.01, 0.05), 0.01);  // close: the minimum suffices
  EXPECT_EQ(m.integration_for(6, 60, 0, 0.01, 0.05), 0.05);   // unreachable: the maximum
}

TEST(DensityModel, CalibrationIsSlowRobustAndBounded) {
  DensityModel m(sensor_spec(SensorModel::horizon), Eigen::Vector3d(0.098, 0.0925, 0.041));
  const double e = m.expected_points(5, 0.1, 0);
  m.observe(5, 0.1, 0, 1000.0 * e);  // one absurd frame
  EXPECT_LT(m.gain(), 1.02);
  for (int k = 0; k < 500; ++k) m.observe(5, 0.1, 0, 2.0 * e);
  EXPECT_NEAR(m.gain(), 2.0, 0.1);
  for (int k = 0; k < 5000; ++k) m.observe(5, 0.1, 0, 100.0 * e);
  EXPECT_LE(m.gain(), 4.0);
}

// The analytic model against the simulator. The tolerance is a factor of 1.6: the model averages
// the Tello's cross-section over yaw and treats its guard rings as a solid box (over-estimates by
// up to ~25 %), and the Horizon's pattern is denser near the centre of its field of view than its
// FoV average (under-estimates on the axis); online calibration removes the remaining gain.
TEST(DensityModel, MatchesSimulatedCountsWithinFactor) {
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  DensityModel m(spec, Eigen::Vector3d(0.098, 0.0925, 0.041), 0.5);
  for (double d : {3.0, 6.0, 10.0}) {
    for (double w : {0.02, 0.05, 0.1}) {
      const double sim = simulated_mean_count(d, 0.3 * d * std::tan(deg_to_rad(20)), w, 0.6);
      const double model = m.expected_points(d, w, 0.0);
      std::printf("d=%4.1f m I=%5.3f s simulated %7.2f model %7.2f ratio %.2f\n", d, w, sim, model, sim / model);
      EXPECT_GT(sim, model / 1.6) << d << " m, " << w << " s";
      EXPECT_LT(sim, model * 1.6) << d << " m, " << w << " s";
    }
  }
}

}  // namespace
}  // namespace mavtrack
