// Tracker configuration YAML (parse_tracker_config). A configuration the parser accepts must
// also run: it drives a tracker through the input checks over a short simulated stream, which
// loses no point.
#include "fuzz_input.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/tracker_config_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/guarded_tracker.hpp"
#include "mavtrack/tracker/tracker.hpp"

namespace {

// 0.1 s of a Horizon looking at a Tello 4 m away.
std::vector<mavtrack::Point> stream() {
  const mavtrack::Scenario s = mavtrack::parse_scenario(R"(seed: 3
duration: 0.1
sensor: {model: horizon, position: [0, 0, 0.5]}
target: {model: tello, reflectivity: 0.3}
trajectory: {type: line, from: [4, 0, 1.0], to: [5, 0, 1.0], speed: 1.0}
)",
                                                        ".", "stream.yaml");
  mavtrack::Simulator sim(s);
  std::vector<mavtrack::Point> points;
  for (mavtrack::PointChunk c; sim.next(c);) points.insert(points.end(), c.points.begin(), c.points.end());
  return points;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<mavtrack::Point> points = stream();
  mavtrack::TrackerConfig cfg;
  try {
    cfg = mavtrack::parse_tracker_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const mavtrack::InputError&) {
    return 0;
  }
  // Through the input checks with the configuration's `input:` settings, as `mavtrack track` runs.
  mavtrack::Tracker tracker(cfg);
  mavtrack::GuardedTracker guarded(tracker, cfg.input, Eigen::Vector3d(4.0, 0.0, 1.0));
  mavtrack::PointChunk chunk;
  for (std::size_t i = 0; i < points.size(); i += 1000) {
    chunk.points.assign(points.begin() + static_cast<std::ptrdiff_t>(i),
                        points.begin() + static_cast<std::ptrdiff_t>(std::min(points.size(), i + 1000)));
    guarded.process(chunk);
  }
  guarded.finish();
  const mavtrack::InputCounts& counts = guarded.report().counts;
  if (counts.read != static_cast<std::int64_t>(points.size()) || counts.passed != counts.read) std::abort();
  return 0;
}
