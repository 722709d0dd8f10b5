// sensor_msgs/PointCloud2 decoding from raw ROS serialisation (parse_cloud + decode_cloud).
#include <span>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/point_cloud2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<mavtrack::Point> out;
  try {
    mavtrack::decode_cloud_bytes(std::span(data, size), out, "fuzz message");
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
