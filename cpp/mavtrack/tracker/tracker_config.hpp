// Configuration of the adaptive multi-rate tracker. Every default is derived from the sensor
// data sheet, the target's size or simple physics; docs/TRACKER.md gives the reasoning and
// config/tracker.yaml mirrors these values.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/tracker/acquisition.hpp"
#include "mavtrack/tracker/background_model.hpp"
#include "mavtrack/tracker/fov_controller.hpp"
#include "mavtrack/tracker/point_guard.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"

namespace mavtrack {

enum class TrackerMode { adaptive, fixed };
enum class TrackStatus { tracking, coasting, lost };
enum class StreamId { hf, mf, lf };

/// Integration-time range and the point count one frame of a stream must reach.
struct StreamLimits {
  double min_integration_s = 0.010;
  double max_integration_s = 0.050;
  int min_points = 4;
};

struct TrackerConfig {
  // --- target -------------------------------------------------------------------------------
  /// Full extents of the MAV (m): DJI Tello 98 x 92.5 x 41 mm.
  Eigen::Vector3d target_size{0.098, 0.0925, 0.041};
  /// Assumed Lambertian reflectivity of the MAV, only used for the detection probability at long
  /// range (white/grey plastic is 0.3-0.6; the lower end keeps the range estimate conservative).
  double target_reflectivity = 0.3;
  /// Solid fraction of the target's side view within its bounding box. Tello: a 54 x 42 x 41 mm
  /// body plus four 12 mm tall guard rings fill ~62 % of the 0.121 x 0.041 m yaw-averaged outline.
  double target_fill = 0.62;

  // --- sensor -------------------------------------------------------------------------------
  SensorModel sensor = SensorModel::horizon;
  SensorPose sensor_pose;             ///< mounting on the robot (world frame at robot yaw 0)
  std::optional<double> range_noise;  ///< 1-sigma range noise (m); none = data sheet
  /// Ground height in the world frame; none = the ground plane (height and tilt) is fitted to the
  /// static scene's returns of the first ground_survey_s (tracker/ground_plane.hpp; the track's
  /// output starts that much later), or, where no ground is in view, estimated around the MAV.
  std::optional<double> ground_z;
  /// Sensor time surveyed for the ground plane at the start (s, at most 10: its points are held);
  /// 0: no survey.
  double ground_survey_s = 1.0;

  // --- streams ------------------------------------------------------------------------------
  TrackerMode mode = TrackerMode::adaptive;
  double fixed_hz = 10.0;             ///< frame rate of the single stream in fixed mode (the paper's baseline)
  StreamLimits hf{0.010, 0.050, 4};   ///< paper: reliable high-speed tracking needs >= 4 points
  StreamLimits mf{0.050, 0.200, 20};  ///< paper: >= 20 points at medium frequency
  double lf_window_s = 2.0;           ///< LF validation window, within the paper's 1-5 s
  double lf_period_s = 1.0;           ///< validation about once per second
  /// Expected count must reach min_points x this factor: Poisson scatter of a count of ~6 is
  /// ~40 %, so 1.5 keeps most frames above the minimum.
  double density_safety = 1.5;
  /// HF motion blur (speed x I) must stay below this fraction of the MAV's smallest horizontal size.
  double blur_fraction = 0.5;

  // --- extraction ---------------------------------------------------------------------------
  double gate_sigma = 3.0;       ///< gate radius: this many position sigmas ...
  double gate_margin = 0.05;     ///< ... plus the MAV's half diagonal, half the blur and this (m)
  double gate_max_radius = 1.0;  ///< cap of the gate while tracking (m)
  /// Fewest points a frame is accepted with. Any MAV-sized cluster (nothing but noise in the shell
  /// out to twice the cluster radius) counts: the sensor may deliver fewer returns than the density
  /// model expects (a dark MAV, a sparse part of the pattern). A cluster below min(stream
  /// min_points, half the expected count) must also pass the innovation test (nis_gate). One point
  /// suffices: its covariance spans the whole MAV.
  int min_cluster_points = 1;
  /// Innovations whose normalised squared distance exceeds this are rejected (chi-square, 3 dof,
  /// 99.9 %); while lost, a cluster beyond it restarts the filter instead.
  double nis_gate = 16.27;
  /// Fastest the MAV can fly (m/s; DJI Tello: 8 m/s). Bounds the search region of a lost track:
  /// the gate at the last fix grown by this speed times the time since.
  double max_speed = 8.0;
  /// Hardest sustained acceleration of the MAV (m/s^2; about half a g for a small quadcopter).
  /// While coasting or lost the search region also holds 0.5 max_accel t^2 around the prediction.
  double max_accel = 5.0;
  bool motion_compensation = true;      ///< move points to the frame's mean time with the velocity
  bool surface_bias_correction = true;  ///< shift the centroid by the hidden half depth of the MAV
  /// Points closer than this to the ground (in units of the ground points' z noise, at least 1 cm)
  /// are removed.
  double ground_margin_sigma = 3.0;

  // --- fusion -------------------------------------------------------------------------------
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

  // --- track state --------------------------------------------------------------------------
  /// tracking -> coasting when no measurement for this long (one longest MF frame + margin; in
  /// fixed mode at least 1.5 frame periods).
  double coast_after_s = 0.25;
  /// coasting -> lost when no measurement for this long (fixed mode: at least 3 frame periods) ...
  double lost_after_s = 1.0;
  /// ... or when the position sigma exceeds this (the gate, capped at gate_max_radius = 1 m,
  /// would no longer hold 3 sigma).
  double lost_pos_sigma = 0.33;

  // --- low-frequency validation and keep-in-FoV control ---------------------------------------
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
};

}  // namespace mavtrack
