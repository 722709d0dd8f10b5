#include "mavtrack/io/recording.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/kitti_bin.hpp"
#include "mavtrack/io/lvx.hpp"
#include "mavtrack/io/pcd.hpp"
#include "mavtrack/io/ply_recording.hpp"

namespace mavtrack {
namespace {

constexpr const char* kSupported =
    "supported: PLY (.ply), PCD (.pcd, ascii/binary/binary_compressed), Livox LVX v1.1 and LVX2 (.lvx, .lvx2), "
    "KITTI Velodyne (.bin), ROS 1 bags (.bag: PointCloud2, Livox CustomMsg)";

std::string head(const std::filesystem::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

bool starts_with(const std::string& s, std::string_view p) { return s.compare(0, p.size(), p) == 0; }

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// PCD headers may open with comment lines; look at the first non-comment keyword.
bool looks_like_pcd(const std::string& h) {
  if (starts_with(h, "# .PCD")) return true;
  std::size_t i = 0;
  while (i < h.size()) {
    const std::size_t e = std::min(h.find('\n', i), h.size());
    const std::string line = h.substr(i, e - i);
    if (line.empty() || line[0] != '#') return starts_with(line, "VERSION") || starts_with(line, "FIELDS");
    i = e + 1;
  }
  return false;
}

}  // namespace

bool is_ros_bag(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char b[12] = {};
  in.read(b, sizeof(b));
  return in.gcount() == sizeof(b) && std::string_view(b, sizeof(b)) == "#ROSBAG V2.0";
}

Recording open_recording(const std::filesystem::path& path, const RecordingOptions& options) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{}: is a directory, not a recording", file));
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("{}: no such file", file));
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("{}: not a regular file", file));
  const std::string h = head(path, 4096);
  const std::string ext = lower_extension(path);
  const SensorModel timing = options.sensor.value_or(SensorModel::horizon);
  Recording rec;
  rec.info.sensor = options.sensor;
  if (starts_with(h, "#ROSBAG V2.0"))
    throw InputError(
        fmt::format("{}: is a ROS bag; this build has no ROS support (configure with -DMAVTRACK_ROS=ON)", file));
  if (starts_with(h, "ply\n") || starts_with(h, "ply\r\n") || (ext == ".ply" && !looks_like_pcd(h))) {
    auto r = std::make_unique<PlyRecordingReader>(path, options.chunk_points, options.sensor);
    rec.info.format = "ply";
    rec.info.duration_s = r->duration_s();
    if (r->info().sensor) rec.info.sensor = r->info().sensor;
    rec.info.sensor_pose = r->info().sensor_pose;
    rec.source = std::move(r);
  } else if (looks_like_pcd(h) || ext == ".pcd") {
    auto r = std::make_unique<PcdReader>(path, options.chunk_points, timing);
    rec.info.format = "pcd";
    if (r->info().sensor) rec.info.sensor = r->info().sensor;
    rec.info.sensor_pose = r->info().sensor_pose;
    rec.source = std::move(r);
  } else if (starts_with(h, "livox_tech") || ext == ".lvx" || ext == ".lvx2") {
    auto r = std::make_unique<LvxReader>(path, options.chunk_points, options.topic);
    rec.info.format = r->info().version == 1 ? "lvx" : "lvx2";
    // The device type in the file names the sensor that recorded it.
    if (r->info().sensor) rec.info.sensor = r->info().sensor;
    rec.info.sensor_pose = r->info().sensor_pose;
    rec.source = std::move(r);
  } else if (ext == ".bag") {
    // Bags are told from their first line (is_ros_bag); without it this is no bag to read.
    throw InputError(fmt::format("{}: not a ROS bag 2.0 ({})", file,
                                 h.empty() ? "the file is empty" : "it does not start with '#ROSBAG V2.0'"));
  } else if (ext == ".bin") {
    rec.source = std::make_unique<KittiBinReader>(path, options.chunk_points, timing);
    rec.info.format = "kitti";
  } else {
    throw InputError(fmt::format("{}: unknown recording format ({})", file, kSupported));
  }
  return rec;
}

}  // namespace mavtrack
