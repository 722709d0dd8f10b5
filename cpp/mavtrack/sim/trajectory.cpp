#include "mavtrack/sim/trajectory.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "mavtrack/core/hermite.hpp"
#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {

constexpr double kSamplePeriod = 0.01;  // 100 Hz, as motion capture delivers
// Longest trajectory built: 360 k samples. Longer ones come from absurd inputs (a line to 1e99 m,
// a speed of 1e-9 m/s, mocap time stamps in the wrong unit) and would exhaust memory.
constexpr double kMaxDurationS = 3600.0;

void require(bool ok, const char* what);

/// Samples in [0, T] at kSamplePeriod; rejects non-finite and over-long durations.
int sample_count(double T, const char* what) {
  require(std::isfinite(T) && T <= kMaxDurationS, what);
  return std::max(1, static_cast<int>(std::ceil(T / kSamplePeriod)));
}

/// Samples a motion given by a velocity function v(t) on [0, T] starting at p0: positions are
/// integrated with fine trapezoid steps, stored every kSamplePeriod.
Trajectory integrate_velocity(const Eigen::Vector3d& p0, double T, const std::function<Eigen::Vector3d(double)>& vel) {
  constexpr int kSub = 100;
  const int n = sample_count(T, "trajectory: longer than one hour (3600 s)");
  const double h = T / n;
  std::vector<double> ts{0.0};
  std::vector<Eigen::Vector3d> ps{p0}, vs{vel(0.0)};
  Eigen::Vector3d p = p0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kSub; ++k) {
      const double a = i * h + k * h / kSub, b = a + h / kSub;
      p += 0.5 * (vel(a) + vel(b)) * (h / kSub);
    }
    ts.push_back((i + 1) * h);
    ps.push_back(p);
    vs.push_back(vel((i + 1) * h));
  }
  return Trajectory(std::move(ts), std::move(ps), std::move(vs));
}

/// Samples a closed planar curve c(phi), phi in [0, 2 pi), at constant speed along its length.
Trajectory constant_speed_curve(const std::function<Eigen::Vector3d(double)>& curve, double speed, double revolutions) {
  constexpr int kFine = 20000;
  std::vector<double> phi(kFine + 1), s(kFine + 1, 0.0);
  for (int i = 0; i <= kFine; ++i) {
    phi[i] = 2.0 * std::numbers::pi * i / kFine;
    if (i > 0) s[i] = s[i - 1] + (curve(phi[i]) - curve(phi[i - 1])).norm();
  }
  const double lap = s.back();
  const double T = revolutions * lap / speed;
  auto at = [&](double dist) {
    const double laps = std::floor(dist / lap);
    const double rem = dist - laps * lap;
    const auto it = std::upper_bound(s.begin(), s.end(), rem);
    const std::size_t j = std::clamp<std::size_t>(it - s.begin(), 1, kFine);
    const double f = (rem - s[j - 1]) / std::max(1e-12, s[j] - s[j - 1]);
    return phi[j - 1] + f * (phi[j] - phi[j - 1]);
  };
  const int n = sample_count(T, "trajectory: longer than one hour (3600 s)");
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps, vs;
  for (int i = 0; i <= n; ++i) {
    const double t = T * i / n;
    const double ph = at(speed * t);
    const double dph = 1e-5;
    Eigen::Vector3d tangent = (curve(ph + dph) - curve(ph - dph)).normalized();
    ts.push_back(t);
    ps.push_back(curve(ph));
    vs.push_back(speed * tangent);
  }
  return Trajectory(std::move(ts), std::move(ps), std::move(vs));
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

Trajectory::Trajectory(std::vector<double> t, std::vector<Eigen::Vector3d> p, std::vector<Eigen::Vector3d> v)
    : t_(std::move(t)), p_(std::move(p)), v_(std::move(v)) {
  require(!t_.empty() && t_.size() == p_.size() && t_.size() == v_.size(), "trajectory: sample count mismatch");
  for (std::size_t i = 1; i < t_.size(); ++i) require(t_[i] > t_[i - 1], "trajectory: times must increase");
  compute_yaw();
}

std::size_t Trajectory::segment(double t) const {
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  return std::clamp<std::size_t>(it - t_.begin(), 1, t_.size() - 1) - 1;
}

Eigen::Vector3d Trajectory::position(double t) const {
  if (t_.size() == 1 || t <= t_.front()) return p_.front();
  if (t >= t_.back()) return p_.back();
  const std::size_t i = segment(t);
  const double h = t_[i + 1] - t_[i];
  return hermite_position(p_[i], v_[i], p_[i + 1], v_[i + 1], h, (t - t_[i]) / h);
}

Eigen::Vector3d Trajectory::velocity(double t) const {
  if (t_.size() == 1 || t < t_.front() || t > t_.back()) return Eigen::Vector3d::Zero();
  const std::size_t i = segment(t);
  const double h = t_[i + 1] - t_[i];
  return hermite_velocity(p_[i], v_[i], p_[i + 1], v_[i + 1], h, (t - t_[i]) / h);
}

double Trajectory::yaw(double t) const {
  if (t_.size() == 1 || t <= t_.front()) return yaw_.front();
  if (t >= t_.back()) return yaw_.back();
  const std::size_t i = segment(t);
  const double s = (t - t_[i]) / (t_[i + 1] - t_[i]);
  return wrap_angle(yaw_[i] + s * (yaw_[i + 1] - yaw_[i]));
}

bool Trajectory::available(double t) const {
  if (t < t_.front() || t > t_.back()) return false;
  return std::none_of(gaps_.begin(), gaps_.end(), [t](const auto& g) { return t > g.first && t < g.second; });
}

void Trajectory::translate(const Eigen::Vector3d& offset) {
  for (auto& p : p_) p += offset;
}

void Trajectory::retime(double t0) {
  const double shift = t0 - t_.front();
  for (auto& t : t_) t += shift;
  for (auto& g : gaps_) {
    g.first += shift;
    g.second += shift;
  }
}

void Trajectory::compute_yaw() {
  // Heading follows the horizontal flight direction; below 0.2 m/s (hovering, standing on the
  // ground) the last heading is held. Unwrapped so that interpolation never spins.
  constexpr double kMinSpeed = 0.2;
  yaw_.assign(t_.size(), 0.0);
  std::size_t first = 0;
  while (first < v_.size() && v_[first].head<2>().norm() < kMinSpeed) ++first;
  double last = first < v_.size() ? std::atan2(v_[first].y(), v_[first].x()) : 0.0;
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (v_[i].head<2>().norm() >= kMinSpeed) {
      const double y = std::atan2(v_[i].y(), v_[i].x());
      last += wrap_angle(y - last);
    }
    yaw_[i] = last;
  }
}

