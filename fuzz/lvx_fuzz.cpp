// Livox Viewer recordings (LvxReader): LVX v1.1 and LVX2 headers, frames and packages.
#include "fuzz_input.hpp"
#include "mavtrack/io/lvx.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mavtrack::fuzz::InputFile file(".lvx");
  try {
    mavtrack::LvxReader reader(file.write(data, size), 7);
    mavtrack::fuzz::track(reader, size);
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
