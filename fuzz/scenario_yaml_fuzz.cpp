// Scenario YAML files (parse_scenario). Relative file names resolve against a directory holding
// one small motion-capture file, so that mocap trajectories can be reached.
#include <fstream>

#include "fuzz_input.hpp"
#include "mavtrack/io/scenario_yaml.hpp"

namespace {

// Removed again at a normal exit (a crash leaves it behind, next to the crashing input).
struct BaseDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("mavtrack_fuzz_scenario_" + std::to_string(::getpid()));
  BaseDir() {
    std::filesystem::create_directories(path);
    std::ofstream(path / "flight.csv")
        << "t,x,y,z\n0,3,0,1\n0.01,3.01,0,1\n0.02,3.02,0,1\n0.03,3.03,0,1\n0.04,3.04,0,1\n";
  }
  ~BaseDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const BaseDir dir;
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    static_cast<void>(mavtrack::parse_scenario(text, dir.path, "fuzz.yaml"));
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
