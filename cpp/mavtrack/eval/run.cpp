#include "mavtrack/eval/run.hpp"

#include <cmath>

#include "mavtrack/sim/simulator.hpp"

namespace mavtrack {

TrackerConfig config_for_scenario(const Scenario& scenario, TrackerConfig base) {
  // The MAV is known (the paper's assumption): the user's configuration gives its size. The
  // recording (recording.ply, a bag) carries the sensor model and its mounting.
  base.target.size = scenario.target.shape.extents();
  return config_for_recording(std::move(base), scenario.sensor.model, scenario.sensor.pose);
}

TrackStart start_for_scenario(const Scenario& scenario, bool auto_init) {
  if (auto_init) return {};
  const Trajectory& truth = scenario.target.trajectory;
  return {truth.position(truth.start())};
}

std::vector<TrackSample> track_samples(const std::vector<Estimate>& estimates) {
  std::vector<TrackSample> out;
  out.reserve(estimates.size());
  for (const Estimate& e : estimates) out.push_back({e.t, e.p, e.v, e.status == TrackStatus::lost});
  return out;
}

EvalResult evaluate(const Scenario& scenario, const TrackerConfig& config, const EvalOptions& options) {
  EvalResult result;
  Simulator sim(scenario);
  TrackerConfig tracker_config = config_for_scenario(scenario, config);
  // The simulator delivers its points in time order: no reorder window, so that in closed loop
  // each yaw command comes from every point so far.
  tracker_config.input.reorder_window_s = 0;
  Tracker tracker(tracker_config);
  tracker.keep_filter_log();
  const Trajectory& truth = scenario.target.trajectory;

  TrackSink sink;
  sink.estimate = [&](const Estimate& e) { result.estimates.push_back(e); };
  sink.validation = [&](const ValidationResult& v) { result.validations.push_back(v); };
  sink.decision = [&](const IntegrationDecision& d) { result.decisions.push_back(d); };
  sink.demotion = [&](const Demotion& d) { result.demotions.push_back(d); };
  sink.progress = options.progress;
  // Returns on the MAV: within its half diagonal plus 3 sigma of range noise of the true
  // position. The robot only turns about the sensor, so a return's range from the sensor rules
  // out most returns before any transform.
  const double noise = scenario.sensor.range_noise.value_or(sensor_spec(scenario.sensor.model).range_noise);
  const double on_mav = 0.5 * scenario.target.shape.extents().norm() + 3.0 * noise;
  const Eigen::Vector3d sensor_origin = scenario.sensor.pose.position;
  // Only the last return of each grid step of the metrics matters to the oracle (it extrapolates
  // from the latest return before each grid time), so a long flight keeps one time per step.
  std::vector<double> returns_on_mav;
  std::int64_t n_returns = 0;
  const double step = options.metrics.grid_step;
  auto collect_returns = [&](const PointChunk& chunk) {
    const double tm = ns_to_s(chunk.begin() + (chunk.end() - chunk.begin()) / 2);
    const double range = (truth.position(tm) - sensor_origin).norm();
    const double slack = on_mav + 10.0 * ns_to_s(chunk.end() - chunk.begin()) + 0.01;  // 10 m/s over the chunk
    for (const Point& p : chunk.points) {
      if (p.is_no_return() || std::abs(p.xyz.cast<double>().norm() - range) > slack) continue;
      const double t = ns_to_s(p.t);
      if ((sim.sensor_to_world(p.t) * p.xyz.cast<double>() - truth.position(t)).norm() > on_mav) continue;
      ++n_returns;
      if (!returns_on_mav.empty() && std::floor(returns_on_mav.back() / step) == std::floor(t / step))
        returns_on_mav.back() = t;
      else
        returns_on_mav.push_back(t);
    }
  };
  // In closed loop: odometry first (the robot knows its own yaw), then the command for what
  // follows. In open loop the robot stands still, as in a recording.
  auto before = [&](const PointChunk& chunk) {
    if (options.keep_in_fov) {
      tracker.add_odometry(chunk.begin(), sim.robot_yaw(chunk.begin()));
      tracker.add_odometry(chunk.end(), sim.robot_yaw(chunk.end()));
    }
    collect_returns(chunk);
  };
  struct ClosedLoop : PointSource {
    Simulator& sim;
    Tracker& tracker;
    bool enabled;
    ClosedLoop(Simulator& s, Tracker& t, bool e) : sim(s), tracker(t), enabled(e) {}
    bool next(PointChunk& c) override {
      if (enabled) sim.command_yaw_rate(tracker.yaw_rate_command());
      return sim.next(c);
    }
  } source(sim, tracker, options.keep_in_fov);
  result.stats = run_tracker(source, tracker, sink, start_for_scenario(scenario, options.auto_init), before);

  result.ground = tracker.ground_plane();
  result.metrics = score_track(track_samples(result.estimates), truth, 0.0, scenario.duration, options.metrics);
  result.smoothed = smoothed(tracker, result.estimates, result.stats.input);
  result.smoothed_metrics = score_track(track_samples(result.smoothed), truth, 0.0, scenario.duration, options.metrics);
  result.return_bound = score_returns(returns_on_mav, truth, 0.0, scenario.duration, options.metrics);
  result.return_bound.returns = n_returns;
  int valid = 0;
  for (const ValidationResult& v : result.validations) valid += v.valid;
  result.validated_fraction = result.validations.empty() ? 0.0 : static_cast<double>(valid) / result.validations.size();
  return result;
}

}  // namespace mavtrack
