// livox_ros_driver/CustomMsg encoded and decoded from the raw ROS serialisation: no Debian
// package ships the message, so bags and the node handle its bytes directly. Layout (ROS 1
// serialisation, little-endian): std_msgs/Header, uint64 timebase (ns), uint32 point_num,
// uint8 lidar_id, uint8[3] rsvd, CustomPoint[] points with CustomPoint = {uint32 offset_time
// (ns after timebase), float32 x, y, z, uint8 reflectivity, tag, line} (19 bytes, packed).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

/// The type this library writes; livox_ros_driver2/CustomMsg (same layout) is read as well.
inline constexpr std::string_view kCustomMsgType = "livox_ros_driver/CustomMsg";
/// ROS md5sum of livox_ros_driver/CustomMsg (from its message definition).
std::string_view custom_msg_md5();
/// Full message definition (with the Header and CustomPoint dependencies) as ROS tools expect it.
std::string_view custom_msg_definition();
/// True for livox_ros_driver/CustomMsg and livox_ros_driver2/CustomMsg.
bool is_custom_msg_type(std::string_view datatype);

struct CustomMsgHeader {
  std::uint32_t seq = 0;
  TimeNs stamp = 0;  ///< header.stamp
  std::string frame_id;
  TimeNs timebase = 0;  ///< time of the first point; point times are timebase + offset_time
  std::uint32_t point_num = 0;
  std::uint8_t lidar_id = 0;
};

/// Serialises `points` (time-ordered, spanning less than 2^32 ns) as one CustomMsg whose timebase
/// and header stamp are the first point's time. Reflectivity is the intensity rounded to 0..255.
/// Throws std::invalid_argument when the span or a time does not fit the format.
std::vector<std::uint8_t> encode_custom_msg(std::span<const Point> points, const std::string& frame_id,
                                            std::uint32_t seq = 0, std::uint8_t lidar_id = 0);

/// Decodes one serialised CustomMsg, appending its points to `out`. On malformed or truncated
/// bytes every complete point before the problem is appended, then InputError is thrown with
/// `context` (file and message), the byte offset and the problem.
CustomMsgHeader decode_custom_msg(std::span<const std::uint8_t> bytes, std::vector<Point>& out,
                                  const std::string& context);

}  // namespace mavtrack