Trajectory make_line(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double speed, double duration,
                     double accel) {
  require(speed > 0 && accel > 0, "line: speed and acceleration must be positive");
  const double L = (to - from).norm();
  const Eigen::Vector3d dir = L > 0 ? Eigen::Vector3d((to - from) / L) : Eigen::Vector3d::UnitX();
  // Trapezoidal speed profile (triangular when the line is too short to reach `speed`).
  const double vmax = std::min(speed, std::sqrt(accel * L));
  const double t_ramp = vmax / accel;
  const double t_cruise = vmax > 0 ? (L - vmax * t_ramp) / vmax : 0.0;
  const double t_move = 2 * t_ramp + t_cruise;
  const double T = std::max(t_move, duration);
  auto vel = [=](double t) -> Eigen::Vector3d {
    double v;
    if (t < t_ramp)
      v = accel * t;
    else if (t < t_ramp + t_cruise)
      v = vmax;
    else if (t < t_move)
      v = vmax - accel * (t - t_ramp - t_cruise);
    else
      v = 0;
    return std::max(0.0, v) * dir;
  };
  return integrate_velocity(from, std::max(T, kSamplePeriod), vel);
}

Trajectory make_circle(const Eigen::Vector3d& center, double radius, double speed, double revolutions) {
  require(radius > 0 && speed > 0 && revolutions > 0, "circle: radius, speed and revolutions must be positive");
  return constant_speed_curve(
      [=](double ph) { return Eigen::Vector3d(center + radius * Eigen::Vector3d(std::cos(ph), std::sin(ph), 0)); },
      speed, revolutions);
}

Trajectory make_figure8(const Eigen::Vector3d& center, double radius, double speed, double revolutions) {
  require(radius > 0 && speed > 0 && revolutions > 0, "figure8: radius, speed and revolutions must be positive");
  return constant_speed_curve(
      [=](double ph) {
        return Eigen::Vector3d(center + Eigen::Vector3d(radius * std::sin(ph), 0.5 * radius * std::sin(2 * ph), 0));
      },
      speed, revolutions);
}

