// sensor_msgs/PointCloud2 decoding from raw ROS serialisation (parse_cloud + decode_cloud), then
// the decoded points (complete ones also after an error) through the input checks into a tracker.
#include <span>
#include <vector>

#include "fuzz_input.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/point_cloud2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mavtrack::PointChunk chunk;
  try {
    chunk.message_start = mavtrack::decode_cloud_bytes(std::span(data, size), chunk.points, "fuzz message").stamp;
  } catch (const mavtrack::InputError&) {
  }
  mavtrack::fuzz::CheckedTracker tracker(size);
  tracker.process(chunk);
  tracker.finish();
  return 0;
}
