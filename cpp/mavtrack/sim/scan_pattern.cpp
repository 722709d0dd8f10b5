#include "mavtrack/sim/scan_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/random.hpp"

namespace mavtrack {
namespace {

// sin and cos of 2 pi t (t in turns, any value). The simulator asks for millions of directions
// per second, and a polynomial on the reduced octant is several times cheaper than std::sin and
// std::cos while accurate to ~1e-16 (the Taylor series is truncated after x^17 / 17! on
// |x| <= pi / 4).
struct SinCos {
  double s, c;
};
SinCos sincos_turns(double t) {
  // Nearest quarter turn n, remainder x in [-pi/4, pi/4]; branch-free (the quadrant is random
  // from point to point, so branches would mispredict).
  const double t4 = 4.0 * t;
  const auto n = static_cast<std::int64_t>(t4 + (t4 >= 0 ? 0.5 : -0.5));
  const double x = 0.5 * std::numbers::pi * (t4 - static_cast<double>(n));
  const double x2 = x * x;
  const double sp =
      x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 +
                             x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 +
                                                       x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800 +
                                                                                     x2 * (-1.0 / 1307674368000))))))));
  const double cp =
      1.0 +
      x2 * (-0.5 + x2 * (1.0 / 24 +
                         x2 * (-1.0 / 720 + x2 * (1.0 / 40320 +
                                                  x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600 +
                                                                               x2 * (-1.0 / 87178291200 +
                                                                                     x2 * (1.0 / 20922789888000))))))));
  const auto q = static_cast<int>(n & 3);
  const bool odd = (q & 1) != 0;
  const double s = odd ? cp : sp, c = odd ? sp : cp;
  return {q >= 2 ? -s : s, (q == 1 || q == 2) ? -c : c};
}
constexpr double kTurnsPerRad = 0.5 / std::numbers::pi;

// Model parameters in degrees and Hz (see docs/SIMULATOR.md for where they come from).
struct Model {
  ScanPattern::Mapping mapping;
  std::vector<double> rotor_hz;
  std::vector<ScanPattern::Term> terms;  // amplitudes and phases in degrees
  double u0, v0;                         // centre, degrees
  std::vector<Eigen::Vector2d> lasers;   // (u, v) offsets, degrees
  double overscan_deg;
};

// Laser stack shared by the Horizon and the Avia: six lasers ~0.9 deg apart vertically. Offsets
// measured on a real Horizon scan (median elevation of each line minus the mean of its firing
// group), in firing order 0..5.
const std::vector<Eigen::Vector2d> kSixStack = {{0.0, 1.340},  {0.0, 2.227},  {0.0, -2.232},
                                                {0.0, -1.339}, {0.0, -0.444}, {0.0, 0.447}};

// Prism rates of Livox's rosette sensors, 7294 rpm and -4664 rpm (121.57 Hz and -77.73 Hz: the
// figure published for the Mid-40's incommensurable scanning and used by public Avia and Mid-70
// models). The exact rpm values are used: the ratio is close to 25 : 16, so the rosette nearly
// closes every 0.206 s and precesses, and the coverage after ~1 s depends on the rates' fourth
// digit (rounded to 0.01 Hz the Mid-40 covers 84.5 % in 1 s, at the exact rpm 93.6 %).
constexpr double kPrismHz1 = 7294.0 / 60.0, kPrismHz2 = -4664.0 / 60.0;

// The Mid-360 (docs/SIMULATOR.md): the head spins at spin_hz with decreasing azimuth, its rate
// varying over the sweep cycle as 1 + rate_c1 cos(phi) + rate_c2 cos(2 phi) (-4 % at the top,
// phi = 0; +3 % at the bottom, phi = pi); the line's centre sweeps in elevation as
// el_mid + el_c1 cos(phi) + el_c3 cos(3 phi), phi = 2 pi sweep_hz t (+47.8 deg at t = 0, -4.2 deg
// at 50 ms, 1.45 deg/ms at the steepest); laser k sits (k - 1.5) steps along a line at angle
// psi = azimuth + psi_shift (1 - cos phi) / 2 from the horizontal, one step being step_across
// across and step_el_mid + step_el_c1 cos(phi) in elevation.
struct SpinSweepParams {
  double spin_hz = 18.0 + 87.0 / 360.0;  // x 10 Hz: 18.2417 rev per cycle, -87.0 deg per frame
  double rate_c1 = -0.035, rate_c2 = -0.005;
  double sweep_hz = 10.0;
  double el_mid = 21.8, el_c1 = 25.27, el_c3 = 0.73;
  double step_across = 1.8, step_el_mid = 2.385, step_el_c1 = 0.385;
  double psi_shift = 30.0;
};
constexpr SpinSweepParams kMid360 = [] {
  SpinSweepParams p;
  p.spin_hz *= p.sweep_hz;
  return p;
}();

