#include "mavtrack/eval/validation_study.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "mavtrack/core/random.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/density_model.hpp"

namespace mavtrack {
namespace {

constexpr double kGroundZ = -1.0;               // the sensor at the origin, 1 m above the floor
constexpr double kPreRoll = 0.5;                // s of flight before the window (the simulator starts at t = 0)
constexpr double kCorridor = 0.45;              // m: beams farther than this from every state are not simulated
constexpr int kPlacementTries = 24;             // random placements tried before a case counts as out of view
constexpr double kMinDistance = 1.0;            // m: the sensors' blind zone and then some
constexpr double kMinHeight = kGroundZ + 0.45;  // m: lowest state (climbing and descending paths)

// Draw `k` of a case: independent of the order in which cases run.
double draw(const ValidationCase& c, std::uint64_t k) {
  std::uint64_t h = splitmix64(c.seed);
  h = splitmix64(h ^ static_cast<std::uint64_t>(c.cls));
  h = splitmix64(h ^ static_cast<std::uint64_t>(c.sensor));
  h = splitmix64(h ^ static_cast<std::uint64_t>(std::llround(c.distance * 1000)));
  h = splitmix64(h ^ static_cast<std::uint64_t>(std::llround(c.speed * 1000)));
  return uniform01(h, 0, k);
}

double symmetric(const ValidationCase& c, std::uint64_t k) { return 2.0 * draw(c, k) - 1.0; }

Eigen::Vector3d rotate_z(const Eigen::Vector3d& p, double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * p;
}

// A constant-velocity track through `centre` (the window's middle), long enough for the pre-roll.
Trajectory straight(const Eigen::Vector3d& centre, const Eigen::Vector3d& v, double window_s) {
  const double half = 0.5 * window_s + kPreRoll;
  return Trajectory({0.0, 2 * half}, {centre - half * v, centre + half * v}, {v, v});
}

Trajectory standing(const Eigen::Vector3d& p, double window_s) {
  return Trajectory({0.0, window_s + 2 * kPreRoll}, {p, p}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
}

// A wall of the given length from `from` along the horizontal unit `dir`, its 0.2 m thickness on
// the side of `away` (so the face through `from` is the one the track sits on).
Box wall(const Eigen::Vector3d& from, const Eigen::Vector3d& dir, const Eigen::Vector3d& away, double length) {
  constexpr double thickness = 0.2, height = 2.5;
  Box b;
  b.center = from + 0.5 * length * dir + 0.5 * thickness * away;
  b.center.z() = kGroundZ + 0.5 * height;
  b.size = {length, thickness, height};
  b.yaw = std::atan2(dir.y(), dir.x());
  b.reflectivity = 0.5;
  return b;
}

struct Placement {
  Scenario scenario;
  Trajectory track;  // what the validated track follows
};

// One random placement (try `attempt`) of the case's object at its distance.
Placement place(const ValidationCase& c, const ValidationStudyOptions& opt, int attempt) {
  const SensorSpec& spec = sensor_spec(c.sensor);
  const auto k = [&](int i) { return static_cast<std::uint64_t>(16 * attempt + i); };
  Placement pl;
  Scenario& sc = pl.scenario;
  sc.seed = splitmix64(c.seed + 7919 * static_cast<std::uint64_t>(attempt + 1));
  sc.duration = opt.window_s + 2 * kPreRoll;
  sc.sensor.model = c.sensor;
  sc.scene.ground_z = kGroundZ;

  // Azimuth within the central part of the field of view (the Mid-360's is all around).
  const double half_h = spec.spinning ? 60.0 : 0.5 * spec.fov_h_deg;
  const double az = deg_to_rad(0.7 * half_h) * symmetric(c, k(0));
  // Height: uniform over the part of the vertical field of view (3 deg inside its edges) between
  // 0.5 m above the floor (lower, the floor's returns enter the validator's corridor) and 1.5 m.
  const double el_lo = deg_to_rad(spec.fov_v_min_deg + 3.0),
               el_hi = deg_to_rad(spec.fov_v_min_deg + spec.fov_v_deg - 3.0);
  const double z_lo = std::max(kGroundZ + 0.5, c.distance * std::tan(el_lo));
  const double z_hi = std::max(z_lo, std::min(1.5, c.distance * std::tan(el_hi)));
  const double z = z_lo + (z_hi - z_lo) * draw(c, k(1));
  const Eigen::Vector3d radial(std::cos(az), std::sin(az), 0.0);
  const Eigen::Vector3d centre = c.distance * radial + Eigen::Vector3d(0, 0, z);
  // Moving objects cross the line of sight at up to 60 degrees off perpendicular.
  const double heading = az + 0.5 * std::numbers::pi + deg_to_rad(60.0) * symmetric(c, k(2));
  const Eigen::Vector3d dir(std::cos(heading), std::sin(heading), 0.0);

  switch (c.cls) {
    case ValidationClass::tello: {
      sc.target.model = "tello";
      sc.target.shape = make_tello_shape(0.1 + 0.5 * draw(c, k(3)));  // dark to light plastic
      const Eigen::Vector3d v = c.speed * (dir + Eigen::Vector3d(0, 0, 0.2 * symmetric(c, k(4)))).normalized();
      sc.target.trajectory = straight(centre, v, opt.window_s);
      pl.track = sc.target.trajectory;
      break;
    }
    case ValidationClass::large_drone: {
      sc.target.model = "box";
      sc.target.shape = make_box_shape({0.5, 0.5, 0.2}, 0.2 + 0.4 * draw(c, k(3)));
      const Eigen::Vector3d v = c.speed * (dir + Eigen::Vector3d(0, 0, 0.2 * symmetric(c, k(4)))).normalized();
      sc.target.trajectory = straight(centre, v, opt.window_s);
      pl.track = sc.target.trajectory;
      break;
    }
    case ValidationClass::person: {
      sc.target.model = "person";
      sc.target.shape = make_person_shape(1.7, 0.3 + 0.4 * draw(c, k(3)));
      Eigen::Vector3d p = centre;
      p.z() = kGroundZ + 0.85;  // walking on the floor; the track holds the body's centre
      sc.target.trajectory = straight(p, c.speed * dir, opt.window_s);
      pl.track = sc.target.trajectory;
      break;
    }
    case ValidationClass::corner: {
      // A wall corner with its bisector within 30 degrees of the line of sight; concave (opening
      // towards the sensor) or convex (the edge pointing at it). The track stands on the edge.
      const double bis = az + std::numbers::pi + deg_to_rad(30.0) * symmetric(c, k(3));
      const bool concave = draw(c, k(4)) < 0.5;
      const double length = std::min(3.0, 0.5 * c.distance);
      for (double side : {-1.0, 1.0}) {
        const double a =
            concave ? bis + side * std::numbers::pi / 4 : bis + std::numbers::pi + side * std::numbers::pi / 4;
        const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.0);
        // Each wall's thickness lies behind its face through the edge: outside the V of a concave
        // corner, inside a convex one.
        const Eigen::Vector3d normal = rotate_z(d, -side * std::numbers::pi / 2);
        sc.scene.boxes.push_back(wall(centre, d, concave ? Eigen::Vector3d(-normal) : normal, length));
      }
      pl.track = standing(centre, opt.window_s);
      break;
    }
    case ValidationClass::column: {
      const double width = 0.2 + 0.3 * draw(c, k(3));
      Box b;
      b.center = centre + 0.5 * width * radial;
      b.center.z() = kGroundZ + 1.5;
      b.size = {width, width, 3.0};
      b.yaw = az + deg_to_rad(45.0) * symmetric(c, k(4));
      b.reflectivity = 0.3 + 0.4 * draw(c, k(5));
      sc.scene.boxes.push_back(b);
      pl.track = standing(centre, opt.window_s);  // on the visible face
      break;
    }
  }
  return pl;
}

// Every state (and 0.15 m either side of it) inside the field of view, beyond the blind zone and
// high enough above the floor that the floor's returns stay out of the validator's corridor.
bool in_view(const std::vector<StateSample>& states, const SensorSpec& spec) {
  for (const StateSample& s : states) {
    if (s.p.norm() < kMinDistance || s.p.z() < kMinHeight) return false;
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(s.p).normalized() * 0.15;
    for (const Eigen::Vector3d& q : {s.p, Eigen::Vector3d(s.p + side), Eigen::Vector3d(s.p - side)})
      if (!spec.in_fov(q.normalized())) return false;
  }
  return true;
}

}  // namespace

const std::vector<ValidationClass>& all_validation_classes() {
  static const std::vector<ValidationClass> all{ValidationClass::tello, ValidationClass::corner,
                                                ValidationClass::column, ValidationClass::person,
                                                ValidationClass::large_drone};
  return all;
}

std::string_view to_string(ValidationClass c) {
  switch (c) {
    case ValidationClass::tello: return "tello";
    case ValidationClass::corner: return "corner";
    case ValidationClass::column: return "column";
    case ValidationClass::person: return "person";
    case ValidationClass::large_drone: return "0.5 m drone";
  }
  return "?";
}

bool is_static(ValidationClass c) { return c == ValidationClass::corner || c == ValidationClass::column; }

std::vector<ValidationCase> validation_cases(const ValidationStudyOptions& opt) {
  std::vector<ValidationCase> out;
  for (SensorModel sensor : opt.sensors)
    for (ValidationClass cls : all_validation_classes())
      for (double d : opt.distances)
        for (std::size_t v = 0; v < opt.speeds.size(); ++v)
          for (int s = 0; s < opt.seeds; ++s) {
            ValidationCase c;
            c.cls = cls;
            c.sensor = sensor;
            c.distance = d;
            c.speed = is_static(cls) ? 0.0 : opt.speeds[v];
            // Static classes have no speed axis: each of its slots is another seed.
            c.seed = 1 + static_cast<std::uint64_t>(s) + (is_static(cls) ? opt.seeds * v : 0);
            out.push_back(c);
          }
  return out;
}

ValidationWindow simulate_validation_window(const ValidationCase& c, const ValidationStudyOptions& opt) {
  const SensorSpec& spec = sensor_spec(c.sensor);
  ValidationWindow w;
  const double t0 = kPreRoll, t1 = kPreRoll + opt.window_s, dt = 1.0 / opt.state_rate_hz;
  for (int attempt = 0; attempt < kPlacementTries && !w.in_view; ++attempt) {
    const Placement pl = place(c, opt, attempt);
    w.states.clear();
    for (double t = t0; t <= t1 + 1e-9; t += dt)
      w.states.push_back({s_to_ns(t), pl.track.position(t), pl.track.velocity(t)});
    if (!in_view(w.states, spec)) continue;
    w.in_view = true;

    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const StateSample& s : w.states) centre += s.p;
    centre /= static_cast<double>(w.states.size());
    double reach = 0;
    for (const StateSample& s : w.states) reach = std::max(reach, (s.p - centre).norm() + kCorridor);

    const Simulator sim(pl.scenario);
    const Eigen::Isometry3d T = sim.sensor_to_world(0);  // the robot does not turn
    w.sensor_origin = T.translation();
    const auto passes = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& dir, double r) {
      const Eigen::Vector3d oc = p - T.translation();
      const double along = oc.dot(dir);
      return along > -r && (oc - along * dir).squaredNorm() < r * r;
    };
    const std::int64_t i0 = sim.pattern().first_index_at(s_to_ns(t0));
    const std::int64_t i1 = sim.pattern().first_index_at(s_to_ns(t1));
    for (std::int64_t i = i0; i < i1; ++i) {
      // States are at most speed / rate apart (15 cm at 3 m/s and 20 Hz), so every corridor
      // point lies within kCorridor of one of them.
      const Eigen::Vector3d dir = T.linear() * sim.pattern().direction(i);
      if (!passes(centre, dir, reach)) continue;
      if (std::none_of(w.states.begin(), w.states.end(),
                       [&](const StateSample& s) { return passes(s.p, dir, kCorridor); }))
        continue;
      const Point p = sim.simulate_point(i);
      if (p.is_no_return()) continue;
      w.points.push_back({(T * p.xyz.cast<double>()).cast<float>(), p.t});
    }
  }
  return w;
}

