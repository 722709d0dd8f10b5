// Ground-truth flight paths of the target: analytic shapes and replays of real flights.
// Every trajectory is held as dense samples (position, velocity) interpolated with cubic Hermite
// segments, so it is C1 and one code path serves all shapes.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace mavtrack {

class Trajectory {
 public:
  Trajectory() = default;
  /// Samples must be strictly increasing in time; velocities in m/s.
  Trajectory(std::vector<double> t, std::vector<Eigen::Vector3d> p, std::vector<Eigen::Vector3d> v);

  double start() const { return t_.front(); }
  double end() const { return t_.back(); }
  double duration() const { return t_.back() - t_.front(); }
  bool empty() const { return t_.empty(); }

  /// Position at time t (seconds; clamped to [start, end]).
  Eigen::Vector3d position(double t) const;
  /// Velocity at time t (zero outside [start, end]).
  Eigen::Vector3d velocity(double t) const;
  /// Heading (radians about z): the flight direction, held while the target hovers.
  double yaw(double t) const;
  /// False where the ground truth is unavailable (a gap in the source data); metrics skip it.
  bool available(double t) const;

  /// Marks [from, to] as ground truth unavailable.
  void add_gap(double from, double to) { gaps_.emplace_back(from, to); }
  const std::vector<std::pair<double, double>>& gaps() const { return gaps_; }
  /// Shifts every position by `offset`.
  void translate(const Eigen::Vector3d& offset);
  /// Shifts the time axis so that the trajectory starts at `t0`.
  void retime(double t0);

  const std::vector<double>& sample_times() const { return t_; }

 private:
  std::size_t segment(double t) const;
  void compute_yaw();

  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_, v_;
  std::vector<double> yaw_;
  std::vector<std::pair<double, double>> gaps_;
};

/// Straight line from `from` to `to` at constant `speed`, then hovering at `to` until `duration`
/// (duration <= 0: ends on arrival). Starts and stops with `accel` (m/s^2) ramps.
Trajectory make_line(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double speed, double duration,
                     double accel = 2.0);
/// Horizontal circle (counter-clockwise from the +x side of `center`).
Trajectory make_circle(const Eigen::Vector3d& center, double radius, double speed, double revolutions);
/// Horizontal figure eight (lemniscate of Gerono) spanning 2*radius along x and radius along y.
Trajectory make_figure8(const Eigen::Vector3d& center, double radius, double speed, double revolutions);
/// Polyline through `points` with one speed per segment (or one speed for all); the velocity
/// changes between segments with bounded acceleration `accel` (parabolic blends).
Trajectory make_waypoints(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& speeds,
                          double accel = 2.0);

/// Options for replaying a real motion-capture flight.
struct MocapCleaning {
  double max_speed = 20.0;  ///< samples implying a faster jump are glitches and dropped (m/s)
  /// Samples farther than this from the line through their neighbours are stale and dropped (m).
  double outlier_distance = 0.05;
  double max_gap = 0.5;     ///< longer holes are marked "ground truth unavailable" (s)
  double smoothing = 0.03;  ///< half-width of the local regression smoothing the samples (s)
  /// Half-width of the regression giving the velocity at the edges of a hole (s): it shapes the
  /// Hermite segment across the hole, so it must not rest on the few samples of a stalled recorder.
  double edge_window = 0.15;
};

/// Builds a trajectory from raw motion-capture samples (time in seconds, any origin): drops
/// glitches, smooths the jitter of the time stamps with a local linear regression, resamples at
/// 100 Hz and marks gaps. The result starts at t = 0.
Trajectory make_from_mocap(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                           const MocapCleaning& options = {});

}  // namespace mavtrack
