// The adaptive multi-rate MAV tracker (the paper's Algorithm 1): three streams (HF, MF, LF)
// over one time-ordered buffer of prefiltered world points, per-frame extraction, constant-
// velocity fusion, track states, LF trajectory validation and keep-in-FoV control.
#pragma once

#include <Eigen/Core>
#include <memory>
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
#include "mavtrack/tracker/tracker_config.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"

namespace mavtrack {

/// One output state of the track (world frame).
struct Estimate {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p = Eigen::Matrix3d::Identity();
  double sigma = 0;  ///< sqrt of the largest eigenvalue of cov_p (m)
  TrackStatus status = TrackStatus::lost;
  StreamId stream = StreamId::hf;  ///< the stream whose frame produced this estimate
  int points = 0;                  ///< points of that frame's MAV cluster (0: no measurement)
  double integration_s = 0;        ///< that frame's integration time
  double confidence = 0;           ///< 0..1: track state and LF validation verdicts
  /// LF validations that rejected this track as oversized in a row, since the last that passed
  /// (validator.demote_after of them demote it): > 0 marks an estimate as suspect.
  int failed_validations = 0;
};

/// A track the LF validation kept rejecting, demoted to lost (Tracker::demote).
struct Demotion {
  TimeNs t = 0;                                 ///< when
  TimeNs since = 0;                             ///< start of the first failed validation window of the run
  int failed = 0;                               ///< validations in a row that rejected the track as oversized
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< where the demoted track was
};

class Tracker {
 public:
  explicit Tracker(TrackerConfig config);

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
  void add_odometry(TimeNs t, double robot_yaw);
  /// Feeds one time-ordered chunk (any size). No-returns and non-finite points are skipped.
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
  const BackgroundModel& background() const { return background_; }
  TrackStatus status() const { return status_; }
  /// Ground height (world z) under `p`: from the ground plane (given, or surveyed at the start),
  /// else the local estimate around the MAV, if any.
  std::optional<double> ground_height(const Eigen::Vector3d& p) const;
  /// The ground plane: config ground_z (horizontal, `inliers` 0), or fitted to the static scene of
  /// the first ground_survey_s (none before that, or where no ground was in view).
  const std::optional<GroundPlane>& ground_plane() const { return plane_; }

 private:
  struct Stream {
    StreamId id;
    TimeNs t_end = 0;
    double integration_s = 0;
    int min_points = 0;
  };
  template <class T>
  static std::vector<T> take(std::vector<T>& v) {
    std::vector<T> out;
    out.swap(v);
    return out;
  }
  double robot_yaw(TimeNs t) const;
  // No ground_z given: the first ground_survey_s of points are held and surveyed for the plane.
  void begin_ground_survey(TimeNs t, const std::optional<Eigen::Vector3d>& mav);
  void end_ground_survey();  // fits the plane, then processes the held points
  void process_now(std::span<const Point> chunk);
  void refresh_reference(TimeNs t);
  // `pts` lie within [t0, t1], the slice's bounds on the time grid (Tracker::process).
  void insert_slice(std::span<const Point> pts, TimeNs t0, TimeNs t1);
  // While acquiring: every return within the search range is learned and kept when foreground.
  void insert_search_slice(std::span<const Point> pts, TimeNs t0, TimeNs t1);
  void run_acquisition(TimeNs t_end);
  // Empties the point buffer, state history, ground samples and streams (the background stays).
  void clear_windows(TimeNs t);
  // Clears everything but the learned background, then starts the track at (p, v).
  void start_track(TimeNs t, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v);
  // Sensor-to-world rotation at the robot's yaw at t (cached).
  const Eigen::Matrix3d& rotation_at(TimeNs t);
  void run_frame(Stream& s);
  void run_validation(TimeNs t_end);
  // The LF validation rejected the track demote_after times in a row: lost, and searched for anew
  // (keeping the learned background and the ground).
  void demote(TimeNs t);
  void plan_next(Stream& s);
  double gate_radius(const KalmanState& pred, double integration_s) const;
  void update_status(TimeNs t);
  std::span<const WorldPoint> window(TimeNs from, TimeNs to) const;
  void trim_buffer(TimeNs t);
  double point_sigma(double distance) const;
  bool is_landed(const KalmanState& s, double margins = 1.0) const;
  double manoeuvre(double since) const;  // deviation by max_accel over `since` seconds (m)
  double lost_after_s() const;           // lost_after_s, scaled with a fixed mode's frame period
  Eigen::Vector3d above_ground(Eigen::Vector3d p) const;
  // The ground cut's margin for a return at `range` from a sensor `drop` metres above the ground.
  double ground_margin_at(double range, double drop) const;
  // The MAV's outline seen along `los` in the line-of-sight frame (Extraction::los_basis), with
  // the beam footprint (m).
  Eigen::Vector3d projected_extent(const Eigen::Vector3d& los, double distance) const;
  double footprint_rad() const { return deg_to_rad(std::max(spec_->beam_div_h_deg, spec_->beam_div_v_deg)); }
  Eigen::Matrix3d measurement_covariance(const Extraction& ex, double distance) const;
  TimeNs next_event() const;
  /// Runs every frame and validation whose time is at or before t, in time order.
  void run_events_until(TimeNs t);