ValidationSample run_validation_case(const ValidationCase& c, const ValidationStudyOptions& opt,
                                     const ValidatorConfig& config) {
  const DensityModel density(sensor_spec(c.sensor), opt.target_size, opt.target_reflectivity, opt.target_fill);
  const TrajectoryValidator validator(config, density);
  const ValidationWindow w = simulate_validation_window(c, opt);
  ValidationSample s;
  s.c = c;
  s.in_view = w.in_view;
  if (w.in_view) s.result = validator.validate(w.states, w.points, w.sensor_origin);
  return s;
}

RocPoint roc_point(const std::vector<ValidationSample>& samples, double threshold, bool dimension_check) {
  int pos = 0, neg = 0, tp = 0, fp = 0;
  for (const ValidationSample& s : samples) {
    if (!s.in_view) continue;
    const bool pass = s.result.iou > threshold && (!dimension_check || s.result.dimensions_ok);
    if (s.c.cls == ValidationClass::tello) {
      ++pos;
      tp += pass;
    } else {
      ++neg;
      fp += pass;
    }
  }
  return {threshold, pos > 0 ? static_cast<double>(tp) / pos : 0.0, neg > 0 ? static_cast<double>(fp) / neg : 0.0};
}

std::vector<RocPoint> roc_curve(const std::vector<ValidationSample>& samples, const std::vector<double>& thresholds,
                                bool dimension_check) {
  std::vector<RocPoint> out;
  for (double t : thresholds) out.push_back(roc_point(samples, t, dimension_check));
  return out;
}

double roc_auc(std::vector<RocPoint> curve) {
  curve.push_back({0, 0, 0});
  curve.push_back({0, 1, 1});
  std::sort(curve.begin(), curve.end(),
            [](const RocPoint& a, const RocPoint& b) { return std::tie(a.fpr, a.tpr) < std::tie(b.fpr, b.tpr); });
  double area = 0;
  for (std::size_t i = 1; i < curve.size(); ++i)
    area += (curve[i].fpr - curve[i - 1].fpr) * 0.5 * (curve[i].tpr + curve[i - 1].tpr);
  return area;
}

}  // namespace mavtrack
