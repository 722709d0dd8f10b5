// A simulation scenario: sensor, scene, target and its flight. Built in code or read from the
// YAML scenario format (io/scenario_yaml.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/sim/scan_pattern.hpp"
#include "mavtrack/sim/scene.hpp"
#include "mavtrack/sim/trajectory.hpp"

namespace mavtrack {

/// A rigid object flying along a trajectory, its heading following the flight direction
/// unless `fixed_yaw` is set.
struct MovingObject {
  std::string model = "tello";  ///< tello | box | person: names the shape for reports
  Shape shape;
  Trajectory trajectory;
  std::optional<double> fixed_yaw;  ///< radians

  double yaw(double t) const { return fixed_yaw ? *fixed_yaw : trajectory.yaw(t); }
};

/// Which echo a beam reports when it hits several surfaces farther apart than the pulse length.
enum class ReturnMode { first, strongest };

struct SensorSetup {
  SensorModel model = SensorModel::horizon;
  SensorPose pose;                             ///< mounting on the robot, world frame at robot yaw 0
  std::optional<double> range_noise;           ///< overrides the model's 1-sigma range noise (m)
  bool emit_no_returns = true;                 ///< emit (0,0,0) for beams without return, as Livox drivers do
  ReturnMode return_mode = ReturnMode::first;  ///< the Livox factory setting
};

struct Scenario {
  std::uint64_t seed = 1;
  double duration = 0;  ///< seconds of recording
  SensorSetup sensor;
  Scene scene;
  MovingObject target;
  std::vector<MovingObject> distractors;  ///< other moving things (people, other drones)
};

}  // namespace mavtrack
