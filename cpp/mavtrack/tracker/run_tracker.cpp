#include "mavtrack/tracker/run_tracker.hpp"

#include <chrono>

namespace mavtrack {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void drain(Tracker& tracker, const TrackSink& sink) {
  for (const Estimate& e : tracker.take_estimates())
    if (sink.estimate) sink.estimate(e);
  for (const ValidationResult& v : tracker.take_validations())
    if (sink.validation) sink.validation(v);
  for (const IntegrationDecision& d : tracker.take_decisions())
    if (sink.decision) sink.decision(d);
  for (const Demotion& d : tracker.take_demotions())
    if (sink.demotion) sink.demotion(d);
}

}  // namespace

RunStats run_tracker(PointSource& source, Tracker& tracker, const TrackSink& sink, const TrackStart& start,
                     const std::function<void(const PointChunk&)>& before_chunk) {
  RunStats stats;
  const auto t_start = std::chrono::steady_clock::now();
  PointChunk chunk;
  bool first = true;
  TimeNs next_progress = 0;
  const TimeNs progress_step = s_to_ns(sink.progress_period_s);
  while (source.next(chunk)) {
    if (chunk.points.empty()) continue;
    if (first) {
      stats.first_t = chunk.begin();
      next_progress = stats.first_t + progress_step;
      first = false;
      if (start.position)
        tracker.initialize(stats.first_t, *start.position);
      else
        tracker.start_search(stats.first_t);
    }
    if (before_chunk) before_chunk(chunk);
    const auto t0 = std::chrono::steady_clock::now();
    tracker.process(chunk.points);
    stats.processing_s += seconds_since(t0);
    stats.points_processed += static_cast<std::int64_t>(chunk.points.size());
    stats.last_t = chunk.end();
    drain(tracker, sink);
    if (sink.progress && stats.last_t >= next_progress) {
      sink.progress(stats.last_t);
      next_progress = stats.last_t + progress_step;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  tracker.finish();
  stats.processing_s += seconds_since(t0);
  drain(tracker, sink);
  stats.total_s = seconds_since(t_start);
  return stats;
}

TrackerConfig config_for_recording(TrackerConfig user, std::optional<SensorModel> sensor,
                                   std::optional<SensorPose> pose) {
  if (sensor) user.sensor.model = *sensor;
  if (pose) user.sensor.pose = *pose;
  return user;
}

}  // namespace mavtrack
