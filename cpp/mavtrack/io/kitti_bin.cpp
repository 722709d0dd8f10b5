#include "mavtrack/io/kitti_bin.hpp"

#include <fmt/format.h>

#include <bit>
#include <vector>

#include "mavtrack/io/recording.hpp"

namespace mavtrack {
namespace {

constexpr std::size_t kRecord = 16;

float get_f32(const unsigned char* b) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= static_cast<std::uint32_t>(b[k]) << (8 * k);
  return std::bit_cast<float>(u);
}

}  // namespace

KittiBinReader::KittiBinReader(const std::filesystem::path& path, std::size_t chunk_points, SensorModel timing)
    : path_(path), in_(path, std::ios::binary), chunk_points_(std::max<std::size_t>(1, chunk_points)), timing_(timing) {
  if (!in_) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(fmt::format("{}: cannot determine the file size: {}", path.string(), ec.message()));
  count_ = size / kRecord;
  tail_bytes_ = size % kRecord;
}

bool KittiBinReader::next(PointChunk& chunk) {
  chunk.points.clear();
  if (index_ >= count_) {
    if (tail_bytes_ != 0 && !error_reported_) {
      error_reported_ = true;
      throw InputError(
          fmt::format("{}: truncated at byte offset {}: {} trailing bytes are not a complete "
                      "16-byte record (x, y, z, reflectance float32)",
                      path_.string(), count_ * kRecord, tail_bytes_));
    }
    return false;
  }
  const std::uint64_t n = std::min<std::uint64_t>(chunk_points_, count_ - index_);
  std::vector<unsigned char> buf(n * kRecord);
  in_.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  if (static_cast<std::size_t>(in_.gcount()) != buf.size())
    throw InputError(fmt::format("{}: read failed at byte offset {}", path_.string(), index_ * kRecord));
  chunk.points.resize(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const unsigned char* r = buf.data() + i * kRecord;
    Point& p = chunk.points[i];
    p.xyz = Eigen::Vector3f(get_f32(r), get_f32(r + 4), get_f32(r + 8));
    p.intensity = get_f32(r + 12);
    p.t = synthetic_point_time(index_, timing_);
    p.line = synthetic_line(index_, timing_);
    ++index_;
  }
  return true;
}

void write_kitti_bin(const std::filesystem::path& path, std::span<const Point> points) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  std::vector<char> buf;
  buf.reserve(points.size() * kRecord);
  auto put = [&](float f) {
    const auto u = std::bit_cast<std::uint32_t>(f);
    for (int k = 0; k < 4; ++k) buf.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
  };
  for (const Point& p : points) {
    put(p.xyz.x());
    put(p.xyz.y());
    put(p.xyz.z());
    put(p.intensity);
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (!out) throw InputError(fmt::format("{}: write failed", path.string()));
}

}  // namespace mavtrack