// Two counter-rotating wedges of equal deflection `a` (u) and `a * k` (v): the classic rosette,
// whose petals all pass through the centre, turning by (f1 + f2) per second.
std::vector<ScanPattern::Term> rosette(double a, double k) {
  return {{0, 1, a, 0.0, a * k, -90.0}, {1, 1, a, 0.0, a * k, -90.0}};
}

Model model_for(SensorModel m) {
  using M = ScanPattern::Mapping;
  switch (m) {
    case SensorModel::horizon:
      // Least-squares fit to the real Horizon scan (../shared/data/livox beside the checkout): a fast, nearly
      // linear azimuth sweep (122.7 Hz, with its 3rd harmonic: the sweep is slightly
      // triangular, and the vertical wobble that steps ~1.2 deg at the turnarounds) and a slow
      // 10.3 Hz circular wander of radius ~11 deg that carries the sweep up and down and left
      // and right. The rates are incommensurate, so the sweep never retraces itself.
      return {M::az_el,
              {122.68, 10.30},
              {{0, 1, 27.45, 0.0, 0.546, -84.8}, {0, 3, 1.107, 1.1, 0.566, -85.2}, {1, 1, 11.42, 0.0, 10.74, 90.3}},
              0.0,
              0.0,
              kSixStack,
              1.5};
    case SensorModel::avia: {
      // Rosette over the 70.4 deg circle; the 4.5 deg laser stack adds the extra vertical
      // extent of the quoted 77.2 deg.
      const double a = 0.5 * 35.2, k = (38.6 - 2.232) / 35.2;
      return {M::deflection, {kPrismHz1, kPrismHz2}, rosette(a, k), 0.0, 0.0, kSixStack, 0.6};
    }
    case SensorModel::mid40:
      return {M::deflection, {kPrismHz1, kPrismHz2}, rosette(9.6, 1.0), 0.0, 0.0, {{0.0, 0.0}}, 0.0};
    case SensorModel::mid70:
      return {M::deflection, {kPrismHz1, kPrismHz2}, rosette(17.6, 1.0), 0.0, 0.0, {{0.0, 0.0}}, 0.0};
    case SensorModel::tele15: {
      // Scaled Avia optics: 14.5 deg rosette, laser stack 1.7 deg tall.
      std::vector<Eigen::Vector2d> lasers;
      for (const Eigen::Vector2d& o : kSixStack) lasers.emplace_back(0.0, o.y() * (0.85 / 2.232));
      const double a = 0.5 * 7.25, k = (8.1 - 0.85) / 7.25;
      return {M::deflection, {kPrismHz1, kPrismHz2}, rosette(a, k), 0.0, 0.0, lasers, 0.25};
    }
    case SensorModel::mid360:
      // Spinning head with a swept line of four lasers: parameters in kMid360 (spin_sweep()).
      return {M::spinning, {kMid360.spin_hz}, {}, 0.0, 0.0, {}, 0.3};
  }
  return model_for(SensorModel::horizon);
}

}  // namespace

ScanPattern::ScanPattern(SensorModel model, std::uint64_t seed) : spec_(&sensor_spec(model)) {
  const Model md = model_for(model);
  mapping_ = md.mapping;
  rotor_hz_ = md.rotor_hz;
  rotor_hz_.resize(std::min(rotor_hz_.size(), kMaxRotors));
  for (std::size_t r = 0; r < rotor_hz_.size(); ++r) {
    turns_per_point_.push_back(rotor_hz_[r] / spec_->point_rate);
    phase_.push_back(2.0 * std::numbers::pi * uniform01(seed, 0x5ca9ULL, r));
  }
  for (double p : phase_) phase_turns_.push_back(p / (2.0 * std::numbers::pi));
  for (const Term& t : md.terms) {
    const double pu = deg_to_rad(t.pu), pv = deg_to_rad(t.pv), au = deg_to_rad(t.au), av = deg_to_rad(t.av);
    terms_.push_back({t.rotor, t.harmonic, au * std::cos(pu), au * std::sin(pu), av * std::cos(pv), av * std::sin(pv)});
  }
  u0_ = deg_to_rad(md.u0);
  v0_ = deg_to_rad(md.v0);
  for (const Eigen::Vector2d& o : md.lasers) laser_offset_.push_back(o * (std::numbers::pi / 180.0));
  laser_offset_.resize(spec_->lasers, Eigen::Vector2d::Zero());
  overscan_deg_ = md.overscan_deg;
}

