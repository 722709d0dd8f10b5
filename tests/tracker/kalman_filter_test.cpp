#include "mavtrack/tracker/kalman_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <random>

namespace mavtrack {
namespace {

// Truth drawn from the filter's own model (discrete white-acceleration process), so a consistent
// filter has NEES ~ chi-square with 6 degrees of freedom.
TEST(KalmanFilter, NeesIsChiSquareConsistent) {
  const double q = 4.0, sigma = 0.02, dt = 0.02;
  const int runs = 100, steps = 100;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01;
  Matrix6d F, Q;
  KalmanFilter::transition(dt, q, F, Q);
  const Matrix6d LQ = Q.llt().matrixL();
  double nees_sum = 0, nis_sum = 0;
  int nis_count = 0;
  for (int r = 0; r < runs; ++r) {
    KalmanFilter kf(q, 0.25);
    Vector6d x;
    x << 3, 1, 1, 1.0, -0.5, 0.2;
    // The initial estimate is drawn from its own stated uncertainty.
    Vector6d x0 = x;
    for (int k = 0; k < 3; ++k) x0[k] += 0.05 * n01(rng);
    for (int k = 3; k < 6; ++k) x0[k] += 1.0 * n01(rng);
    kf.initialize(0, x0.head<3>(), x0.tail<3>(), 0.05, 1.0);
    for (int s = 1; s <= steps; ++s) {
      Vector6d w;
      for (int k = 0; k < 6; ++k) w[k] = n01(rng);
      x = F * x + LQ * w;
      Measurement m;
      m.t = s_to_ns(s * dt);
      m.z = x.head<3>() + sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      m.R = sigma * sigma * Eigen::Matrix3d::Identity();
      ASSERT_TRUE(kf.update(m));
      if (s > 10) {
        nis_sum += kf.last_nis();
        ++nis_count;
      }
    }
    const Vector6d e = x - kf.state().x;
    nees_sum += e.dot(kf.state().P.ldlt().solve(e));
  }
  const double nees = nees_sum / runs;
  // 99 % two-sided bounds of chi2(6 * 100) / 100.
  EXPECT_GT(nees, 5.11);
  EXPECT_LT(nees, 6.89);
  EXPECT_NEAR(nis_sum / nis_count, 3.0, 0.3);
}

TEST(KalmanFilter, OverconfidentProcessNoiseFailsNees) {
  // The same data with a 100x too small process noise must be detected as inconsistent; this
  // shows the NEES test above can fail.
  const double q = 4.0, sigma = 0.02, dt = 0.02;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  Matrix6d F, Q;
  KalmanFilter::transition(dt, q, F, Q);
  const Matrix6d LQ = Q.llt().matrixL();
  double nees_sum = 0;
  for (int r = 0; r < 50; ++r) {
    KalmanFilter kf(q / 100, 0.25);
    Vector6d x = Vector6d::Zero();
    kf.initialize(0, x.head<3>(), x.tail<3>(), 0.05, 1.0);
    for (int s = 1; s <= 100; ++s) {
      Vector6d w;
      for (int k = 0; k < 6; ++k) w[k] = n01(rng);
      x = F * x + LQ * w;
      Measurement m;
      m.t = s_to_ns(s * dt);
      m.z = x.head<3>() + sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      m.R = sigma * sigma * Eigen::Matrix3d::Identity();
      kf.update(m);
    }
    const Vector6d e = x - kf.state().x;
    nees_sum += e.dot(kf.state().P.ldlt().solve(e));
  }
  EXPECT_GT(nees_sum / 50, 9.0);
}

std::vector<Measurement> sequence() {
  std::vector<Measurement> ms;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (int k = 1; k <= 60; ++k) {
    const double t = 0.013 * k;
    Measurement m;
    m.t = s_to_ns(t);
    m.z = Eigen::Vector3d(5 + 1.5 * t, std::sin(t), 1.0) + 0.01 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    m.R = (k % 3 == 0 ? 4e-4 : 1e-4) * Eigen::Matrix3d::Identity();
    ms.push_back(m);
  }
  return ms;
}

TEST(KalmanFilter, OutOfOrderEqualsInOrder) {
  const auto ms = sequence();
  KalmanFilter a(4.0, 0.25), b(4.0, 0.25);
  a.initialize(0, Eigen::Vector3d(5, 0, 1), Eigen::Vector3d::Zero(), 0.1, 1.0);
  b.initialize(0, Eigen::Vector3d(5, 0, 1), Eigen::Vector3d::Zero(), 0.1, 1.0);
  for (const auto& m : ms) ASSERT_TRUE(a.update(m));
  // b: every third measurement (the "MF" one) arrives after the next three ones.
  std::vector<Measurement> shuffled = ms;
  for (std::size_t k = 2; k + 3 < shuffled.size(); k += 4)
    std::rotate(shuffled.begin() + k, shuffled.begin() + k + 1, shuffled.begin() + k + 4);
  ASSERT_NE(shuffled[2].t, ms[2].t);
  for (const auto& m : shuffled) ASSERT_TRUE(b.update(m));
  EXPECT_EQ(a.state().t, b.state().t);
  EXPECT_LT((a.state().x - b.state().x).norm(), 1e-9);
  EXPECT_LT((a.state().P - b.state().P).norm(), 1e-12);
}

TEST(KalmanFilter, RejectsMeasurementsOlderThanTheLag) {
  const auto ms = sequence();
  KalmanFilter kf(4.0, 0.1);
  kf.initialize(0, Eigen::Vector3d(5, 0, 1), Eigen::Vector3d::Zero(), 0.1, 1.0);
  for (const auto& m : ms) kf.update(m);
  Measurement old = ms[10];
  EXPECT_FALSE(kf.update(old));
  Measurement recent = ms[ms.size() - 2];
  recent.t += 1;
  EXPECT_TRUE(kf.update(recent));
}

TEST(KalmanFilter, PredictsConstantVelocity) {
  KalmanFilter kf(4.0, 0.25);
  kf.initialize(0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 0, -1), 0.1, 0.1);
  const KalmanState s = kf.predict(s_to_ns(0.5));
  EXPECT_TRUE(s.p().isApprox(Eigen::Vector3d(1.5, 2, 2.5)));
  EXPECT_GT(s.P(0, 0), kf.state().P(0, 0));
}

// A velocity measurement (a MAV resting on the ground has zero velocity) is the scalar Kalman
// update on each velocity axis, and it is replayed like a position measurement when an earlier
// one arrives late.
TEST(KalmanFilter, VelocityMeasurement) {
  KalmanFilter kf(1.0, 0.25);
  kf.initialize(0, {5, 0, 0}, {1.0, -0.5, 0.2}, 0.05, 1.0);
  Measurement rest;
  rest.t = 0;
  rest.velocity = true;
  rest.R = 0.05 * 0.05 * Eigen::Matrix3d::Identity();
  ASSERT_TRUE(kf.update(rest));
  // Prior variance 1, measurement variance 0.0025: the gain is 1 / 1.0025.
  const double keep = 0.0025 / 1.0025;
  EXPECT_NEAR(kf.state().v().x(), 1.0 * keep, 1e-12);
  EXPECT_NEAR(kf.state().v().y(), -0.5 * keep, 1e-12);
  EXPECT_NEAR(kf.state().P(3, 3), keep, 1e-12);
  EXPECT_NEAR(kf.state().p().x(), 5.0, 1e-12);  // position and velocity were uncorrelated

  // A position measurement older than the velocity one: both are re-filtered in time order.
  KalmanFilter in_order(1.0, 0.25), late(1.0, 0.25);
  for (KalmanFilter* f : {&in_order, &late}) f->initialize(0, {5, 0, 0}, {1.0, 0, 0}, 0.05, 1.0);
  Measurement pos;
  pos.t = s_to_ns(0.05);
  pos.z = {5.1, 0.02, 0};
  pos.R = 0.02 * 0.02 * Eigen::Matrix3d::Identity();
  rest.t = s_to_ns(0.1);
  ASSERT_TRUE(in_order.update(pos));
  ASSERT_TRUE(in_order.update(rest));
  ASSERT_TRUE(late.update(rest));
  ASSERT_TRUE(late.update(pos));
  EXPECT_LT((in_order.state().x - late.state().x).norm(), 1e-12);
  EXPECT_LT((in_order.state().P - late.state().P).norm(), 1e-12);
}

// A bounded measurement: along y the centre lies anywhere within +-0.3 m of z.y; x is the line
// of sight (R), z is bounded too but far wider than the prior.
Measurement bounded_at(const Eigen::Vector3d& z) {
  Measurement m;
  m.z = z;
  m.R = Eigen::Vector3d(0.01 * 0.01, 0.1 * 0.1, 0.1 * 0.1).asDiagonal();
  m.bounded = true;
  m.half_span = Eigen::Vector2d(0.3, 10.0);
  return m;
}

KalmanState prior_at_origin(double sigma) {
  KalmanState s;
  s.P.topLeftCorner<3, 3>() = sigma * sigma * Eigen::Matrix3d::Identity();
  return s;
}

// The posterior's mean and variance along y, by numerical integration of the prior times the
// flat likelihood.
std::pair<double, double> truncated_moments(double mu, double sigma, double lo, double hi) {
  double w = 0, m1 = 0, m2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double y = lo + (hi - lo) * (i + 0.5) / n;
    const double p = std::exp(-0.5 * std::pow((y - mu) / sigma, 2));
    w += p;
    m1 += p * y;
    m2 += p * y * y;
  }
  return {m1 / w, m2 / w - (m1 / w) * (m1 / w)};
}

