// Trajectory validation against the simulator: the real Tello passes, tracks that followed
// something else (walls, columns, people, a larger drone) fail.
#include "mavtrack/tracker/trajectory_validator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mavtrack/sim/simulator.hpp"

using namespace mavtrack;

namespace {

const Eigen::Vector3d kTelloSize(0.098, 0.0925, 0.041);

Scenario base_scenario(std::uint64_t seed) {
  Scenario sc;
  sc.seed = seed;
  sc.duration = 10.0;
  sc.sensor.model = SensorModel::horizon;  // at the origin, looking along +x
  sc.scene.ground_z = -1.0;
  sc.target.model = "tello";
  sc.target.shape = make_tello_shape(0.6);
  return sc;
}

struct Window {
  std::vector<StateSample> states;
  std::vector<WorldPoint> points;
};

// World-frame returns of [t0, t1] and states sampled at 20 Hz from `track` (the track the
// tracker would have produced: truth for the real MAV, a mistaken object otherwise). Beams that
// pass far from the track are not simulated: the validator only looks at points within its
// corridor (~0.3 m around the path), and skipping the rest keeps the test fast.
Window simulate_window(const Scenario& sc, double t0, double t1, const Trajectory& track) {
  Window w;
  for (double t = t0; t <= t1 + 1e-9; t += 0.05) w.states.push_back({s_to_ns(t), track.position(t), track.velocity(t)});
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const StateSample& s : w.states) centre += s.p;
  centre /= static_cast<double>(w.states.size());
  double reach = 0;
  for (const StateSample& s : w.states) reach = std::max(reach, (s.p - centre).norm() + 0.45);

  const Simulator sim(sc);
  const Eigen::Isometry3d T = sim.sensor_to_world(0);  // the robot does not turn here
  const auto passes = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& dir, double r) {
    const Eigen::Vector3d oc = p - T.translation();
    const double along = oc.dot(dir);
    return along > -r && (oc - along * dir).squaredNorm() < r * r;
  };
  const std::int64_t i0 = sim.pattern().first_index_at(s_to_ns(t0)), i1 = sim.pattern().first_index_at(s_to_ns(t1));
  for (std::int64_t i = i0; i < i1; ++i) {
    // States are <= 15 cm apart, so every corridor point is within 0.45 m of one of them.
    const Eigen::Vector3d dir = T.linear() * sim.pattern().direction(i);
    const bool near =
        passes(centre, dir, reach) &&
        std::any_of(w.states.begin(), w.states.end(), [&](const StateSample& s) { return passes(s.p, dir, 0.45); });
    if (!near) continue;
    const Point p = sim.simulate_point(i);
    if (p.is_no_return()) continue;
    w.points.push_back({(sim.sensor_to_world(p.t) * p.xyz.cast<double>()).cast<float>(), p.t});
  }
  return w;
}

