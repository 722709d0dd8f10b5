// Standard benchmark workloads: deterministic simulator recordings (the simulator is
// deterministic per seed), cached as PLY recordings under the build directory.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/scenario.hpp"

namespace mavtrack::bench {

struct Workload {
  std::string name;         ///< W1, W2, W3, W4 or tiny
  std::string description;  ///< one line for the reports
  Scenario scenario;        ///< sensor, scene and flight (seed of the first sensor)
  /// Co-located sensors of the same model whose streams are merged in time order (W4: eleven
  /// Horizons with different power-on phases give a 2.6 M points/s stream).
  int sensors = 1;
  double point_rate() const;  ///< points per second of the merged stream (returns and no-returns)
};

/// The names make_workload accepts.
const std::vector<std::string>& workload_names();
/// Builds a workload; `seconds` > 0 shortens (or lengthens) it. Throws std::invalid_argument for
/// an unknown name.
Workload make_workload(std::string_view name, double seconds = 0);

/// Streams the workload straight from the simulator(s), in time order; `w` must outlive it.
std::unique_ptr<PointSource> open_stream(const Workload& w, int chunk_points = 100);

/// Every point of the workload in memory. Read from `cache_dir`/<name>-<seconds>s.ply when that
/// file exists and is newer than this executable (a rebuilt simulator invalidates it), else
/// simulated and written there. `simulated` tells which happened.
std::vector<Point> load_points(const Workload& w, const std::filesystem::path& cache_dir, bool& simulated);

}  // namespace mavtrack::bench
