#include "mavtrack/io/ply_recording.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace mavtrack {
namespace {

using Property = PlyRecordingReader::Property;

constexpr std::size_t kRecordSize = 4 * 4 + 1 + 1 + 8;  // x y z intensity line tag time
constexpr int kCountWidth = 20;                         // digits of the patchable count field
// |t - time_base| below this keeps llround(double(d) / 1e9 * 1e9) == d (relative error 2^-52).
constexpr TimeNs kMaxRelativeNs = 1'000'000'000'000'000;

template <typename U>
void put_le(std::vector<char>& buf, U v) {
  for (std::size_t i = 0; i < sizeof(U); ++i) buf.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::string count_field(std::uint64_t n) { return fmt::format("{:0{}}", n, kCountWidth); }

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream ss(s);
  std::vector<std::string> out;
  for (std::string w; ss >> w;) out.push_back(w);
  return out;
}

std::optional<Property::Type> parse_type(const std::string& s) {
  using T = Property::Type;
  if (s == "char" || s == "int8") return T::i8;
  if (s == "uchar" || s == "uint8") return T::u8;
  if (s == "short" || s == "int16") return T::i16;
  if (s == "ushort" || s == "uint16") return T::u16;
  if (s == "int" || s == "int32") return T::i32;
  if (s == "uint" || s == "uint32") return T::u32;
  if (s == "float" || s == "float32") return T::f32;
  if (s == "double" || s == "float64") return T::f64;
  return std::nullopt;
}

std::size_t type_size(Property::Type t) {
  using T = Property::Type;
  switch (t) {
    case T::i8:
    case T::u8: return 1;
    case T::i16:
    case T::u16: return 2;
    case T::i32:
    case T::u32:
    case T::f32: return 4;
    case T::f64: return 8;
  }
  return 0;
}

// One binary scalar of `type` at `b`, as a double.
double decode_binary(const char* b, Property::Type type, bool big_endian) {
  unsigned char bytes[8];
  const std::size_t sz = type_size(type);
  std::memcpy(bytes, b, sz);
  if (big_endian) std::reverse(bytes, bytes + sz);
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < sz; ++k) u |= static_cast<std::uint64_t>(bytes[k]) << (8 * k);
  using T = Property::Type;
  switch (type) {
    case T::i8: return static_cast<std::int8_t>(u);
    case T::u8: return static_cast<std::uint8_t>(u);
    case T::i16: return static_cast<std::int16_t>(u);
    case T::u16: return static_cast<std::uint16_t>(u);
    case T::i32: return static_cast<std::int32_t>(u);
    case T::u32: return static_cast<std::uint32_t>(u);
    case T::f32: return std::bit_cast<float>(static_cast<std::uint32_t>(u));
    case T::f64: return std::bit_cast<double>(u);
  }
  return 0;
}

Property::Role role_of(const std::string& name) {
  using R = Property::Role;
  if (name == "x") return R::x;
  if (name == "y") return R::y;
  if (name == "z") return R::z;
  if (name == "intensity" || name == "reflectivity") return R::intensity;
  if (name == "line") return R::line;
  if (name == "tag") return R::tag;
  if (name == "time" || name == "timestamp") return R::time;
  return R::other;
}

template <typename T>
std::optional<T> parse_num(const std::string& s) {
  T v{};
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || b == e) return std::nullopt;
  return v;
}

std::uint8_t to_u8(double v) { return static_cast<std::uint8_t>(std::clamp(std::llround(v), 0LL, 255LL)); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

PlyRecordingWriter::PlyRecordingWriter(const std::filesystem::path& path, const PlyRecordingInfo& info,
                                       std::size_t flush_points)
    : path_(path),
      info_(info),
      out_(path, std::ios::binary | std::ios::trunc),
      flush_points_(std::max<std::size_t>(1, flush_points)) {
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  buffer_.reserve(std::min<std::size_t>(flush_points_, 1 << 16) * kRecordSize);
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment mavtrack recording\n";
  h += fmt::format("comment mavtrack time_base_ns {}\n", info.time_base_ns);
  if (info.sensor) h += fmt::format("comment mavtrack sensor {}\n", to_string(*info.sensor));
  if (info.sensor_pose) {
    const SensorPose& p = *info.sensor_pose;
    // Degrees to 12 digits: 15 deg stays "15" after the round trip through radians.
    h += fmt::format("comment mavtrack sensor_pose {} {} {} {:.12g} {:.12g} {:.12g}\n", p.position.x(), p.position.y(),
                     p.position.z(), rad_to_deg(p.roll), rad_to_deg(p.pitch), rad_to_deg(p.yaw));
  }
  h += "element point ";
  count_pos_ = static_cast<std::streamoff>(h.size());
  h += count_field(0);
  h += "\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\n"
       "property uchar line\nproperty uchar tag\nproperty double time\nend_header\n";
  out_.write(h.data(), static_cast<std::streamsize>(h.size()));
  out_.flush();
  if (!out_) throw InputError(fmt::format("{}: write failed", path.string()));
}

PlyRecordingWriter::~PlyRecordingWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see write errors.
  }
}

