#include "mavtrack/tracker/density_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {
namespace {

// Times of the returns inside the MAV's bounding box (grown by 6 cm: 3 sigma of range noise) while
// a Tello hovers at `p` in front of a Horizon.
std::vector<TimeNs> simulated_hits(const Eigen::Vector3d& p, double duration_s) {
  Scenario sc;
  sc.seed = 7;
  sc.duration = duration_s;
  sc.sensor.model = SensorModel::horizon;
  sc.sensor.emit_no_returns = false;
  sc.target.shape = make_tello_shape(0.5);
  sc.target.trajectory = Trajectory({0.0, duration_s}, {p, p}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  sc.target.fixed_yaw = 0.3;
  Simulator sim(sc);
  const Eigen::Vector3d half = 0.5 * Eigen::Vector3d(0.098, 0.0925, 0.041) + Eigen::Vector3d::Constant(0.06);
  std::vector<TimeNs> hits;
  PointChunk c;
  while (sim.next(c))
    for (const Point& pt : c.points)
      if (!pt.is_no_return() && ((pt.xyz.cast<double>() - p).cwiseAbs() - half).maxCoeff() <= 0) hits.push_back(pt.t);
  return hits;
}

// Mean count per complete window of `window_s`.
double mean_per_window(const std::vector<TimeNs>& hits, double window_s, double duration_s) {
  const auto windows = static_cast<int>(std::floor(duration_s / window_s + 1e-9));
  int n = 0;
  for (TimeNs t : hits) n += ns_to_s(t) < windows * window_s;
  return static_cast<double>(n) / windows;
}

Eigen::Vector3d at(double d, double az_deg, double el_deg) {
  const double az = deg_to_rad(az_deg), el = deg_to_rad(el_deg);
  return d * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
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

// The analytic model against the simulator. The model is a field-of-view average, so the
// simulated counts are averaged over six positions spread across the Horizon's FoV; that mean
// must lie within a factor 2 of the prediction. Measured ratios (simulated / model) are 0.6-0.8:
// the model treats the beam footprint as growing the MAV's outline by the full divergence, while
// the footprint's Gaussian edge and the single-return echo selection lose some grazing hits
// (hence the ratio falling with distance, where the footprint rivals the Tello's 41 mm height);
// the fill factor is yaw-averaged (+-20 % with yaw) and a 0.5 s sample of a non-repetitive
// pattern keeps a scatter of ~20 %. Online calibration (observe()) absorbs the remaining gain.
TEST(DensityModel, MatchesSimulatedCountsWithinFactor) {
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  const TrackerConfig cfg;
  DensityModel m(spec, cfg.target.size, 0.5, cfg.target.fill);
  const std::vector<std::pair<double, double>> directions{{0, 0}, {12, 5}, {-25, -4}, {33, 8}, {-8, -9}, {20, -2}};
  const double duration = 0.5;
  for (double d : {3.0, 6.0, 10.0}) {
    std::vector<std::vector<TimeNs>> hits;
    for (const auto& [az, el] : directions) hits.push_back(simulated_hits(at(d, az, el), duration));
    for (double w : {0.02, 0.05, 0.1}) {
      double sum = 0;
      for (const auto& h : hits) sum += mean_per_window(h, w, duration);
      const double sim = sum / static_cast<double>(hits.size());
      const double model = m.expected_points(d, w, 0.0);
      std::printf("d=%4.1f m I=%5.3f s simulated %7.2f model %7.2f ratio %.2f\n", d, w, sim, model, sim / model);
      EXPECT_GT(sim, model / 2.0) << d << " m, " << w << " s";
      EXPECT_LT(sim, model * 2.0) << d << " m, " << w << " s";
    }
  }
}

}  // namespace
}  // namespace mavtrack
