// ROS 1 bags (BagRecordingReader): rosbag_storage for indexed bags, the record scanner for cut
// ones, then every message of the point-cloud topic.
#include "fuzz_input.hpp"
#include "mavtrack/ros/bag_recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mavtrack::fuzz::InputFile file(".bag");
  try {
    mavtrack::BagRecordingReader reader(file.write(data, size));
    mavtrack::fuzz::track(reader, size);
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