void PlyRecordingWriter::write(std::span<const Point> points) {
  if (closed_) throw std::logic_error("PlyRecordingWriter: write after close");
  for (const Point& p : points) {
    const TimeNs d = p.t - info_.time_base_ns;
    if (d > kMaxRelativeNs || d < -kMaxRelativeNs)
      throw std::out_of_range(fmt::format("{}: point time {} ns too far from the time base {} ns", path_.string(), p.t,
                                          info_.time_base_ns));
    for (int k = 0; k < 3; ++k) put_le(buffer_, std::bit_cast<std::uint32_t>(p.xyz[k]));
    put_le(buffer_, std::bit_cast<std::uint32_t>(p.intensity));
    buffer_.push_back(static_cast<char>(p.line));
    buffer_.push_back(static_cast<char>(p.tag));
    put_le(buffer_, std::bit_cast<std::uint64_t>(static_cast<double>(d) / 1e9));
    ++unflushed_;
    if (unflushed_ >= flush_points_) flush();
  }
}

void PlyRecordingWriter::flush() {
  if (closed_) return;
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  written_ += unflushed_;
  unflushed_ = 0;
  // Data first, count second: the declared count never exceeds the points on disk.
  out_.flush();
  out_.seekp(count_pos_);
  const std::string c = count_field(written_);
  out_.write(c.data(), static_cast<std::streamsize>(c.size()));
  out_.seekp(0, std::ios::end);
  out_.flush();
  if (!out_) throw InputError(fmt::format("{}: write failed", path_.string()));
}

void PlyRecordingWriter::close() {
  if (closed_) return;
  flush();
  closed_ = true;
  out_.close();
  if (!out_) throw InputError(fmt::format("{}: close failed", path_.string()));
}

// ---------------------------------------------------------------------------------------------
// Reader

