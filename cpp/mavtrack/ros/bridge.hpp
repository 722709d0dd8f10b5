// The C++17 boundary to ROS 1. Debian's generated ROS 1 message headers do not compile as C++20
// (they use std::allocator<void>::rebind), so the translation units that include them are built
// as C++17 (target mavtrack_ros_bridge) and talk to the C++20 rest only through this header:
// plain structs, std types, no core headers. Errors are std::runtime_error with rosbag's message.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mavtrack::rosbridge {

struct TypeInfo {
  std::string datatype, md5, definition;
};
/// sensor_msgs/PointCloud2 (from the installed message package).
TypeInfo point_cloud2_type();

/// tf2_msgs/TFMessage as bytes: a uint32 count and that many geometry_msgs/TransformStamped.
TypeInfo tf_message_type();
/// One transform of a TFMessage.
struct TransformData {
  std::string parent, child;
  std::int64_t stamp = 0;
  std::array<double, 3> translation{};
  std::array<double, 4> rotation{0, 0, 0, 1};  ///< x, y, z, w
};
/// Decodes a serialised tf2_msgs/TFMessage; throws std::runtime_error when it is malformed.
std::vector<TransformData> decode_tf_message(const std::vector<std::uint8_t>& bytes);

struct TopicInfo {
  std::string topic, datatype;
  std::uint64_t messages = 0;
  std::int64_t begin_ns = 0, end_ns = 0;  ///< bag times of the first and the last message
};

struct RawMessage {
  std::string datatype;
  std::int64_t time_ns = 0;  ///< bag (receive) time
  std::vector<std::uint8_t> bytes;
};

/// Raw read access to a bag.
class BagReader {
 public:
  explicit BagReader(const std::string& path);
  ~BagReader();
  std::vector<TopicInfo> topics() const;
  /// The data of every std_msgs/String on `topic`.
  std::vector<std::string> strings(const std::string& topic) const;
  /// Iterates `topic` from its first message.
  void select(const std::string& topic);
  bool next(RawMessage& m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One tracker estimate in plain numbers (world frame).
struct EstimateData {
  std::int64_t t = 0;  ///< sensor time, ns
  std::array<double, 3> p{}, v{};
  std::array<double, 9> cov{};  ///< position covariance, row-major
  int status = 2;               ///< 0 tracking, 1 coasting, 2 lost
  double gate_radius = 0;       ///< for the gate marker (m)
};

struct ValidationData {
  bool valid = false;
  double iou = 0;
  int observed_points = 0;
};

/// Bag writing: raw messages (the codecs' bytes) and the typed messages the tracker produces.
class BagWriter {
 public:
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  /// Times below ros::TIME_MIN (1 ns) are written at 1 ns.
  void write_raw(const std::string& topic, std::int64_t t, const TypeInfo& type,
                 const std::vector<std::uint8_t>& bytes);
  /// `latched`: played back latched (rosbag play), so that a node subscribing later gets it.
  void write_string(const std::string& topic, std::int64_t t, const std::string& data, bool latched = false);
  /// One tf2_msgs/TFMessage on /tf_static (latched): frame `child` at `translation` with the
  /// unit quaternion `rotation` (x, y, z, w) in frame `parent`.
  void write_tf_static(std::int64_t t, const std::string& parent, const std::string& child,
                       const std::array<double, 3>& translation, const std::array<double, 4>& rotation);
  /// geometry_msgs/PoseStamped with the heading `yaw` as orientation.
  void write_pose(const std::string& topic, std::int64_t t, const std::string& frame_id, std::uint32_t seq,
                  const std::array<double, 3>& p, double yaw);
  /// The tracker's topics (track_msgs.hpp): pose, point and odometry unless lost, markers always.
  void write_estimate(const EstimateData& e, const std::string& frame_id);
  void write_validation(const ValidationData& v);
  void write_yaw_rate(std::int64_t t, double yaw_rate);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavtrack::rosbridge
