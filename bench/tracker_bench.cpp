// Tracker throughput: points per second through Tracker::process with all three streams, on a
// pre-simulated recording held in memory (one core).
#include <benchmark/benchmark.h>

#include <map>

#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/tracker/tracker.hpp"

using namespace mavtrack;

namespace {

struct Recording {
  Scenario scenario;
  std::vector<PointChunk> chunks;
  std::int64_t points = 0;
};

// 10 s of a Tello flying away from a Livox sensor at 1.5 m/s in an open hall, in 1000-point chunks.
const Recording& recording(SensorModel model) {
  static std::map<SensorModel, Recording> cache;
  auto [it, fresh] = cache.try_emplace(model);
  Recording& r = it->second;
  if (fresh) {
    r.scenario.seed = 1;
    r.scenario.duration = 10.0;
    r.scenario.sensor.model = model;
    r.scenario.sensor.pose.position = {0, 0, 0.45};
    r.scenario.sensor.pose.pitch = deg_to_rad(7);
    r.scenario.scene.ground_z = 0.0;
    r.scenario.scene.boxes = {{{24, 0, 4}, {0.3, 30, 8}, 0, 0.6}, {{8, 4.5, 3}, {0.4, 0.4, 6}, 0, 0.5}};
    r.scenario.target.shape = make_tello_shape(0.1);
    r.scenario.target.trajectory = make_line({2, 0, 1}, {15, 0, 1.8}, 1.5, 10.0);
    Simulator sim(r.scenario, SimulatorOptions{1000});
    PointChunk c;
    while (sim.next(c)) {
      r.points += static_cast<std::int64_t>(c.points.size());
      r.chunks.push_back(c);
    }
  }
  return r;
}

void BM_Track(benchmark::State& state, SensorModel model) {
  const Recording& rec = recording(model);
  for (auto _ : state) {
    TrackerConfig cfg;
    cfg.sensor.model = model;
    cfg.sensor.pose = rec.scenario.sensor.pose;
    cfg.sensor.ground_z = 0.0;
    Tracker tracker(cfg);
    tracker.initialize(0, rec.scenario.target.trajectory.position(0));
    for (const PointChunk& c : rec.chunks) tracker.process(c.points);
    tracker.finish();
    benchmark::DoNotOptimize(tracker.take_estimates());
  }
  state.SetItemsProcessed(state.iterations() * rec.points);
  state.counters["realtime_x"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * rec.scenario.duration, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Track, horizon, SensorModel::horizon)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Track, avia, SensorModel::avia)->Unit(benchmark::kMillisecond);
