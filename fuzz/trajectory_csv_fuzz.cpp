// Motion-capture trajectory CSV files: parsing, sequence-time restoration and the cleaning that
// turns the samples into a trajectory (load_mocap_trajectory), then a few evaluations of it.
#include "fuzz_input.hpp"
#include "mavtrack/io/trajectory_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mavtrack::fuzz::InputFile file(".csv");
  try {
    const mavtrack::Trajectory traj = mavtrack::load_mocap_trajectory(file.write(data, size));
    if (!traj.empty()) {
      for (double s : {0.0, 0.37, 1.0}) {
        const double t = traj.start() + s * traj.duration();
        static_cast<void>(traj.position(t));
        static_cast<void>(traj.velocity(t));
        static_cast<void>(traj.yaw(t));
        static_cast<void>(traj.available(t));
      }
    }
  } catch (const mavtrack::InputError&) {
  }
  return 0;
}
