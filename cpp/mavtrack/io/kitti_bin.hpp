// KITTI Velodyne scans (.bin): packed little-endian float32 records x, y, z, reflectance
// (16 bytes, no header, no time).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"
#include "mavtrack/core/sensor_spec.hpp"

namespace mavtrack {

/// Streams a KITTI .bin scan. The file holds one frame without times: point i gets the time
/// i x the point interval of `timing` and the line i mod its laser count; the reflectance is
/// delivered unscaled as the intensity. A size that is not a multiple of 16 bytes throws
/// InputError from next() after every complete record has been delivered.
class KittiBinReader : public PointSource {
 public:
  explicit KittiBinReader(const std::filesystem::path& path, std::size_t chunk_points = 1000,
                          SensorModel timing = SensorModel::horizon);
  bool next(PointChunk& chunk) override;
  std::uint64_t point_count() const { return count_; }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t chunk_points_;
  SensorModel timing_;
  std::uint64_t count_ = 0, index_ = 0, tail_bytes_ = 0;
  bool error_reported_ = false;
};

/// Writes points as a KITTI .bin (times, lines and tags are dropped).
void write_kitti_bin(const std::filesystem::path& path, std::span<const Point> points);

}  // namespace mavtrack
