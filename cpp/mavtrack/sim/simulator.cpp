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
enum : std::uint64_t { kRangeNoise = 0, kAngleNoise = 1, kDetect = 7, kDetectLater = 32 };

}  // namespace

Simulator::Simulator(const Scenario& scenario, SimulatorOptions options)
    : scenario_(scenario), options_(options), pattern_(make_scan_pattern(scenario.sensor, scenario.seed)) {
  const SensorSpec& spec = pattern_.spec();
  range_noise_ = scenario.sensor.range_noise.value_or(spec.range_noise);
  // Detection limit from the data sheet: a 10 % Lambertian target at normal incidence is seen up
  // to range_at_10pct, and the returned energy falls with reflectivity * cos(incidence) / r^2.
  energy_threshold_ = 0.1 / (spec.range_at_10pct * spec.range_at_10pct);
  max_range_ = spec.range_at_10pct * std::sqrt(10.0);  // a 100 % target
  end_ = s_to_ns(scenario.duration);
  yaw_.push_back({0, 0.0, 0.0});
  const SensorPose& pose = scenario.sensor.pose;
  mount_rotation_ = rotation_from_rpy(pose.roll, pose.pitch, pose.yaw);
  for (const Box& b : scenario.scene.boxes)
    boxes_.push_back({b.center, 0.5 * b.size, std::cos(b.yaw), std::sin(b.yaw), b.reflectivity});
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
  if (t >= yaw_.back().t0) return yaw_.back().yaw0 + yaw_.back().rate * ns_to_s(t - yaw_.back().t0);
  auto it = std::upper_bound(yaw_.begin(), yaw_.end(), t, [](TimeNs a, const YawSegment& s) { return a < s.t0; });
  const YawSegment& s = it == yaw_.begin() ? yaw_.front() : *(it - 1);
  return s.yaw0 + s.rate * ns_to_s(t - s.t0);
}

Eigen::Isometry3d Simulator::sensor_to_world(TimeNs t) const { return scenario_.sensor.pose.to_world(robot_yaw(t)); }

