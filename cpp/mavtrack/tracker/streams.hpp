// The streams' schedule: the HF and MF frames (adaptive) or the single fixed-rate stream, and
// the LF validation, each an event at the end of its window, run in time order.
#pragma once

#include <vector>

#include "mavtrack/tracker/integration_policy.hpp"
#include "mavtrack/tracker/tracker_config.hpp"
#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

/// One stream's next frame: it ends at t_end and integrates integration_s before it.
struct Stream {
  StreamId id;
  TimeNs t_end = 0;
  double integration_s = 0;
  int min_points = 0;
};

class Streams {
 public:
  Streams(const TrackerConfig& config, const IntegrationPolicy& policy);

  /// New streams whose first frames start at t (plan() gives their lengths) and the first LF
  /// validation one period later.
  void start(TimeNs t);
  void clear() { streams_.clear(); }
  std::vector<Stream>& all() { return streams_; }
  const std::vector<Stream>& all() const { return streams_; }

  /// Plans `s`'s next frame from the MAV's distance and speed at its start: its integration time
  /// (IntegrationPolicy), after which its end moves on by it.
  IntegrationDecision plan(Stream& s, double distance, double speed) const;

  /// The earliest frame end or validation.
  TimeNs next_event() const;
  /// The stream whose frame ends at t, or none (the validation's turn).
  Stream* due(TimeNs t);
  /// Time of the next LF validation, and moving it on by a period after one at t_end.
  TimeNs next_validation() const { return lf_next_; }
  void validated(TimeNs t_end) { lf_next_ = t_end + s_to_ns(config_->streams.lf_period_s); }
  /// The longest integration time of the streams' current frames (s).
  double longest_integration() const;

 private:
  const TrackerConfig* config_;
  const IntegrationPolicy* policy_;
  std::vector<Stream> streams_;
  TimeNs lf_next_ = 0;
};

}  // namespace mavtrack