PlyRecordingReader::PlyRecordingReader(const std::filesystem::path& path, std::size_t chunk_points,
                                       std::optional<SensorModel> timing)
    : path_(path), in_(path, std::ios::binary), chunk_points_(std::max<std::size_t>(1, chunk_points)) {
  const std::string file = path.string();
  if (!in_) throw InputError(fmt::format("{}: cannot open", file));
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> props;
    bool has_list = false;
    int line = 0;
  };
  std::vector<Element> elements;
  std::string line;
  int n = 0;
  bool format_seen = false, ended = false;
  auto fail = [&](const std::string& what) { return InputError(fmt::format("{}: header line {}: {}", file, n, what)); };
  while (std::getline(in_, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "ply") throw InputError(fmt::format("{}: not a PLY file (first line is not 'ply')", file));
      continue;
    }
    if (in_.tellg() > 1 << 20) throw fail("no end_header within the first MiB");
    const std::vector<std::string> w = split_ws(line);
    if (w.empty()) continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0") throw fail(fmt::format("bad format line '{}'", line));
      if (w[1] == "ascii")
        encoding_ = Encoding::ascii;
      else if (w[1] == "binary_little_endian")
        encoding_ = Encoding::binary_le;
      else if (w[1] == "binary_big_endian")
        encoding_ = Encoding::binary_be;
      else
        throw fail(fmt::format("unknown format '{}'", w[1]));
      format_seen = true;
    } else if (w[0] == "comment") {
      if (w.size() >= 2 && w[1] == "mavtrack" && w.size() >= 3) {
        if (w[2] == "time_base_ns") {
          const auto v = w.size() == 4 ? parse_num<std::int64_t>(w[3]) : std::nullopt;
          if (!v) throw fail("time_base_ns needs one integer (nanoseconds)");
          info_.time_base_ns = *v;
        } else if (w[2] == "sensor") {
          const auto m = w.size() == 4 ? parse_sensor_model(w[3]) : std::nullopt;
          if (!m) throw fail(fmt::format("unknown sensor model in '{}'", line));
          info_.sensor = m;
        } else if (w[2] == "sensor_pose") {
          double v[6];
          for (int k = 0; k < 6; ++k) {
            const auto x = w.size() == 9 ? parse_num<double>(w[3 + k]) : std::nullopt;
            if (!x) throw fail("sensor_pose needs six numbers: x y z (m) roll pitch yaw (deg)");
            v[k] = *x;
          }
          SensorPose p;
          p.position = Eigen::Vector3d(v[0], v[1], v[2]);
          p.roll = deg_to_rad(v[3]);
          p.pitch = deg_to_rad(v[4]);
          p.yaw = deg_to_rad(v[5]);
          info_.sensor_pose = p;
        }
      }
    } else if (w[0] == "obj_info") {
    } else if (w[0] == "element") {
      const auto c = w.size() == 3 ? parse_num<std::uint64_t>(w[2]) : std::nullopt;
      if (!c) throw fail(fmt::format("bad element line '{}'", line));
      elements.push_back({w[1], *c, {}, false, n});
    } else if (w[0] == "property") {
      if (elements.empty()) throw fail("property before any element");
      if (w.size() == 5 && w[1] == "list") {
        elements.back().has_list = true;
        elements.back().props.push_back({Property::Role::other, Property::Type::u8, w[4], 0});
      } else {
        const auto t = w.size() == 3 ? parse_type(w[1]) : std::nullopt;
        if (!t) throw fail(fmt::format("bad property line '{}'", line));
        elements.back().props.push_back({role_of(w[2]), *t, w[2], 0});
      }
    } else {
      throw fail(fmt::format("unexpected keyword '{}'", w[0]));
    }
  }
  if (!ended) throw InputError(fmt::format("{}: header has no end_header line", file));
  if (!format_seen) throw InputError(fmt::format("{}: header has no format line", file));
  auto it = std::find_if(elements.begin(), elements.end(),
                         [](const Element& e) { return e.name == "point" || e.name == "vertex"; });
  if (it == elements.end()) throw InputError(fmt::format("{}: header declares no 'point' or 'vertex' element", file));
  if (it->has_list)
    throw InputError(
        fmt::format("{}: header line {}: list properties in element '{}' are not supported", file, it->line, it->name));
  // Skip the elements stored before the points.
  for (auto e = elements.begin(); e != it; ++e) {
    if (e->has_list)
      throw InputError(fmt::format("{}: element '{}' (line {}) before the points has list properties: not supported",
                                   file, e->name, e->line));
    if (encoding_ == Encoding::ascii) {
      for (std::uint64_t k = 0; k < e->count; ++k)
        if (!std::getline(in_, line)) throw InputError(fmt::format("{}: truncated in element '{}'", file, e->name));
      line_no_ += e->count;
    } else {
      std::size_t size = 0;
      for (const auto& p : e->props) size += type_size(p.type);
      in_.seekg(static_cast<std::streamoff>(size * e->count), std::ios::cur);
    }
  }
  line_no_ += static_cast<std::uint64_t>(n);
  count_ = it->count;
  props_ = it->props;
  bool have[3] = {false, false, false};
  for (Property& p : props_) {
    p.offset = record_size_;
    record_size_ += type_size(p.type);
    if (p.role <= Property::Role::z) have[static_cast<int>(p.role)] = true;
    if (p.role == Property::Role::time) has_time_ = true;
  }
  if (!have[0] || !have[1] || !have[2])
    throw InputError(fmt::format("{}: element '{}' lacks one of the properties x, y, z", file, it->name));
  if (info_.sensor) timing = info_.sensor;
  if (!has_time_ && timing) point_interval_s_ = sensor_spec(*timing).point_interval_ns() * 1e-9;
  data_start_ = in_.tellg();
  // Later occurrences of a role are ignored: the first x (etc.) wins.
  for (std::size_t i = 0; i < props_.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (props_[i].role != Property::Role::other && props_[i].role == props_[j].role)
        props_[i].role = Property::Role::other;
}

PlyRecordingReader::~PlyRecordingReader() = default;

double PlyRecordingReader::duration_s() const {
  if (count_ < 2) return 0;
  if (!has_time_) return static_cast<double>(count_ - 1) * point_interval_s_;
  if (encoding_ == Encoding::ascii) return 0;
  const auto time =
      std::find_if(props_.begin(), props_.end(), [](const Property& p) { return p.role == Property::Role::time; });
  std::ifstream in(path_, std::ios::binary);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path_, ec);
  if (!in || ec || static_cast<std::uintmax_t>(data_start_) + record_size_ > size) return 0;
  // The last complete record the header declares.
  const std::uint64_t last = std::min<std::uint64_t>(count_, (size - data_start_) / record_size_) - 1;
  double t[2];
  for (int k = 0; k < 2; ++k) {
    char b[8];
    in.seekg(data_start_ + static_cast<std::streamoff>((k ? last : 0) * record_size_ + time->offset));
    if (!in.read(b, static_cast<std::streamsize>(type_size(time->type)))) return 0;
    t[k] = decode_binary(b, time->type, encoding_ == Encoding::binary_be);
  }
  const double d = t[1] - t[0];
  return std::isfinite(d) && d > 0 && d < 86400.0 ? d : 0.0;
}