Trajectory make_waypoints(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& speeds, double accel) {
  require(points.size() >= 2, "waypoints: at least two points");
  const std::size_t nseg = points.size() - 1;
  require(speeds.size() == 1 || speeds.size() == nseg, "waypoints: one speed, or one per segment");
  require(accel > 0, "waypoints: acceleration must be positive");
  // Constant-velocity segments joined by parabolic blends centred on the waypoint times.
  std::vector<Eigen::Vector3d> vseg(nseg);
  std::vector<double> tw(points.size(), 0.0);  // nominal time at each waypoint
  for (std::size_t i = 0; i < nseg; ++i) {
    const double sp = speeds.size() == 1 ? speeds[0] : speeds[i];
    require(sp > 0, "waypoints: speeds must be positive");
    const Eigen::Vector3d d = points[i + 1] - points[i];
    require(d.norm() > 0, "waypoints: consecutive points must differ");
    vseg[i] = sp * d.normalized();
    tw[i + 1] = tw[i] + d.norm() / sp;
  }
  // Blend k changes the velocity from vin(k) to vout(k) around tw[k].
  auto vin = [&](std::size_t k) { return k == 0 ? Eigen::Vector3d::Zero() : vseg[k - 1]; };
  auto vout = [&](std::size_t k) { return k == nseg ? Eigen::Vector3d::Zero() : vseg[k]; };
  std::vector<double> tau(points.size());
  for (std::size_t k = 0; k <= nseg; ++k) {
    double t = (vout(k) - vin(k)).norm() / accel;
    if (k > 0) t = std::min(t, tw[k] - tw[k - 1]);
    if (k < nseg) t = std::min(t, tw[k + 1] - tw[k]);
    tau[k] = t;
  }
  const double t0 = -0.5 * tau[0];
  auto vel = [&](double tt) -> Eigen::Vector3d {
    const double t = tt + t0;
    for (std::size_t k = 0; k <= nseg; ++k) {
      if (std::abs(t - tw[k]) < 0.5 * tau[k] && tau[k] > 0) {
        const double f = (t - (tw[k] - 0.5 * tau[k])) / tau[k];
        return vin(k) + f * (vout(k) - vin(k));
      }
    }
    if (t <= tw[0]) return Eigen::Vector3d::Zero();
    if (t >= tw[nseg]) return Eigen::Vector3d::Zero();
    const std::size_t i = std::upper_bound(tw.begin(), tw.end(), t) - tw.begin() - 1;
    return vseg[std::min(i, nseg - 1)];
  };
  const double T = tw[nseg] + 0.5 * tau[nseg] - t0;
  return integrate_velocity(points[0], T, vel);
}

