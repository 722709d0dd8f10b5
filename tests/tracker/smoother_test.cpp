#include "mavtrack/tracker/smoother.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace mavtrack {
namespace {

Measurement position(double t, const Eigen::Vector3d& z, double sigma) {
  Measurement m;
  m.t = s_to_ns(t);
  m.z = z;
  m.R = sigma * sigma * Eigen::Matrix3d::Identity();
  return m;
}

// Without process noise and with a vague start, the smoothed track is the least-squares line
// through all measurements, at every time (between and before measurements too).
TEST(Smoother, WithoutProcessNoiseItIsTheLeastSquaresLine) {
  KalmanFilter kf(0.0, 0.25);
  kf.keep_log(true);
  kf.initialize(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1e4, 1e4);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  const Eigen::Vector3d a(1.0, -2.0, 0.5), b(0.8, 0.3, -0.4);
  Eigen::MatrixXd A(20, 2);
  Eigen::MatrixXd Z(20, 3);
  for (int i = 0; i < 20; ++i) {
    const double t = 0.1 + 0.05 * i;
    const Eigen::Vector3d z = a + b * t + 0.05 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    ASSERT_TRUE(kf.update(position(t, z, 0.05)));
    A.row(i) << 1.0, t;
    Z.row(i) = z.transpose();
  }
  const Eigen::MatrixXd coef = A.colPivHouseholderQr().solve(Z);  // rows: intercept, slope
  const std::vector<TimeNs> times = {s_to_ns(0.1), s_to_ns(0.33), s_to_ns(0.6), s_to_ns(1.05)};
  const auto states = smooth(kf.log(), times, 0.0);
  ASSERT_EQ(states.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    ASSERT_TRUE(states[k].has_value());
    const double t = ns_to_s(times[k]);
    const Eigen::Vector3d line = coef.row(0).transpose() + coef.row(1).transpose() * t;
    EXPECT_LT((states[k]->state.p() - line).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((states[k]->state.v() - coef.row(1).transpose()).norm(), 1e-6) << "t = " << t;
  }
}

// At the last measurement the smoothed state is the filtered one; before it the smoother is
// more certain than the filter was.
TEST(Smoother, EndsOnTheFilteredStateAndIsMoreCertainBefore) {
  KalmanFilter kf(1.0, 0.25);
  kf.keep_log(true);
  kf.initialize(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.1, 1.0);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n01;
  double filtered_var_mid = 0;
  for (int i = 1; i <= 40; ++i) {
    const double t = 0.025 * i;
    ASSERT_TRUE(kf.update(position(t, Eigen::Vector3d(t, 0, 0) + 0.03 * Eigen::Vector3d(n01(rng), 0, 0), 0.03)));
    if (i == 20) filtered_var_mid = kf.state().P(0, 0);
  }
  const auto states = smooth(kf.log(), {s_to_ns(0.5), s_to_ns(1.0)}, 1.0);
  ASSERT_TRUE(states[0] && states[1]);
  EXPECT_LT((states[1]->state.x - kf.state().x).norm(), 1e-9);
  EXPECT_LT((states[1]->state.P - kf.state().P).norm(), 1e-12);
  EXPECT_LT(states[0]->state.P(0, 0), 0.8 * filtered_var_mid);
}

// A restart cuts the track: nothing before it reaches the states after it, and times before
// the first start have no state.
TEST(Smoother, RestartsAreNotBridged) {
  KalmanFilter kf(1.0, 0.25);
  kf.keep_log(true);
  kf.initialize(s_to_ns(0.1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.1, 1.0);
  for (int i = 1; i <= 10; ++i) kf.update(position(0.1 + 0.05 * i, Eigen::Vector3d(0, 0, 0), 0.05));
  kf.initialize(s_to_ns(1.0), Eigen::Vector3d(5, 0, 0), Eigen::Vector3d::Zero(), 0.1, 1.0);
  for (int i = 1; i <= 10; ++i) kf.update(position(1.0 + 0.05 * i, Eigen::Vector3d(5, 1, 0), 0.05));
  const std::vector<TimeNs> times = {s_to_ns(0.05), s_to_ns(0.5), s_to_ns(1.0), s_to_ns(1.2)};
  const auto all = smooth(kf.log(), times, 1.0);
  EXPECT_FALSE(all[0].has_value());
  // The second segment alone gives the same states after the restart.
  std::vector<FilterEvent> second = kf.log();
  second.erase(second.begin(), std::find_if(second.begin() + 1, second.end(), [](auto& e) { return e.start; }));
  const auto alone = smooth(second, {s_to_ns(1.0), s_to_ns(1.2)}, 1.0);
  for (int k = 0; k < 2; ++k) EXPECT_LT((all[2 + k]->state.x - alone[k]->state.x).norm(), 1e-12);
  EXPECT_LT(all[1]->state.p().norm(), 0.1);  // the first segment stays where its measurements were
}

// Measurements fused out of order are logged in time order, as the filter finally fused them.
TEST(Smoother, OutOfOrderArrivalsAreLoggedInTimeOrder) {
  KalmanFilter kf(1.0, 0.25);
  kf.keep_log(true);
  kf.initialize(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.1, 1.0);
  for (double t : {0.10, 0.20, 0.15, 0.30, 0.25, 0.60, 0.55, 1.2})
    ASSERT_TRUE(kf.update(position(t, Eigen::Vector3d::Zero(), 0.05)));
  const std::vector<FilterEvent> log = kf.log();
  ASSERT_EQ(log.size(), 9u);
  EXPECT_TRUE(log[0].start);
  for (std::size_t k = 2; k < log.size(); ++k) EXPECT_LT(log[k - 1].m.t, log[k].m.t);
}

}  // namespace
}  // namespace mavtrack
