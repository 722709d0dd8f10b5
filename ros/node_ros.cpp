// C++17: roscpp and the generated message headers (see node_ros.hpp).
#include "node_ros.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <topic_tools/shape_shifter.h>

#include <mutex>
#include <sstream>

#include "mavtrack/ros/track_msgs.hpp"

namespace mavtrack::rosnode {

struct RosNode::Impl {
  ros::NodeHandle nh, pnh{"~"};
  NodeParams params;
  rosbridge::TrackTopics topics;
  rosbridge::TrackMarkers markers;
  std::mutex markers_mutex;
  ros::Subscriber cloud_sub, init_sub;
  ros::Publisher pose, point, odometry, marker, yaw_rate, status;
};

RosNode::RosNode(int& argc, char** argv) {
  ros::init(argc, argv, "mavtrack_node");
  impl_ = std::make_unique<Impl>();
}

RosNode::~RosNode() = default;

NodeParams RosNode::params() const {
  NodeParams p;
  const ros::NodeHandle& n = impl_->pnh;
  n.param<std::string>("config", p.config, p.config);
  n.param<std::string>("mode", p.mode, p.mode);
  n.param<std::string>("input_topic", p.input_topic, p.input_topic);
  n.param<std::string>("input_type", p.input_type, p.input_type);
  n.param<std::string>("init_topic", p.init_topic, p.init_topic);
  n.param<std::string>("frame_id", p.frame_id, p.frame_id);
  n.param<int>("queue_size", p.queue_size, p.queue_size);
  // A YAML list from a launch file or rosparam; "x,y,z" or "[x, y, z]" from the command line,
  // where roscpp keeps `_init:=...` as a string.
  if (!n.getParam("init", p.init)) {
    std::string text;
    if (n.getParam("init", text) && text == "auto") {
      p.auto_init = true;
    } else if (!text.empty()) {
      for (char& c : text)
        if (c == ',' || c == '[' || c == ']') c = ' ';
      std::istringstream in(text);
      for (double v; in >> v;) p.init.push_back(v);
      if (p.init.size() != 3) p.init.assign(1, 0.0);  // reported as malformed by the caller
    }
  }
  return p;
}

void RosNode::start(const NodeParams& p, std::function<void(InputMessage&&)> on_cloud,
                    std::function<void(const std::array<double, 3>&)> on_init) {
  Impl& m = *impl_;
  m.params = p;
  // roscpp's own queue stays short: the tracker-side queue is the one that drops and counts.
  m.cloud_sub = m.nh.subscribe<topic_tools::ShapeShifter>(
      p.input_topic, 2, [on_cloud](const topic_tools::ShapeShifter::ConstPtr& msg) {
        InputMessage in;
        in.datatype = msg->getDataType();
        in.bytes.resize(msg->size());
        ros::serialization::OStream s(in.bytes.data(), static_cast<std::uint32_t>(in.bytes.size()));
        msg->write(s);
        on_cloud(std::move(in));
      });
  m.init_sub = m.nh.subscribe<geometry_msgs::PoseStamped>(
      p.init_topic, 1, [on_init](const geometry_msgs::PoseStamped::ConstPtr& msg) {
        on_init({msg->pose.position.x, msg->pose.position.y, msg->pose.position.z});
      });
  m.pose = m.nh.advertise<geometry_msgs::PoseStamped>(m.topics.pose, 100);
  m.point = m.nh.advertise<geometry_msgs::PointStamped>(m.topics.point, 100);
  m.odometry = m.nh.advertise<nav_msgs::Odometry>(m.topics.odometry, 100);
  m.marker = m.nh.advertise<visualization_msgs::MarkerArray>(m.topics.markers, 10);
  m.yaw_rate = m.nh.advertise<geometry_msgs::Twist>(m.topics.yaw_rate, 10);
  m.status = m.nh.advertise<diagnostic_msgs::DiagnosticArray>(m.topics.status, 10);
}

void RosNode::publish(const rosbridge::EstimateData& e) {
  Impl& m = *impl_;
  if (e.status != 2) {
    m.pose.publish(rosbridge::to_pose_msg(e, m.params.frame_id));
    m.point.publish(rosbridge::to_point_msg(e, m.params.frame_id));
    m.odometry.publish(rosbridge::to_odometry_msg(e, m.params.frame_id));
  }
  std::lock_guard<std::mutex> lock(m.markers_mutex);
  m.marker.publish(m.markers.update(e, m.params.frame_id));
}

void RosNode::publish(const rosbridge::ValidationData& v) {
  std::lock_guard<std::mutex> lock(impl_->markers_mutex);
  impl_->markers.add(v);
}

void RosNode::publish_yaw_rate(double yaw_rate) { impl_->yaw_rate.publish(rosbridge::to_yaw_rate_msg(yaw_rate)); }

void RosNode::publish_status(std::int64_t t, int level, const std::string& message, const KeyValues& values) {
  diagnostic_msgs::DiagnosticArray a;
  a.header.stamp = rosbridge::to_ros_time(t);
  diagnostic_msgs::DiagnosticStatus s;
  s.level = static_cast<std::uint8_t>(level);
  s.name = "mavtrack_node: tracker";
  s.hardware_id = impl_->params.input_topic;
  s.message = message;
  for (const auto& [k, v] : values) {
    diagnostic_msgs::KeyValue kv;
    kv.key = k;
    kv.value = v;
    s.values.push_back(kv);
  }
  a.status.push_back(s);
  impl_->status.publish(a);
}

void RosNode::info(const std::string& text) { ROS_INFO("%s", text.c_str()); }
void RosNode::warn(const std::string& text) { ROS_WARN("%s", text.c_str()); }

void RosNode::spin() { ros::spin(); }

}  // namespace mavtrack::rosnode
