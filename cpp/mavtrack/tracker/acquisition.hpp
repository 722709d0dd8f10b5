// Automatic start (`--init auto`): finds the MAV without a known position. The foreground returns
// of short windows (neither the learned static scene nor the ground) are clustered over the whole
// field of view; clusters of the MAV's size become candidates, and the first candidate that keeps
// the MAV's size and return count while it moves along a consistent path is the MAV. A person or a
// larger drone fails the size or count test, clutter and the leftover returns of walls fail the
// path test, a box of the right size fails the motion test.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/tracker/density_model.hpp"
#include "mavtrack/tracker/sensor_noise.hpp"
#include "mavtrack/tracker/trajectory_validator.hpp"

namespace mavtrack {

struct AcquisitionConfig {
  double window_s = 0.1;    ///< clustering window (s): MF-like, dense enough for a Tello to ~12 m
  double max_range = 40.0;  ///< searched out to this range from the sensor (m)
  int min_points = 2;       ///< fewest returns of a candidate cluster in one window (one is any noise return)
  /// A cluster's radius (its farthest point from its centroid, blur removed with the candidate's
  /// velocity) may exceed the MAV's half diagonal by this, plus 3 sigma of point noise (m).
  double size_tolerance = 0.05;
  /// More returns than this times the density model's count for the MAV at the cluster's range
  /// make it a larger object.
  double max_count_ratio = 5.0;
  /// Detections a candidate needs before it is the MAV (its newest 16 are kept) ...
  int confirm_detections = 6;
  double min_travel = 0.25;  ///< ... over which it moved at least this far (m) ...
  /// ... along a path a constant velocity fits within this RMS (m, plus a quarter of the MAV's
  /// diagonal).
  double max_residual = 0.08;
  double max_gap_s = 0.4;  ///< a candidate not seen for this long is dropped
  friend bool operator==(const AcquisitionConfig&, const AcquisitionConfig&) = default;
};

/// The MAV found: its state at `t`, for Tracker initialisation.
struct AcquisitionLock {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  int detections = 0;
};

class Acquirer {
 public:
  /// max_speed and max_accel (m/s, m/s^2) bound how far a candidate can move between windows.
  Acquirer(const AcquisitionConfig& config, const Eigen::Vector3d& target_size, double max_speed, double max_accel,
           const SensorNoise& noise);

  /// One window's foreground points (world, time-ordered) ending at t_end; returns the MAV once a
  /// candidate is confirmed.
  std::optional<AcquisitionLock> step(std::span<const WorldPoint> points, TimeNs t_end,
                                      const Eigen::Vector3d& sensor_origin, const DensityModel& density);
  void clear() { candidates_.clear(); }

 private:
  struct Cluster {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();  // centroid
    TimeNs t = 0;                                 // mean time of its points
    int n = 0;
    std::vector<std::size_t> members;  // indices into the window's points
    bool used = false;
  };
  struct Detection {
    TimeNs t;
    Eigen::Vector3d p;
    bool fits;  // size and count tests passed with the candidate's velocity
  };
  struct Candidate {
    std::vector<Detection> dets;
  };
  // Constant-velocity least-squares fit through a candidate's detections: position at `t`,
  // velocity, RMS residual.
  struct Fit {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    double rms = 0;
  };
  static Fit fit(const Candidate& k, TimeNs t);
  void cluster(std::span<const WorldPoint> points, const Eigen::Vector3d& sensor_origin);
  // Farthest member from the centroid after removing motion at velocity v (m).
  double radius(const Cluster& c, std::span<const WorldPoint> points, const Eigen::Vector3d& v) const;
  double point_sigma(double distance) const;

  AcquisitionConfig config_;
  Eigen::Vector3d size_;
  double half_diag_, voxel_, max_speed_, max_accel_;
  SensorNoise noise_;
  std::vector<Candidate> candidates_;
  std::vector<Cluster> clusters_;
  // Scratch for the voxel clustering.
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed_;
  std::vector<int> label_;
};

}  // namespace mavtrack