ScanPattern::ScanPattern(SensorModel model, std::shared_ptr<const Table> table)
    : spec_(&sensor_spec(model)), mapping_(Mapping::table), table_(std::move(table)) {
  if (!table_ || table_->empty()) throw std::invalid_argument("scan pattern: empty scan table");
}

TimeNs ScanPattern::time(std::int64_t index) const {
  return static_cast<TimeNs>(std::llround(static_cast<double>(index) * spec_->point_interval_ns()));
}

std::int64_t ScanPattern::first_index_at(TimeNs t) const {
  auto i = static_cast<std::int64_t>(std::floor(static_cast<double>(t) / spec_->point_interval_ns()));
  while (time(i) < t) ++i;
  while (i > 0 && time(i - 1) >= t) --i;
  return std::max<std::int64_t>(i, 0);
}

Eigen::Vector3d ScanPattern::direction(std::int64_t index) const {
  if (mapping_ == Mapping::table) {
    const auto n = static_cast<std::int64_t>(table_->size());
    return (*table_)[static_cast<std::size_t>(((index % n) + n) % n)];
  }
  const auto x = static_cast<double>(index);
  if (mapping_ == Mapping::spinning) return spin_sweep(index);
  // One sin/cos per rotor, from the phase in turns (reduced before the multiplication by 2 pi,
  // so long recordings keep full precision); harmonics follow by complex multiplication.
  std::array<double, kMaxRotors> rc{}, rs{};
  for (std::size_t r = 0; r < turns_per_point_.size(); ++r) {
    const SinCos sc = sincos_turns(turns_per_point_[r] * x + phase_turns_[r]);
    rc[r] = sc.c;
    rs[r] = sc.s;
  }
  const Eigen::Vector2d& off = laser_offset_[static_cast<std::size_t>(line(index))];
  double u = u0_ + off.x(), v = v0_ + off.y();
  for (const FastTerm& term : terms_) {
    const auto r = static_cast<std::size_t>(term.rotor);
    double c = rc[r], s = rs[r];
    for (int h = 1; h < term.harmonic; ++h) {
      const double cn = c * rc[r] - s * rs[r];
      s = s * rc[r] + c * rs[r];
      c = cn;
    }
    // a cos(theta + p) = a cos p cos theta - a sin p sin theta
    u += term.uc * c - term.us * s;
    v += term.vc * c - term.vs * s;
  }
  if (mapping_ == Mapping::deflection) {
    const double r = std::sqrt(u * u + v * v);
    if (r < 1e-12) return Eigen::Vector3d::UnitX();
    const SinCos sc = sincos_turns(r * kTurnsPerRad);
    const double sr = sc.s / r;
    return Eigen::Vector3d(sc.c, sr * u, sr * v);
  }
  const SinCos a = sincos_turns(u * kTurnsPerRad), e = sincos_turns(v * kTurnsPerRad);
  return Eigen::Vector3d(e.c * a.c, e.c * a.s, e.s);
}

Eigen::Vector3d ScanPattern::spin_sweep(std::int64_t index) const {
  const SpinSweepParams& p = kMid360;
  const auto x = static_cast<double>(index);
  // Sweep phase phi (turns) and its harmonics.
  const SinCos s1 = sincos_turns(x * (p.sweep_hz / spec_->point_rate));
  const double sin2 = 2.0 * s1.s * s1.c;
  const double cos3 = s1.c * (4.0 * s1.c * s1.c - 3.0);
  // Azimuth (turns, decreasing): the integral of spin_hz (1 + c1 cos phi + c2 cos 2 phi).
  const double k = p.spin_hz / (2.0 * std::numbers::pi * p.sweep_hz);
  double az = phase_turns_[0] - x * (p.spin_hz / spec_->point_rate) - k * (p.rate_c1 * s1.s + 0.5 * p.rate_c2 * sin2);
  az -= std::floor(az);
  const double el_centre = p.el_mid + p.el_c1 * s1.c + p.el_c3 * cos3;  // degrees
  // The laser's place on the line, whose angle from the horizontal turns with the azimuth.
  const SinCos psi = sincos_turns(az + p.psi_shift * (1.0 - s1.c) / 720.0);
  const double o = static_cast<double>(line(index)) - 0.5 * static_cast<double>(spec_->lasers - 1);
  const double el = el_centre + o * (p.step_el_mid + p.step_el_c1 * s1.c) * psi.s;
  const double across = o * p.step_across * psi.c;
  const SinCos ec = sincos_turns(el_centre / 360.0);
  const SinCos a = sincos_turns(az + across / (360.0 * ec.c)), e = sincos_turns(el / 360.0);
  return Eigen::Vector3d(e.c * a.c, e.c * a.s, e.s);
}

