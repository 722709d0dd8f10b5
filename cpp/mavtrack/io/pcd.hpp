// Point Cloud Library PCD files (v0.7): DATA ascii, binary and binary_compressed, any field
// layout (docs/FORMATS.md, "Reading recordings").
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

enum class PcdEncoding { ascii, binary, binary_compressed };

struct PcdInfo {
  PcdEncoding encoding = PcdEncoding::ascii;
  std::uint64_t points = 0;  ///< POINTS (or WIDTH x HEIGHT)
  /// Relative times are offsets from this absolute time (`# mavtrack time_base_ns` comment).
  TimeNs time_base_ns = 0;
  std::optional<SensorModel> sensor;      ///< `# mavtrack sensor <model>`
  std::optional<SensorPose> sensor_pose;  ///< `# mavtrack sensor_pose x y z roll pitch yaw`
  std::string time_field;                 ///< name of the per-point time field; empty: none
};

/// Streams the points of a PCD file. x, y, z are required; intensity (or reflectivity), line
/// (or ring), tag and a time field (timestamp, time, t or offset_time) are optional, found by
/// name. Time units: integer fields hold nanoseconds; float fields hold seconds, or nanoseconds
/// when the first point's magnitude is >= 1e12. A first time beyond 1e9 s is absolute, else
/// relative to the time base. Without a time field point i gets time_base + i x the point
/// interval of the header's sensor, else of `timing`; without a line field then line i mod the
/// laser count. Header errors throw InputError from the constructor; data errors from next(),
/// after every complete point before them (binary_compressed stores fields column-wise and is
/// decompressed as a whole first, so a damaged block delivers nothing).
class PcdReader : public PointSource {
 public:
  explicit PcdReader(const std::filesystem::path& path, std::size_t chunk_points = 1000,
                     SensorModel timing = SensorModel::horizon);
  ~PcdReader() override;
  bool next(PointChunk& chunk) override;
  const PcdInfo& info() const { return info_; }

  struct Field {
    std::string name;
    char type = 'F';  ///< I, U or F
    std::size_t size = 4, count = 1;
    std::size_t offset = 0;  ///< byte offset in a binary record
    std::size_t column = 0;  ///< index of its first value in an ASCII line
  };

 private:
  bool read_point(Point& p);
  void decompress();

  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t chunk_points_;
  SensorModel timing_;
  PcdInfo info_;
  std::vector<Field> fields_;
  int role_[7] = {-1, -1, -1, -1, -1, -1, -1};  // x y z intensity line tag time -> field index
  std::size_t record_size_ = 0, columns_ = 0;
  std::uint64_t index_ = 0;
  std::uint64_t offset_ = 0, line_no_ = 0;  // position of the next record / ASCII line
  std::vector<unsigned char> soa_;          // binary_compressed: the decompressed columns
  bool time_decided_ = false, time_in_ns_ = false, time_absolute_ = false;
  PointBatcher batcher_;
};

/// Writes a PCD file with fields x y z intensity (F4), tag line (U1) and timestamp (F8, seconds
/// relative to `info.time_base_ns`, which is written as a comment together with the sensor and
/// its pose). Reading it back gives the points bit-exactly, times included, as long as every
/// time lies within 1e15 ns of the base (std::out_of_range otherwise).
void write_pcd(const std::filesystem::path& path, std::span<const Point> points, PcdEncoding encoding,
               const PcdInfo& info = {});

/// LZF (liblzf format, as used by PCD binary_compressed). `decompress` throws InputError naming
/// `what` on malformed input or a size mismatch.
std::vector<unsigned char> lzf_compress(std::span<const unsigned char> in);
std::vector<unsigned char> lzf_decompress(std::span<const unsigned char> in, std::size_t out_size,
                                          const std::string& what);

}  // namespace mavtrack
