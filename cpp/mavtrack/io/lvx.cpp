#include "mavtrack/io/lvx.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace mavtrack {
namespace {

constexpr std::uint32_t kMagic = 0xAC0EA767;
constexpr std::size_t kPublicHeader = 24, kPrivateHeader = 5, kFrameHeader = 24;
constexpr std::size_t kDeviceV1 = 59, kDeviceV2 = 63, kPackageV1 = 19, kPackageV2 = 27;

template <typename T>
T get(const unsigned char* b) {
  using U = std::conditional_t<(sizeof(T) > 4), std::uint64_t, std::uint32_t>;
  U u = 0;
  for (std::size_t k = 0; k < sizeof(T); ++k) u |= static_cast<U>(b[k]) << (8 * k);
  return static_cast<T>(static_cast<std::make_unsigned_t<T>>(u));  // two's complement for signed T
}
float get_f32(const unsigned char* b) { return std::bit_cast<float>(get<std::uint32_t>(b)); }

template <typename U>
void put(std::vector<char>& buf, U v) {
  for (std::size_t k = 0; k < sizeof(U); ++k) buf.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}
void put_f32(std::vector<char>& buf, float f) { put(buf, std::bit_cast<std::uint32_t>(f)); }
void put_str(std::vector<char>& buf, const std::string& s, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) buf.push_back(k < s.size() ? s[k] : '\0');
}

// Per point data type: points per package (v1 only), bytes per point, returns per shot
// (0: IMU, skipped), spherical coordinates.
struct DataType {
  std::size_t points, size, returns;
  bool spherical;
  int coord_scale_mm;  // Cartesian unit in mm (1: mm, 10: cm)
};
std::optional<DataType> data_type(int version, int t) {
  if (version == 1) {
    switch (t) {
      case 0: return DataType{100, 13, 1, false, 1};
      case 1: return DataType{100, 9, 1, true, 1};
      case 2: return DataType{96, 14, 1, false, 1};
      case 3: return DataType{96, 10, 1, true, 1};
      case 4: return DataType{48, 28, 2, false, 1};
      case 5: return DataType{48, 16, 2, true, 1};
      case 6: return DataType{1, 24, 0, false, 1};
      case 7: return DataType{30, 42, 3, false, 1};
      case 8: return DataType{30, 22, 3, true, 1};
      default: return std::nullopt;
    }
  }
  switch (t) {
    case 0: return DataType{0, 24, 0, false, 1};  // IMU
    case 1: return DataType{0, 14, 1, false, 1};
    case 2: return DataType{0, 8, 1, false, 10};
    case 3: return DataType{0, 10, 1, true, 1};
    default: return std::nullopt;
  }
}

// Device type -> model, point interval (Livox SDK product table), laser lines.
struct DeviceModel {
  std::optional<SensorModel> model;
  TimeNs interval;
  int lines;
};
DeviceModel device_model(int version, int type) {
  if (version == 1) {
    switch (type) {
      case 1: return {SensorModel::mid40, 10000, 1};
      case 2: return {SensorModel::tele15, 4167, 6};
      case 3: return {SensorModel::horizon, 4167, 6};
      case 6: return {SensorModel::mid70, 10000, 1};
      case 7: return {SensorModel::avia, 4167, 6};
      default: return {std::nullopt, 0, 1};  // interval from the data type
    }
  }
  switch (type) {
    case 9: return {SensorModel::mid360, 5000, 4};
    case 10:
    case 15: return {std::nullopt, 3703, 6};  // HAP
    default: return {std::nullopt, 5000, 1};
  }
}

int device_type_of(int version, SensorModel m) {
  if (version == 2) {
    if (m == SensorModel::mid360) return 9;
  } else {
    switch (m) {
      case SensorModel::mid40: return 1;
      case SensorModel::tele15: return 2;
      case SensorModel::horizon: return 3;
      case SensorModel::mid70: return 6;
      case SensorModel::avia: return 7;
      case SensorModel::mid360: break;
    }
  }
  throw std::invalid_argument(fmt::format("LVX v{} cannot store a {}", version == 2 ? "2" : "1.1", to_string(m)));
}

