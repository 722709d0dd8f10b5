// Point-cloud recordings as PLY files (docs/FORMATS.md). The writer produces binary
// little-endian PLY with one `point` element (x, y, z, intensity, line, tag, time) that
// CloudCompare, Open3D and other PLY readers open directly; the reader also accepts ASCII and
// big-endian PLY and other property layouts (properties are found by name).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"
#include "mavtrack/core/pose.hpp"
#include "mavtrack/core/sensor_spec.hpp"
#include "mavtrack/io/point_batcher.hpp"

namespace mavtrack {

/// What a recording's header says besides its points.
struct PlyRecordingInfo {
  /// Point times are stored as seconds relative to this absolute time (integer ns).
  TimeNs time_base_ns = 0;
  std::optional<SensorModel> sensor;      ///< `comment mavtrack sensor <model>`
  std::optional<SensorPose> sensor_pose;  ///< `comment mavtrack sensor_pose x y z roll pitch yaw`
};

/// Streams points into a binary little-endian PLY file. The vertex count in the header is a
/// fixed-width field: every `flush_points` points the data are flushed and the count is patched
/// to the number of points on disk, so an interrupted recording stays a valid PLY file holding at
/// least all points up to the last flush (the up to `flush_points` points written after it sit
/// behind the declared count, where PLY readers ignore them). close() writes the final count.
class PlyRecordingWriter {
 public:
  /// Throws InputError when the file cannot be created.
  PlyRecordingWriter(const std::filesystem::path& path, const PlyRecordingInfo& info,
                     std::size_t flush_points = 100000);
  ~PlyRecordingWriter();
  PlyRecordingWriter(const PlyRecordingWriter&) = delete;
  PlyRecordingWriter& operator=(const PlyRecordingWriter&) = delete;

  /// Appends points (any chunk size). Times must stay within ~1e15 ns of the time base for the
  /// seconds stored as doubles to round-trip exactly (std::out_of_range otherwise).
  void write(std::span<const Point> points);
  void write(const PointChunk& chunk) { write(std::span<const Point>(chunk.points)); }
  /// Flushes the data and patches the header count now.
  void flush();
  /// Writes the remaining points and the final count; further writes throw std::logic_error.
  void close();

  std::uint64_t points_written() const { return written_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  PlyRecordingInfo info_;
  std::ofstream out_;
  std::streamoff count_pos_ = 0;  // offset of the fixed-width count field
  std::size_t flush_points_;
  std::uint64_t written_ = 0, unflushed_ = 0;
  std::vector<char> buffer_;
  bool closed_ = false;
};

/// Reads a PLY point file chunk by chunk. The point element may be called `point` or `vertex`;
/// x, y, z are required, intensity (or reflectivity), line, tag and time (or timestamp, seconds
/// relative to the time base) are optional. Without a time property the points get the times
/// time_base + index * the point interval of the header's sensor, else of `timing` (0 when
/// neither is given). Malformed headers throw InputError from the constructor; malformed or
/// truncated data throw from next() after every complete point before the problem has been
/// delivered.
class PlyRecordingReader : public PointSource {
 public:
  explicit PlyRecordingReader(const std::filesystem::path& path, std::size_t chunk_points = 1000,
                              std::optional<SensorModel> timing = std::nullopt);
  ~PlyRecordingReader() override;

  bool next(PointChunk& chunk) override;

  const PlyRecordingInfo& info() const { return info_; }
  /// Points declared in the header.
  std::uint64_t point_count() const { return count_; }
  /// Points delivered so far.
  std::uint64_t points_read() const { return index_; }
  /// Sensor time from the first point to the last declared one (s): their stored times in a
  /// binary file, the point interval without times; 0 when unknown (ASCII with times).
  double duration_s() const;

  /// One scalar property of the point element.
  struct Property {
    enum class Role { x, y, z, intensity, line, tag, time, other } role = Role::other;
    enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 } type = Type::f32;
    std::string name;
    std::size_t offset = 0;  ///< byte offset in a binary record
  };

 private:
  bool read_point(Point& p);  // false at the end of the element; throws on malformed data

  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t chunk_points_;
  PlyRecordingInfo info_;
  enum class Encoding { ascii, binary_le, binary_be } encoding_ = Encoding::ascii;
  std::vector<Property> props_;
  std::size_t record_size_ = 0;  // binary only
  std::uint64_t count_ = 0, index_ = 0;
  std::uint64_t line_no_ = 0;  // ascii only
  double point_interval_s_ = 0;
  bool has_time_ = false;
  std::streamoff data_start_ = 0;  // byte offset of the first point (binary)
  PointBatcher batcher_;
};

}  // namespace mavtrack
