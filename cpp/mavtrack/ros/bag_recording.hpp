// Point-cloud recordings as ROS 1 bags (rosbag_storage: no roscore needed). The reader delivers
// one chunk per message of the selected topic (sensor_msgs/PointCloud2 in any layout that
// point_cloud2.hpp reads, or livox_ros_driver[2]/CustomMsg); the writer produces the
// livox_ros_driver2 PointCloud2 layout or CustomMsg, plus the ground truth as
// geometry_msgs/PoseStamped. This header keeps ROS out of its users (pimpl).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/io/recording.hpp"
#include "mavtrack/sim/trajectory.hpp"

namespace mavtrack {

/// What a mavtrack-written bag says besides its points: a std_msgs/String on
/// kRecordingInfoTopic holding "sensor <model>" and "sensor_pose x y z roll pitch yaw" lines
/// (metres, degrees), as the PLY header comments do. Bags from a real driver have none.
struct BagRecordingInfo {
  std::optional<SensorModel> sensor;
  std::optional<SensorPose> sensor_pose;
  double duration_s = 0;  ///< of the point-cloud topic read (0: unknown); not written
};
inline constexpr const char* kRecordingInfoTopic = "/mavtrack/recording_info";
/// The "sensor ..." and "sensor_pose ..." lines of a recording info message.
BagRecordingInfo parse_recording_info(const std::string& text);

struct BagTopic {
  std::string topic, datatype;
  std::uint64_t messages = 0;
  double duration_s = 0;  ///< from the first message's bag time to the last one's
};

/// Point-cloud topics (PointCloud2 or CustomMsg) of a bag; throws InputError when the file is not
/// a readable bag.
std::vector<BagTopic> bag_point_cloud_topics(const std::filesystem::path& path);

/// Reads one point-cloud topic of a bag message by message. An empty `topic` selects the bag's
/// only point-cloud topic; with none or several, the constructor throws InputError listing them.
/// Malformed messages throw InputError from next() naming the file, the message (index, topic,
/// time) and the problem, after every complete point before it has been delivered.
class BagRecordingReader : public PointSource {
 public:
  explicit BagRecordingReader(const std::filesystem::path& path, const std::string& topic = "");
  ~BagRecordingReader() override;

  bool next(PointChunk& chunk) override;

  const std::string& topic() const;
  const std::string& datatype() const;
  const BagRecordingInfo& info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A bag as a Recording (format "bag") for the front ends that open any recording.
Recording open_bag_recording(const std::filesystem::path& path, const std::string& topic = "");

enum class BagCloudFormat { driver2, custommsg };
/// "driver2" | "custommsg"; nullopt otherwise.
std::optional<BagCloudFormat> parse_bag_cloud_format(const std::string& name);

struct BagWriterOptions {
  BagCloudFormat format = BagCloudFormat::driver2;
  std::string topic = "/livox/lidar";
  std::string frame_id = "livox_frame";
  /// Each message holds the points of one period (the Livox drivers publish at 10 Hz).
  double message_period_s = 0.1;
};

/// Streams points into a bag, one message per period, each stamped (bag time) with its last
/// point's time, as a driver publishes it when the period is complete. close() writes the rest.
/// The recording info goes to kRecordingInfoTopic and, with a sensor pose, the mounting to
/// /tf_static (`world` <- the messages' frame), both played back latched.
class BagRecordingWriter {
 public:
  /// Throws InputError when the file cannot be created.
  BagRecordingWriter(const std::filesystem::path& path, const BagWriterOptions& options,
                     const BagRecordingInfo& info = {});
  ~BagRecordingWriter();
  BagRecordingWriter(const BagRecordingWriter&) = delete;
  BagRecordingWriter& operator=(const BagRecordingWriter&) = delete;

  /// Appends time-ordered points (any chunk size; times >= 0).
  void write(std::span<const Point> points);
  void write(const PointChunk& chunk) { write(std::span<const Point>(chunk.points)); }
  /// geometry_msgs/PoseStamped samples of `truth` (heading as orientation) at `rate_hz` over
  /// [t_begin, t_end] seconds on `topic` in frame `frame_id`; times where the truth is
  /// unavailable are left out.
  void write_ground_truth(const Trajectory& truth, double t_begin, double t_end, double rate_hz,
                          const std::string& topic = "/ground_truth", const std::string& frame_id = "world");
  void close();

  std::uint64_t points_written() const;
  std::uint64_t messages_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavtrack
