// Opening a recording of any supported format (docs/FORMATS.md, "Reading recordings"): the format
// is told from the file's first bytes, else from its extension, and the matching streaming reader
// is returned as a PointSource.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "mavtrack/core/point.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

struct RecordingOptions {
  /// Stream to read: a ROS topic, or for LVX files a device (serial number or device index);
  /// empty: the first one.
  std::string topic;
  std::size_t chunk_points = 1000;  ///< points per delivered chunk
  /// Model whose point interval gives synthetic times to files without per-point times
  /// (single PCD/PLY/KITTI frames); nullopt: the file's own model, else the Horizon.
  std::optional<SensorModel> sensor;
};

struct RecordingInfo {
  std::string format;  ///< "ply", "pcd", "lvx", "lvx2" or "kitti"
  std::optional<SensorModel> sensor;
  std::optional<SensorPose> sensor_pose;
  double duration_s = 0;  ///< sensor time the recording spans, where its index says (0: unknown)
};

struct Recording {
  std::unique_ptr<PointSource> source;
  RecordingInfo info;
};

/// True when the file starts with the ROS bag magic "#ROSBAG V2.0".
bool is_ros_bag(const std::filesystem::path& path);

/// Opens `path` with the reader its content (or, failing that, its extension) calls for.
/// Throws InputError for missing files, ROS bags, unknown formats and malformed headers.
Recording open_recording(const std::filesystem::path& path, const RecordingOptions& options = {});

/// Time of point `index` of a frame recorded without per-point times: index x the model's point
/// interval (ns, rounded), the Livox firing order.
inline TimeNs synthetic_point_time(std::uint64_t index, SensorModel model) {
  return static_cast<TimeNs>(static_cast<double>(index) * sensor_spec(model).point_interval_ns() + 0.5);
}

/// Laser line of point `index` of such a frame: the lasers fire round-robin.
inline std::uint8_t synthetic_line(std::uint64_t index, SensorModel model) {
  return static_cast<std::uint8_t>(index % static_cast<std::uint64_t>(sensor_spec(model).lasers));
}

}  // namespace mavtrack
