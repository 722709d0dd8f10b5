#include "mavtrack/tracker/guarded_tracker.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace mavtrack {
namespace {

// A new segment starts this long after the previous one's last point on the tracker's clock:
// after every frame and estimate of that segment.
constexpr TimeNs kSegmentGapNs = 1'000'000;

// t + offset and t - offset, saturated: times may be anything a file holds.
TimeNs shift(TimeNs t, TimeNs offset) {
  TimeNs out = 0;
  if (!__builtin_add_overflow(t, offset, &out)) return out;
  return offset > 0 ? std::numeric_limits<TimeNs>::max() : std::numeric_limits<TimeNs>::min();
}

TimeNs unshift(TimeNs t, TimeNs offset) {
  TimeNs out = 0;
  if (!__builtin_sub_overflow(t, offset, &out)) return out;
  return offset < 0 ? std::numeric_limits<TimeNs>::max() : std::numeric_limits<TimeNs>::min();
}

}  // namespace

TimeNs InputReport::to_sensor(TimeNs tracker_t) const {
  for (auto s = segments.rbegin(); s != segments.rend(); ++s)
    if (tracker_t >= s->tracker_begin || std::next(s) == segments.rend()) return unshift(tracker_t, s->offset);
  return tracker_t;
}

double InputReport::rejected_fraction() const {
  return counts.read > 0 ? static_cast<double>(counts.rejected_total()) / static_cast<double>(counts.read) : 0.0;
}

GuardedTracker::GuardedTracker(Tracker& tracker, const InputConfig& config, std::optional<Eigen::Vector3d> start)
    : tracker_(tracker),
      start_(start),
      guard_(config, {[this](std::span<const Point> points) { track(points); },
                      [this](const ClockReset& reset) { restart(reset); }}) {}

void GuardedTracker::process(const PointChunk& chunk) { guard_.push(chunk); }

void GuardedTracker::finish() {
  guard_.finish();
  if (started()) tracker_.finish();
}

void GuardedTracker::track(std::span<const Point> points) {
  if (points.empty()) return;
  if (!started()) {
    const TimeNs t = points.front().t;
    report_.segments.push_back({t, t, 0, t, 0, !start_});
    if (start_)
      tracker_.initialize(t, *start_);
    else
      tracker_.start_search(t);
  }
  InputSegment& s = report_.segments.back();
  s.last_t = points.back().t;
  if (s.offset == 0) return tracker_.process(points);
  shifted_.assign(points.begin(), points.end());
  for (Point& p : shifted_) p.t = shift(p.t, s.offset);
  tracker_.process(shifted_);
}

void GuardedTracker::restart(const ClockReset& reset) {
  if (!started()) return;
  // Everything the old segment holds comes out before the new one begins.
  tracker_.finish();
  pull();
  const InputSegment& old = report_.segments.back();
  const TimeNs old_end = shift(old.last_t, old.offset);  // the old segment's last point, tracker clock
  TimeNs begin = shift(old_end, kSegmentGapNs);
  if (last_) begin = std::max(begin, shift(last_->t, kSegmentGapNs));
  InputSegment s;
  s.first_t = s.last_t = reset.first_t;
  s.tracker_begin = begin;
  s.offset = unshift(begin, reset.first_t);
  s.first_estimate = estimates_out_ + estimates_.size();
  s.searched = tracker_.acquiring() || !last_ || last_->status == TrackStatus::lost;
  report_.segments.push_back(s);
  if (s.searched) {
    tracker_.start_search(begin);
  } else {
    // The flight went on while the clock jumped: the last state, moved on to the old segment's
    // last point (the first point after the jump follows it).
    const double dt = std::max(0.0, ns_to_s(unshift(old_end, last_->t)));
    tracker_.initialize(begin, last_->p + dt * last_->v, last_->v);
  }
}

void GuardedTracker::pull() {
  for (Estimate& e : tracker_.take_estimates()) {
    last_ = e;
    e.t = report_.to_sensor(e.t);
    estimates_.push_back(e);
  }
  for (ValidationResult& v : tracker_.take_validations()) {
    const TimeNs off = unshift(v.t_end, report_.to_sensor(v.t_end));
    v.t_begin = unshift(v.t_begin, off);
    v.t_end = unshift(v.t_end, off);
    validations_.push_back(v);
  }
  for (IntegrationDecision& d : tracker_.take_decisions()) {
    d.t = report_.to_sensor(d.t);
    decisions_.push_back(d);
  }
  for (Demotion& d : tracker_.take_demotions()) {
    const TimeNs off = unshift(d.t, report_.to_sensor(d.t));
    d.t = unshift(d.t, off);
    d.since = unshift(d.since, off);
    demotions_.push_back(d);
  }
}

std::vector<Estimate> GuardedTracker::take_estimates() {
  pull();
  estimates_out_ += estimates_.size();
  return std::exchange(estimates_, {});
}

std::vector<ValidationResult> GuardedTracker::take_validations() {
  pull();
  return std::exchange(validations_, {});
}

std::vector<IntegrationDecision> GuardedTracker::take_decisions() {
  pull();
  return std::exchange(decisions_, {});
}

std::vector<Demotion> GuardedTracker::take_demotions() {
  pull();
  return std::exchange(demotions_, {});
}

const InputReport& GuardedTracker::report() {
  report_.counts = guard_.counts();
  report_.resets = guard_.resets();
  return report_;
}

std::vector<Estimate> smoothed(const Tracker& tracker, std::vector<Estimate> estimates, const InputReport& input) {
  if (input.segments.size() <= 1) return tracker.smoothed(std::move(estimates));
  auto offset = [&](std::size_t i) {
    std::size_t k = input.segments.size() - 1;
    while (k > 0 && input.segments[k].first_estimate > i) --k;
    return input.segments[k].offset;
  };
  for (std::size_t i = 0; i < estimates.size(); ++i) estimates[i].t = shift(estimates[i].t, offset(i));
  std::vector<Estimate> out = tracker.smoothed(std::move(estimates));
  for (std::size_t i = 0; i < out.size(); ++i) out[i].t = unshift(out[i].t, offset(i));
  return out;
}

}  // namespace mavtrack
