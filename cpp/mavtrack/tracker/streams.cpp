#include "mavtrack/tracker/streams.hpp"

#include <algorithm>
#include <cmath>

namespace mavtrack {

Streams::Streams(const TrackerConfig& config, const IntegrationPolicy& policy) : config_(&config), policy_(&policy) {}

void Streams::start(TimeNs t) {
  streams_.clear();
  if (config_->mode == TrackerMode::adaptive) {
    streams_.push_back({StreamId::hf, t, 0, config_->streams.hf.min_points});
    streams_.push_back({StreamId::mf, t, 0, config_->streams.mf.min_points});
  } else {
    const double i = 1.0 / config_->fixed_hz;
    streams_.push_back({i <= config_->streams.hf.max_integration_s ? StreamId::hf : StreamId::mf, t, i,
                        config_->streams.hf.min_points});
  }
  lf_next_ = t + s_to_ns(config_->streams.lf_period_s);
}

IntegrationDecision Streams::plan(Stream& s, double distance, double speed) const {
  IntegrationDecision d = config_->mode == TrackerMode::fixed
                              ? policy_->fixed(s.id, s.integration_s, s.min_points, distance, speed)
                          : s.id == StreamId::hf ? policy_->hf(distance, speed)
                                                 : policy_->mf(distance, speed);
  d.t = s.t_end;
  // A degenerate configuration (accepted limits that make the density model overflow) must not
  // stop the streams: fall back to the stream's shortest window.
  if (!std::isfinite(d.integration_s) || d.integration_s <= 0)
    d.integration_s =
        s.id == StreamId::hf ? config_->streams.hf.min_integration_s : config_->streams.mf.min_integration_s;
  s.integration_s = d.integration_s;
  s.t_end += std::max<TimeNs>(s_to_ns(d.integration_s), 1);
  return d;
}

TimeNs Streams::next_event() const {
  TimeNs t = lf_next_;
  for (const Stream& s : streams_) t = std::min(t, s.t_end);
  return t;
}

Stream* Streams::due(TimeNs t) {
  for (Stream& s : streams_)
    if (s.t_end == t) return &s;
  return nullptr;
}

double Streams::longest_integration() const {
  double longest = 0;
  for (const Stream& s : streams_) longest = std::max(longest, s.integration_s);
  return longest;
}

}  // namespace mavtrack