void Simulator::prepare(TimeNs t) const {
  // Moving objects are linearised over one chunk (~0.4 ms): position p0 + v (t - t0), heading
  // held. The error is below a micrometre for any drone acceleration.
  const double t_s = ns_to_s(t);
  objects_.clear();
  auto add = [&](const MovingObject& obj) {
    if (obj.trajectory.empty()) return;
    ObjectState o;
    o.object = &obj;
    o.t0 = t_s;
    o.p0 = obj.trajectory.position(t_s);
    o.v = obj.trajectory.velocity(t_s);
    o.world_to_body = Eigen::AngleAxisd(-obj.yaw(t_s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    o.radius = obj.shape.bounding_radius();
    objects_.push_back(o);
  };
  add(scenario_.target);
  for (const MovingObject& d : scenario_.distractors) add(d);
}

std::optional<Hit> Simulator::intersect_scene(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  std::optional<Hit> best;
  const Scene& scene = scenario_.scene;
  if (scene.ground_z && std::abs(d.z()) > 1e-9) {
    const double t = (*scene.ground_z - o.z()) / d.z();
    if (t > 1e-9 && t < max_range_) best = Hit{t, std::abs(d.z()), scene.ground_reflectivity};
  }
  for (const PreparedBox& b : boxes_) {
    // Slab test in the box frame (rotation cached per box).
    const Eigen::Vector3d r = o - b.center;
    const Eigen::Vector3d ob(b.c * r.x() + b.s * r.y(), -b.s * r.x() + b.c * r.y(), r.z());
    const Eigen::Vector3d db(b.c * d.x() + b.s * d.y(), -b.s * d.x() + b.c * d.y(), d.z());
    double t_near = -1e300, t_far = best ? best->range : max_range_;
    int axis = 0;
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (std::abs(db[a]) < 1e-12) {
        miss = std::abs(ob[a]) > b.half[a];
        continue;
      }
      const double inv = 1.0 / db[a];
      double t1 = (-b.half[a] - ob[a]) * inv, t2 = (b.half[a] - ob[a]) * inv;
      if (t1 > t2) std::swap(t1, t2);
      if (t1 > t_near) {
        t_near = t1;
        axis = a;
      }
      t_far = std::min(t_far, t2);
      miss = t_near > t_far;
    }
    if (!miss && t_near > 1e-9) best = Hit{t_near, std::abs(db[axis]), b.reflectivity};
  }
  return best;
}

Point Simulator::simulate_point(std::int64_t index) const {
  prepare(pattern_.time(index));
  return render(index);
}

Point Simulator::render(std::int64_t index) const {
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
  const Eigen::Vector2d jitter = normal_pair(seed, uidx, kAngleNoise);
  const Eigen::Vector3d beam = (nominal + sa * jitter.x() * e1 + sa * jitter.y() * e2).normalized();

  const double yaw = robot_yaw(out.t);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d Rz;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  const Eigen::Matrix3d R = Rz * mount_rotation_;
  const Eigen::Vector3d& origin = scenario_.sensor.pose.position;
  const Eigen::Vector3d dir = R * beam;
  const double t_s = ns_to_s(out.t);

  // Moving objects whose bounding sphere (grown by the beam footprint) the beam passes.
  const double div = deg_to_rad(std::max(spec.beam_div_h_deg, spec.beam_div_v_deg));
  struct Near {
    const ObjectState* state;
    Eigen::Vector3d origin_body;  // beam origin in the body frame
  };
  std::array<Near, 8> near{};
  int n_near = 0;
  for (const ObjectState& o : objects_) {
    const Eigen::Vector3d c = o.p0 + (t_s - o.t0) * o.v;
    const Eigen::Vector3d oc = c - origin;
    const double along = oc.dot(dir);
    if (along <= 0) continue;
    if ((oc - along * dir).norm() > o.radius + 0.5 * div * along + 1e-3) continue;
    if (n_near == static_cast<int>(near.size())) break;
    near[n_near++] = {&o, o.world_to_body * (origin - c)};
  }

  auto cast = [&](const Eigen::Vector3d& d) -> std::optional<Hit> {
    std::optional<Hit> best = intersect_scene(origin, d);
    for (int k = 0; k < n_near; ++k) {
      auto h = near[k].state->object->shape.intersect(near[k].origin_body, near[k].state->world_to_body * d);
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
    const Eigen::Vector3d ey = R * nominal.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d ez = R * nominal.cross(nominal.cross(Eigen::Vector3d::UnitZ())).normalized();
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

  // Merge echoes closer than the pulse length into groups; each group is detected on its own
  // energy. First-return mode (the Livox factory setting) reports the nearest detected group, so a
  // dark MAV in front of a bright wall still returns; strongest-return mode the strongest one.
  std::sort(echoes.begin(), echoes.begin() + n_echo, [](const Echo& a, const Echo& b) { return a.range < b.range; });
  const bool first = scenario_.sensor.return_mode == ReturnMode::first;
  double best_e = 0, best_r = 0, best_refl = 0;
  int group = 0;
  for (int k = 0; k < n_echo; ++group) {
    double e = 0, er = 0, erefl = 0;
    int j = k;
    while (j < n_echo && echoes[j].range - echoes[k].range < options_.echo_merge_distance) {
      const double ej = echoes[j].energy / (echoes[j].range * echoes[j].range);
      e += ej;
      er += ej * echoes[j].range;
      erefl += ej * echoes[j].reflectivity;
      ++j;
    }
    k = j;
    if (e <= best_e || er / e < spec.min_range) continue;
    // Detection probability rises smoothly around the data-sheet limit: logistic in log energy
    // with a 10 % width, i.e. 1 / (1 + (threshold / energy)^10).
    const double q = energy_threshold_ / e, q2 = q * q, q4 = q2 * q2, q10 = q4 * q4 * q2;
    if (uniform01(seed, uidx, group == 0 ? kDetect : kDetectLater + group) >= 1.0 / (1.0 + q10)) continue;
    best_e = e;
    best_r = er / e;
    best_refl = erefl / e;
    if (first) break;
  }
  if (best_e <= 0) return out;  // (0,0,0): no return
  const double range = best_r + range_noise_ * normal01(seed, uidx, kRangeNoise);
  out.xyz = (nominal * range).cast<float>();
  out.intensity = static_cast<float>(std::clamp(std::round(best_refl * 150.0), 0.0, 150.0));
  return out;
}

bool Simulator::next(PointChunk& chunk) {
  chunk.points.clear();
  bool prepared = false;
  while (static_cast<int>(chunk.points.size()) < options_.chunk_points) {
    if (pattern_.time(next_index_) >= end_) break;
    if (chunk.points.empty() && !prepared) {
      prepare(pattern_.time(next_index_));
      prepared = true;
    }
    Point p = render(next_index_++);
    if (!p.is_no_return() || scenario_.sensor.emit_no_returns) chunk.points.push_back(p);
  }
  return !chunk.points.empty();
}

}  // namespace mavtrack