// A track standing still at p (the tracker locked on a static object).
Trajectory static_track(const Eigen::Vector3d& p) {
  return Trajectory({0.0, 100.0}, {p, p}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
}

ValidationResult run(const Window& w, const ValidatorConfig& cfg = {}) {
  static const DensityModel density(sensor_spec(SensorModel::horizon), kTelloSize);
  const TrajectoryValidator validator(cfg, density);
  return validator.validate(w.states, w.points, Eigen::Vector3d::Zero());
}

void print(const std::string& name, const ValidationResult& r) {
  std::printf(
      "%-28s iou %.3f  voxels obs %4d exp %4d  pts obs %5d exp %6.1f  extent %.3f/%.3f (allowed %.3f/%.3f) %s\n",
      name.c_str(), r.iou, r.observed_voxels, r.expected_voxels, r.observed_points, r.expected_points,
      r.observed_extent.x(), r.observed_extent.y(), r.allowed_extent.x(), r.allowed_extent.y(),
      r.valid ? "VALID" : "invalid");
}

Window tello_line(std::uint64_t seed, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed) {
  Scenario sc = base_scenario(seed);
  sc.target.trajectory = make_line(a, b, speed, 10.0);
  return simulate_window(sc, 0.5, 1.5, sc.target.trajectory);
}

Window tello_circle(std::uint64_t seed, const Eigen::Vector3d& c, double radius, double speed) {
  Scenario sc = base_scenario(seed);
  sc.target.trajectory = make_circle(c, radius, speed, 2.0);
  return simulate_window(sc, 0.5, 1.5, sc.target.trajectory);
}

// Concave wall corner at (x, y) opening towards the sensor; the track sits on the corner edge.
Window wall_corner(std::uint64_t seed, double x, double y) {
  Scenario sc = base_scenario(seed);
  sc.scene.boxes.push_back(Box{{x + 0.1, y + 1.5, 0.25}, {0.2, 3.0, 2.5}, 0.0, 0.5});
  sc.scene.boxes.push_back(Box{{x - 1.5, y - 0.1, 0.25}, {3.0, 0.2, 2.5}, 0.0, 0.5});
  sc.target.trajectory = make_line({0, 30, 0}, {1, 30, 0}, 0.5, 10.0);  // the real MAV is elsewhere
  return simulate_window(sc, 0.5, 1.5, static_track({x, y, 0.3}));
}

// A column of the given footprint, 3 m tall; the track sits on its visible face.
Window column(std::uint64_t seed, const Eigen::Vector3d& c, double width) {
  Scenario sc = base_scenario(seed);
  sc.scene.boxes.push_back(Box{c, {width, width, 3.0}, 0.0, 0.5});
  sc.target.trajectory = make_line({0, 30, 0}, {1, 30, 0}, 0.5, 10.0);
  const Eigen::Vector3d face = c - 0.5 * width * c.normalized();
  return simulate_window(sc, 0.5, 1.5, static_track({face.x(), face.y(), 0.3}));
}

// A 1.7 m person walking along a line, followed by mistake (states = the person's centre).
Window person(std::uint64_t seed, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed) {
  Scenario sc = base_scenario(seed);
  sc.target.model = "person";
  sc.target.shape = make_person_shape(1.7, 0.4);
  sc.target.trajectory = make_line(a, b, speed, 10.0);
  return simulate_window(sc, 0.5, 1.5, sc.target.trajectory);
}

// A drone larger than the Tello (0.5 x 0.5 x 0.2 m box), tracked correctly.
Window big_drone(std::uint64_t seed, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed) {
  Scenario sc = base_scenario(seed);
  sc.target.model = "box";
  sc.target.shape = make_box_shape({0.5, 0.5, 0.2}, 0.5);
  sc.target.trajectory = make_line(a, b, speed, 10.0);
  return simulate_window(sc, 0.5, 1.5, sc.target.trajectory);
}

struct Case {
  std::string name;
  bool positive;
  std::function<Window()> make;
};

// Real Tello flights at 3-10 m (lines, circles, a slow drift, different seeds) and tracks that
// followed something else by mistake. Shared by the individual tests and the ROC.
const std::vector<Case>& cases() {
  static const std::vector<Case> all{
      {"tello line 5 m", true,
       [] {
         return tello_line(1, {5, -1.5, 0.3}, {5, 1.5, 0.3}, 1.5);
       }},
      {"tello line 3 m", true,
       [] {
         return tello_line(2, {3, -0.8, -0.2}, {3, 0.8, 0.2}, 1.0);
       }},
      {"tello approach 10 m", true,
       [] {
         return tello_line(3, {10, 1, 0.6}, {6, -1, 0.0}, 2.0);
       }},
      {"tello circle 7 m", true,
       [] {
         return tello_circle(4, {7, 0, 0.5}, 1.5, 2.0);
       }},
      {"tello line 6 m fast", true,
       [] {
         return tello_line(12, {6, -2, 0.5}, {6, 2, 0.5}, 3.0);
       }},
      {"tello line 8 m", true,
       [] {
         return tello_line(13, {8, 1.5, 0.2}, {8, -1.5, 0.8}, 1.5);
       }},
      {"tello slow 6 m", true,
       [] {
         return tello_line(15, {6, 0.5, 0.4}, {6, 0.8, 0.4}, 0.2);
       }},
      {"tello circle 4 m", true,
       [] {
         return tello_circle(17, {4, 0, 0.2}, 1.0, 1.5);
       }},
      {"tello circle 9 m", true,
       [] {
         return tello_circle(18, {9, 1, 0.6}, 2.0, 2.5);
       }},
      {"corner 6 m", false, [] { return wall_corner(5, 6.0, -1.0); }},
      {"corner 8 m", false, [] { return wall_corner(22, 8.0, -2.0); }},
      {"column 0.4 m at 6 m", false,
       [] {
         return column(6, {6, 1, 0.5}, 0.4);
       }},
      {"column 0.25 m at 8 m", false,
       [] {
         return column(24, {8, 2, 0.5}, 0.25);
       }},
      {"person 5 m", false,
       [] {
         return person(7, {5, -2, -0.15}, {5, 2, -0.15}, 1.2);
       }},
      {"person 8 m", false,
       [] {
         return person(26, {8, -2, -0.15}, {6, 2, -0.15}, 1.5);
       }},
      {"0.5 m drone 5 m", false,
       [] {
         return big_drone(8, {5, -1.5, 0.3}, {5, 1.5, 0.3}, 1.5);
       }},
      {"0.5 m drone 7 m", false,
       [] {
         return big_drone(27, {7, -1.5, 0.3}, {7, 1.5, 0.6}, 1.5);
       }},
  };
  return all;
}

// Simulated once per test program.
const Window& window(const std::string& name) {
  static std::map<std::string, Window> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const auto c = std::find_if(cases().begin(), cases().end(), [&](const Case& k) { return k.name == name; });
    EXPECT_NE(c, cases().end()) << name;
    it = cache.emplace(name, c->make()).first;
  }
  return it->second;
}

