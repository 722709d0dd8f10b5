// Generates what a Livox sensor records while the target flies: one ray per scan-pattern point,
// exact ray casting against the scene and the moving objects, beam divergence (mixed pixels at
// object edges), reflectivity-dependent detection range and range noise.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/scan_pattern.hpp"
#include "mavtrack/sim/scenario.hpp"

namespace mavtrack {

struct SimulatorOptions {
  int chunk_points = 100;  ///< points per chunk (a Livox Ethernet packet carries ~100)
  /// Echoes from surfaces closer than this along one beam merge into one return at their
  /// energy-weighted mean range (the pulse length of a Livox laser is ~3 ns, i.e. ~0.45 m).
  double echo_merge_distance = 0.45;
  int footprint_rays = 9;  ///< sub-rays across the beam footprint near moving objects
};

class Simulator : public PointSource {
 public:
  explicit Simulator(const Scenario& scenario, SimulatorOptions options = {});

  bool next(PointChunk& chunk) override;

  /// Time of the next point to be generated.
  TimeNs now() const;
  /// End of the recording.
  TimeNs end_time() const { return end_; }
  /// Commands the robot's yaw rate (rad/s) from now on (closed-loop keep-in-FoV control).
  void command_yaw_rate(double rate);
  /// Robot yaw at time t (integral of the commanded rates).
  double robot_yaw(TimeNs t) const;
  /// Sensor-to-world transform at time t.
  Eigen::Isometry3d sensor_to_world(TimeNs t) const;

  const Scenario& scenario() const { return scenario_; }
  const ScanPattern& pattern() const { return pattern_; }

  /// Simulates the single point of pattern index `index` (exposed for tests and benchmarks).
  Point simulate_point(std::int64_t index) const;

 private:
  struct PreparedBox {
    Eigen::Vector3d center, half;
    double c, s, reflectivity;
  };
  struct ObjectState {
    const MovingObject* object = nullptr;
    double t0 = 0;
    Eigen::Vector3d p0, v;
    Eigen::Matrix3d world_to_body;
    double radius = 0;
  };
  void prepare(TimeNs t) const;
  Point render(std::int64_t index) const;
  std::optional<Hit> intersect_scene(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

  struct YawSegment {
    TimeNs t0;
    double yaw0, rate;
  };

  const Scenario& scenario_;
  SimulatorOptions options_;
  ScanPattern pattern_;
  double range_noise_;
  double energy_threshold_;  // reflectivity * cos / r^2 at the detection limit
  double max_range_;
  std::int64_t next_index_ = 0;
  TimeNs end_;
  std::vector<YawSegment> yaw_;
  Eigen::Matrix3d mount_rotation_;
  std::vector<PreparedBox> boxes_;
  mutable std::vector<ObjectState> objects_;  // per-chunk state of the moving objects
};

}  // namespace mavtrack
