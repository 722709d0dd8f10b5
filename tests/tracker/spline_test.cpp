#include "mavtrack/tracker/hermite_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

using namespace mavtrack;

namespace {

Eigen::Vector3d quad_p(double t) { return {1.0 + 2.0 * t - 0.7 * t * t, -3.0 * t + 0.4 * t * t, 0.5 + 1.1 * t * t}; }
Eigen::Vector3d quad_v(double t) { return {2.0 - 1.4 * t, -3.0 + 0.8 * t, 2.2 * t}; }

HermiteSpline sample(double t0, double t1, int n, Eigen::Vector3d (*p)(double), Eigen::Vector3d (*v)(double)) {
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + (t1 - t0) * i / (n - 1);
    ts.push_back(t);
    ps.push_back(p(t));
    vs.push_back(v(t));
  }
  return HermiteSpline(ts, ps, vs);
}

}  // namespace

TEST(HermiteSpline, ReproducesQuadraticExactly) {
  // Unevenly spaced knots: a cubic Hermite segment represents any quadratic exactly.
  const HermiteSpline s({0.0, 0.3, 1.1, 1.5, 2.6}, {quad_p(0), quad_p(0.3), quad_p(1.1), quad_p(1.5), quad_p(2.6)},
                        {quad_v(0), quad_v(0.3), quad_v(1.1), quad_v(1.5), quad_v(2.6)});
  for (double t = 0; t <= 2.6; t += 0.0173) {
    EXPECT_LT((s.position(t) - quad_p(t)).norm(), 1e-12) << t;
    EXPECT_LT((s.velocity(t) - quad_v(t)).norm(), 1e-12) << t;
  }
}

TEST(HermiteSpline, PassesThroughKnotsWithGivenDerivatives) {
  // Velocities that do not belong to any smooth curve through the positions (an abrupt change
  // of acceleration): the spline must honour them anyway.
  const std::vector<double> t{0.0, 0.5, 1.0, 2.0};
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 2, 0}};
  const std::vector<Eigen::Vector3d> v{{0, 0, 0}, {3, 2, 0}, {-1, 1, 0}, {0, 0, -2}};
  const HermiteSpline s(t, p, v);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_LT((s.position(t[i]) - p[i]).norm(), 1e-12) << i;
    EXPECT_LT((s.velocity(t[i]) - v[i]).norm(), 1e-12) << i;
  }
  // C1 across interior knots: left and right limits agree.
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    EXPECT_LT((s.velocity(t[i] - 1e-9) - s.velocity(t[i] + 1e-9)).norm(), 1e-6) << i;
    EXPECT_LT((s.position(t[i] - 1e-9) - s.position(t[i] + 1e-9)).norm(), 1e-8) << i;
  }
  // Clamped outside the knot range.
  EXPECT_LT((s.position(-1.0) - p.front()).norm(), 1e-12);
  EXPECT_LT((s.position(5.0) - p.back()).norm(), 1e-12);
}

TEST(HermiteSpline, CircleErrorBound) {
  // Unit-speed circle of radius R sampled every h seconds: the Hermite interpolation error is
  // bounded by h^4 / 384 * max|p''''| = h^4 / 384 * R w^4 (w = 1/R).
  const double R = 4.0, w = 1.0 / R, h = 0.25;
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (double t = 0; t <= 2 * std::numbers::pi * R + 1e-9; t += h) {
    ts.push_back(t);
    ps.emplace_back(R * std::cos(w * t), R * std::sin(w * t), 1.0);
    vs.emplace_back(-std::sin(w * t), std::cos(w * t), 0.0);
  }
  const HermiteSpline s(ts, ps, vs);
  const double bound = std::pow(h, 4) / 384.0 * R * std::pow(w, 4);
  double worst = 0;
  for (double t = 0; t <= ts.back(); t += 0.0031) {
    const Eigen::Vector3d truth(R * std::cos(w * t), R * std::sin(w * t), 1.0);
    worst = std::max(worst, (s.position(t) - truth).norm());
  }
  EXPECT_LE(worst, bound * 1.001);
  EXPECT_GT(worst, bound * 0.1);  // the bound is tight: the test would notice a cruder scheme
  // Arc length of the full circle.
  EXPECT_NEAR(s.length(), ts.back(), 1e-6);
}

TEST(HermiteSpline, ArcLengthSamplingIsEvenAndMonotone) {
  const HermiteSpline s = sample(0.0, 2.0, 9, quad_p, quad_v);
  // Reference arc length by fine chords.
  double ref = 0;
  for (int i = 0; i < 200000; ++i) ref += (quad_p(2.0 * (i + 1) / 200000) - quad_p(2.0 * i / 200000)).norm();
  EXPECT_NEAR(s.length(), ref, 1e-6);
  const auto pts = s.sample_by_arc_length(0.05);
  ASSERT_GE(pts.size(), 3u);
  const double step = s.length() / static_cast<double>(pts.size() - 1);
  EXPECT_LE(step, 0.05 + 1e-12);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    EXPECT_GT(pts[i].t, pts[i - 1].t);
    EXPECT_NEAR(pts[i].s - pts[i - 1].s, step, 1e-9);
    EXPECT_NEAR(s.arc_length(pts[i].t), pts[i].s, 1e-7);
    // Chord slightly shorter than the arc, never longer.
    EXPECT_LE((pts[i].p - pts[i - 1].p).norm(), step + 1e-9);
    EXPECT_GT((pts[i].p - pts[i - 1].p).norm(), 0.99 * step);
  }
  EXPECT_LT((pts.back().p - quad_p(2.0)).norm(), 1e-12);
}

TEST(HermiteSpline, HoverHasZeroLengthAndOneSample) {
  const Eigen::Vector3d p(3, 1, 2);
  const HermiteSpline s({0.0, 1.0, 2.0}, {p, p, p},
                        {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_DOUBLE_EQ(s.length(), 0.0);
  const auto pts = s.sample_by_arc_length(0.05);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_LT((pts[0].p - p).norm(), 1e-12);
}

TEST(HermiteSpline, RejectsBadKnots) {
  EXPECT_THROW(HermiteSpline({0.0, 0.0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()},
                             {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(HermiteSpline({0.0, 1.0}, {Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
               std::invalid_argument);
}
