#include "mavtrack/tracker/point_guard.hpp"

#include <algorithm>
#include <limits>

namespace mavtrack {
namespace {

// Without a reorder window a point this far ahead of the newest still continues the stream
// (Livox points are microseconds apart).
constexpr TimeNs kMinStepNs = 1'000'000;

// At most this many accepted points wait for the window (32 MB): a stream whose times stand still
// must not hold everything it delivers.
constexpr std::size_t kMaxHeld = std::size_t{1} << 20;

bool earlier(const Point& a, const Point& b) { return a.t < b.t; }

}  // namespace

TimeNs PointGuard::plus(TimeNs a, TimeNs b) {  // a + b, saturated: times may be anything
  TimeNs sum = 0;
  if (!__builtin_add_overflow(a, b, &sum)) return sum;
  return b > 0 ? std::numeric_limits<TimeNs>::max() : std::numeric_limits<TimeNs>::min();
}

TimeNs PointGuard::floor() const {
  const TimeNs f = plus(frontier_, -window_);
  return any_passed_ ? std::max(f, last_passed_) : f;
}

std::string_view to_string(RejectReason r) {
  switch (r) {
    case RejectReason::non_finite: return "non_finite";
    case RejectReason::ahead: return "ahead";
    case RejectReason::late: return "late";
  }
  return "unknown";
}

PointGuard::PointGuard(const InputConfig& config, Output output)
    : window_(std::max<TimeNs>(0, s_to_ns(config.reorder_window_s))),
      step_(std::max(window_, kMinStepNs)),
      confirm_(std::max(1, config.confirm_points)),
      out_(std::move(output)) {}

std::int64_t PointGuard::held() const {
  std::size_t n = buffer_.size() - head_ + pending_.size();
  for (const Run& r : runs_) n += r.points.size();
  return static_cast<std::int64_t>(n);
}

void PointGuard::push(const PointChunk& chunk) {
  if (chunk.message_start) on_message(*chunk.message_start);
  for (const Point& p : chunk.points) {
    ++counts_.read;
    if (!p.xyz.allFinite()) {
      ++counts_.rejected[static_cast<int>(RejectReason::non_finite)];
      continue;
    }
    ++arrivals_;
    place(p);
    if (!runs_.empty()) expire();
  }
  if (started_) release(plus(frontier_, -window_));
}

void PointGuard::finish() {
  // Nothing follows the open runs. The largest stands if it reached confirm_points, or if the
  // stream never started (a recording of a few points); the others fall.
  if (!runs_.empty()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < runs_.size(); ++i)
      if (runs_[i].points.size() > runs_[best].points.size()) best = i;
    if (!started_ || static_cast<std::int64_t>(runs_[best].points.size()) >= confirm_) confirm(best);
  }
  while (!runs_.empty()) reject(0);
  release(std::numeric_limits<TimeNs>::max());
}

void PointGuard::place(const Point& p) {
  if (started_ && p.t >= floor() && p.t <= plus(frontier_, step_)) return accept(p);
  for (std::size_t i = 0; i < runs_.size(); ++i) {
    Run& r = runs_[i];
    if (!continues(r.max_t, p.t)) continue;
    r.reordered += p.t < r.max_t;
    r.points.push_back(p);
    r.min_t = std::min(r.min_t, p.t);
    r.max_t = std::max(r.max_t, p.t);
    r.last_arrival = arrivals_;
    // In a message stream the next message's start decides (on_message).
    if (message_ < 0 && static_cast<std::int64_t>(r.points.size()) >= confirm_) confirm(i);
    return;
  }
  constexpr std::size_t kMaxRuns = 8;
  if (runs_.size() == kMaxRuns) {  // the smallest falls
    std::size_t least = 0;
    for (std::size_t i = 1; i < runs_.size(); ++i)
      if (runs_[i].points.size() < runs_[least].points.size()) least = i;
    reject(least);
  }
  Run r;
  r.points.push_back(p);
  r.min_t = r.max_t = p.t;
  r.last_arrival = arrivals_;
  r.behind = started_ && p.t < floor();
  runs_.push_back(std::move(r));
  if (message_ < 0 && confirm_ == 1) confirm(runs_.size() - 1);
}

