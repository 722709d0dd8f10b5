// The ground plane from the static scene: where the user gives no ground height, the tracker
// surveys the returns of the recording's first moments and fits the plane (height and tilt, for a
// robot standing on a slope) the lowest extended surface around the sensor lies on.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

/// z = height + slope_x (x - x0) + slope_y (y - y0) in the world frame, (x0, y0) the sensor's
/// position: `height` is the ground's height under the sensor.
struct GroundPlane {
  double height = 0, slope_x = 0, slope_y = 0;
  double x0 = 0, y0 = 0;
  int inliers = 0;      ///< returns the plane was fitted to (0: given, not estimated)
  double rms_m = 0;     ///< their RMS distance from the plane (m)
  double extent_m = 0;  ///< largest horizontal distance of an inlier from the sensor (m)

  double at(double x, double y) const { return height + slope_x * (x - x0) + slope_y * (y - y0); }
  /// Angle between the plane's normal and the world's z axis (degrees).
  double tilt_deg() const;
};

struct GroundSurveyConfig {
  /// Returns of rays at least this far below the horizon are ground candidates (degrees): the
  /// ground is only ever seen looking down.
  double min_depression_deg = 1.0;
  double min_distance = 0.5, max_distance = 60.0;  ///< horizontal distance from the sensor (m)
  double cell_size = 1.0;                          ///< m; each cell's low quantile votes for the plane
  int min_cell_points = 3;
  double max_tilt_deg = 20.0;  ///< a steeper "ground" is a wall or a ramp: no plane
  int min_inliers = 100;
  int min_cells = 8;
  /// The plane's cells must span this far (m, 10-90 % of them) across their narrowest direction:
  /// a row of cells (a wall's foot) fixes no tilt across it.
  double min_span = 2.0;
};

/// Collects candidate returns and fits the ground plane robustly: each cell's low quantile (the
/// ground is the lowest surface, objects stand on it) gives a robust first plane, refined by least
/// squares on the returns within a few sigma of their noise of it. A MAV standing on the ground
/// leaves a handful of returns among thousands and cannot move it.
class GroundSurvey {
 public:
  GroundSurvey(GroundSurveyConfig config, const Eigen::Vector3d& sensor_origin, double range_sigma,
               double angular_sigma_rad);

  /// A return (world frame); those not looking down enough or out of range are ignored.
  void add(const Eigen::Vector3f& world);
  /// Candidates collected so far.
  std::size_t size() const { return points_.size(); }
  /// The plane, or none where too little ground was seen (no ground in view, too few returns).
  std::optional<GroundPlane> estimate() const;

 private:
  double z_sigma(const Eigen::Vector3d& rel) const;  // height noise of a ground return at `rel`

 public:
  /// z = c + a x + b y, relative to the sensor.
  struct Plane {
    double c = 0, a = 0, b = 0;
    double at(double x, double y) const { return c + a * x + b * y; }
  };

 private:
  // The plane refined by least squares on the returns near it, as a GroundPlane (none when it
  // rests on too few returns or is too steep).
  std::optional<GroundPlane> refine(Plane plane) const;

  GroundSurveyConfig config_;
  Eigen::Vector3d origin_;
  double sr_, sa_, tan_min_;
  std::vector<Eigen::Vector3f> points_;  // relative to the sensor
};

/// The start of a run without a given ground: the first points are held and the static scene's
/// returns among them surveyed; when the survey ends the plane is fitted and the held points are
/// tracked.
class StartupSurvey {
 public:
  /// Surveys from t for duration_s; the returns within `exclusion` of `mav` (a known start) are
  /// no ground. A restart within a running survey only moves the exclusion.
  void begin(TimeNs t, double duration_s, const std::optional<Eigen::Vector3d>& mav, const Eigen::Vector3d& origin,
             double range_sigma, double angular_sigma_rad, double exclusion, double min_range);
  bool active() const { return survey_.has_value(); }
  /// Holds the points of `chunk` before the survey's end and surveys its returns in the world
  /// (`rotation_at(t)`: sensor-to-world rotation); returns how many it held.
  template <class RotationAt>
  std::size_t hold(std::span<const Point> chunk, RotationAt&& rotation_at);
  /// The plane (none where too little ground was seen); the held points move to `held`.
  std::optional<GroundPlane> end(std::vector<Point>& held);

 private:
  std::optional<GroundSurvey> survey_;
  TimeNs end_ = 0;
  std::optional<Eigen::Vector3d> mav_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double exclusion_ = 0;
  float blind2_ = 0;
  std::vector<Point> held_;
};

template <class RotationAt>
std::size_t StartupSurvey::hold(std::span<const Point> chunk, RotationAt&& rotation_at) {
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const Point& pt = chunk[i];
    if (pt.t >= end_) return i;
    held_.push_back(pt);
    if (!pt.xyz.allFinite() || pt.is_no_return() || pt.xyz.squaredNorm() < blind2_) continue;
    const Eigen::Vector3d pw = rotation_at(pt.t) * pt.xyz.cast<double>() + origin_;
    if (mav_ && (pw - *mav_).norm() < exclusion_) continue;
    survey_->add(pw.cast<float>());
  }
  return chunk.size();
}

}  // namespace mavtrack
