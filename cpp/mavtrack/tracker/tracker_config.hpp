// Configuration of the adaptive multi-rate tracker, nested as config/tracker.yaml is: every
// default below is the one place it is written (the YAML file is checked against it), derived
// from the sensor data sheet, the target's size or simple physics; docs/TRACKER.md gives the
// reasoning. validate() checks a configuration however it was built.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/tracker/acquisition.hpp"
#include "mavtrack/tracker/background_model.hpp"
#include "mavtrack/tracker/extraction.hpp"
#include "mavtrack/tracker/fov_controller.hpp"
#include "mavtrack/tracker/integration_policy.hpp"
#include "mavtrack/tracker/point_guard.hpp"
#include "mavtrack/tracker/track_state.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

struct TargetConfig {
  /// Full extents of the MAV (m): DJI Tello 98 x 92.5 x 41 mm.
  Eigen::Vector3d size{0.098, 0.0925, 0.041};
  /// Assumed Lambertian reflectivity of the MAV, only used for the detection probability at long
  /// range (white/grey plastic is 0.3-0.6; the lower end keeps the range estimate conservative).
  double reflectivity = 0.3;
  /// Solid fraction of the target's side view within its bounding box. Tello: a 54 x 42 x 41 mm
  /// body plus four 12 mm tall guard rings fill ~62 % of the 0.121 x 0.041 m yaw-averaged outline.
  double fill = 0.62;

  double half_diagonal() const { return 0.5 * size.norm(); }
  friend bool operator==(const TargetConfig&, const TargetConfig&) = default;
};

struct SensorConfig {
  SensorModel model = SensorModel::horizon;
  SensorPose pose;                    ///< mounting on the robot (world frame at robot yaw 0)
  std::optional<double> range_noise;  ///< 1-sigma range noise (m); none = data sheet
  /// Ground height in the world frame; none = the ground plane (height and tilt) is fitted to the
  /// static scene's returns of the first ground_survey_s (tracker/ground_plane.hpp; the track's
  /// output starts that much later), or, where no ground is in view, estimated around the MAV.
  std::optional<double> ground_z;
  /// Sensor time surveyed for the ground plane at the start (s, at most 10: its points are held);
  /// 0: no survey. A second of the static scene holds tens of thousands of ground returns on
  /// every sensor.
  double ground_survey_s = 1.0;
  friend bool operator==(const SensorConfig&, const SensorConfig&) = default;
};

struct FusionConfig {
  /// White-acceleration spectral density (m^2/s^3), q = a^2 dt: a Tello accelerates by up to
  /// a ~ 3 m/s^2, and measurements come every dt ~ 0.1 s (HF and MF together), so q ~ 1.
  double accel_psd = 1.0;
  double measurement_floor = 0.01;  ///< unmodelled shape error of one centroid, 1 sigma (m)
  /// Across the line of sight, for a dense frame covering only part of the MAV: a flat
  /// likelihood over where its outline fits around the covered span (instead of a Gaussian
  /// about the span's middle).
  bool flat_coverage = true;
  double fixed_lag_s = 0.25;        ///< out-of-order window: > the longest MF frame (0.2 s)
  double initial_pos_sigma = 0.05;  ///< uncertainty of the position given to initialize() (m)
  double initial_vel_sigma = 1.0;   ///< uncertainty of the given velocity (m/s)
  friend bool operator==(const FusionConfig&, const FusionConfig&) = default;
};

struct TrackerConfig {
  TargetConfig target;
  SensorConfig sensor;
  TrackerMode mode = TrackerMode::adaptive;
  double fixed_hz = 10.0;  ///< frame rate of the single stream in fixed mode (the paper's baseline)
  StreamsConfig streams;
  ExtractionConfig extraction;
  FusionConfig fusion;
  TrackConfig track;
  /// Low-frequency validation and keep-in-FoV control.
  ValidatorConfig validator;
  FovControllerConfig fov;
  /// Static-scene model that keeps walls, columns and the floor out of the MAV's search (valid
  /// while the robot stands or only turns about the sensor).
  BackgroundConfig background;
  /// Automatic start without a known position (Tracker::start_search, `--init auto`).
  AcquisitionConfig acquisition;
  /// The checks every point passes before the tracker (GuardedTracker): reorder window, jump
  /// confirmation, the fraction of rejected points that fails a run.
  InputConfig input;
  friend bool operator==(const TrackerConfig&, const TrackerConfig&) = default;
};

/// One value a configuration may not hold: its key path as config/tracker.yaml spells it (e.g.
/// "streams.hf.min_points", or a section for a rule across its keys) and what is wrong.
struct ConfigViolation {
  std::string key;
  std::string problem;
  friend bool operator==(const ConfigViolation&, const ConfigViolation&) = default;
};

/// Every violation of the ranges and rules the tracker relies on (empty: valid). The Tracker
/// refuses a configuration with any (InputError).
std::vector<ConfigViolation> validate(const TrackerConfig& config);
/// "key: problem; key: problem" for messages.
std::string describe(const std::vector<ConfigViolation>& violations);

/// The tracker mode of `adaptive` or `fixed:HZ` (0 < HZ <= 1000, nothing after it) and its rate,
/// as the CLI's --mode and the node's ~mode take it; none for anything else.
std::optional<std::pair<TrackerMode, double>> parse_mode(std::string_view text);

}  // namespace mavtrack
