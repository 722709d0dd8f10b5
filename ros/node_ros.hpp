// The roscpp side of mavtrack_node (C++17, see cpp/mavtrack/ros/bridge.hpp for why): parameters,
// subscriptions (point clouds as raw bytes through topic_tools::ShapeShifter, so PointCloud2 and
// the Livox CustomMsg arrive the same way) and publishers. No tracker code here.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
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
  std::string frame_id = "world";             ///< ~frame_id of the outputs
  int queue_size = 10;                        ///< ~queue_size: input messages waiting for the tracker
};

struct InputMessage {
  std::string datatype;
  std::vector<std::uint8_t> bytes;
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

class RosNode {
 public:
  /// ros::init with the default SIGINT handler (it shuts roscpp down; spin() then returns).
  RosNode(int& argc, char** argv);
  ~RosNode();
  NodeParams params() const;
  /// Subscribes and advertises. Callbacks run on the spinner thread.
  void start(const NodeParams& p, std::function<void(InputMessage&&)> on_cloud,
             std::function<void(const std::array<double, 3>&)> on_init);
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
