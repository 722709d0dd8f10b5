// Core point-stream types shared by every component: the simulator produces them, readers
// decode them, the tracker consumes them. Eigen and std only.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace mavtrack {

/// Time stamp in nanoseconds. Simulated streams start at 0; recordings keep their absolute clock.
using TimeNs = std::int64_t;

constexpr double ns_to_s(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs s_to_ns(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

/// a + b, or nothing when the sum does not fit: readers add file-supplied offsets to file-supplied
/// bases, and a corrupt pair must become an error, not signed overflow.
constexpr std::optional<TimeNs> add_ns(TimeNs a, TimeNs b) {
  TimeNs sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return std::nullopt;
  return sum;
}

/// One lidar return as a Livox driver delivers it.
struct Point {
  Eigen::Vector3f xyz{0.f, 0.f, 0.f};  ///< sensor frame, metres; exactly (0,0,0) marks a no-return
  TimeNs t = 0;                        ///< this point's own time stamp
  float intensity = 0.f;               ///< Livox reflectivity, 0..255 (0..150 diffuse ~ 0..100 %)
  std::uint8_t line = 0;               ///< laser index
  std::uint8_t tag = 0;                ///< Livox return tag (bit fields as in the driver)

  bool is_no_return() const { return xyz.x() == 0.f && xyz.y() == 0.f && xyz.z() == 0.f; }
  friend bool operator==(const Point&, const Point&) = default;
};

/// A batch of time-ordered points, as a driver delivers them (a Livox packet holds ~100 points,
/// a ROS message 10-100 ms).
struct PointChunk {
  std::vector<Point> points;
  /// When the chunk is one message of a driver (a ROS message): the start its header gives
  /// (CustomMsg timebase, PointCloud2 header.stamp). The input checks judge points that jump in
  /// time by where the next message starts (tracker/point_guard.hpp). None: a reader's block of
  /// a recording without messages.
  std::optional<TimeNs> message_start;
  TimeNs begin() const { return points.empty() ? 0 : points.front().t; }
  TimeNs end() const { return points.empty() ? 0 : points.back().t; }
};

/// The one streaming interface every producer (simulator, file readers, ROS) implements.
class PointSource {
 public:
  virtual ~PointSource() = default;
  /// Replaces `chunk` with the next batch; returns false when the stream is over.
  /// Errors in the underlying data are reported by throwing `InputError`; everything returned
  /// before the error stays valid.
  virtual bool next(PointChunk& chunk) = 0;
};

}  // namespace mavtrack
