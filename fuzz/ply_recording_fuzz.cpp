// PLY recordings (PlyRecordingReader): header parsing, ASCII and binary data, truncation.
#include "fuzz_input.hpp"
#include "mavtrack/io/ply_recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mavtrack::fuzz::InputFile file(".ply");
  try {
    // Small chunks so that chunk boundaries fall inside the data.
    mavtrack::PlyRecordingReader reader(file.write(data, size), 7);
    mavtrack::fuzz::track(reader, size);
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