TEST(KalmanFilter, BoundedMeasurementWellInsideItsSpanLeavesTheCentreAcrossUnchanged) {
  KalmanState s = prior_at_origin(0.02);
  KalmanFilter::correct(s, bounded_at({0.01, -0.05, 0.0}));
  // Across: the prior lies 12 sigma inside the span's edge, so nothing moves and nothing shrinks.
  EXPECT_NEAR(s.x[1], 0.0, 1e-9);
  EXPECT_NEAR(s.P(1, 1), 0.02 * 0.02, 1e-9);
  // Along the line of sight R applies: the usual Kalman update.
  const double k = 0.02 * 0.02 / (0.02 * 0.02 + 0.01 * 0.01);
  EXPECT_NEAR(s.x[0], 0.01 * k, 1e-9);
  EXPECT_NEAR(s.P(0, 0), 0.02 * 0.02 * (1 - k), 1e-9);
  // A Gaussian about the span's middle would have pulled the centre towards it.
  KalmanState g = prior_at_origin(0.02);
  Measurement m = bounded_at({0.01, -0.05, 0.0});
  m.bounded = false;
  KalmanFilter::correct(g, m);
  EXPECT_LT(g.x[1], -0.001);
}

TEST(KalmanFilter, BoundedMeasurementNearItsEdgeMatchesTheTruncatedPrior) {
  for (const double z : {0.25, 0.28, 0.295}) {
    KalmanState s = prior_at_origin(0.05);
    KalmanFilter::correct(s, bounded_at({0.0, z, 0.0}));
    // The span [z - 0.3, z + 0.3] cuts the prior's lower tail at z - 0.3 (1, 0.4 and 0.1 sigma).
    const auto [mean, var] = truncated_moments(0.0, 0.05, z - 0.3, z + 0.3);
    EXPECT_NEAR(s.x[1], mean, 1e-6) << z;
    EXPECT_NEAR(s.P(1, 1), var, 1e-6) << z;
    EXPECT_GT(s.x[1], 0.0) << z;
  }
}

