// The checks every point passes before the tracker sees it: a point with non-finite coordinates,
// or with a time that the stream around it does not confirm, is rejected and counted by reason;
// small disorder is put back in time order within a bounded window; a jump back in time that
// the stream continues from is a clock reset, which starts a new segment. Nothing a rejected
// point carries reaches the tracker, its clock least of all. Eigen and std only.
//
// The time rules (docs/RELIABILITY.md, "Point times"):
// - A point within the reorder window behind the newest accepted point, or up to that much ahead
//   of it, continues the stream. The window holds the points until no earlier one can follow,
//   then releases them in time order.
// - A point further ahead or further back opens a candidate run; the points that follow decide.
//   A run is confirmed once `confirm_points` points continue it and, when the stream comes in
//   messages (PointChunk::message_start), once the next message starts where the run is. Ahead
//   of the stream, a confirmed run is a gap in the data; behind it, a clock reset. A run that the
//   stream leaves behind (`confirm_points` points arrive and none continues it), or that lies
//   ahead of the next message's start, is rejected: `ahead` or `late`.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "mavtrack/core/point.hpp"

namespace mavtrack {

/// The input checks' settings (the `input:` section of the tracker configuration).
struct InputConfig {
  /// Points up to this much out of time order are put back in order (s). Livox packets are in
  /// firing order; drivers that merge packets, returns or clouds reorder by a few ms (4 ms
  /// measured on merged clouds), and a merge of several lidars needs their message period.
  /// The track's outputs lag the stream by this much.
  double reorder_window_s = 0.01;
  /// Points that must continue a jump in time (forward beyond the window, or back) before it is
  /// believed; fewer are a spike and rejected.
  int confirm_points = 64;
  /// A run that rejects more than this fraction of the points it read is an error (exit code 2
  /// of `mavtrack track`; `--strict` makes any rejection one).
  double max_rejected_fraction = 0.001;
  friend bool operator==(const InputConfig&, const InputConfig&) = default;
};

/// Why a point was not passed on.
enum class RejectReason {
  non_finite,  ///< a coordinate is NaN or infinite
  ahead,       ///< ahead of the stream or of the next message's start, and not continued
  late,        ///< behind the stream by more than the reorder window, and not continued
};
inline constexpr int kRejectReasons = 3;
std::string_view to_string(RejectReason r);

/// What happened to the points offered so far.
struct InputCounts {
  std::int64_t read = 0;       ///< points offered
  std::int64_t passed = 0;     ///< passed on in time order
  std::int64_t reordered = 0;  ///< of those, points that arrived behind a later one (within the window)
  std::int64_t rejected[kRejectReasons] = {};
  std::int64_t rejected_total() const { return rejected[0] + rejected[1] + rejected[2]; }
  std::int64_t of(RejectReason r) const { return rejected[static_cast<int>(r)]; }
};

/// A jump back in time that the stream continued from: the points after it form a new segment.
struct ClockReset {
  TimeNs last_t = 0;   ///< time of the last point passed on before the jump
  TimeNs first_t = 0;  ///< time of the first point after it
};

/// The checks as a stream filter: push() the chunks as they arrive, finish() at the end. Accepted
/// points leave through `points` in time order (any batch size); `reset` is called between the
/// last point of a segment and the first of the next. The output depends on the points and the
/// messages' starts, not on how a reader cuts the stream into chunks.
class PointGuard {
 public:
  struct Output {
    std::function<void(std::span<const Point>)> points;
    std::function<void(const ClockReset&)> reset;
  };
  PointGuard(const InputConfig& config, Output output);

  void push(const PointChunk& chunk);
  /// Ends the stream: confirms or rejects the open runs and passes on everything held.
  void finish();

  const InputCounts& counts() const { return counts_; }
  const std::vector<ClockReset>& resets() const { return resets_; }
  /// Points held: read, neither passed on nor rejected yet.
  std::int64_t held() const;

 private:
  struct Run {
    std::vector<Point> points;
    TimeNs min_t = 0, max_t = 0;
    std::int64_t last_arrival = 0;  // arrival index of its latest point
    std::int64_t reordered = 0;     // points that arrived behind a later one of the run
    bool behind = false;            // began behind the stream (a reset if confirmed)
  };
  void place(const Point& p);
  void accept(const Point& p);
  void on_message(TimeNs start);
  void expire();
  void confirm(std::size_t i);
  void reject(std::size_t i);
  void release(TimeNs up_to);
  bool continues(TimeNs last, TimeNs t) const { return t >= plus(last, -window_) && t <= plus(last, step_); }
  static TimeNs plus(TimeNs a, TimeNs b);
  // The earliest time a point may have to continue the stream: the window behind the newest, and
  // never before what was passed on.
  TimeNs floor() const;

  TimeNs window_, step_;
  std::int64_t confirm_;
  Output out_;
  bool started_ = false;       // a run has been confirmed: the stream has a frontier
  TimeNs frontier_ = 0;        // newest accepted time of the current segment
  std::vector<Point> buffer_;  // accepted, not yet passed on; time-ordered from head_
  std::size_t head_ = 0;
  std::vector<Point> pending_;  // accepted since the last release, in arrival order
  std::vector<Run> runs_;       // candidates, oldest first
  std::int64_t arrivals_ = 0;
  std::int64_t message_ = -1;
  InputCounts counts_;
  std::vector<ClockReset> resets_;
  TimeNs last_passed_ = 0;
  bool any_passed_ = false;  // in the current segment
};

}  // namespace mavtrack
