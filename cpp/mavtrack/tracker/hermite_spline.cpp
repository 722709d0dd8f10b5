#include "mavtrack/tracker/hermite_spline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "mavtrack/core/hermite.hpp"

namespace mavtrack {
namespace {

constexpr int kSub = 16;  // arc-length table steps per segment

// 5-point Gauss-Legendre on [-1, 1]: exact for polynomials up to degree 9, and |p'| of a cubic
// is smooth, so one rule per sub-step is accurate to ~1e-10 m for MAV-scale segments.
constexpr std::array<double, 5> kGaussX{-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                        0.9061798459386640};
constexpr std::array<double, 5> kGaussW{0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                        0.2369268850561891};

}  // namespace

HermiteSpline::HermiteSpline(std::vector<double> t, std::vector<Eigen::Vector3d> p, std::vector<Eigen::Vector3d> v)
    : t_(std::move(t)), p_(std::move(p)), v_(std::move(v)) {
  if (t_.empty() || p_.size() != t_.size() || v_.size() != t_.size())
    throw std::invalid_argument("HermiteSpline: need one position and one velocity per knot");
  for (std::size_t i = 1; i < t_.size(); ++i)
    if (!(t_[i] > t_[i - 1])) throw std::invalid_argument("HermiteSpline: knot times must increase strictly");
  table_t_.push_back(t_.front());
  s_.push_back(0.0);
  for (std::size_t i = 0; i + 1 < t_.size(); ++i) {
    const double seg = t_[i + 1] - t_[i], h = seg / kSub;
    for (int k = 0; k < kSub; ++k) {
      const double a = t_[i] + k * h, mid = a + 0.5 * h;
      double ds = 0;
      // The segment is known: no search per evaluation.
      for (std::size_t g = 0; g < kGaussX.size(); ++g)
        ds += kGaussW[g] *
              hermite_velocity(p_[i], v_[i], p_[i + 1], v_[i + 1], seg, (mid + 0.5 * h * kGaussX[g] - t_[i]) / seg)
                  .norm();
      table_t_.push_back(k + 1 == kSub ? t_[i + 1] : a + h);
      s_.push_back(s_.back() + 0.5 * h * ds);
    }
  }
}

std::size_t HermiteSpline::segment(double t) const {
  if (t_.size() < 2) return 0;
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  return std::clamp<std::size_t>(static_cast<std::size_t>(it - t_.begin()), 1, t_.size() - 1) - 1;
}

Eigen::Vector3d HermiteSpline::position(double t) const {
  if (t_.size() == 1) return p_.front();
  t = std::clamp(t, t_.front(), t_.back());
  const std::size_t i = segment(t);
  const double h = t_[i + 1] - t_[i];
  return hermite_position(p_[i], v_[i], p_[i + 1], v_[i + 1], h, (t - t_[i]) / h);
}

Eigen::Vector3d HermiteSpline::velocity(double t) const {
  if (t_.size() == 1) return v_.front();
  t = std::clamp(t, t_.front(), t_.back());
  const std::size_t i = segment(t);
  const double h = t_[i + 1] - t_[i];
  return hermite_velocity(p_[i], v_[i], p_[i + 1], v_[i + 1], h, (t - t_[i]) / h);
}

double HermiteSpline::arc_length(double t) const {
  if (t_.size() < 2) return 0.0;
  t = std::clamp(t, t_.front(), t_.back());
  const auto it = std::upper_bound(table_t_.begin(), table_t_.end(), t);
  const std::size_t k =
      std::clamp<std::size_t>(static_cast<std::size_t>(it - table_t_.begin()), 1, table_t_.size() - 1) - 1;
  const double a = table_t_[k], h = t - a;
  if (h <= 0) return s_[k];
  double ds = 0;
  for (std::size_t g = 0; g < kGaussX.size(); ++g) ds += kGaussW[g] * speed(a + 0.5 * h * (1.0 + kGaussX[g]));
  return s_[k] + 0.5 * h * ds;
}

double HermiteSpline::time_at_arc_length(double s) const {
  if (t_.size() < 2 || length() <= 0) return t_.front();
  s = std::clamp(s, 0.0, length());
  const auto it = std::lower_bound(s_.begin(), s_.end(), s);
  const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - s_.begin()), 1, s_.size() - 1);
  const double s0 = s_[k - 1], s1 = s_[k], t0 = table_t_[k - 1], t1 = table_t_[k];
  if (s1 - s0 <= 0) return t0;  // the curve stands still here
  double t = t0 + (t1 - t0) * (s - s0) / (s1 - s0);
  // Newton steps on arc_length(t) = s, kept inside the bracketing table step.
  for (int it_n = 0; it_n < 3; ++it_n) {
    const double v = speed(t);
    if (v < 1e-12) break;
    t = std::clamp(t - (arc_length(t) - s) / v, t0, t1);
  }
  return t;
}

std::vector<HermiteSpline::Sample> HermiteSpline::sample_by_arc_length(double spacing) const {
  std::vector<Sample> out;
  if (empty()) return out;
  const double L = length();
  if (L <= 1e-9 || spacing <= 0) {  // a hover: rounding of equal knots leaves ~1e-15 m
    out.push_back({t_.front(), 0.0, p_.front()});
    return out;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(L / spacing)));
  out.reserve(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    const double s = L * i / n;
    const double t = i == n ? t_.back() : time_at_arc_length(s);
    out.push_back({t, s, position(t)});
  }
  return out;
}

}  // namespace mavtrack