bool PlyRecordingReader::read_point(Point& p) {
  if (index_ >= count_) return false;
  const std::string file = path_.string();
  double values[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // by role
  float xyz_f[3] = {0, 0, 0};
  bool xyz_is_float[3] = {false, false, false};
  if (encoding_ == Encoding::ascii) {
    std::string line;
    do {
      ++line_no_;
      if (!std::getline(in_, line))
        throw InputError(fmt::format("{}: truncated: header declares {} points, the file ends after {} (line {})", file,
                                     count_, index_, line_no_ - 1));
    } while (line.find_first_not_of(" \t\r") == std::string::npos);
    const std::vector<std::string> w = split_ws(line);
    if (w.size() < props_.size())
      throw InputError(fmt::format("{}: line {} (point {}): expected {} values, got {}", file, line_no_, index_,
                                   props_.size(), w.size()));
    for (std::size_t i = 0; i < props_.size(); ++i) {
      if (props_[i].role == Property::Role::other) continue;
      // float32 values parse as floats: a shortest float representation gives the same bits back.
      std::optional<double> v;
      if (props_[i].type != Property::Type::f32)
        v = parse_num<double>(w[i]);
      else if (const auto f = parse_num<float>(w[i]))
        v = *f;
      if (!v)
        throw InputError(fmt::format("{}: line {} (point {}): property '{}': not a number: '{}'", file, line_no_,
                                     index_, props_[i].name, w[i]));
      values[static_cast<int>(props_[i].role)] = *v;
      if (props_[i].role <= Property::Role::z && props_[i].type == Property::Type::f32) {
        xyz_f[static_cast<int>(props_[i].role)] = static_cast<float>(*v);
        xyz_is_float[static_cast<int>(props_[i].role)] = true;
      }
    }
  } else {
    char rec[256];
    std::vector<char> big;
    char* buf = rec;
    if (record_size_ > sizeof(rec)) {
      big.resize(record_size_);
      buf = big.data();
    }
    const std::streamoff offset = in_.tellg();
    in_.read(buf, static_cast<std::streamsize>(record_size_));
    const auto got = static_cast<std::size_t>(in_.gcount());
    if (got < record_size_) {
      if (got == 0)
        throw InputError(fmt::format("{}: truncated at byte offset {}: header declares {} points, the file holds {}",
                                     file, offset, count_, index_));
      throw InputError(fmt::format("{}: truncated at byte offset {}: point {} of {} is incomplete ({} of {} bytes)",
                                   file, offset + static_cast<std::streamoff>(got), index_, count_, got, record_size_));
    }
    for (const Property& pr : props_) {
      if (pr.role == Property::Role::other) continue;
      const double v = decode_binary(buf + pr.offset, pr.type, encoding_ == Encoding::binary_be);
      values[static_cast<int>(pr.role)] = v;
      if (pr.role <= Property::Role::z && pr.type == Property::Type::f32) {
        xyz_f[static_cast<int>(pr.role)] = static_cast<float>(v);
        xyz_is_float[static_cast<int>(pr.role)] = true;
      }
    }
  }
  using R = Property::Role;
  for (int k = 0; k < 3; ++k) p.xyz[k] = xyz_is_float[k] ? xyz_f[k] : static_cast<float>(values[k]);
  p.intensity = static_cast<float>(values[static_cast<int>(R::intensity)]);
  p.line = to_u8(values[static_cast<int>(R::line)]);
  p.tag = to_u8(values[static_cast<int>(R::tag)]);
  const double secs = has_time_ ? values[static_cast<int>(R::time)] : static_cast<double>(index_) * point_interval_s_;
  if (!std::isfinite(secs) || std::abs(secs) > 9e9)
    throw InputError(fmt::format("{}: point {}: time {} s is not a usable time stamp", file, index_, secs));
  const auto t = add_ns(info_.time_base_ns, std::llround(secs * 1e9));
  if (!t)
    throw InputError(fmt::format("{}: point {}: time {} s plus time_base_ns {} does not fit a 64-bit ns time stamp",
                                 file, index_, secs, info_.time_base_ns));
  p.t = *t;
  ++index_;
  return true;
}

bool PlyRecordingReader::next(PointChunk& chunk) {
  return batcher_.next(chunk, chunk_points_, [&](Point& p) { return read_point(p); });
}

}  // namespace mavtrack
