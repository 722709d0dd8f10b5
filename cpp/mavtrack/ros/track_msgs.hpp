// The tracker's output as ROS messages (C++17, includes the generated message headers), shared by
// the bag writer and the node. Every stamp is the estimate's sensor time, never the wall clock.
#pragma once

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <visualization_msgs/MarkerArray.h>

#include <deque>
#include <optional>
#include <string>

#include "mavtrack/ros/bridge.hpp"

namespace mavtrack::rosbridge {

/// Topic names.
struct TrackTopics {
  std::string pose = "/mavtrack/pose";          ///< geometry_msgs/PoseStamped (identity orientation)
  std::string point = "/mavtrack/point";        ///< geometry_msgs/PointStamped
  std::string odometry = "/mavtrack/odometry";  ///< nav_msgs/Odometry with the position covariance
  std::string markers = "/mavtrack/markers";    ///< visualization_msgs/MarkerArray
  std::string yaw_rate = "/mavtrack/yaw_rate";  ///< geometry_msgs/Twist (angular.z, rad/s)
  std::string status = "/mavtrack/status";      ///< diagnostic_msgs/DiagnosticArray (node)
};

ros::Time to_ros_time(std::int64_t t_ns);

geometry_msgs::PoseStamped to_pose_msg(const EstimateData& e, const std::string& frame_id);
geometry_msgs::PointStamped to_point_msg(const EstimateData& e, const std::string& frame_id);
/// Position covariance from the filter; orientation and twist covariances are unknown (1e6 on
/// the diagonal); the twist holds the velocity in the same frame.
nav_msgs::Odometry to_odometry_msg(const EstimateData& e, const std::string& frame_id);
geometry_msgs::Twist to_yaw_rate_msg(double yaw_rate);

/// Markers for rviz/Foxglove: the recent track (line strip coloured by status: green tracking,
/// orange coasting, red lost), the gate (translucent sphere) and the last LF validation (text).
class TrackMarkers {
 public:
  explicit TrackMarkers(std::size_t history = 300) : history_(history) {}
  void add(const ValidationData& v) { validation_ = v; }
  visualization_msgs::MarkerArray update(const EstimateData& e, const std::string& frame_id);

 private:
  std::size_t history_;
  std::deque<EstimateData> recent_;
  std::optional<ValidationData> validation_;
};

}  // namespace mavtrack::rosbridge
