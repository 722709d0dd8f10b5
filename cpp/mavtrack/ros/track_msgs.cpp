#include "mavtrack/ros/track_msgs.hpp"

#include <cstdio>
#include <stdexcept>

namespace mavtrack::rosbridge {
namespace {

std_msgs::Header header(std::int64_t t, const std::string& frame_id) {
  std_msgs::Header h;
  h.stamp = to_ros_time(t);
  h.frame_id = frame_id;
  return h;
}

geometry_msgs::Point point(const std::array<double, 3>& p, double dz = 0) {
  geometry_msgs::Point out;
  out.x = p[0];
  out.y = p[1];
  out.z = p[2] + dz;
  return out;
}

std_msgs::ColorRGBA colour(float r, float g, float b, float a = 1.f) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

std_msgs::ColorRGBA status_colour(int status) {
  if (status == 0) return colour(0.f, 0.8f, 0.2f);
  if (status == 1) return colour(1.f, 0.6f, 0.f);
  return colour(0.9f, 0.1f, 0.1f);
}

}  // namespace

ros::Time to_ros_time(std::int64_t t) {
  if (t < 0 || t / 1000000000 > 0xffffffffLL)
    throw std::invalid_argument("time " + std::to_string(t) + " ns cannot be a ROS time");
  return ros::Time(static_cast<std::uint32_t>(t / 1000000000), static_cast<std::uint32_t>(t % 1000000000));
}

geometry_msgs::PoseStamped to_pose_msg(const EstimateData& e, const std::string& frame_id) {
  geometry_msgs::PoseStamped m;
  m.header = header(e.t, frame_id);
  m.pose.position = point(e.p);
  m.pose.orientation.w = 1.0;
  return m;
}

geometry_msgs::PointStamped to_point_msg(const EstimateData& e, const std::string& frame_id) {
  geometry_msgs::PointStamped m;
  m.header = header(e.t, frame_id);
  m.point = point(e.p);
  return m;
}

nav_msgs::Odometry to_odometry_msg(const EstimateData& e, const std::string& frame_id) {
  nav_msgs::Odometry m;
  m.header = header(e.t, frame_id);
  m.child_frame_id = "mav";
  m.pose.pose.position = point(e.p);
  m.pose.pose.orientation.w = 1.0;
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 3; ++c) m.pose.covariance[r * 6 + c] = e.cov[r * 3 + c];
  for (std::size_t i = 3; i < 6; ++i) m.pose.covariance[i * 7] = 1e6;
  m.twist.twist.linear.x = e.v[0];
  m.twist.twist.linear.y = e.v[1];
  m.twist.twist.linear.z = e.v[2];
  for (std::size_t i = 0; i < 6; ++i) m.twist.covariance[i * 7] = 1e6;
  return m;
}

geometry_msgs::Twist to_yaw_rate_msg(double yaw_rate) {
  geometry_msgs::Twist m;
  m.angular.z = yaw_rate;
  return m;
}

visualization_msgs::MarkerArray TrackMarkers::update(const EstimateData& e, const std::string& frame_id) {
  recent_.push_back(e);
  while (recent_.size() > history_) recent_.pop_front();
  visualization_msgs::MarkerArray out;

  visualization_msgs::Marker track;
  track.header = header(e.t, frame_id);
  track.ns = "track";
  track.type = visualization_msgs::Marker::LINE_STRIP;
  track.action = visualization_msgs::Marker::ADD;
  track.pose.orientation.w = 1.0;
  track.scale.x = 0.02;
  track.color = status_colour(0);
  for (const EstimateData& r : recent_) {
    track.points.push_back(point(r.p));
    track.colors.push_back(status_colour(r.status));
  }
  out.markers.push_back(track);

  visualization_msgs::Marker gate;
  gate.header = track.header;
  gate.ns = "gate";
  gate.type = visualization_msgs::Marker::SPHERE;
  gate.action = visualization_msgs::Marker::ADD;
  gate.pose.position = point(e.p);
  gate.pose.orientation.w = 1.0;
  gate.scale.x = gate.scale.y = gate.scale.z = 2.0 * e.gate_radius;
  gate.color = status_colour(e.status);
  gate.color.a = 0.25f;
  out.markers.push_back(gate);

  if (validation_) {
    visualization_msgs::Marker text;
    text.header = track.header;
    text.ns = "validation";
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.action = visualization_msgs::Marker::ADD;
    text.pose.position = point(e.p, 0.3);
    text.pose.orientation.w = 1.0;
    text.scale.z = 0.12;
    text.color = validation_->valid ? colour(0.f, 0.8f, 0.2f) : colour(0.9f, 0.1f, 0.1f);
    char buf[96];
    std::snprintf(buf, sizeof buf, "LF %s (IoU %.2f, %d points)", validation_->valid ? "valid" : "invalid",
                  validation_->iou, validation_->observed_points);
    text.text = buf;
    out.markers.push_back(text);
  }
  return out;
}

}  // namespace mavtrack::rosbridge
