#include "mavtrack/sim/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "mavtrack/core/random.hpp"

namespace mavtrack {
namespace {

struct Echo {
  double range, energy, reflectivity;
};

// Draw indices of the counter-based random streams.
enum : std::uint64_t { kRangeNoise = 0, kAngleNoiseA = 1, kAngleNoiseB = 2, kDetect = 7 };

}  // namespace

Simulator::Simulator(const Scenario& scenario, SimulatorOptions options)
    : scenario_(scenario), options_(options), pattern_(scenario.sensor.model, scenario.seed) {
  const SensorSpec& spec = pattern_.spec();
  range_noise_ = scenario.sensor.range_noise.value_or(spec.range_noise);
  // Detection limit from the data sheet: a 10 % Lambertian target at normal incidence is seen up
  // to range_at_10pct, and the returned energy falls with reflectivity * cos(incidence) / r^2.
  energy_threshold_ = 0.1 / (spec.range_at_10pct * spec.range_at_10pct);
  max_range_ = spec.range_at_10pct * std::sqrt(10.0);  // a 100 % target
  end_ = s_to_ns(scenario.duration);
  yaw_.push_back({0, 0.0, 0.0});
}

TimeNs Simulator::now() const { return pattern_.time(next_index_); }

void Simulator::command_yaw_rate(double rate) {
  const TimeNs t = now();
  const double y = robot_yaw(t);
  if (yaw_.back().t0 == t)
    yaw_.back() = {t, y, rate};
  else
    yaw_.push_back({t, y, rate});
}

double Simulator::robot_yaw(TimeNs t) const {
  auto it = std::upper_bound(yaw_.begin(), yaw_.end(), t, [](TimeNs a, const YawSegment& s) { return a < s.t0; });
  const YawSegment& s = it == yaw_.begin() ? yaw_.front() : *(it - 1);
  return s.yaw0 + s.rate * ns_to_s(t - s.t0);
}

Eigen::Isometry3d Simulator::sensor_to_world(TimeNs t) const {
  return scenario_.sensor.pose.to_world(robot_yaw(t));
}

Point Simulator::simulate_point(std::int64_t index) const {
  const SensorSpec& spec = pattern_.spec();
  const std::uint64_t seed = scenario_.seed;
  const auto uidx = static_cast<std::uint64_t>(index);
  Point out;
  out.t = pattern_.time(index);
  out.line = static_cast<std::uint8_t>(pattern_.line(index));
  const Eigen::Vector3d nominal = pattern_.direction(index);
  // The beam leaves along the nominal direction plus pointing jitter; the sensor reports the
  // nominal direction times the measured range.
  const double sa = deg_to_rad(spec.angular_noise_deg);
  const Eigen::Vector3d up = std::abs(nominal.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = nominal.cross(up).normalized(), e2 = nominal.cross(e1);
  const Eigen::Vector3d beam =
      (nominal + sa * normal01(seed, uidx, kAngleNoiseA) * e1 + sa * normal01(seed, uidx, kAngleNoiseB) * e2)
          .normalized();

  const Eigen::Isometry3d T = sensor_to_world(out.t);
  const Eigen::Vector3d origin = T.translation();
  const Eigen::Vector3d dir = T.linear() * beam;
  const double t_s = ns_to_s(out.t);

  // Moving objects whose bounding sphere (grown by the beam footprint) the beam passes.
  const double div = deg_to_rad(std::max(spec.beam_div_h_deg, spec.beam_div_v_deg));
  struct Near {
    const MovingObject* object;
    Eigen::Isometry3d world_to_body;
  };
  std::array<Near, 8> near{};
  int n_near = 0;
  auto consider = [&](const MovingObject& obj) {
    if (obj.trajectory.empty()) return;
    const Eigen::Vector3d c = obj.trajectory.position(t_s);
    const Eigen::Vector3d oc = c - origin;
    const double along = oc.dot(dir);
    if (along <= 0) return;
    const double miss = (oc - along * dir).norm();
    if (miss > obj.shape.bounding_radius() + 0.5 * div * along + 1e-3) return;
    if (n_near == static_cast<int>(near.size())) return;
    Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
    body.linear() = Eigen::AngleAxisd(obj.yaw(t_s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    body.translation() = c;
    near[n_near++] = {&obj, body.inverse()};
  };
  consider(scenario_.target);
  for (const MovingObject& d : scenario_.distractors) consider(d);

  auto cast = [&](const Eigen::Vector3d& d) -> std::optional<Hit> {
    std::optional<Hit> best = scenario_.scene.intersect(origin, d, max_range_);
    for (int k = 0; k < n_near; ++k) {
      const Eigen::Isometry3d& W = near[k].world_to_body;
      auto h = near[k].object->shape.intersect(W * origin, W.linear() * d);
      if (h && h->range < max_range_ && (!best || h->range < best->range)) best = h;
    }
    return best;
  };

  // Echoes: one ray far from moving objects; near them, sub-rays across the elliptical footprint
  // with Gaussian weights (edges of the beam carry less energy).
  std::array<Echo, 32> echoes{};
  int n_echo = 0;
  if (n_near == 0 || options_.footprint_rays <= 1) {
    if (auto h = cast(dir)) echoes[n_echo++] = {h->range, h->reflectivity * h->cos_incidence, h->reflectivity};
  } else {
    const Eigen::Vector3d ey = T.linear() * nominal.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d ez = T.linear() * nominal.cross(nominal.cross(Eigen::Vector3d::UnitZ())).normalized();
    const double hh = 0.5 * deg_to_rad(spec.beam_div_h_deg), hv = 0.5 * deg_to_rad(spec.beam_div_v_deg);
    const int n = std::min<int>(options_.footprint_rays, 31);
    double wsum = 0;
    for (int k = 0; k < n; ++k) {
      // Sub-rays on a golden-angle spiral over the unit disc, stretched to the footprint.
      const double r = std::sqrt((k + 0.5) / n), a = k * 2.399963229728653;
      const double u = r * std::cos(a), v = r * std::sin(a);
      const double w = std::exp(-2.0 * r * r);  // 1/e^2 beam edge at the footprint boundary
      wsum += w;
      const Eigen::Vector3d d = (dir + u * hh * ey + v * hv * ez).normalized();
      if (auto h = cast(d)) echoes[n_echo++] = {h->range, w * h->reflectivity * h->cos_incidence, h->reflectivity};
    }
    for (int k = 0; k < n_echo; ++k) echoes[k].energy /= wsum;
  }

  // Merge echoes closer than the pulse length, keep the strongest group (single-return mode).
  std::sort(echoes.begin(), echoes.begin() + n_echo, [](const Echo& a, const Echo& b) { return a.range < b.range; });
  double best_e = 0, best_r = 0, best_refl = 0;
  for (int k = 0; k < n_echo;) {
    double e = 0, er = 0, erefl = 0;
    int j = k;
    while (j < n_echo && echoes[j].range - echoes[k].range < options_.echo_merge_distance) {
      const double ej = echoes[j].energy / (echoes[j].range * echoes[j].range);
      e += ej;
      er += ej * echoes[j].range;
      erefl += ej * echoes[j].reflectivity;
      ++j;
    }
    if (e > best_e) {
      best_e = e;
      best_r = er / e;
      best_refl = erefl / e;
    }
    k = j;
  }
  // Detection probability rises smoothly around the data-sheet limit (log-energy logistic).
  const bool detected =
      best_e > 0 && best_r >= spec.min_range &&
      uniform01(seed, uidx, kDetect) < 1.0 / (1.0 + std::exp(-std::log(best_e / energy_threshold_) / 0.1));
  if (!detected) return out;  // (0,0,0): no return
  const double range = best_r + range_noise_ * normal01(seed, uidx, kRangeNoise);
  out.xyz = (nominal * range).cast<float>();
  out.intensity = static_cast<float>(std::clamp(std::round(best_refl * 150.0), 0.0, 150.0));
  return out;
}

bool Simulator::next(PointChunk& chunk) {
  chunk.points.clear();
  while (static_cast<int>(chunk.points.size()) < options_.chunk_points) {
    if (pattern_.time(next_index_) >= end_) break;
    Point p = simulate_point(next_index_++);
    if (!p.is_no_return() || scenario_.sensor.emit_no_returns) chunk.points.push_back(p);
  }
  return !chunk.points.empty();
}

}  // namespace mavtrack
