// The adaptive multi-rate MAV tracker (the paper's Algorithm 1). It orchestrates its parts: the
// prefilter puts each return into the point window; the streams' schedule cuts frames from it;
// each frame is extracted, measured (measurement model), fused (Kalman filter) and advances the
// track state; the LF validation checks the path; the keep-in-FoV controller turns the robot.
// docs/TRACKER.md draws the data flow.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/acquisition.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/extraction.hpp"
#include "mavtrack/tracker/fov_controller.hpp"
#include "mavtrack/tracker/ground_plane.hpp"
#include "mavtrack/tracker/integration_policy.hpp"
#include "mavtrack/tracker/kalman_filter.hpp"
#include "mavtrack/tracker/lf_validation.hpp"
#include "mavtrack/tracker/measurement_model.hpp"
#include "mavtrack/tracker/point_window.hpp"
#include "mavtrack/tracker/prefilter.hpp"
#include "mavtrack/tracker/sensor_noise.hpp"
#include "mavtrack/tracker/streams.hpp"
#include "mavtrack/tracker/track_state.hpp"
#include "mavtrack/tracker/tracker_config.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

class Tracker {
 public:
  explicit Tracker(TrackerConfig config);
  // The parts hold references to the configuration and to each other.
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// Starts the track at time t with a known position (and velocity).
  void initialize(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v = Eigen::Vector3d::Zero());
  /// Starts without a known position: searches the whole field of view for the MAV (after the
  /// static scene has been learned for background.min_static_s) and starts the track on it.
  void start_search(TimeNs t);
  bool initialized() const { return kf_.initialized() || acquiring_; }
  /// Searching for the MAV after start_search(), no track yet.
  bool acquiring() const { return acquiring_; }
  /// Time at which start_search() found the MAV.
  std::optional<TimeNs> lock_time() const { return lock_t_; }
  /// Robot yaw (rad) about the sensor's vertical axis at time t; interpolated per point.
  void add_odometry(TimeNs t, double robot_yaw) { prefilter_.odometry().add(t, robot_yaw); }
  /// Feeds one time-ordered chunk (any size). No-returns and non-finite points are skipped; a
  /// point earlier than one already processed is dropped (late_points()).
  void process(std::span<const Point> chunk);
  /// Processes the frames whose windows are complete up to the last point seen.
  void finish();

  std::vector<Estimate> take_estimates() { return take(estimates_); }
  std::vector<IntegrationDecision> take_decisions() { return take(decisions_); }
  std::vector<ValidationResult> take_validations() { return take(validations_); }
  std::vector<Demotion> take_demotions() { return take(demotions_); }
  /// Keeps the filter's inputs from now on, so that smoothed() can run (memory grows with the
  /// recording: for offline runs).
  void keep_filter_log() { kf_.keep_log(true); }
  /// `estimates` (this tracker's, time-ordered) with position, velocity and covariance replaced by
  /// the fixed-interval smoothed state (tracker/smoother.hpp); status and the rest are kept.
  /// Needs keep_filter_log() before the first initialize() or start_search().
  std::vector<Estimate> smoothed(std::vector<Estimate> estimates) const;
  /// Latest keep-in-FoV yaw-rate command (rad/s); 0 while lost.
  double yaw_rate_command() const { return yaw_rate_; }

  const TrackerConfig& config() const { return config_; }
  const DensityModel& density() const { return density_; }
  /// The static scene learned so far.
  const BackgroundModel& background() const { return prefilter_.background(); }
  TrackStatus status() const { return track_.status(); }
  /// Points dropped for coming earlier than one already processed.
  std::int64_t late_points() const { return prefilter_.late(); }
  /// Ground height (world z) under `p`: from the ground plane (given, or surveyed at the start),
  /// else the local estimate around the MAV, if any.
  std::optional<double> ground_height(const Eigen::Vector3d& p) const {
    return ground_under(plane_, prefilter_.local_ground(), p);
  }
  /// The ground plane: config ground_z (horizontal, `inliers` 0), or fitted to the static scene of
  /// the first ground_survey_s (none before that, or where no ground was in view).
  const std::optional<GroundPlane>& ground_plane() const { return plane_; }

 private:
  template <class T>
  static std::vector<T> take(std::vector<T>& v) {
    std::vector<T> out;
    out.swap(v);
    return out;
  }
  // No ground_z given: the first ground_survey_s of points are held and surveyed for the plane.
  void begin_ground_survey(TimeNs t, const std::optional<Eigen::Vector3d>& mav);
  void end_ground_survey();  // fits the plane, then processes the held points
  void process_now(std::span<const Point> chunk);
  TimeNs next_event() const;
  /// Runs every frame and validation whose time is at or before t, in time order.
  void run_events_until(TimeNs t);
  void run_acquisition(TimeNs t_end);
  // Clears everything but the learned background, then starts the track at (p, v).
  void start_track(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v);
  // Empties the point window, state history, ground samples and streams (the background stays).
  void clear_windows(TimeNs t);
  // Searches for the MAV from t as at an automatic start.
  void begin_search(TimeNs t);

  // One frame of stream s: predict, extract, measure and fuse, advance the track state, emit,
  // plan the next frame.
  void run_frame(Stream& s);
  const Extraction& extract(const Stream& s, TimeNs from, TimeNs to, const KalmanState& pred, double distance,
                            bool ground_noise_ok);
  int fuse(const Stream& s, const Extraction& ex, const KalmanState& pred, double distance);  // points used
  void hold_landed(TimeNs t);
  void update_status(TimeNs t);
  void emit(const Stream& s, TimeNs t, int used);
  void plan(Stream& s);
  void refresh_reference(TimeNs t);
  void trim(TimeNs t);

  void run_validation(TimeNs t_end);
  // The LF validation rejected the track demote_after times in a row: lost, and searched for anew
  // (keeping the learned background and the ground).
  void demote(TimeNs t);

  bool is_landed(const KalmanState& s, double margins = 1.0) const;
  Eigen::Vector3d above_ground(Eigen::Vector3d p) const;

  TrackerConfig config_;
  SensorNoise noise_;
  DensityModel density_;
  IntegrationPolicy policy_;
  Extractor extractor_;
  MeasurementModel measurement_;
  Streams streams_;
  TrackState track_;
  KalmanFilter kf_;
  LfValidation lf_;
  FovController fov_;
  Prefilter prefilter_;
  PointWindow window_;
  Acquirer acquirer_;

  std::optional<GroundPlane> plane_;
  StartupSurvey survey_;

  bool acquiring_ = false;
  TimeNs acq_next_ = 0, acq_start_ = 0;
  std::optional<TimeNs> lock_t_;

  double yaw_rate_ = 0;

  std::vector<Estimate> estimates_;
  std::vector<IntegrationDecision> decisions_;
  std::vector<ValidationResult> validations_;
  std::vector<Demotion> demotions_;
};

}  // namespace mavtrack
