// Simulated flights in tests: the scenarios several tests share and fly(), the tracker over a
// simulated recording with its digest recorded (output_digest.hpp) and its track scored.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mavtrack/eval/metrics.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/scenario.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "support/output_digest.hpp"
#include "support/points.hpp"

namespace mavtrack::test {

/// A Horizon at the origin, the ground 1 m below it, and a Tello of `reflectivity` flying
/// `trajectory` to its end.
inline Scenario make_scenario(Trajectory trajectory, std::uint64_t seed = 3, double reflectivity = 0.5) {
  Scenario sc;
  sc.seed = seed;
  sc.sensor.model = SensorModel::horizon;
  sc.scene.ground_z = -1.0;
  sc.target.shape = make_tello_shape(reflectivity);
  sc.target.trajectory = std::move(trajectory);
  sc.duration = sc.target.trajectory.end();
  return sc;
}

/// At rest at `p` for `duration` seconds.
inline Trajectory hover(const Eigen::Vector3d& p, double duration) {
  return Trajectory({0.0, duration}, {p, p}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
}

/// The short Horizon flight of the command-line tests: a dark Tello on a line 3 -> 6 m, as YAML.
inline std::string short_flight_yaml(double duration_s = 4) {
  std::ostringstream yaml;
  yaml << "seed: 5\nduration: " << duration_s << R"(
sensor: {model: horizon, position: [0, 0, 0.5], rpy: [0, 5, 0]}
scene: {ground_z: 0.0}
target: {model: tello, reflectivity: 0.1}
trajectory: {type: line, from: [3, 0, 1.0], to: [6, 0.5, 1.2], speed: 1.0}
)";
  return yaml.str();
}

/// The short flight as a scenario.
inline Scenario short_flight(double duration_s = 4) {
  return parse_scenario(short_flight_yaml(duration_s), ".", "short.yaml");
}

/// What the tracker emitted over a flight, and its track's metrics.
struct FlightRun {
  Metrics metrics;
  std::vector<Estimate> estimates;
  std::vector<IntegrationDecision> decisions;
  std::vector<ValidationResult> validations;
  std::optional<double> ground;
};

/// The tracker with `cfg` over `chunks` (a recording of `sc`), started at the true state.
inline FlightRun fly(const Scenario& sc, const TrackerConfig& cfg, const std::vector<PointChunk>& chunks) {
  Tracker tracker(cfg);
  const Trajectory& gt = sc.target.trajectory;
  tracker.initialize(0, gt.position(0.0), gt.velocity(0.0));
  FlightRun r;
  auto drain = [&] {
    for (const Estimate& e : tracker.take_estimates()) r.estimates.push_back(e);
    for (const auto& d : tracker.take_decisions()) r.decisions.push_back(d);
    for (const auto& v : tracker.take_validations()) r.validations.push_back(v);
  };
  for (const PointChunk& chunk : chunks) {
    tracker.process(chunk.points);
    drain();
  }
  tracker.finish();
  drain();
  r.ground = tracker.ground_height(gt.position(0.0));
  record_digest(r.estimates, r.decisions, r.validations);
  std::vector<TrackSample> track;
  for (const Estimate& e : r.estimates) track.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
  r.metrics = score_track(track, gt, 0.0, sc.duration);
  return r;
}

/// The same over the simulated recording of `sc`.
inline FlightRun fly(const Scenario& sc, const TrackerConfig& cfg) { return fly(sc, cfg, record(sc)); }

/// The validations that passed.
inline int valid_count(const FlightRun& r) {
  int n = 0;
  for (const ValidationResult& v : r.validations) n += v.valid;
  return n;
}

/// Prints the flight's metrics and validations under `name`.
inline void report(const char* name, const FlightRun& r) {
  std::printf("%-22s ATE RMSE %.4f m  max %.3f m  persistence %.4f  estimates %d  validations %d/%zu valid\n", name,
              r.metrics.ate_rmse_m, r.metrics.max_error_m, r.metrics.persistence, r.metrics.estimates, valid_count(r),
              r.validations.size());
}

}  // namespace mavtrack::test