ValidationResult run_case(const std::string& name) {
  const ValidationResult r = run(window(name));
  print(name, r);
  return r;
}

}  // namespace

TEST(TrajectoryValidator, RealTelloPasses) {
  for (const std::string name : {"tello line 5 m", "tello line 3 m", "tello approach 10 m", "tello circle 7 m"}) {
    const ValidationResult r = run_case(name);
    EXPECT_TRUE(r.dimensions_ok) << name;
    EXPECT_GT(r.iou, ValidatorConfig{}.iou_threshold) << name;
    EXPECT_TRUE(r.valid) << name;
  }
}

TEST(TrajectoryValidator, WallCornerFails) {
  const ValidationResult r = run_case("corner 6 m");
  EXPECT_GT(r.observed_points, 100);  // the corridor does hold the corner's points
  EXPECT_LT(r.iou, ValidatorConfig{}.iou_threshold);
  EXPECT_FALSE(r.dimensions_ok);
  EXPECT_FALSE(r.valid);
}

TEST(TrajectoryValidator, ColumnFails) {
  const ValidationResult r = run_case("column 0.4 m at 6 m");
  EXPECT_GT(r.observed_points, 100);
  EXPECT_LT(r.iou, ValidatorConfig{}.iou_threshold);
  EXPECT_FALSE(r.dimensions_ok);
  EXPECT_FALSE(r.valid);
}

TEST(TrajectoryValidator, WalkingPersonFails) {
  const ValidationResult r = run_case("person 5 m");
  EXPECT_GT(r.observed_points, 100);
  EXPECT_LT(r.iou, ValidatorConfig{}.iou_threshold);
  EXPECT_FALSE(r.dimensions_ok);
  EXPECT_FALSE(r.valid);
}

TEST(TrajectoryValidator, LargerDroneFailsDimensionCheck) {
  const ValidationResult r = run_case("0.5 m drone 5 m");
  EXPECT_GT(r.observed_points, 100);
  EXPECT_FALSE(r.dimensions_ok);
  EXPECT_GT(r.observed_extent.y(), r.allowed_extent.y());  // 0.2 m tall vs the Tello's 41 mm
  EXPECT_FALSE(r.valid);
}

