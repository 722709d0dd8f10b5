// Every example scenario in config/scenarios/ must load and describe a sensible flight.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include "mavtrack/io/scenario_yaml.hpp"

using namespace mavtrack;
namespace fs = std::filesystem;

namespace {

/// Fraction of the target's flight (sampled at 10 Hz) inside the sensor's field of view.
double fraction_in_fov(const Scenario& sc) {
  const SensorSpec& spec = sensor_spec(sc.sensor.model);
  const Eigen::Isometry3d world_to_sensor = sc.sensor.pose.to_world().inverse();
  int in = 0, n = 0;
  for (double t = 0; t <= sc.duration; t += 0.1, ++n)
    in += spec.in_fov((world_to_sensor * sc.target.trajectory.position(t)).normalized());
  return static_cast<double>(in) / n;
}

/// Same, for a robot that turns to face the target (keep-in-FoV control): only the elevation
/// relative to the sensor's pitch has to fit the vertical field of view.
double fraction_in_vertical_fov(const Scenario& sc) {
  const SensorSpec& spec = sensor_spec(sc.sensor.model);
  int in = 0, n = 0;
  for (double t = 0; t <= sc.duration; t += 0.1, ++n) {
    const Eigen::Vector3d d = sc.target.trajectory.position(t) - sc.sensor.pose.position;
    const double el = std::atan2(d.z(), d.head<2>().norm()) - sc.sensor.pose.pitch;
    in += el >= deg_to_rad(spec.fov_v_min_deg) && el <= deg_to_rad(spec.fov_v_min_deg + spec.fov_v_deg);
  }
  return static_cast<double>(in) / n;
}

}  // namespace

TEST(ScenarioFiles, ExamplesLoad) {
  const fs::path dir = fs::path(MAVTRACK_SOURCE_DIR) / "config" / "scenarios";
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().filename().string());
    const Scenario sc = load_scenario(entry.path());
    ++count;
    EXPECT_GT(sc.duration, 10.0);
    EXPECT_GE(fraction_in_fov(sc), 0.99);
    // The drone is never inside a box or below the ground.
    for (double t = 0; t <= sc.duration; t += 0.1) {
      const Eigen::Vector3d p = sc.target.trajectory.position(t);
      if (sc.scene.ground_z) {
        EXPECT_GT(p.z(), *sc.scene.ground_z + 0.1);
      }
      for (const Box& b : sc.scene.boxes) {
        const Eigen::Vector3d d = (Eigen::AngleAxisd(-b.yaw, Eigen::Vector3d::UnitZ()) * (p - b.center)).cwiseAbs();
        EXPECT_FALSE((d.array() < 0.5 * b.size.array() + 0.15).all()) << "t=" << t;
      }
    }
  }
  EXPECT_GE(count, 3);

  const Scenario corridor = load_scenario(dir / "corridor_35m.yaml");
  EXPECT_GT(corridor.target.trajectory.position(corridor.duration).x(), 30.0);
  EXPECT_GE(corridor.scene.boxes.size(), 4u);
  const Scenario hall = load_scenario(dir / "hall_open_area.yaml");
  EXPECT_EQ(hall.sensor.model, SensorModel::horizon);
  EXPECT_NEAR((hall.target.trajectory.position(0) - hall.sensor.pose.position).norm(), 2.0, 0.1);
  EXPECT_NEAR((hall.target.trajectory.position(hall.duration) - hall.sensor.pose.position).norm(), 17.0, 0.1);
  EXPECT_EQ(hall.distractors.size(), 1u);
  const Scenario arena = load_scenario(dir / "arena_circle.yaml");
  EXPECT_NEAR(arena.duration, 1 + 4 * 2 * std::numbers::pi * 1.5 / 1.0, 0.05);  // start_time + 4 laps
}

TEST(ScenarioFiles, RealFlightReplaysLoad) {
  const fs::path shared = fs::path(MAVTRACK_SHARED_DIR) / "data" / "trajectories";
  if (!fs::is_directory(shared)) GTEST_SKIP() << "shared reference data not found at " << shared;
  const fs::path dir = fs::path(MAVTRACK_SOURCE_DIR) / "config" / "scenarios" / "real";
  int count = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(e.path().filename().string());
    const Scenario sc = load_scenario(e.path());
    // <sensor>_<flight>.yaml, the sensor one of avia, horizon, mid360.
    std::string flight = e.path().stem().string();
    std::optional<SensorModel> model;
    for (const auto& [prefix, m] : {std::pair{"avia_", SensorModel::avia},
                                    {"horizon_", SensorModel::horizon},
                                    {"mid360_", SensorModel::mid360}}) {
      if (flight.rfind(prefix, 0) == 0) {
        flight = flight.substr(std::string(prefix).size());
        model = m;
      }
    }
    ASSERT_TRUE(model) << "no sensor prefix";
    EXPECT_TRUE(fs::exists(shared / (flight + ".csv")));
    EXPECT_GT(sc.duration, 20.0);
    EXPECT_EQ(sc.sensor.model, *model);
    EXPECT_GE(*model == SensorModel::horizon ? fraction_in_vertical_fov(sc) : fraction_in_fov(sc), 0.999);
    // Resting on the ground at the start: the body's bottom touches the ground plane.
    ASSERT_TRUE(sc.scene.ground_z);
    const double bottom = sc.target.trajectory.position(0).z() - 0.5 * sc.target.shape.extents().z();
    if (flight != "HolybroStdn01") {
      EXPECT_NEAR(bottom, *sc.scene.ground_z, 0.03);
    }
  }
  EXPECT_EQ(count, 24);
}