void PointGuard::accept(const Point& p) {
  // The stream goes on where it was: no open run is a jump of the stream.
  while (!runs_.empty()) reject(0);
  counts_.reordered += p.t < frontier_;
  pending_.push_back(p);
  frontier_ = std::max(frontier_, p.t);
}

void PointGuard::on_message(TimeNs start) {
  ++message_;
  // Every open run began in an earlier message, and this message's start judges it: a run ahead
  // of it is malformed, a run behind the stream that this message does not continue was late.
  // The oldest run that the start agrees with stands (a gap, or a reset); the others fall.
  while (!runs_.empty()) {
    const Run& r = runs_.front();
    const bool ahead_of_message = r.min_t > plus(start, window_);
    const bool stream_went_on = r.behind && start >= plus(frontier_, -window_);
    if (ahead_of_message || stream_went_on)
      reject(0);
    else
      confirm(0);
  }
}

void PointGuard::expire() {
  for (std::size_t i = 0; i < runs_.size();) {
    if (arrivals_ - runs_[i].last_arrival > confirm_)
      reject(i);
    else
      ++i;
  }
}

void PointGuard::confirm(std::size_t i) {
  Run r = std::move(runs_[i]);
  runs_.erase(runs_.begin() + static_cast<std::ptrdiff_t>(i));
  counts_.reordered += r.reordered;
  if (started_ && r.behind) {
    // A clock reset: the segment before it ends with everything it holds.
    release(std::numeric_limits<TimeNs>::max());
    const ClockReset reset{any_passed_ ? last_passed_ : frontier_, r.min_t};
    resets_.push_back(reset);
    if (out_.reset) out_.reset(reset);
    any_passed_ = false;
    frontier_ = r.max_t;
    pending_ = std::move(r.points);
  } else {
    // The stream's start, or a gap in it. Points the window has passed meanwhile are late.
    for (const Point& p : r.points) {
      if (started_ && p.t < floor()) {
        ++counts_.rejected[static_cast<int>(RejectReason::late)];
        continue;
      }
      pending_.push_back(p);
    }
    frontier_ = started_ ? std::max(frontier_, r.max_t) : r.max_t;
  }
  started_ = true;
  while (!runs_.empty()) reject(0);
}

void PointGuard::reject(std::size_t i) {
  const Run& r = runs_[i];
  const RejectReason why = started_ && r.max_t < frontier_ ? RejectReason::late : RejectReason::ahead;
  counts_.rejected[static_cast<int>(why)] += static_cast<std::int64_t>(r.points.size());
  runs_.erase(runs_.begin() + static_cast<std::ptrdiff_t>(i));
}

void PointGuard::release(TimeNs up_to) {
  if (!pending_.empty()) {
    // Arrival order is kept among equal times: the output is the points sorted by (time, arrival).
    if (!std::is_sorted(pending_.begin(), pending_.end(), earlier))
      std::stable_sort(pending_.begin(), pending_.end(), earlier);
    const auto mid = static_cast<std::ptrdiff_t>(buffer_.size());
    buffer_.insert(buffer_.end(), pending_.begin(), pending_.end());
    pending_.clear();
    if (mid > static_cast<std::ptrdiff_t>(head_) && buffer_[mid].t < buffer_[mid - 1].t)
      std::inplace_merge(buffer_.begin() + static_cast<std::ptrdiff_t>(head_), buffer_.begin() + mid, buffer_.end(),
                         earlier);
  }
  const auto first = buffer_.begin() + static_cast<std::ptrdiff_t>(head_);
  if (buffer_.size() - head_ > kMaxHeld) up_to = std::max(up_to, (buffer_.end() - kMaxHeld / 2)->t);
  const auto last = std::upper_bound(first, buffer_.end(), up_to, [](TimeNs t, const Point& p) { return t < p.t; });
  const auto n = static_cast<std::size_t>(last - first);
  if (n > 0) {
    counts_.passed += static_cast<std::int64_t>(n);
    last_passed_ = (last - 1)->t;
    any_passed_ = true;
    if (out_.points) out_.points(std::span<const Point>(&*first, n));
    head_ += n;
  }
  if (head_ == buffer_.size()) {
    buffer_.clear();
    head_ = 0;
  } else if (head_ > 4096 && head_ > buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
}

}  // namespace mavtrack
