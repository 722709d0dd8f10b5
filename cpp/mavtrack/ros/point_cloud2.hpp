// sensor_msgs/PointCloud2 <-> mavtrack points.
//
// Written layout (livox_ros_driver2): x, y, z, intensity float32 at 0/4/8/12, tag uint8 at 16,
// line uint8 at 17, timestamp float64 (absolute ns) at 18; packed, point_step 26, so fields are
// unaligned and read with memcpy. header.stamp is the first point's time.
//
// Read: any little-endian cloud with float32/float64 x, y, z. Optional fields by name:
// intensity | reflectivity (any numeric type), tag, line | ring (integers), and the per-point time
// timestamp | time | t | offset_time. Time units: integer fields are ns (Ouster `t`, Livox
// `offset_time`); float fields are ns for the Livox layout (a float `timestamp` next to `tag` and
// `line`) and seconds otherwise (Velodyne `time`, Hesai/Robosense `timestamp`). Relative or
// absolute is decided per message: the times are offsets from header.stamp when the smallest one
// is below half the stamp (offsets within one message are far smaller than any clock stamp),
// absolute otherwise (for a stamp near 0 both readings agree). Without a time field every point
// gets header.stamp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

/// sensor_msgs/PointField datatypes.
enum class PointFieldType : std::uint8_t { int8 = 1, uint8, int16, uint16, int32, uint32, float32, float64 };

struct PointFieldDesc {
  std::string name;
  std::uint32_t offset = 0;
  PointFieldType datatype = PointFieldType::float32;
  std::uint32_t count = 1;
};

/// A sensor_msgs/PointCloud2 (its data as bytes).
struct PointCloud2Msg {
  std::uint32_t seq = 0;
  TimeNs stamp = 0;
  std::string frame_id;
  std::uint32_t height = 1, width = 0;
  std::vector<PointFieldDesc> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = true;
};

/// ROS 1 serialisation of the message.
std::vector<std::uint8_t> serialize_cloud(const PointCloud2Msg& msg);
/// Parses the serialised message. When the bytes end inside `data`, the complete part is kept
/// and `truncated` is set (decode_cloud() then delivers the complete points before failing);
/// other malformations throw InputError with `context`.
PointCloud2Msg parse_cloud(std::span<const std::uint8_t> bytes, const std::string& context, bool& truncated);

/// One cloud in the livox_ros_driver2 layout. Times round-trip exactly below 2^53 ns (104 days);
/// a float64 absolute clock (~1.7e18 ns) keeps them to 256 ns, a limit of that layout.
PointCloud2Msg make_driver2_cloud(std::span<const Point> points, const std::string& frame_id, std::uint32_t seq = 0);

/// Appends the points of `msg` to `out`. Malformed clouds (missing x/y/z, fields beyond the point
/// step, data shorter than declared, big-endian) throw InputError with `context`, after every
/// complete point before the problem has been appended.
void decode_cloud(const PointCloud2Msg& msg, std::vector<Point>& out, const std::string& context);

/// The header of a decoded cloud.
struct CloudHeader {
  std::uint32_t seq = 0;
  TimeNs stamp = 0;
  std::string frame_id;
};

/// parse_cloud() + decode_cloud() of one serialised message; returns its header.
CloudHeader decode_cloud_bytes(std::span<const std::uint8_t> bytes, std::vector<Point>& out,
                               const std::string& context);

}  // namespace mavtrack
