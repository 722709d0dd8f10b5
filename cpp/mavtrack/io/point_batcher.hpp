// Chunking shared by the readers that decode one point at a time: every complete point before a
// data error is delivered first, the error on the next call, so nothing read is lost.
#pragma once

#include <cstddef>
#include <optional>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"

namespace mavtrack {

class PointBatcher {
 public:
  /// Replaces `chunk` with up to `chunk_points` points from `read` (bool(Point&): false at the
  /// end of the data, throws InputError on bad data); returns false once the stream is over.
  template <class ReadPoint>
  bool next(PointChunk& chunk, std::size_t chunk_points, ReadPoint&& read) {
    if (pending_) {
      const InputError e = *pending_;
      pending_.reset();
      throw e;
    }
    chunk.points.clear();
    if (done_) return false;
    Point p;
    while (chunk.points.size() < chunk_points) {
      try {
        if (!read(p)) {
          done_ = true;
          break;
        }
      } catch (const InputError& e) {
        done_ = true;
        if (chunk.points.empty()) throw;
        pending_ = e;
        break;
      }
      chunk.points.push_back(p);
    }
    return !chunk.points.empty();
  }

 private:
  std::optional<InputError> pending_;
  bool done_ = false;
};

}  // namespace mavtrack
