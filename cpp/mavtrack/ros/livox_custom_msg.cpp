#include "mavtrack/ros/livox_custom_msg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/byte_codec.hpp"

namespace mavtrack {
namespace {

constexpr std::size_t kPointBytes = 19;
using rosbytes::Cursor;
using rosbytes::put;

}  // namespace

std::string_view custom_msg_md5() { return "e4d6829bdfe657cb6c21a746c86b21a6"; }

std::string_view custom_msg_definition() {
  return "# Livox publish pointcloud msg format.\n"
         "\n"
         "Header header             # ROS standard message header\n"
         "uint64 timebase          # The time of first point\n"
         "uint32 point_num      # Total number of pointclouds\n"
         "uint8  lidar_id       # Lidar device id number\n"
         "uint8[3]  rsvd        # Reserved use\n"
         "CustomPoint[] points    # Pointcloud data\n"
         "\n"
         "================================================================================\n"
         "MSG: std_msgs/Header\n"
         "uint32 seq\n"
         "time stamp\n"
         "string frame_id\n"
         "\n"
         "================================================================================\n"
         "MSG: livox_ros_driver/CustomPoint\n"
         "# Livox costom pointcloud format.\n"
         "\n"
         "uint32 offset_time      # offset time relative to the base time\n"
         "float32 x               # X axis, unit:m\n"
         "float32 y               # Y axis, unit:m\n"
         "float32 z               # Z axis, unit:m\n"
         "uint8 reflectivity      # reflectivity, 0~255\n"
         "uint8 tag               # livox tag\n"
         "uint8 line              # laser number in lidar\n";
}

bool is_custom_msg_type(std::string_view datatype) {
  return datatype == "livox_ros_driver/CustomMsg" || datatype == "livox_ros_driver2/CustomMsg";
}

std::vector<std::uint8_t> encode_custom_msg(std::span<const Point> points, const std::string& frame_id,
                                            std::uint32_t seq, std::uint8_t lidar_id) {
  const TimeNs base = points.empty() ? 0 : points.front().t;
  if (base < 0) throw std::invalid_argument("CustomMsg: negative time stamp");
  std::vector<std::uint8_t> out;
  out.reserve(40 + frame_id.size() + points.size() * kPointBytes);
  rosbytes::put_header(out, seq, base, frame_id);
  put<std::uint64_t>(out, static_cast<std::uint64_t>(base));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(points.size()));
  put<std::uint8_t>(out, lidar_id);
  for (int i = 0; i < 3; ++i) put<std::uint8_t>(out, 0);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(points.size()));
  for (const Point& p : points) {
    const TimeNs off = p.t - base;
    if (off < 0 || off > std::numeric_limits<std::uint32_t>::max())
      throw std::invalid_argument(
          fmt::format("CustomMsg: point time {} ns is outside timebase {} + 2^32 ns", p.t, base));
    put<std::uint32_t>(out, static_cast<std::uint32_t>(off));
    put<float>(out, p.xyz.x());
    put<float>(out, p.xyz.y());
    put<float>(out, p.xyz.z());
    put<std::uint8_t>(out, static_cast<std::uint8_t>(std::clamp(std::lround(p.intensity), 0L, 255L)));
    put<std::uint8_t>(out, p.tag);
    put<std::uint8_t>(out, p.line);
  }
  return out;
}

CustomMsgHeader decode_custom_msg(std::span<const std::uint8_t> bytes, std::vector<Point>& out,
                                  const std::string& context) {
  Cursor c(bytes, context, "CustomMsg");
  CustomMsgHeader h;
  h.seq = c.get<std::uint32_t>("header.seq");
  const auto sec = c.get<std::uint32_t>("header.stamp");
  const auto nsec = c.get<std::uint32_t>("header.stamp");
  h.stamp = static_cast<TimeNs>(sec) * 1000000000 + nsec;
  h.frame_id = c.get_string("header.frame_id");
  const auto timebase = c.get<std::uint64_t>("timebase");
  if (timebase > static_cast<std::uint64_t>(std::numeric_limits<TimeNs>::max() / 2))
    throw InputError(fmt::format("{}: CustomMsg timebase {} ns is not a valid time", context, timebase));
  h.timebase = static_cast<TimeNs>(timebase);
  h.point_num = c.get<std::uint32_t>("point_num");
  h.lidar_id = c.get<std::uint8_t>("lidar_id");
  c.skip(3, "rsvd");
  const auto n = c.get<std::uint32_t>("points length");
  if (n != h.point_num)
    throw InputError(
        fmt::format("{}: CustomMsg point_num {} does not match the {} points it holds", context, h.point_num, n));
  out.reserve(out.size() + std::min<std::size_t>(n, c.remaining() / kPointBytes));
  for (std::uint32_t i = 0; i < n; ++i) {
    if (c.remaining() < kPointBytes)
      throw InputError(fmt::format("{}: CustomMsg truncated at byte {} of {}: point {} of {} is incomplete", context,
                                   c.pos(), bytes.size(), i, n));
    Point p;
    p.t = h.timebase + c.get<std::uint32_t>("offset_time");
    const float x = c.get<float>("x"), y = c.get<float>("y"), z = c.get<float>("z");
    p.xyz = {x, y, z};
    p.intensity = static_cast<float>(c.get<std::uint8_t>("reflectivity"));
    p.tag = c.get<std::uint8_t>("tag");
    p.line = c.get<std::uint8_t>("line");
    out.push_back(p);
  }
  if (c.remaining() != 0)
    throw InputError(
        fmt::format("{}: CustomMsg has {} unexpected bytes after its {} points", context, c.remaining(), n));
  return h;
}

}  // namespace mavtrack
