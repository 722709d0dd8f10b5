// C++17: roscpp and the generated message headers (see node_ros.hpp).
#include "node_ros.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <topic_tools/shape_shifter.h>

#include <cmath>
#include <map>
#include <mutex>
#include <sstream>

#include "mavtrack/ros/track_msgs.hpp"

namespace mavtrack::rosnode {

namespace {

using Quaternion = std::array<double, 4>;  // x, y, z, w

Quaternion multiply(const Quaternion& a, const Quaternion& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1], a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3], a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

std::array<double, 3> rotate(const Quaternion& q, const std::array<double, 3>& v) {
  const Quaternion p = multiply(multiply(q, {v[0], v[1], v[2], 0}), {-q[0], -q[1], -q[2], q[3]});
  return {p[0], p[1], p[2]};
}

// a * b: the pose b (in a's child frame) expressed in a's parent frame.
FrameTransform compose(const FrameTransform& a, const FrameTransform& b) {
  FrameTransform out;
  const std::array<double, 3> t = rotate(a.rotation, b.translation);
  for (int k = 0; k < 3; ++k) out.translation[k] = a.translation[k] + t[k];
  out.rotation = multiply(a.rotation, b.rotation);
  return out;
}

FrameTransform inverse(const FrameTransform& a) {
  FrameTransform out;
  out.rotation = {-a.rotation[0], -a.rotation[1], -a.rotation[2], a.rotation[3]};
  const std::array<double, 3> t = rotate(out.rotation, a.translation);
  for (int k = 0; k < 3; ++k) out.translation[k] = -t[k];
  return out;
}

std::string bare(std::string frame) {  // TF frames are compared without a leading '/'
  if (!frame.empty() && frame.front() == '/') frame.erase(0, 1);
  return frame;
}

}  // namespace

struct RosNode::Impl {
  ros::NodeHandle nh, pnh{"~"};
  NodeParams params;
  rosbridge::TrackTopics topics;
  rosbridge::TrackMarkers markers;
  std::mutex markers_mutex;
  ros::Subscriber cloud_sub, init_sub, tf_sub, tf_static_sub, info_sub;
  ros::Publisher pose, point, odometry, marker, yaw_rate, status;
  std::vector<ros::WallTimer> timers;
  mutable std::mutex tf_mutex;
  std::map<std::string, std::pair<std::string, FrameTransform>> tf;  // child -> (parent, pose in parent)

  void add_transforms(const topic_tools::ShapeShifter::ConstPtr& msg) {
    std::vector<std::uint8_t> bytes(msg->size());
    ros::serialization::OStream s(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
    msg->write(s);
    std::vector<rosbridge::TransformData> transforms;
    try {
      transforms = rosbridge::decode_tf_message(bytes);
    } catch (const std::exception& e) {
      ROS_WARN_ONCE("ignoring a malformed TF message: %s", e.what());
      return;
    }
    std::lock_guard<std::mutex> lock(tf_mutex);
    for (const rosbridge::TransformData& t : transforms)
      tf[bare(t.child)] = {bare(t.parent), {t.translation, t.rotation}};
  }
  // The pose of `frame` in the root of its tree, and that root.
  std::pair<std::string, FrameTransform> to_root(std::string frame) const {
    FrameTransform pose;
    for (int depth = 0; depth < 64; ++depth) {
      const auto it = tf.find(frame);
      if (it == tf.end()) break;
      pose = compose(it->second.second, pose);
      frame = it->second.first;
    }
    return {frame, pose};
  }
};

RosNode::RosNode(int& argc, char** argv) { ros::init(argc, argv, "mavtrack_node"); }

RosNode::~RosNode() = default;

bool RosNode::connect() {
  if (!ros::master::check()) return false;
  impl_ = std::make_unique<Impl>();
  return true;
}

std::string RosNode::master_uri() { return ros::master::getURI(); }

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
                    std::function<void(const std::array<double, 3>&)> on_init,
                    std::function<void(const std::string&)> on_recording_info) {
  Impl& m = *impl_;
  m.params = p;
  // roscpp's queue holds as many messages as the tracker-side one: the callback only moves them
  // on, and what is lost anyway shows as a gap in header.seq (counted by the caller).
  m.cloud_sub = m.nh.subscribe<topic_tools::ShapeShifter>(
      p.input_topic, static_cast<std::uint32_t>(std::max(1, p.queue_size)),
      [on_cloud](const topic_tools::ShapeShifter::ConstPtr& msg) {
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
  // TF as raw bytes (tf2_msgs/TFMessage is an array of TransformStamped).
  auto on_tf = [&m](const topic_tools::ShapeShifter::ConstPtr& msg) { m.add_transforms(msg); };
  m.tf_static_sub = m.nh.subscribe<topic_tools::ShapeShifter>("/tf_static", 100, on_tf);
  m.tf_sub = m.nh.subscribe<topic_tools::ShapeShifter>("/tf", 100, on_tf);
  m.info_sub = m.nh.subscribe<std_msgs::String>(
      p.recording_info_topic, 1,
      [on_recording_info](const std_msgs::String::ConstPtr& msg) { on_recording_info(msg->data); });
  m.pose = m.nh.advertise<geometry_msgs::PoseStamped>(m.topics.pose, 100);
  m.point = m.nh.advertise<geometry_msgs::PointStamped>(m.topics.point, 100);
  m.odometry = m.nh.advertise<nav_msgs::Odometry>(m.topics.odometry, 100);
  m.marker = m.nh.advertise<visualization_msgs::MarkerArray>(m.topics.markers, 10);
  m.yaw_rate = m.nh.advertise<geometry_msgs::Twist>(m.topics.yaw_rate, 10);
  m.status = m.nh.advertise<diagnostic_msgs::DiagnosticArray>(m.topics.status, 10);
}

std::optional<FrameTransform> RosNode::lookup(const std::string& parent, const std::string& child) const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.tf_mutex);
  const auto [child_root, child_pose] = m.to_root(bare(child));
  const auto [parent_root, parent_pose] = m.to_root(bare(parent));
  if (child_root != parent_root) return std::nullopt;
  return compose(inverse(parent_pose), child_pose);
}

void RosNode::every(double period_s, std::function<void()> tick) {
  impl_->timers.push_back(
      impl_->nh.createWallTimer(ros::WallDuration(period_s), [tick](const ros::WallTimerEvent&) { tick(); }));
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
