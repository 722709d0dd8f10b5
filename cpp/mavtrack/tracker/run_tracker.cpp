#include "mavtrack/tracker/run_tracker.hpp"

#include <chrono>

namespace mavtrack {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void drain(GuardedTracker& tracker, const TrackSink& sink) {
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
  GuardedTracker guarded(tracker, tracker.config().input, start.position);
  while (source.next(chunk)) {
    if (chunk.points.empty()) continue;
    if (before_chunk) before_chunk(chunk);
    const auto t0 = std::chrono::steady_clock::now();
    guarded.process(chunk);
    stats.processing_s += seconds_since(t0);
    drain(guarded, sink);
    if (!guarded.started()) continue;
    const TimeNs t = guarded.report().segments.back().last_t;
    if (first) {
      next_progress = guarded.report().segments.front().first_t + progress_step;
      first = false;
    }
    if (sink.progress && t >= next_progress) {
      sink.progress(t);
      next_progress = t + progress_step;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  guarded.finish();
  stats.processing_s += seconds_since(t0);
  drain(guarded, sink);
  stats.input = guarded.report();
  stats.points_processed = stats.input.counts.passed;
  if (guarded.started()) {
    stats.first_t = stats.input.segments.front().first_t;
    stats.last_t = stats.input.segments.back().last_t;
  }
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
