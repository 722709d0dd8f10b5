// The prefilter: every return passes here once, on its way from the sensor to the streams'
// point window. It transforms returns to the world (robot yaw per point), keeps those in the
// region of interest around the prediction (blocks of returns tested together), learns the
// static scene, cuts the ground and samples it around the MAV, and shifts returns mixed with a
// surface behind the MAV.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/background_model.hpp"
#include "mavtrack/tracker/extraction.hpp"
#include "mavtrack/tracker/ground_plane.hpp"
#include "mavtrack/tracker/kalman_filter.hpp"
#include "mavtrack/tracker/odometry.hpp"
#include "mavtrack/tracker/point_window.hpp"
#include "mavtrack/tracker/sensor_noise.hpp"
#include "mavtrack/tracker/tracker_config.hpp"

namespace mavtrack {

/// Where the prefilter keeps returns: around the prediction (p, v at t, world).
struct PrefilterRegion {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  TimeNs t = 0;
  double radius = 1.0;          ///< kept within this of the prediction (m)
  double learn_lead = 0;        ///< the background learns this much farther out (m)
  double annulus_inner = 0.15;  ///< ground samples lie beyond this horizontally (m): not the MAV
  double ground_margin = 0.01;  ///< the ground cut's margin under the MAV (m)
};

/// Ground height (world z) under p: the plane where there is one, else the local estimate.
inline std::optional<double> ground_under(const std::optional<GroundPlane>& plane, const GroundModel& local,
                                          const Eigen::Vector3d& p) {
  if (plane) return plane->at(p.x(), p.y());
  return local.height();
}

class Prefilter {
 public:
  Prefilter(const TrackerConfig& config, const SensorNoise& noise);

  /// Tracking: the returns `pts` within [t0, t1] (a slice of the time grid) that lie in the
  /// region go to `out`; the ground under the MAV is sampled when there is no plane.
  void insert(std::span<const Point> pts, TimeNs t0, TimeNs t1, const std::optional<GroundPlane>& plane,
              PointWindow& out);
  /// Searching: every foreground return within the acquisition's range from `collect_from` on
  /// goes to `out`, every return is learned.
  void insert_search(std::span<const Point> pts, TimeNs t0, TimeNs t1, TimeNs collect_from,
                     const std::optional<GroundPlane>& plane, PointWindow& out);

  /// Follows the prediction `pred` (`center`: its position kept above the ground): returns within
  /// `radius` of it are kept, the background learns `learn_lead` farther out.
  void follow(const KalmanState& pred, const Eigen::Vector3d& center, double radius, double learn_lead,
              const std::optional<GroundPlane>& plane);
  const PrefilterRegion& region() const { return region_; }
  /// The ground cut's margin for a return at `range` from a sensor `drop` metres above the ground.
  double ground_margin_at(double range, double drop) const;

  /// Sensor-to-world rotation at the robot's yaw at t (cached).
  const Eigen::Matrix3d& rotation_at(TimeNs t);
  Odometry& odometry() { return odometry_; }
  const Odometry& odometry() const { return odometry_; }
  BackgroundModel& background() { return background_; }
  const BackgroundModel& background() const { return background_; }
  /// Ground heights sampled around the MAV (used without a plane).
  GroundModel& local_ground() { return local_ground_; }
  const GroundModel& local_ground() const { return local_ground_; }

  /// Time of the latest return passed on, and whether any was.
  TimeNs clock() const { return last_t_; }
  bool any() const { return any_; }
  /// Returns later ones must not precede (a restart at t).
  void reset_clock(TimeNs t) { last_t_ = t; }
  /// Returns dropped for coming earlier than one already passed on.
  std::int64_t late() const { return late_; }

 private:
  struct Slice;
  Slice slice(TimeNs t0, TimeNs t1, const std::optional<GroundPlane>& plane);
  // A return within the learning radius (or sampled for the background beyond it).
  void admit(const Slice& s, const Point& pt, float q2, PointWindow& out);

  const TrackerConfig* config_;
  SensorNoise noise_;
  Odometry odometry_;
  BackgroundModel background_;
  GroundModel local_ground_;
  unsigned countdown_;  // returns until the next sampled one (far from the region)
  PrefilterRegion region_;
  Eigen::Matrix3d mount_R_;   // sensor-to-world at robot yaw 0
  Eigen::Matrix3d cached_R_;  // ... at cached_yaw_
  double cached_yaw_ = 0.0;
  TimeNs last_t_ = 0;
  bool any_ = false;
  std::int64_t late_ = 0;
};

}  // namespace mavtrack
