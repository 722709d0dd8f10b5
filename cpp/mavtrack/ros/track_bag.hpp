// Tracker output as a ROS 1 bag: the topics of track_msgs.hpp (evo reads the PoseStamped and
// PointStamped topics; rviz and Foxglove show all of them). Keeps ROS out of its users.
#pragma once

#include <filesystem>
#include <memory>

#include "mavtrack/tracker/tracker.hpp"

namespace mavtrack::rosbridge {
struct EstimateData;
}

namespace mavtrack {

/// The gate radius the markers show: gate_sigma position sigmas plus the MAV's half diagonal and
/// the margin, capped at gate_max_radius (the tracker's rule without its motion-blur term).
double display_gate_radius(const Estimate& e, const TrackerConfig& config);
/// An estimate in the bridge's plain form (shared with the node).
rosbridge::EstimateData to_estimate_data(const Estimate& e, const TrackerConfig& config);

class TrackBagWriter {
 public:
  /// Throws InputError when the file cannot be created.
  TrackBagWriter(const std::filesystem::path& path, const TrackerConfig& config, const std::string& frame_id = "world");
  ~TrackBagWriter();
  TrackBagWriter(const TrackBagWriter&) = delete;
  TrackBagWriter& operator=(const TrackBagWriter&) = delete;

  /// Pose, point and odometry for non-lost estimates; markers for every estimate.
  void write(const Estimate& e);
  void write(const ValidationResult& v);
  /// Keep-in-FoV command at sensor time t.
  void write_yaw_rate(TimeNs t, double yaw_rate);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavtrack
