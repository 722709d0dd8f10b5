// Simulator throughput: rays per second for the paper-like scenes (one core).
#include <benchmark/benchmark.h>

#include "mavtrack/sim/simulator.hpp"

using namespace mavtrack;

namespace {

// A Tello crossing a hall with walls and columns, as in the demo.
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
  s.target.trajectory = make_line({2, 0, 1}, {17, 0, 2}, 1.5, duration);
  return s;
}

void BM_Simulate(benchmark::State& state, SensorModel model) {
  const Scenario s = hall(model, 1.0);
  std::int64_t points = 0;
  for (auto _ : state) {
    Simulator sim(s);
    PointChunk c;
    while (sim.next(c)) points += static_cast<std::int64_t>(c.points.size());
    benchmark::DoNotOptimize(c.points.data());
  }
  state.SetItemsProcessed(points);
  state.counters["realtime_x"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * s.duration, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Simulate, horizon, SensorModel::horizon)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, avia, SensorModel::avia)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, mid360, SensorModel::mid360)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
