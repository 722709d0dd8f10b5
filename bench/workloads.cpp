#include "workloads.hpp"

#include <fmt/format.h>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "mavtrack/core/pose.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/sim/simulator.hpp"

namespace mavtrack::bench {
namespace {

// A hall with walls and columns (the demo's scene): the walls and the ground put most of the
// stream's points far from the MAV, as in the original experiments.
Scenario hall(SensorModel model, double duration) {
  Scenario s;
  s.seed = 1;
  s.duration = duration;
  s.sensor.model = model;
  s.sensor.pose.position = {0, 0, 0.45};
  s.sensor.pose.pitch = deg_to_rad(7);
  s.scene.ground_z = 0.0;
  s.scene.boxes = {{{24, 0, 4}, {0.3, 30, 8}, 0, 0.6},    {{9, 7.5, 4}, {30, 0.3, 8}, 0, 0.6},
                   {{9, -7.5, 4}, {30, 0.3, 8}, 0, 0.6},  {{8, 4.5, 3}, {0.4, 0.4, 6}, 0, 0.5},
                   {{8, -4.5, 3}, {0.4, 0.4, 6}, 0, 0.5}, {{16, 4.5, 3}, {0.4, 0.4, 6}, 0, 0.5},
                   {{16, -4.5, 3}, {0.4, 0.4, 6}, 0, 0.5}};
  s.target.shape = make_tello_shape(0.1);
  // A figure eight 4-14 m in front of the sensor at 2 m/s, repeated for the whole recording.
  double revolutions = 1;
  for (;;) {
    s.target.trajectory = make_figure8({9, 0, 1.5}, 5.0, 2.0, revolutions);
    if (s.target.trajectory.duration() >= duration) break;
    revolutions = std::ceil(revolutions * duration / s.target.trajectory.duration() + 0.5);
  }
  return s;
}

// Merges the streams of several simulators (one per sensor) in time order.
class MergedSource : public PointSource {
 public:
  MergedSource(const Workload& w, int chunk_points) : chunk_points_(static_cast<std::size_t>(chunk_points)) {
    // The first sensor simulates the workload's own scenario (no copy of its ground truth).
    scenarios_.reserve(static_cast<std::size_t>(w.sensors));
    for (int k = 1; k < w.sensors; ++k) {
      scenarios_.push_back(w.scenario);
      scenarios_.back().seed = w.scenario.seed + static_cast<std::uint64_t>(k);
    }
    for (int k = 0; k < w.sensors; ++k) {
      const Scenario& s = k == 0 ? w.scenario : scenarios_[static_cast<std::size_t>(k - 1)];
      heads_.push_back({std::make_unique<Simulator>(s, SimulatorOptions{1000}), {}, 0});
      refill(heads_.back());
    }
  }
  bool next(PointChunk& chunk) override {
    chunk.points.clear();
    while (chunk.points.size() < chunk_points_) {
      Head* best = nullptr;
      for (Head& h : heads_)
        if (h.pos < h.chunk.points.size() && (!best || h.chunk.points[h.pos].t < best->chunk.points[best->pos].t))
          best = &h;
      if (!best) break;
      chunk.points.push_back(best->chunk.points[best->pos++]);
      if (best->pos == best->chunk.points.size()) refill(*best);
    }
    return !chunk.points.empty();
  }

 private:
  struct Head {
    std::unique_ptr<Simulator> sim;
    PointChunk chunk;
    std::size_t pos;
  };
  static void refill(Head& h) {
    h.pos = 0;
    if (!h.sim->next(h.chunk)) h.chunk.points.clear();
  }
  std::size_t chunk_points_;
  std::vector<Scenario> scenarios_;  // the simulators keep references to these
  std::vector<Head> heads_;
};

}  // namespace

double Workload::point_rate() const { return sensor_spec(scenario.sensor.model).point_rate * sensors; }

const std::vector<std::string>& workload_names() {
  static const std::vector<std::string> names{"W1", "W2", "W3", "W4", "tiny"};
  return names;
}

Workload make_workload(std::string_view name, double seconds) {
  Workload w;
  w.name = std::string(name);
  auto len = [&](double standard) { return seconds > 0 ? seconds : standard; };
  if (name == "W1" || name == "tiny") {
    w.scenario = hall(SensorModel::horizon, len(name == "W1" ? 60.0 : 3.0));
    w.description = "Horizon, Tello figure eight at 2 m/s in a hall";
  } else if (name == "W2") {
    w.scenario = hall(SensorModel::avia, len(60.0));
    w.description = "Avia, the same flight";
  } else if (name == "W3") {
    w.scenario = hall(SensorModel::horizon, len(600.0));
    w.description = "Horizon, the W1 flight continued (memory growth)";
  } else if (name == "W4") {
    w.scenario = hall(SensorModel::horizon, len(10.0));
    w.sensors = 11;
    w.description = "11 co-located Horizons merged: a spinning-lidar-like 2.6 M points/s";
  } else {
    throw std::invalid_argument(fmt::format("unknown workload '{}' (W1, W2, W3, W4, tiny)", name));
  }
  return w;
}

std::unique_ptr<PointSource> open_stream(const Workload& w, int chunk_points) {
  return std::make_unique<MergedSource>(w, chunk_points);
}

std::vector<Point> load_points(const Workload& w, const std::filesystem::path& cache_dir, bool& simulated) {
  namespace fs = std::filesystem;
  const fs::path file = cache_dir / fmt::format("{}-{:g}s.ply", w.name, w.scenario.duration);
  std::error_code ec;
  const auto exe_time = fs::last_write_time("/proc/self/exe", ec);
  std::vector<Point> points;
  points.reserve(static_cast<std::size_t>(w.point_rate() * w.scenario.duration) + 1000);
  if (fs::exists(file) && (ec || fs::last_write_time(file) > exe_time)) {
    PlyRecordingReader reader(file, 100000);
    PointChunk c;
    while (reader.next(c)) points.insert(points.end(), c.points.begin(), c.points.end());
    simulated = false;
    return points;
  }
  fs::create_directories(cache_dir);
  const fs::path tmp = file.string() + ".part";
  {
    PlyRecordingInfo info;
    info.sensor = w.scenario.sensor.model;
    info.sensor_pose = w.scenario.sensor.pose;
    PlyRecordingWriter writer(tmp, info, 1u << 22);
    auto source = open_stream(w, 10000);
    PointChunk c;
    while (source->next(c)) {
      writer.write(c);
      points.insert(points.end(), c.points.begin(), c.points.end());
    }
    writer.close();
  }
  fs::rename(tmp, file);
  simulated = true;
  return points;
}

}  // namespace mavtrack::bench