TEST(TrajectoryValidator, TooFewStatesAreNotValid) {
  Window w = window("tello line 5 m");
  w.states.resize(3);
  const ValidationResult r = run(w);
  EXPECT_FALSE(r.valid);
}

TEST(TrajectoryValidator, OffsetTrackFails) {
  // The right object but a track 0.3 m beside it (a bad estimate): the expected cloud misses.
  Window w = window("tello line 5 m");
  for (StateSample& s : w.states) s.p.x() -= 0.3;
  const ValidationResult r = run(w);
  print("tello line 5 m, offset", r);
  EXPECT_LT(r.iou, ValidatorConfig{}.iou_threshold);
  EXPECT_FALSE(r.valid);
}

// Prints the IoU of every case and the ROC of the IoU alone (the dimension check comes on top),
// and checks that the default threshold separates the two classes with the full verdict.
// Reproduce: tracker_test --gtest_filter=TrajectoryValidator.RocOfIoU
TEST(TrajectoryValidator, RocOfIoU) {
  const ValidatorConfig cfg;
  std::vector<double> pos, neg;
  for (const Case& c : cases()) {
    const ValidationResult r = run_case(c.name);
    (c.positive ? pos : neg).push_back(r.iou);
    EXPECT_EQ(r.valid, c.positive) << c.name;
  }
  std::printf("threshold   TPR    FPR   (IoU alone)\n");
  for (double th = 0.0; th < 0.801; th += 0.05) {
    const auto above = [&](const std::vector<double>& v) {
      return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x > th; })) /
             static_cast<double>(v.size());
    };
    std::printf("%9.2f %6.2f %6.2f\n", th, above(pos), above(neg));
  }
  const double min_pos = *std::min_element(pos.begin(), pos.end());
  const double max_neg = *std::max_element(neg.begin(), neg.end());
  std::printf("lowest positive IoU %.3f, highest negative IoU %.3f, threshold %.3f\n", min_pos, max_neg,
              cfg.iou_threshold);
  EXPECT_GT(min_pos, cfg.iou_threshold);
  EXPECT_LT(max_neg, cfg.iou_threshold);
}

// Why 10 cm voxels and the 0.5-return "don't care" cut: the gap between the lowest IoU of a real
// Tello and the highest IoU of a mistaken track, over the ROC cases, for other choices.
// Reproduce: tracker_test --gtest_filter=TrajectoryValidator.VoxelSizeAndDropSweep
TEST(TrajectoryValidator, VoxelSizeAndDropSweep) {
  const auto gap = [](double voxel, double min_expected) {
    ValidatorConfig cfg;
    cfg.voxel_size = voxel;
    cfg.min_expected = min_expected;
    double min_pos = 1, max_neg = 0;
    for (const Case& c : cases()) {
      const double iou = run(window(c.name), cfg).iou;
      if (c.positive)
        min_pos = std::min(min_pos, iou);
      else
        max_neg = std::max(max_neg, iou);
    }
    std::printf("voxel %.2f m, drop below %.1f: lowest positive %.3f, highest negative %.3f\n", voxel, min_expected,
                min_pos, max_neg);
    return min_pos - max_neg;
  };
  const ValidatorConfig def;
  double chosen = 0, keep_all = 0, fine = 0;
  for (double voxel : {0.05, def.voxel_size, 0.15})
    for (double drop : {0.0, def.min_expected, 1.0}) {
      const double g = gap(voxel, drop);
      if (voxel == def.voxel_size && drop == def.min_expected) chosen = g;
      if (voxel == def.voxel_size && drop == 0.0) keep_all = g;
      if (voxel == 0.05 && drop == def.min_expected) fine = g;
    }
  EXPECT_GT(chosen, 0.2);
  EXPECT_GT(chosen, fine);
  EXPECT_GE(chosen, keep_all);
}
