// Velocity-constrained cubic Hermite spline through estimated states (the paper's trajectory
// validation): each segment matches the positions and velocities at its two knots. It is C1 but
// deliberately not C2, because a MAV's acceleration can change abruptly between states.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mavtrack {

class HermiteSpline {
 public:
  HermiteSpline() = default;
  /// Knot times (seconds) must be strictly increasing; one position and one velocity per knot.
  /// Throws std::invalid_argument otherwise.
  HermiteSpline(std::vector<double> t, std::vector<Eigen::Vector3d> p, std::vector<Eigen::Vector3d> v);

  bool empty() const { return t_.empty(); }
  double start() const { return t_.front(); }
  double end() const { return t_.back(); }

  /// Position at time t (clamped to [start, end]).
  Eigen::Vector3d position(double t) const;
  /// Velocity at time t (clamped to [start, end]).
  Eigen::Vector3d velocity(double t) const;

  /// Arc length from start() to t.
  double arc_length(double t) const;
  /// Total arc length.
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  /// Time at which the arc length from start() reaches s (clamped to [0, length()]).
  double time_at_arc_length(double s) const;

  struct Sample {
    double t;  ///< seconds
    double s;  ///< arc length from start(), metres
    Eigen::Vector3d p;
  };
  /// Points evenly spaced along the curve, at most `spacing` apart, both ends included. A curve
  /// of zero length (a hover) yields its single point.
  std::vector<Sample> sample_by_arc_length(double spacing) const;

 private:
  std::size_t segment(double t) const;
  double speed(double t) const { return velocity(t).norm(); }

  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_, v_;
  // Arc-length table: tables_t_[k] and s_[k] at kSub sub-steps per segment, so the arc-length
  // inversion is a table lookup plus a Newton step.
  std::vector<double> table_t_, s_;
};

}  // namespace mavtrack