Trajectory make_from_mocap(const std::vector<double>& t_in, const std::vector<Eigen::Vector3d>& p_in,
                           const MocapCleaning& opt) {
  require(t_in.size() == p_in.size(), "mocap: time and position counts differ");
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < t_in.size(); ++i)
    if (std::isfinite(t_in[i]) && p_in[i].allFinite()) order.push_back(i);
  require(order.size() >= 2, "mocap: fewer than two valid samples");
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return t_in[a] < t_in[b]; });

  // Nominal sample period: the median positive spacing (time stamps are bunched by the recorder).
  std::vector<double> dts;
  for (std::size_t k = 1; k < order.size(); ++k) {
    const double dt = t_in[order[k]] - t_in[order[k - 1]];
    if (dt > 0) dts.push_back(dt);
  }
  require(!dts.empty(), "mocap: all samples share one time stamp");
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double period = dts[dts.size() / 2];

  // Glitches: a jump from the last accepted sample faster than max_speed. A long run of
  // rejections means the anchor itself was the glitch: restart from the current sample.
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps;
  int streak = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double t = t_in[order[k]];
    const Eigen::Vector3d& p = p_in[order[k]];
    if (!ts.empty()) {
      const double dt = std::max(t - ts.back(), period);
      if ((p - ps.back()).norm() > opt.max_speed * dt + 0.01 && streak < 10) {
        ++streak;
        continue;
      }
      if (streak >= 10) {  // the anchor was wrong: drop it
        ts.pop_back();
        ps.pop_back();
      }
    }
    streak = 0;
    ts.push_back(t);
    ps.push_back(p);
  }
  require(ts.size() >= 2, "mocap: fewer than two samples after glitch removal");

  // Stale samples: a recorder that has stalled delivers its first sample late, stamped with its
  // arrival time. Such a sample is slower than the speed test catches but lies off the line
  // through its neighbours (leave-one-out linear fit over the smoothing window, same side of any
  // hole): drop it before it bends the velocity at the hole's edge.
  {
    const double h = 2.0 * opt.smoothing;
    std::vector<char> keep(ts.size(), 1);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      double sw = 0, st = 0, stt = 0;
      Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
      auto add = [&](std::size_t j) {
        const double d = ts[j] - ts[i];
        sw += 1;
        st += d;
        stt += d * d;
        sp += ps[j];
        stp += d * ps[j];
      };
      for (std::size_t j = i; j-- > 0 && ts[i] - ts[j] <= h && ts[j + 1] - ts[j] <= opt.max_gap;) add(j);
      for (std::size_t j = i + 1; j < ts.size() && ts[j] - ts[i] <= h && ts[j] - ts[j - 1] <= opt.max_gap; ++j) add(j);
      const double det = sw * stt - st * st;
      if (sw < 3 || det <= 0.01 * sw * sw * h * h) continue;  // too few or bunched neighbours
      const Eigen::Vector3d at_i = (stt * sp - st * stp) / det;
      if ((ps[i] - at_i).norm() > opt.outlier_distance) keep[i] = 0;
    }
    std::size_t w = 0;
    for (std::size_t i = 0; i < ts.size(); ++i)
      if (keep[i]) {
        ts[w] = ts[i];
        ps[w] = ps[i];
        ++w;
      }
    ts.resize(w);
    ps.resize(w);
  }
  require(ts.size() >= 2, "mocap: fewer than two samples after glitch removal");

  // Gaps split the samples into pieces; each piece is smoothed on its own.
  struct Piece {
    std::size_t a, b;  // [a, b)
  };
  std::vector<Piece> pieces;
  std::size_t a = 0;
  for (std::size_t i = 1; i <= ts.size(); ++i) {
    if (i == ts.size() || ts[i] - ts[i - 1] > opt.max_gap) {
      pieces.push_back({a, i});
      a = i;
    }
  }
  // Local linear regression (triangular kernel) at time tq over samples [pa, pb).
  auto fit = [&](double tq, std::size_t pa, std::size_t pb, Eigen::Vector3d& pos, Eigen::Vector3d& vel, int attempts,
                 double h) {
    for (int attempt = 0; attempt < attempts; ++attempt, h *= 2) {
      const auto lo = std::lower_bound(ts.begin() + pa, ts.begin() + pb, tq - h) - ts.begin();
      const auto hi = std::upper_bound(ts.begin() + pa, ts.begin() + pb, tq + h) - ts.begin();
      double sw = 0, st = 0, stt = 0;
      Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
      for (auto i = lo; i < hi; ++i) {
        const double d = ts[i] - tq, w = 1.0 - std::abs(d) / (h * 1.0001);
        sw += w;
        st += w * d;
        stt += w * d * d;
        sp += w * ps[i];
        stp += w * d * ps[i];
      }
      const double det = sw * stt - st * st;
      // The stamps come in bursts (pairs microseconds apart): a window whose samples bunch in
      // time makes the slope ill-conditioned and the fit shoots off, so demand a real spread.
      if (hi - lo >= 3 && det > 0.01 * sw * sw * h * h) {
        pos = (stt * sp - st * stp) / det;
        vel = (sw * stp - st * sp) / det;
        return true;
      }
    }
    pos = ps[pa];
    vel.setZero();
    return false;
  };
  std::vector<double> out_t;
  std::vector<Eigen::Vector3d> out_p, out_v;
  Trajectory result;
  std::vector<std::pair<double, double>> gaps;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& pc = pieces[k];
    const double t_begin = ts[pc.a], t_end = ts[pc.b - 1];
    require(t_end - t_begin <= kMaxDurationS, "mocap: a flight longer than one hour (3600 s)");
    const int n = std::max(0, static_cast<int>(std::floor((t_end - t_begin) / kSamplePeriod)));
    for (int i = 0; i <= n; ++i) {
      const double tq = (i == n) ? t_end : t_begin + i * kSamplePeriod;
      if (!out_t.empty() && tq <= out_t.back() + 1e-6) continue;
      Eigen::Vector3d pos, vel;
      // Inside a short hole (< max_gap) a widened window would jump between bandwidths and
      // extrapolate: leave the hole to the Hermite segment between its edges instead.
      const bool edge = i == 0 || i == n;
      if (!fit(tq, pc.a, pc.b, pos, vel, edge ? 8 : 2, opt.smoothing) && !edge) continue;
      // The velocity at the edge of a hole shapes the whole Hermite segment across it: a few
      // samples of a recorder that has just stalled (late, stale positions) would make it shoot
      // off, so it comes from the wider edge window.
      const bool hole_edge = (i == 0 && k > 0) || (i == n && k + 1 < pieces.size());
      Eigen::Vector3d p_wide, v_wide;
      if (hole_edge && fit(tq, pc.a, pc.b, p_wide, v_wide, 4, opt.edge_window)) vel = v_wide;
      out_t.push_back(tq);
      out_p.push_back(pos);
      out_v.push_back(vel);
    }
    if (k + 1 < pieces.size()) gaps.emplace_back(t_end, ts[pieces[k + 1].a]);
  }
  const double t0 = out_t.front();
  for (double& t : out_t) t -= t0;
  Trajectory traj(std::move(out_t), std::move(out_p), std::move(out_v));
  for (const auto& g : gaps) traj.add_gap(g.first - t0, g.second - t0);
  return traj;
}

}  // namespace mavtrack
