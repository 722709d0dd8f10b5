// livox_ros_driver/CustomMsg decoding from raw ROS serialisation (decode_custom_msg), then the
// decoded points (complete ones also after an error) through the input checks into a tracker.
#include <span>
#include <vector>

#include "fuzz_input.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mavtrack::PointChunk chunk;
  try {
    chunk.message_start = mavtrack::decode_custom_msg(std::span(data, size), chunk.points, "fuzz message").timebase;
  } catch (const mavtrack::InputError&) {
  }
  mavtrack::fuzz::CheckedTracker tracker(size);
  tracker.process(chunk);
  tracker.finish();
  return 0;
}
