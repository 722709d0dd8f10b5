// The roscpp side of mavtrack_node (C++17, see cpp/mavtrack/ros/bridge.hpp for why): parameters,
// subscriptions (point clouds as raw bytes through topic_tools::ShapeShifter, so PointCloud2 and
// the Livox CustomMsg arrive the same way) and publishers. No tracker code here.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mavtrack/ros/bridge.hpp"

namespace mavtrack::rosnode {

struct NodeParams {
  std::string config;                         ///< ~config: tracker YAML (the CLI's --config)
  std::string mode;                           ///< ~mode: adaptive | fixed:HZ (empty: the YAML's)
  std::string input_topic = "/livox/lidar";   ///< ~input_topic
  std::string input_type = "auto";            ///< ~input_type: auto | pointcloud2 | custommsg
  std::vector<double> init;                   ///< ~init: [x, y, z] (empty: wait for ~init_topic)
  bool auto_init = false;                     ///< ~init: auto (search for the MAV, Tracker::start_search)
  std::string init_topic = "/mavtrack/init";  ///< ~init_topic: geometry_msgs/PoseStamped
  std::string frame_id = "world";             ///< ~frame_id of the outputs (and TF's parent of the sensor)
  int queue_size = 10;                        ///< ~queue_size: input messages waiting for the tracker
  std::string recording_info_topic = "/mavtrack/recording_info";  ///< what mavtrack bags say of the sensor
};

struct InputMessage {
  std::string datatype;
  std::vector<std::uint8_t> bytes;
};

/// A transform from TF: `parent` <- `child` (the child frame's pose in the parent frame).
struct FrameTransform {
  std::array<double, 3> translation{};
  std::array<double, 4> rotation{0, 0, 0, 1};  ///< quaternion x, y, z, w
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

class RosNode {
 public:
  /// ros::init with the default SIGINT handler (it shuts roscpp down; spin() then returns).
  RosNode(int& argc, char** argv);
  ~RosNode();
  /// Connects to the ROS master; false when none answers at master_uri() (roscpp would wait for
  /// one forever). Everything below needs it.
  bool connect();
  static std::string master_uri();
  NodeParams params() const;
  /// Subscribes and advertises. Callbacks run on the spinner thread. Besides the point clouds
  /// and the initial pose the node follows /tf_static and /tf (for the sensor's mounting, see
  /// lookup()) and the recording info a mavtrack bag carries (`on_recording_info`: the
  /// std_msgs/String of /mavtrack/recording_info).
  void start(const NodeParams& p, std::function<void(InputMessage&&)> on_cloud,
             std::function<void(const std::array<double, 3>&)> on_init,
             std::function<void(const std::string&)> on_recording_info);
  /// The pose of frame `child` in frame `parent` from the transforms received on /tf_static and
  /// /tf (the latest of each), chained through intermediate frames; none when TF does not
  /// connect them.
  std::optional<FrameTransform> lookup(const std::string& parent, const std::string& child) const;
  /// Calls `tick` every `period_s` of wall time on the spinner thread.
  void every(double period_s, std::function<void()> tick);
  void publish(const rosbridge::EstimateData& e);
  void publish(const rosbridge::ValidationData& v);
  void publish_yaw_rate(double yaw_rate);
  /// diagnostic_msgs/DiagnosticArray stamped with sensor time t; level 0 OK, 1 WARN, 2 ERROR.
  void publish_status(std::int64_t t, int level, const std::string& message, const KeyValues& values);
  void info(const std::string& text);
  void warn(const std::string& text);
  /// Blocks until shutdown (SIGINT, rosnode kill, master gone).
  void spin();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavtrack::rosnode
