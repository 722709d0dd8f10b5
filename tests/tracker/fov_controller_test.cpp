#include "mavtrack/tracker/fov_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mavtrack/sim/simulator.hpp"

using namespace mavtrack;

namespace {

// A Tello circling the sensor at 4 m radius and sensor height for half a revolution: without
// control it is inside the Horizon's 81.7-degree FoV only ~23 % of the time.
Scenario circling_tello(double speed) {
  Scenario sc;
  sc.seed = 3;
  sc.sensor.model = SensorModel::horizon;
  sc.target.model = "tello";
  sc.target.shape = make_tello_shape(0.6);
  sc.target.trajectory = make_circle(Eigen::Vector3d(0, 0, 0.2), 4.0, speed, 0.5);
  sc.duration = sc.target.trajectory.duration();
  return sc;
}

double sensor_azimuth(const Simulator& sim, TimeNs t, const Eigen::Vector3d& world) {
  const Eigen::Vector3d d = sim.sensor_to_world(t).inverse() * world;
  return std::atan2(d.y(), d.x());
}

}  // namespace

TEST(FovController, ClosedLoopKeepsCirclingTelloInFov) {
  const Scenario sc = circling_tello(2.4);
  // 2400 points = 10 ms per chunk at 240 kHz: one control step per chunk.
  SimulatorOptions opt;
  opt.chunk_points = 2400;
  Simulator sim(sc, opt);
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  const FovControllerConfig cfg;
  FovController ctl(cfg, spec, sc.sensor.pose);

  const TimeNs period = s_to_ns(0.01);  // control at 100 Hz
  TimeNs next_control = 0;
  int steps = 0, inside = 0, inside_uncontrolled = 0;
  double last_u = 0, max_abs_u = 0;
  TimeNs last_t = 0;
  PointChunk chunk;
  while (sim.next(chunk)) {
    const TimeNs t = sim.now();
    if (t < next_control) continue;
    next_control += period;
    const double ts = ns_to_s(t);
    const Eigen::Vector3d p = sc.target.trajectory.position(ts), v = sc.target.trajectory.velocity(ts);
    const Eigen::Vector3d d = sim.sensor_to_world(t).inverse() * p;
    ++steps;
    if (spec.in_fov(d.normalized())) ++inside;
    if (spec.in_fov(sc.sensor.pose.to_world(0.0).inverse() * p)) ++inside_uncontrolled;

    const double u = ctl.command(t, p, v, sim.robot_yaw(t));
    EXPECT_NEAR(ctl.azimuth(p, sim.robot_yaw(t)), sensor_azimuth(sim, t, p), 1e-9);
    if (steps > 1) {
      EXPECT_LE(std::abs(u - last_u), cfg.max_accel * ns_to_s(t - last_t) + 1e-9) << ts;
    }
    max_abs_u = std::max(max_abs_u, std::abs(u));
    last_u = u;
    last_t = t;
    sim.command_yaw_rate(u);
  }
  ASSERT_GT(steps, 500);
  const double frac = static_cast<double>(inside) / steps;
  const double frac_open = static_cast<double>(inside_uncontrolled) / steps;
  std::printf("in FoV: %.1f %% with control, %.1f %% without; max |u| = %.3f rad/s\n", 100 * frac, 100 * frac_open,
              max_abs_u);
  EXPECT_GE(frac, 0.99);
  EXPECT_LT(frac_open, 0.4);  // the scenario does leave the FoV without control
  EXPECT_LE(max_abs_u, cfg.max_rate + 1e-12);
  // 2.4 m/s on 4 m radius needs 0.6 rad/s: the robot must actually turn (half a revolution).
  EXPECT_GT(max_abs_u, 0.55);
  EXPECT_NEAR(sim.robot_yaw(sim.end_time()), std::numbers::pi, 0.8);
}

TEST(FovController, ZeroAtCentreAndInsideDeadBand) {
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  SensorPose mount;
  mount.position = Eigen::Vector3d(0.3, -0.2, 0.5);
  mount.yaw = 0.4;
  FovController ctl({}, spec, mount);
  const double robot_yaw = -1.1;
  const double heading = mount.yaw + robot_yaw;
  for (int k = 0; k < 50; ++k) {
    const TimeNs t = s_to_ns(0.02 * k);
    const Eigen::Vector3d centre = mount.position + 6.0 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.1);
    EXPECT_EQ(ctl.command(t, centre, Eigen::Vector3d::Zero(), robot_yaw), 0.0) << k;
  }
  // 3 degrees off centre, static: inside the 5-degree dead band.
  const double a = heading + deg_to_rad(3.0);
  const Eigen::Vector3d off = mount.position + 6.0 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  EXPECT_NEAR(ctl.azimuth(off, robot_yaw), deg_to_rad(3.0), 1e-9);
  EXPECT_EQ(ctl.command(s_to_ns(1.0), off, Eigen::Vector3d::Zero(), robot_yaw), 0.0);
}

TEST(FovController, TurnsTowardsTargetWithBoundedRateAndAcceleration) {
  const SensorSpec& spec = sensor_spec(SensorModel::horizon);
  const FovControllerConfig cfg;
  FovController ctl(cfg, spec, SensorPose{});
  // Target at +60 degrees (left, beyond the FoV edge) and at -25 degrees (right, inside).
  for (double deg : {60.0, -25.0}) {
    ctl.reset();
    const double a = deg_to_rad(deg);
    const Eigen::Vector3d p(5 * std::cos(a), 5 * std::sin(a), 0);
    double u = 0, prev = 0;
    for (int k = 0; k <= 100; ++k) {
      u = ctl.command(s_to_ns(0.01 * k), p, Eigen::Vector3d::Zero(), 0.0);
      EXPECT_LE(std::abs(u), cfg.max_rate + 1e-12);
      EXPECT_LE(std::abs(u - prev), cfg.max_accel * 0.01 + 1e-9);
      EXPECT_GE(u * deg, 0.0);  // never turns away
      prev = u;
    }
    const double expected = std::abs(deg) > 0.5 * spec.fov_h_deg - cfg.margin_deg
                                ? cfg.max_rate
                                : cfg.gain * deg_to_rad(std::abs(deg) - cfg.deadband_deg);
    EXPECT_NEAR(std::abs(u), std::min(expected, cfg.max_rate), 1e-9) << deg;
  }
}

TEST(FovController, ZeroForSpinningSensorOrWhenDisabled) {
  const Eigen::Vector3d p(0, 5, 0);  // 90 degrees to the left
  FovController spinning({}, sensor_spec(SensorModel::mid360), SensorPose{});
  FovControllerConfig off;
  off.enabled = false;
  FovController disabled(off, sensor_spec(SensorModel::horizon), SensorPose{});
  FovController on({}, sensor_spec(SensorModel::horizon), SensorPose{});
  for (int k = 0; k < 20; ++k) {
    const TimeNs t = s_to_ns(0.05 * k);
    EXPECT_EQ(spinning.command(t, p, Eigen::Vector3d::Zero(), 0.0), 0.0);
    EXPECT_EQ(disabled.command(t, p, Eigen::Vector3d::Zero(), 0.0), 0.0);
  }
  double u = 0;
  for (int k = 0; k < 20; ++k) u = on.command(s_to_ns(0.05 * k), p, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_GT(u, 0.5);  // the enabled controller does turn for the same input
}
