// Scenario YAML files (parse_scenario). Relative file names resolve against a directory holding
// one small motion-capture file, so that mocap trajectories can be reached.
#include <fstream>

#include "fuzz_input.hpp"
#include "mavtrack/io/scenario_yaml.hpp"

namespace {

std::filesystem::path base_dir() {
  const auto dir = std::filesystem::temp_directory_path() / ("mavtrack_fuzz_scenario_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "flight.csv") << "t,x,y,z\n0,3,0,1\n0.01,3.01,0,1\n0.02,3.02,0,1\n0.03,3.03,0,1\n0.04,3.04,0,1\n";
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = base_dir();
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    static_cast<void>(mavtrack::parse_scenario(text, dir, "fuzz.yaml"));
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
