// open_recording(): format detection from content and extension, and through it every file
// reader, including the KITTI .bin reader (which has no header to detect). The extension is
// taken from the input's size so that the content itself stays unchanged.
#include <array>

#include "fuzz_input.hpp"
#include "mavtrack/io/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::array<mavtrack::fuzz::InputFile, 6> files{
      mavtrack::fuzz::InputFile(".bin"), mavtrack::fuzz::InputFile(".ply"),  mavtrack::fuzz::InputFile(".pcd"),
      mavtrack::fuzz::InputFile(".lvx"), mavtrack::fuzz::InputFile(".lvx2"), mavtrack::fuzz::InputFile(".xyz")};
  // Half of the inputs go to the KITTI reader: the other readers have their own targets.
  const std::size_t k = size % 10 < 5 ? 0 : size % 10 - 4;
  try {
    mavtrack::RecordingOptions options;
    options.chunk_points = 5;
    if (size % 3 == 0) options.sensor = mavtrack::SensorModel::mid360;
    mavtrack::Recording recording = mavtrack::open_recording(files[k].write(data, size), options);
    mavtrack::fuzz::track(*recording.source, size);
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
