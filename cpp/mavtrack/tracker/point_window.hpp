// The time-ordered buffer of prefiltered world points the streams' frames are cut from.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "mavtrack/tracker/types.hpp"

namespace mavtrack {

class PointWindow {
 public:
  PointWindow() { buffer_.reserve(1 << 16); }

  /// Appends a point; points come in time order.
  void push(const WorldPoint& p) { buffer_.push_back(p); }
  /// The live points with from <= t < to.
  std::span<const WorldPoint> between(TimeNs from, TimeNs to) const;
  /// Forgets the points before t (the memory is reclaimed in bulk, not point by point).
  void drop_before(TimeNs t);
  void clear();
  /// Live points.
  std::size_t size() const { return buffer_.size() - begin_; }

 private:
  std::vector<WorldPoint> buffer_;
  std::size_t begin_ = 0;  // [begin_, end) is live
};

}  // namespace mavtrack