double fov_coverage(const ScanPattern& pattern, double duration_s, double cell_deg) {
  return fov_coverage_curve(pattern, {duration_s}, cell_deg).front();
}

std::vector<double> fov_coverage_curve(const ScanPattern& pattern, std::vector<double> durations_s, double cell_deg) {
  const SensorSpec& s = pattern.spec();
  const double el_lo = s.fov_v_min_deg, el_hi = s.fov_v_min_deg + s.fov_v_deg;
  const int rows = static_cast<int>(std::ceil((el_hi - el_lo) / cell_deg));
  // Row r spans elevations [el_lo + r cell, el_lo + (r+1) cell); its azimuth cells are
  // cell / cos(el) wide, so every cell covers about cell^2 of solid angle.
  std::vector<int> cols(rows), first(rows + 1, 0);
  for (int r = 0; r < rows; ++r) {
    const double el = el_lo + (r + 0.5) * cell_deg;
    cols[r] = std::max(1, static_cast<int>(std::floor(360.0 * std::cos(deg_to_rad(el)) / cell_deg)));
    first[r + 1] = first[r] + cols[r];
  }
  auto cell_dir = [&](int r, int c) {
    const double el = deg_to_rad(el_lo + (r + 0.5) * cell_deg);
    const double az = deg_to_rad(-180.0 + (c + 0.5) * 360.0 / cols[r]);
    return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  };
  // 0: outside the FoV, 1: inside and not yet hit, 2: hit.
  std::vector<std::uint8_t> state(static_cast<std::size_t>(first[rows]), 0);
  std::int64_t total = 0;
  // Non-spinning FoVs lie within +-fov_h / 2 of azimuth (circles and ellipses too, to well
  // under the margin), so only those columns need the in_fov test.
  const double az_half = s.spinning ? 180.0 : 0.5 * s.fov_h_deg + 1.0;
  for (int r = 0; r < rows; ++r) {
    const double width = 360.0 / cols[r];
    const int c_lo = std::max(0, static_cast<int>(std::floor((180.0 - az_half) / width)));
    const int c_hi = std::min(cols[r], static_cast<int>(std::ceil((180.0 + az_half) / width)));
    for (int c = c_lo; c < c_hi; ++c)
      if (s.in_fov(cell_dir(r, c))) {
        state[static_cast<std::size_t>(first[r] + c)] = 1;
        ++total;
      }
  }
  std::int64_t hit = 0;
  // One pass over the points, reading the coverage off at each duration (in increasing order).
  std::vector<std::size_t> order(durations_s.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return durations_s[a] < durations_s[b]; });
  std::vector<double> out(durations_s.size(), 0.0);
  std::int64_t i = 0;
  for (std::size_t k : order) {
    const auto n = static_cast<std::int64_t>(std::llround(durations_s[k] * s.point_rate));
    for (; i < n; ++i) {
      const Eigen::Vector3d d = pattern.direction(i);
      const double el = rad_to_deg(std::asin(std::clamp(d.z(), -1.0, 1.0)));
      const auto r = static_cast<int>(std::floor((el - el_lo) / cell_deg));
      if (r < 0 || r >= rows) continue;
      const double az = rad_to_deg(std::atan2(d.y(), d.x()));
      const int c = std::clamp(static_cast<int>(std::floor((az + 180.0) / 360.0 * cols[r])), 0, cols[r] - 1);
      std::uint8_t& st = state[static_cast<std::size_t>(first[r] + c)];
      if (st == 1) {
        st = 2;
        ++hit;
      }
    }
    out[k] = total > 0 ? static_cast<double>(hit) / static_cast<double>(total) : 0.0;
  }
  return out;
}

}  // namespace mavtrack
