// livox_ros_driver/CustomMsg decoding from raw ROS serialisation (decode_custom_msg).
#include <span>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<mavtrack::Point> out;
  try {
    static_cast<void>(mavtrack::decode_custom_msg(std::span(data, size), out, "fuzz message"));
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
