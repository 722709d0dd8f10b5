#include "mavtrack/ros/track_bag.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/bridge.hpp"

namespace mavtrack {

rosbridge::EstimateData to_estimate_data(const Estimate& e, const TrackerConfig& config) {
  rosbridge::EstimateData d;
  d.t = e.t;
  for (int i = 0; i < 3; ++i) {
    d.p[static_cast<std::size_t>(i)] = e.p[i];
    d.v[static_cast<std::size_t>(i)] = e.v[i];
    for (int j = 0; j < 3; ++j) d.cov[static_cast<std::size_t>(i * 3 + j)] = e.cov_p(i, j);
  }
  d.status = e.status == TrackStatus::tracking ? 0 : e.status == TrackStatus::coasting ? 1 : 2;
  d.gate_radius = display_gate_radius(e, config);
  return d;
}

double display_gate_radius(const Estimate& e, const TrackerConfig& config) {
  return std::min(
      config.extraction.gate_max_radius,
      config.extraction.gate_sigma * e.sigma + 0.5 * config.target.size.norm() + config.extraction.gate_margin);
}

struct TrackBagWriter::Impl {
  std::unique_ptr<rosbridge::BagWriter> bag;
  TrackerConfig config;
  std::string frame;
};

TrackBagWriter::TrackBagWriter(const std::filesystem::path& path, const TrackerConfig& config,
                               const std::string& frame_id)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->frame = frame_id;
  try {
    impl_->bag = std::make_unique<rosbridge::BagWriter>(path.string());
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot create the bag: {}", path.string(), e.what()));
  }
}

TrackBagWriter::~TrackBagWriter() = default;

void TrackBagWriter::write(const Estimate& e) {
  impl_->bag->write_estimate(to_estimate_data(e, impl_->config), impl_->frame);
}

void TrackBagWriter::write(const ValidationResult& v) {
  impl_->bag->write_validation({v.valid, v.iou, v.observed_points});
}

void TrackBagWriter::write_yaw_rate(TimeNs t, double yaw_rate) { impl_->bag->write_yaw_rate(t, yaw_rate); }

void TrackBagWriter::close() { impl_->bag->close(); }

}  // namespace mavtrack
