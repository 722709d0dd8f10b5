// A simulation scenario: sensor, scene, target and its flight. Built in code or read from the
// YAML scenario format (io/scenario_yaml.hpp).
#pragma once

#include <cstdint>
#include <memory>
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
  /// A Livox scan table that replaces the model's built-in pattern (`sensor.pattern`), and the
  /// file it came from (for reports); null: the built-in pattern.
  std::shared_ptr<const ScanPattern::Table> pattern_table;
  std::string pattern_file;
};

/// The scan pattern of a sensor setup: its scan table when it has one, else the model's
/// built-in pattern with the power-on phases of `seed`.
inline ScanPattern make_scan_pattern(const SensorSetup& s, std::uint64_t seed) {
  return s.pattern_table ? ScanPattern(s.model, s.pattern_table) : ScanPattern(s.model, seed);
}

struct Scenario {
  std::uint64_t seed = 1;
  double duration = 0;  ///< seconds of recording
  SensorSetup sensor;
  Scene scene;
  MovingObject target;
  std::vector<MovingObject> distractors;  ///< other moving things (people, other drones)
};

}  // namespace mavtrack
