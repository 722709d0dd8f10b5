// PCD files (PcdReader): header, ASCII, binary and binary_compressed (LZF) data.
#include "fuzz_input.hpp"
#include "mavtrack/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mavtrack::fuzz::InputFile file(".pcd");
  try {
    mavtrack::PcdReader reader(file.write(data, size), 7);
    mavtrack::fuzz::track(reader, size);
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