TEST(KalmanFilter, BoundedMeasurementThePriorContradictsIsGaussian) {
  // The prior's mean lies outside the span on both axes: the Gaussian R, as if unbounded.
  KalmanState a = prior_at_origin(0.05), b = a;
  Measurement m = bounded_at({0.0, 0.4, -0.4});
  m.half_span = Eigen::Vector2d(0.3, 0.3);
  KalmanFilter::correct(a, m);
  m.bounded = false;
  KalmanFilter::correct(b, m);
  EXPECT_NEAR((a.x - b.x).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.P - b.P).norm(), 0.0, 1e-12);
}

TEST(KalmanFilter, BoundedMeasurementWithAnInfiniteSpanIsGaussianOnThatAxis) {
  KalmanState a = prior_at_origin(0.05), b = a;
  Measurement m = bounded_at({0.0, -0.05, 0.0});
  m.half_span = Eigen::Vector2d(std::numeric_limits<double>::infinity(), 10.0);
  KalmanFilter::correct(a, m);
  m.bounded = false;
  KalmanFilter::correct(b, m);
  EXPECT_NEAR(a.x[1], b.x[1], 1e-12);
  EXPECT_NEAR(a.P(1, 1), b.P(1, 1), 1e-12);
  EXPECT_LT(a.x[1], -0.005);
  // The other axis is bounded (and wide): unchanged, unlike the Gaussian's.
  EXPECT_NEAR(a.P(2, 2), 0.05 * 0.05, 1e-9);
  EXPECT_LT(b.P(2, 2), 0.05 * 0.05 * 0.99);
}

}  // namespace
}  // namespace mavtrack