  TrackerConfig config_;
  const SensorSpec* spec_;
  DensityModel density_;
  IntegrationPolicy policy_;
  Extractor extractor_;
  GroundModel ground_;
  std::optional<GroundPlane> plane_;
  std::optional<GroundSurvey> survey_;
  TimeNs survey_end_ = 0;
  std::optional<Eigen::Vector3d> survey_mav_;  // the start position: its returns are no ground
  std::vector<Point> held_;                    // points of the survey, processed after it
  KalmanFilter kf_;
  TrajectoryValidator validator_;
  FovController fov_;
  BackgroundModel background_;
  unsigned background_countdown_ = 32;  // returns until the next sampled one (kBackgroundStride)
  Acquirer acquirer_;
  bool acquiring_ = false;
  TimeNs acq_next_ = 0, acq_start_ = 0;
  std::optional<TimeNs> lock_t_;

  std::vector<Stream> streams_;  // HF, MF (adaptive) or the single fixed stream
  TimeNs lf_next_ = 0;

  // One time-ordered buffer of prefiltered world points; [begin_, end) is live.
  std::vector<WorldPoint> buffer_;
  std::size_t begin_ = 0;
  TimeNs last_point_t_ = 0;
  bool any_point_ = false;

  // Region of interest reference (prediction) for the prefilter.
  Eigen::Vector3d ref_p_ = Eigen::Vector3d::Zero(), ref_v_ = Eigen::Vector3d::Zero();
  TimeNs ref_t_ = 0;
  double roi_radius_ = 1.0;
  double learn_lead_ = 0;                                   // learned beyond the region of interest by this (m)
  Eigen::Matrix3d mount_R_ = Eigen::Matrix3d::Identity();   // sensor-to-world at robot yaw 0
  Eigen::Matrix3d cached_R_ = Eigen::Matrix3d::Identity();  // ... at cached_yaw_
  double cached_yaw_ = 0.0;
  double annulus_inner_ = 0.15;
  double ground_margin_ = 0.01;

  std::vector<std::pair<TimeNs, double>> odometry_;
  std::vector<StateSample> history_;  // fused states for the LF validator
  TimeNs last_measurement_t_ = 0;
  double fix_gate_ = 1.0;       // gate radius just after the last fused measurement (m)
  double clutter_density_ = 0;  // rival MAV-sized clusters per m^3 and second in the gate (moving average)
  TrackStatus status_ = TrackStatus::lost;
  bool stale_ = false;   // lost for so long that the filter was restarted without velocity
  bool landed_ = false;  // resting on the ground at the latest frame (see is_landed)
  // Airborne; on the ground after a slow touchdown (or from the start); or on the ground after
  // arriving fast or by a restart of the search, which is not held as resting.
  enum class GroundState { airborne, resting, captured };
  GroundState ground_state_ = GroundState::airborne;
  double track_confidence_ = 0.5;
  double yaw_rate_ = 0;

  std::vector<Estimate> estimates_;
  std::vector<IntegrationDecision> decisions_;
  std::vector<ValidationResult> validations_;
  std::vector<Demotion> demotions_;
  int failed_validations_ = 0;
  TimeNs failing_since_ = 0;
};

}  // namespace mavtrack