std::string c_string(const unsigned char* b, std::size_t n) {
  std::size_t len = 0;
  while (len < n && b[len] != 0) ++len;
  return std::string(reinterpret_cast<const char*>(b), len);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reader

LvxReader::LvxReader(const std::filesystem::path& path, std::size_t chunk_points, const std::string& device)
    : path_(path), in_(path, std::ios::binary), chunk_points_(std::max<std::size_t>(1, chunk_points)) {
  const std::string file = path.string();
  if (!in_) throw InputError(fmt::format("{}: cannot open", file));
  std::error_code ec;
  file_size_ = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(fmt::format("{}: cannot determine the file size: {}", file, ec.message()));
  unsigned char h[kPublicHeader + kPrivateHeader];
  read_exact(h, kPublicHeader, "public header");
  if (std::memcmp(h, "livox_tech", 10) != 0)
    throw InputError(fmt::format("{}: byte offset 0: bad magic: no 'livox_tech' signature, not an LVX file", file));
  if (get<std::uint32_t>(h + 20) != kMagic)
    throw InputError(fmt::format("{}: byte offset 20: bad magic code 0x{:08X} (expected 0x{:08X})", file,
                                 get<std::uint32_t>(h + 20), kMagic));
  if (h[16] == 1 && h[17] == 1)
    info_.version = 1;
  else if (h[16] == 2)
    info_.version = 2;
  else
    throw InputError(fmt::format("{}: byte offset 16: unsupported LVX version {}.{}.{}.{} (readable: 1.1, 2.0)", file,
                                 h[16], h[17], h[18], h[19]));
  read_exact(h + kPublicHeader, kPrivateHeader, "private header");
  info_.frame_duration_ms = get<std::uint32_t>(h + kPublicHeader);
  const int count = h[kPublicHeader + 4];
  if (count == 0) throw InputError(fmt::format("{}: byte offset {}: the header lists no device", file, pos_ - 1));
  const std::size_t dsize = info_.version == 1 ? kDeviceV1 : kDeviceV2;
  for (int k = 0; k < count; ++k) {
    unsigned char d[kDeviceV2];
    read_exact(d, dsize, "device info block");
    LvxDevice dev;
    dev.lidar_sn = c_string(d, 16);
    dev.hub_sn = c_string(d + 16, 16);
    const unsigned char* rest = d + 32;
    if (info_.version == 1) {
      dev.id = rest[0];
      rest += 1;
    } else {
      dev.id = get<std::uint32_t>(rest);
      rest += 5;  // lidar id, lidar type
    }
    dev.device_type = rest[0];
    dev.extrinsic_enabled = rest[1] != 0;
    dev.roll_deg = get_f32(rest + 2);
    dev.pitch_deg = get_f32(rest + 6);
    dev.yaw_deg = get_f32(rest + 10);
    dev.x = get_f32(rest + 14);
    dev.y = get_f32(rest + 18);
    dev.z = get_f32(rest + 22);
    info_.devices.push_back(dev);
  }
  if (!device.empty()) {
    auto it = std::find_if(info_.devices.begin(), info_.devices.end(),
                           [&](const LvxDevice& d) { return d.lidar_sn == device || std::to_string(d.id) == device; });
    if (it == info_.devices.end()) {
      std::string list;
      for (const LvxDevice& d : info_.devices)
        list += fmt::format("{}{} (id {})", list.empty() ? "" : ", ", d.lidar_sn, d.id);
      throw InputError(fmt::format("{}: no device '{}'; the file holds {}", file, device, list));
    }
    info_.device = static_cast<std::size_t>(it - info_.devices.begin());
  }
  const LvxDevice& dev = info_.devices[info_.device];
  const DeviceModel dm = device_model(info_.version, dev.device_type);
  info_.sensor = dm.model;
  info_.point_interval_ns = dm.interval;
  lasers_ = dm.lines;
  if (dev.extrinsic_enabled) {
    // Livox extrinsics: R = Rz(yaw) Ry(pitch) Rx(roll), degrees; our pitch is positive upwards.
    SensorPose p;
    p.position = Eigen::Vector3d(dev.x, dev.y, dev.z);
    p.roll = deg_to_rad(dev.roll_deg);
    p.pitch = -deg_to_rad(dev.pitch_deg);
    p.yaw = deg_to_rad(dev.yaw_deg);
    info_.sensor_pose = p;
  }
}

LvxReader::~LvxReader() = default;

void LvxReader::read_exact(void* dst, std::size_t n, const char* what) {
  in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
  const auto got = static_cast<std::uint64_t>(in_.gcount());
  if (got != n)
    throw InputError(fmt::format("{}: truncated at byte offset {}: {} needs {} bytes, the file holds {}",
                                 path_.string(), pos_, what, n, got));
  pos_ += n;
}

bool LvxReader::read_package() {
  const std::string file = path_.string();
  const int v = info_.version;
  for (;;) {
    if (!in_frame_) {
      if (pos_ >= file_size_) return false;
      const std::uint64_t at = pos_;
      unsigned char fh[kFrameHeader];
      read_exact(fh, kFrameHeader, "frame header");
      const auto cur = get<std::uint64_t>(fh), nxt = get<std::uint64_t>(fh + 8);
      if (cur != at)
        throw InputError(fmt::format("{}: byte offset {}: frame {} header gives current offset {}: mismatching offsets",
                                     file, at, frame_index_, cur));
      if (nxt < pos_)
        throw InputError(fmt::format("{}: byte offset {}: frame {} ends at byte offset {}, before its own header ends",
                                     file, at, frame_index_, nxt));
      frame_end_ = nxt;
      in_frame_ = true;
      ++frame_index_;
    }
    if (pos_ >= frame_end_) {
      in_frame_ = false;
      continue;
    }
    if (pos_ >= file_size_)
      throw InputError(fmt::format("{}: truncated at byte offset {}: frame {} declares its end at byte offset {}", file,
                                   pos_, frame_index_ - 1, frame_end_));
    const std::uint64_t at = pos_;
    const std::size_t hsize = v == 1 ? kPackageV1 : kPackageV2;
    if (at + hsize > frame_end_ && frame_end_ <= file_size_)
      throw InputError(fmt::format("{}: byte offset {}: package header crosses the frame end at byte offset {}", file,
                                   at, frame_end_));
    unsigned char ph[kPackageV2];
    read_exact(ph, hsize, "package header");
    int type = 0;
    std::uint64_t stamp = 0;
    std::uint32_t device_id = 0;
    std::uint64_t length = 0;
    if (v == 1) {
      device_id = ph[0];
      type = ph[10];
      stamp = get<std::uint64_t>(ph + 11);
    } else {
      device_id = get<std::uint32_t>(ph + 1);
      stamp = get<std::uint64_t>(ph + 7);
      type = ph[17];
      length = get<std::uint32_t>(ph + 18);
    }
    const std::optional<DataType> dt = data_type(v, type);
    if (!dt) throw InputError(fmt::format("{}: byte offset {}: package has unknown data type {}", file, at, type));
    // A real stamp (ns since 1970 or since power-on) is far below 2^62; beyond it is corruption.
    if (stamp >= (std::uint64_t{1} << 62))
      throw InputError(
          fmt::format("{}: byte offset {}: package time stamp {} ns is not a valid time", file, at, stamp));
    if (v == 1) length = dt->points * dt->size;
    if (length % dt->size != 0)
      throw InputError(
          fmt::format("{}: byte offset {}: package length {} is not a multiple of the {}-byte points of "
                      "data type {}",
                      file, at, length, dt->size, type));
    if (pos_ + length > file_size_)
      throw InputError(
          fmt::format("{}: truncated at byte offset {}: package at byte offset {} needs {} bytes of "
                      "points, the file holds {}",
                      file, file_size_, at, length, file_size_ - pos_));
    if (pos_ + length > frame_end_)
      throw InputError(fmt::format("{}: byte offset {}: package of {} bytes crosses the frame end at byte offset {}",
                                   file, at, hsize + length, frame_end_));
    std::vector<unsigned char> data(length);
    read_exact(data.data(), length, "package points");
    if (dt->returns == 0 || device_id != info_.devices[info_.device].id) continue;  // IMU, other device
    const TimeNs interval = info_.point_interval_ns > 0 ? info_.point_interval_ns : (type <= 1 ? 10000 : 4167);
    const std::size_t n = length / dt->size;
    const std::size_t per_return =
        dt->spherical ? (dt->returns == 1 ? dt->size : (dt->size - 4) / dt->returns) : dt->size / dt->returns;
    for (std::size_t k = 0; k < n; ++k) {
      const unsigned char* b = data.data() + k * dt->size;
      const auto shot = static_cast<TimeNs>(k);
      for (std::size_t r = 0; r < dt->returns; ++r) {
        Point p;
        p.t = static_cast<TimeNs>(stamp) + shot * interval;
        p.line = static_cast<std::uint8_t>(k % static_cast<std::size_t>(lasers_));
        if (!dt->spherical) {
          const unsigned char* q = b + r * per_return;
          if (dt->coord_scale_mm == 1) {
            for (int c = 0; c < 3; ++c)
              p.xyz[c] = static_cast<float>(static_cast<double>(get<std::int32_t>(q + 4 * c)) / 1000.0);
            p.intensity = q[12];
            p.tag = dt->size > 13 ? q[13] : 0;
          } else {
            for (int c = 0; c < 3; ++c)
              p.xyz[c] = static_cast<float>(static_cast<double>(get<std::int16_t>(q + 2 * c)) / 100.0);
            p.intensity = q[6];
            p.tag = q[7];
          }
        } else {
          // Single return: depth u32, zenith u16, azimuth u16; multi-return: zenith, azimuth,
          // then (depth, reflectivity, tag) per return.
          std::uint32_t depth = 0;
          std::uint16_t theta = 0, phi = 0;
          const unsigned char* rt = nullptr;
          if (dt->returns == 1) {
            depth = get<std::uint32_t>(b);
            theta = get<std::uint16_t>(b + 4);
            phi = get<std::uint16_t>(b + 6);
            rt = b + 8;
          } else {
            theta = get<std::uint16_t>(b);
            phi = get<std::uint16_t>(b + 2);
            const unsigned char* q = b + 4 + r * per_return;
            depth = get<std::uint32_t>(q);
            rt = q + 4;
          }
          const double rng = depth / 1000.0, th = deg_to_rad(theta / 100.0), ph = deg_to_rad(phi / 100.0);
          if (depth != 0)
            p.xyz = Eigen::Vector3f(static_cast<float>(rng * std::sin(th) * std::cos(ph)),
                                    static_cast<float>(rng * std::sin(th) * std::sin(ph)),
                                    static_cast<float>(rng * std::cos(th)));
          p.intensity = rt[0];
          p.tag = (dt->returns > 1 || dt->size > 9) ? rt[1] : 0;
        }
        buffer_.push_back(p);
      }
    }
    return true;
  }
}

bool LvxReader::next(PointChunk& chunk) {
  if (pending_) {
    const InputError e = *pending_;
    pending_.reset();
    throw e;
  }
  chunk.points.clear();
  while (!done_ && buffer_.size() - buffer_pos_ < chunk_points_) {
    if (buffer_pos_ > 0) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(buffer_pos_));
      buffer_pos_ = 0;
    }
    try {
      if (!read_package()) done_ = true;
    } catch (const InputError& e) {
      done_ = true;
      if (buffer_.size() == buffer_pos_) throw;
      pending_ = e;  // deliver the complete packages first, report on the next call
    }
  }
  const std::size_t n = std::min(chunk_points_, buffer_.size() - buffer_pos_);
  const auto b = buffer_.begin() + static_cast<std::ptrdiff_t>(buffer_pos_);
  chunk.points.assign(b, b + static_cast<std::ptrdiff_t>(n));
  buffer_pos_ += n;
  if (chunk.points.empty() && pending_) {
    const InputError e = *pending_;
    pending_.reset();
    throw e;
  }
  return !chunk.points.empty();
}

