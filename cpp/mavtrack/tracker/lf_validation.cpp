#include "mavtrack/tracker/lf_validation.hpp"

#include <algorithm>

namespace mavtrack {
namespace {
// Change of track confidence per validation verdict.
constexpr double kConfidenceStep = 0.25;
}  // namespace

LfValidation::LfValidation(const TrackerConfig& config, const DensityModel& density)
    : config_(&config), validator_(config.validator, density) {
  history_.reserve(1024);
}

void LfValidation::start() {
  confidence_ = 0.5;
  failed_ = 0;
}

void LfValidation::trim(TimeNs t) {
  const TimeNs keep = t - s_to_ns(config_->streams.lf_window_s + 0.5);
  std::size_t drop = 0;
  while (drop < history_.size() && history_[drop].t < keep) ++drop;
  if (drop > 64) history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(drop));
}

std::optional<ValidationResult> LfValidation::validate(TimeNs t_end, std::span<const WorldPoint> points,
                                                       const Eigen::Vector3d& origin) {
  const TimeNs from = t_end - s_to_ns(config_->streams.lf_window_s);
  auto first = std::partition_point(history_.begin(), history_.end(), [&](const StateSample& s) { return s.t < from; });
  auto last = std::partition_point(first, history_.end(), [&](const StateSample& s) { return s.t < t_end; });
  const std::span<const StateSample> states(&*history_.begin() + (first - history_.begin()),
                                            static_cast<std::size_t>(last - first));
  if (static_cast<int>(states.size()) < config_->validator.min_states) return std::nullopt;
  const ValidationResult r = validator_.validate(states, points, origin);
  confidence_ = std::clamp(confidence_ + (r.valid ? kConfidenceStep : -kConfidenceStep), 0.0, 1.0);
  if (r.valid)
    failed_ = 0;
  else if (r.oversized && failed_++ == 0)
    failing_since_ = r.t_begin;
  return r;
}

bool LfValidation::demote_now() const {
  return config_->validator.demote_after > 0 && failed_ >= config_->validator.demote_after;
}

}  // namespace mavtrack
