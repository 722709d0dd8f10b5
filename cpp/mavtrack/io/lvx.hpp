// Livox Viewer recordings: LVX v1.1 (Horizon, Avia, Mid-40/70, Tele-15) and LVX2 v2.0
// (Mid-360, HAP), after the public "Livox LVX Specifications" (docs/FORMATS.md).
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

namespace mavtrack {

struct LvxDevice {
  std::string lidar_sn, hub_sn;
  std::uint32_t id = 0;  ///< v1: device index; v2: lidar id
  std::uint8_t device_type = 0;
  bool extrinsic_enabled = false;
  float roll_deg = 0, pitch_deg = 0, yaw_deg = 0, x = 0, y = 0, z = 0;  ///< Livox conventions
};

struct LvxInfo {
  int version = 1;  ///< 1 (LVX v1.1) or 2 (LVX2)
  std::uint32_t frame_duration_ms = 50;
  std::vector<LvxDevice> devices;
  std::size_t device = 0;                 ///< index into `devices` of the device being read
  std::optional<SensorModel> sensor;      ///< from its device type
  std::optional<SensorPose> sensor_pose;  ///< from its extrinsic, when enabled
  TimeNs point_interval_ns = 0;           ///< between consecutive (multi-return: groups of) points
};

/// Streams the points of one device of an LVX/LVX2 file, frame by frame. Point k of a package
/// gets the time package timestamp + (k / returns per shot) x the device's point interval, line
/// (k / returns) mod its laser count; spherical data are converted to Cartesian; IMU packages are
/// skipped. `device`: a serial number or device index/lidar id; empty: the first device.
/// Header errors throw InputError from the constructor, data errors (truncated frames and
/// packages, offsets beyond the file, unknown data types) from next() after every complete
/// package before them has been delivered; each message names the file and the byte offset.
class LvxReader : public PointSource {
 public:
  explicit LvxReader(const std::filesystem::path& path, std::size_t chunk_points = 1000,
                     const std::string& device = "");
  ~LvxReader() override;
  bool next(PointChunk& chunk) override;
  const LvxInfo& info() const { return info_; }

 private:
  bool read_package();  // appends the next package's points to buffer_; false at the end
  void read_exact(void* dst, std::size_t n, const char* what);

  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t chunk_points_;
  LvxInfo info_;
  int lasers_ = 1;
  std::uint64_t file_size_ = 0, pos_ = 0, frame_end_ = 0, frame_index_ = 0;
  bool in_frame_ = false;
  std::vector<Point> buffer_;
  std::size_t buffer_pos_ = 0;
  std::optional<InputError> pending_;
  bool done_ = false;
};

struct LvxWriterOptions {
  int version = 1;  ///< 1: LVX v1.1 with data type 2 (96 points/package); 2: LVX2 with data type 1
  SensorModel sensor = SensorModel::horizon;
  std::optional<SensorPose> sensor_pose;  ///< stored as the device extrinsic
  std::uint32_t frame_duration_ms = 50;
  std::string lidar_sn = "0TFDFG700601881";
};

/// Writes points as an LVX file, streaming frame by frame. Coordinates are rounded to mm;
/// each package stores its first point's time and the reader reconstructs the others from the
/// model's point interval, so times round-trip exactly when consecutive points of a package are
/// one interval apart. v1 packages hold exactly 96 points: the last one is padded with
/// no-return points. Times must not decrease.
class LvxWriter {
 public:
  LvxWriter(const std::filesystem::path& path, const LvxWriterOptions& options = {});
  ~LvxWriter();
  LvxWriter(const LvxWriter&) = delete;
  LvxWriter& operator=(const LvxWriter&) = delete;

  void write(std::span<const Point> points);
  void close();
  /// Interval (ns) the reader uses for this model.
  static TimeNs point_interval_ns(SensorModel m);

 private:
  void flush_package();
  void flush_frame();

  std::filesystem::path path_;
  LvxWriterOptions opt_;
  std::ofstream out_;
  std::vector<Point> package_;
  std::vector<char> frame_;
  TimeNs frame_start_ = 0;
  bool frame_open_ = false, closed_ = false;
  std::uint64_t offset_ = 0, frame_index_ = 0;
  std::uint16_t udp_counter_ = 0;
};

}  // namespace mavtrack