// ---------------------------------------------------------------------------------------------
// Writer

TimeNs LvxWriter::point_interval_ns(SensorModel m) {
  switch (m) {
    case SensorModel::mid40:
    case SensorModel::mid70: return 10000;
    case SensorModel::mid360: return 5000;
    default: return 4167;
  }
}

LvxWriter::LvxWriter(const std::filesystem::path& path, const LvxWriterOptions& options)
    : path_(path), opt_(options), out_(path, std::ios::binary | std::ios::trunc) {
  if (opt_.version != 1 && opt_.version != 2) throw std::invalid_argument("LvxWriter: version must be 1 or 2");
  const int device_type = device_type_of(opt_.version, opt_.sensor);
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  std::vector<char> h;
  put_str(h, "livox_tech", 16);
  const char version[4] = {static_cast<char>(opt_.version), static_cast<char>(opt_.version == 1 ? 1 : 0), 0, 0};
  h.insert(h.end(), version, version + 4);
  put(h, kMagic);
  put(h, opt_.frame_duration_ms);
  h.push_back(1);  // one device
  put_str(h, opt_.lidar_sn, 16);
  put_str(h, "", 16);
  if (opt_.version == 1) {
    h.push_back(0);  // device index
  } else {
    put<std::uint32_t>(h, 0);  // lidar id
    h.push_back(8);            // lidar type
  }
  h.push_back(static_cast<char>(device_type));
  h.push_back(opt_.sensor_pose ? 1 : 0);
  const SensorPose p = opt_.sensor_pose.value_or(SensorPose{});
  for (const double v :
       {rad_to_deg(p.roll), -rad_to_deg(p.pitch), rad_to_deg(p.yaw), p.position.x(), p.position.y(), p.position.z()})
    put_f32(h, static_cast<float>(v));
  out_.write(h.data(), static_cast<std::streamsize>(h.size()));
  offset_ = h.size();
  if (!out_) throw InputError(fmt::format("{}: write failed", path.string()));
}

