#include "mavtrack/tracker/point_window.hpp"

#include <algorithm>

namespace mavtrack {
namespace {
// Compact the buffer once this many dead points sit in front of it.
constexpr std::size_t kCompactAfter = 1 << 14;
}  // namespace

std::span<const WorldPoint> PointWindow::between(TimeNs from, TimeNs to) const {
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(begin_);
  const auto lo = std::partition_point(b, buffer_.end(), [&](const WorldPoint& p) { return p.t < from; });
  const auto hi = std::partition_point(lo, buffer_.end(), [&](const WorldPoint& p) { return p.t < to; });
  return {buffer_.data() + (lo - buffer_.begin()), static_cast<std::size_t>(hi - lo)};
}

void PointWindow::drop_before(TimeNs t) {
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(begin_);
  begin_ = static_cast<std::size_t>(
      std::partition_point(b, buffer_.end(), [&](const WorldPoint& p) { return p.t < t; }) - buffer_.begin());
  if (begin_ > kCompactAfter && begin_ > buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(begin_));
    begin_ = 0;
  }
}

void PointWindow::clear() {
  buffer_.clear();
  begin_ = 0;
}

}  // namespace mavtrack