LvxWriter::~LvxWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see write errors.
  }
}

void LvxWriter::write(std::span<const Point> points) {
  if (closed_) throw std::logic_error("LvxWriter: write after close");
  for (const Point& p : points) {
    package_.push_back(p);
    if (package_.size() == 96) flush_package();
  }
}

void LvxWriter::flush_package() {
  if (package_.empty()) return;
  const TimeNs stamp = package_.front().t;
  if (!frame_open_) {
    frame_start_ = stamp;
    frame_open_ = true;
  } else if (stamp - frame_start_ >= static_cast<TimeNs>(opt_.frame_duration_ms) * 1'000'000) {
    flush_frame();
    frame_start_ = stamp;
    frame_open_ = true;
  }
  auto mm = [](float v) {
    return static_cast<std::int32_t>(std::clamp(std::llround(static_cast<double>(v) * 1000.0),
                                                static_cast<long long>(INT32_MIN), static_cast<long long>(INT32_MAX)));
  };
  const std::size_t n = opt_.version == 1 ? 96 : package_.size();
  if (opt_.version == 1) {
    frame_.push_back(0);  // device index
    frame_.push_back(5);  // protocol version
    frame_.push_back(0);  // slot
    frame_.push_back(1);  // lidar id
    frame_.push_back(0);
    put<std::uint32_t>(frame_, 0);  // status
    frame_.push_back(1);            // timestamp type: PTP (ns)
    frame_.push_back(2);            // data type: Cartesian with tag
    put(frame_, static_cast<std::uint64_t>(stamp));
  } else {
    frame_.push_back(0);            // version
    put<std::uint32_t>(frame_, 0);  // lidar id
    frame_.push_back(8);            // lidar type
    frame_.push_back(1);            // timestamp type: PTP (ns)
    put(frame_, static_cast<std::uint64_t>(stamp));
    put(frame_, udp_counter_++);
    frame_.push_back(1);  // data type: Cartesian int32 mm
    put<std::uint32_t>(frame_, static_cast<std::uint32_t>(n * 14));
    frame_.push_back(static_cast<char>(frame_index_ & 0xff));
    put<std::uint32_t>(frame_, 0);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const Point q = k < package_.size() ? package_[k] : Point{};
    for (int c = 0; c < 3; ++c) put(frame_, static_cast<std::uint32_t>(mm(q.xyz[c])));
    frame_.push_back(static_cast<char>(std::clamp(std::lround(q.intensity), 0L, 255L)));
    frame_.push_back(static_cast<char>(q.tag));
  }
  package_.clear();
}

void LvxWriter::flush_frame() {
  if (!frame_open_) return;
  std::vector<char> fh;
  const std::uint64_t next = offset_ + kFrameHeader + frame_.size();
  put(fh, offset_);
  put(fh, next);
  put(fh, frame_index_);
  out_.write(fh.data(), static_cast<std::streamsize>(fh.size()));
  out_.write(frame_.data(), static_cast<std::streamsize>(frame_.size()));
  if (!out_) throw InputError(fmt::format("{}: write failed", path_.string()));
  offset_ = next;
  ++frame_index_;
  frame_.clear();
  frame_open_ = false;
}

void LvxWriter::close() {
  if (closed_) return;
  closed_ = true;
  flush_package();
  flush_frame();
  out_.close();
  if (!out_) throw InputError(fmt::format("{}: close failed", path_.string()));
}

}  // namespace mavtrack
