#include "mavtrack/io/pcd.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mavtrack/io/printable.hpp"
#include "mavtrack/io/recording.hpp"

namespace mavtrack {
namespace {

using Field = PcdReader::Field;

enum Role { kX, kY, kZ, kIntensity, kLine, kTag, kTime, kRoles };

// |t - time_base| below this keeps llround(double(d) / 1e9 * 1e9) == d.
constexpr TimeNs kMaxRelativeNs = 1'000'000'000'000'000;
// A float time field with a magnitude at least this large cannot be seconds (31 700 years).
constexpr double kFloatNsThreshold = 1e12;
// Times beyond 1e9 s (2001-09-09) are absolute epoch times.
constexpr double kAbsoluteThresholdNs = 1e18;
// Largest point record accepted (bytes).
constexpr std::size_t kMaxRecordBytes = 1 << 20;

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

template <typename T>
std::optional<T> parse_num(std::string_view s) {
  T v{};
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || b == e) return std::nullopt;
  return v;
}

int role_of(const std::string& name) {
  if (name == "x") return kX;
  if (name == "y") return kY;
  if (name == "z") return kZ;
  if (name == "intensity" || name == "reflectivity") return kIntensity;
  if (name == "line" || name == "ring") return kLine;
  if (name == "tag") return kTag;
  if (name == "timestamp" || name == "time" || name == "t" || name == "offset_time") return kTime;
  return -1;
}

std::uint8_t to_u8(double v) {
  return std::isfinite(v) ? static_cast<std::uint8_t>(std::clamp(std::llround(v), 0LL, 255LL)) : 0;
}

// One value of a field: `d` always, `i` exactly for integer fields (64-bit times exceed a double).
struct Value {
  double d = 0;
  std::int64_t i = 0;
};

Value decode(const unsigned char* b, const Field& f) {
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < f.size; ++k) u |= static_cast<std::uint64_t>(b[k]) << (8 * k);
  Value v;
  if (f.type == 'F') {
    v.d = f.size == 4 ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(u)))
                      : std::bit_cast<double>(u);
  } else if (f.type == 'U') {
    v.i = static_cast<std::int64_t>(u);
    v.d = static_cast<double>(u);
  } else {
    const int shift = static_cast<int>(64 - 8 * f.size);
    v.i = static_cast<std::int64_t>(u << shift) >> shift;  // sign-extend
    v.d = static_cast<double>(v.i);
  }
  return v;
}

std::optional<Value> parse_value(std::string_view s, const Field& f) {
  Value v;
  if (f.type == 'F') {
    if (f.size == 4) {
      const auto x = parse_num<float>(s);
      if (!x) return std::nullopt;
      v.d = *x;
    } else {
      const auto x = parse_num<double>(s);
      if (!x) return std::nullopt;
      v.d = *x;
    }
  } else if (f.type == 'U') {
    const auto x = parse_num<std::uint64_t>(s);
    if (!x) return std::nullopt;
    v.i = static_cast<std::int64_t>(*x);
    v.d = static_cast<double>(*x);
  } else {
    const auto x = parse_num<std::int64_t>(s);
    if (!x) return std::nullopt;
    v.i = *x;
    v.d = static_cast<double>(*x);
  }
  return v;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// LZF

std::vector<unsigned char> lzf_compress(std::span<const unsigned char> in) {
  constexpr std::size_t kMaxOff = 1 << 13, kMaxLen = 264, kHash = 1 << 14;
  std::vector<unsigned char> out;
  out.reserve(in.size() + in.size() / 32 + 8);
  std::vector<std::int64_t> table(kHash, -1);
  const std::size_t n = in.size();
  std::size_t i = 0, lit = 0;
  auto flush_literals = [&](std::size_t end) {
    while (lit < end) {
      const std::size_t run = std::min<std::size_t>(32, end - lit);
      out.push_back(static_cast<unsigned char>(run - 1));
      out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(lit),
                 in.begin() + static_cast<std::ptrdiff_t>(lit + run));
      lit += run;
    }
  };
  while (i + 2 < n) {
    const std::uint32_t key = (std::uint32_t{in[i]} << 16) | (std::uint32_t{in[i + 1]} << 8) | in[i + 2];
    const std::size_t h = ((key * 2654435761u) >> 18) & (kHash - 1);
    const std::int64_t ref = table[h];
    table[h] = static_cast<std::int64_t>(i);
    if (ref >= 0 && i - static_cast<std::size_t>(ref) <= kMaxOff) {
      const auto r = static_cast<std::size_t>(ref);
      std::size_t len = 0;
      while (i + len < n && len < kMaxLen && in[r + len] == in[i + len]) ++len;
      if (len >= 3) {
        flush_literals(i);
        const std::size_t off = i - r - 1, l = len - 2;
        if (l < 7) {
          out.push_back(static_cast<unsigned char>((l << 5) | (off >> 8)));
        } else {
          out.push_back(static_cast<unsigned char>((7 << 5) | (off >> 8)));
          out.push_back(static_cast<unsigned char>(l - 7));
        }
        out.push_back(static_cast<unsigned char>(off & 0xff));
        i += len;
        lit = i;
        continue;
      }
    }
    ++i;
  }
  flush_literals(n);
  return out;
}

std::vector<unsigned char> lzf_decompress(std::span<const unsigned char> in, std::size_t out_size,
                                          const std::string& what) {
  std::vector<unsigned char> out;
  out.reserve(out_size);
  std::size_t i = 0;
  auto fail = [&](const std::string& problem) {
    return InputError(fmt::format("{}: LZF data byte {}: {}", what, i, problem));
  };
  while (i < in.size()) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {
      const std::size_t run = ctrl + 1;
      if (i + run > in.size()) throw fail("literal run beyond the end of the compressed data");
      if (out.size() + run > out_size) throw fail("output exceeds the declared uncompressed size");
      out.insert(out.end(), in.begin() + static_cast<std::ptrdiff_t>(i),
                 in.begin() + static_cast<std::ptrdiff_t>(i + run));
      i += run;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (i >= in.size()) throw fail("back reference cut off");
        len += in[i++];
      }
      len += 2;
      if (i >= in.size()) throw fail("back reference cut off");
      const std::size_t off = ((ctrl & 0x1fu) << 8) + in[i++] + 1;
      if (off > out.size()) throw fail("back reference before the start of the data");
      if (out.size() + len > out_size) throw fail("output exceeds the declared uncompressed size");
      const std::size_t from = out.size() - off;
      for (std::size_t k = 0; k < len; ++k) out.push_back(out[from + k]);  // may overlap itself
    }
  }
  if (out.size() != out_size)
    throw InputError(
        fmt::format("{}: LZF data decompress to {} bytes, the header declares {}", what, out.size(), out_size));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reader

PcdReader::PcdReader(const std::filesystem::path& path, std::size_t chunk_points, SensorModel timing)
    : path_(path), in_(path, std::ios::binary), chunk_points_(std::max<std::size_t>(1, chunk_points)), timing_(timing) {
  const std::string file = path.string();
  if (!in_) throw InputError(fmt::format("{}: cannot open", file));
  std::vector<std::string> names, sizes, types, counts;
  std::optional<std::uint64_t> width, height, points;
  std::string line, data;
  int n = 0;
  auto fail = [&](const std::string& what) { return InputError(fmt::format("{}: header line {}: {}", file, n, what)); };
  while (data.empty()) {
    if (!std::getline(in_, line)) throw InputError(fmt::format("{}: PCD header has no DATA line", file));
    ++n;
    if (in_.tellg() > 1 << 20) throw fail("no DATA line within the first MiB");
    const std::vector<std::string> w = split_ws(line);
    if (w.empty()) continue;
    if (w[0][0] == '#') {
      if (w.size() >= 3 && w[1] == "mavtrack") {
        if (w[2] == "time_base_ns") {
          const auto v = w.size() == 4 ? parse_num<std::int64_t>(w[3]) : std::nullopt;
          if (!v) throw fail("time_base_ns needs one integer (nanoseconds)");
          info_.time_base_ns = *v;
        } else if (w[2] == "sensor") {
          const auto m = w.size() == 4 ? parse_sensor_model(w[3]) : std::nullopt;
          if (!m) throw fail(fmt::format("unknown sensor model in '{}'", printable(line)));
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
      continue;
    }
    const std::vector<std::string> rest(w.begin() + 1, w.end());
    auto one_count = [&]() -> std::uint64_t {
      const auto v = rest.size() == 1 ? parse_num<std::uint64_t>(rest[0]) : std::nullopt;
      if (!v) throw fail(fmt::format("{} needs one non-negative integer", w[0]));
      return *v;
    };
    if (w[0] == "VERSION" || w[0] == "VIEWPOINT") {
    } else if (w[0] == "FIELDS" || w[0] == "COLUMNS") {
      names = rest;
    } else if (w[0] == "SIZE") {
      sizes = rest;
    } else if (w[0] == "TYPE") {
      types = rest;
    } else if (w[0] == "COUNT") {
      counts = rest;
    } else if (w[0] == "WIDTH") {
      width = one_count();
    } else if (w[0] == "HEIGHT") {
      height = one_count();
    } else if (w[0] == "POINTS") {
      points = one_count();
    } else if (w[0] == "DATA") {
      if (rest.size() != 1) throw fail("DATA needs one of ascii, binary, binary_compressed");
      data = rest[0];
    } else {
      throw fail(fmt::format("unknown keyword '{}'", printable(w[0])));
    }
  }
  if (data == "ascii")
    info_.encoding = PcdEncoding::ascii;
  else if (data == "binary")
    info_.encoding = PcdEncoding::binary;
  else if (data == "binary_compressed")
    info_.encoding = PcdEncoding::binary_compressed;
  else
    throw fail(fmt::format("unknown DATA encoding '{}' (ascii, binary, binary_compressed)", printable(data)));
  if (names.empty()) throw InputError(fmt::format("{}: PCD header has no FIELDS line", file));
  if (sizes.size() != names.size() || types.size() != names.size() ||
      (!counts.empty() && counts.size() != names.size()))
    throw InputError(fmt::format("{}: PCD header: FIELDS lists {} fields, SIZE {}, TYPE {}, COUNT {}", file,
                                 names.size(), sizes.size(), types.size(), counts.size()));
  for (std::size_t k = 0; k < names.size(); ++k) {
    Field f;
    f.name = names[k];
    const auto sz = parse_num<std::size_t>(sizes[k]);
    const auto ct = counts.empty() ? std::optional<std::size_t>(1) : parse_num<std::size_t>(counts[k]);
    f.type = types[k].size() == 1 ? types[k][0] : '?';
    const bool ok_size =
        sz && (f.type == 'F' ? (*sz == 4 || *sz == 8) : (*sz == 1 || *sz == 2 || *sz == 4 || *sz == 8));
    if ((f.type != 'F' && f.type != 'I' && f.type != 'U') || !ok_size)
      throw InputError(fmt::format("{}: PCD header: field '{}' has unsupported TYPE {} SIZE {}", file,
                                   printable(f.name), printable(types[k]), printable(sizes[k])));
    if (!ct || *ct == 0)
      throw InputError(fmt::format("{}: PCD header: field '{}' has a bad COUNT '{}'", file, printable(f.name),
                                   printable(counts[k])));
    // A point record beyond this is no point cloud (PCL's widest descriptors are a few KB); the
    // bound also keeps size x count from overflowing.
    if (*ct > (kMaxRecordBytes - record_size_) / *sz)
      throw InputError(
          fmt::format("{}: PCD header: field '{}' with COUNT {} makes a point record of more than {} bytes", file,
                      printable(f.name), printable(counts[k]), kMaxRecordBytes));
    f.size = *sz;
    f.count = *ct;
    f.offset = record_size_;
    f.column = columns_;
    record_size_ += f.size * f.count;
    columns_ += f.count;
    const int r = role_of(f.name);
    if (r >= 0 && role_[r] < 0) {  // the first field of a role wins
      if (f.count != 1)
        throw InputError(fmt::format("{}: PCD header: field '{}' must have COUNT 1, has {}", file, f.name, f.count));
      role_[r] = static_cast<int>(fields_.size());
    }
    fields_.push_back(f);
  }
  if (role_[kX] < 0 || role_[kY] < 0 || role_[kZ] < 0)
    throw InputError(fmt::format("{}: PCD header: FIELDS lacks one of x, y, z", file));
  if (points)
    info_.points = *points;
  else if (width)
    info_.points = *width * height.value_or(1);
  else
    throw InputError(fmt::format("{}: PCD header has neither POINTS nor WIDTH", file));
  if (role_[kTime] >= 0) info_.time_field = fields_[static_cast<std::size_t>(role_[kTime])].name;
  offset_ = static_cast<std::uint64_t>(in_.tellg());
  line_no_ = static_cast<std::uint64_t>(n);
}

PcdReader::~PcdReader() = default;

void PcdReader::decompress() {
  const std::string file = path_.string();
  unsigned char h[8];
  in_.read(reinterpret_cast<char*>(h), 8);
  if (in_.gcount() != 8)
    throw InputError(fmt::format("{}: truncated at byte offset {}: binary_compressed block header (8 bytes) missing",
                                 file, offset_));
  const std::uint32_t csize = h[0] | (h[1] << 8) | (h[2] << 16) | (std::uint32_t{h[3]} << 24);
  const std::uint32_t usize = h[4] | (h[5] << 8) | (h[6] << 16) | (std::uint32_t{h[7]} << 24);
  // One block holds every point (its size is a 32-bit field): compare without overflowing.
  if (info_.points > std::numeric_limits<std::uint32_t>::max() / record_size_ || usize != info_.points * record_size_)
    throw InputError(
        fmt::format("{}: byte offset {}: binary_compressed block holds {} bytes, {} points x {} bytes "
                    "declared",
                    file, offset_ + 4, usize, info_.points, record_size_));
  // Both sizes come from the file: check them before allocating. The compressed block must fit in
  // the rest of the file, and LZF expands at most 88-fold (a 3-byte back reference copies up to
  // 264 bytes), so a larger uncompressed size is corrupt.
  const std::streampos at = in_.tellg();
  in_.seekg(0, std::ios::end);
  const std::uint64_t left = static_cast<std::uint64_t>(in_.tellg() - at);
  in_.seekg(at);
  if (csize > left)
    throw InputError(
        fmt::format("{}: truncated at byte offset {}: compressed block declares {} bytes, the file holds {}", file,
                    offset_ + 8 + left, csize, left));
  if (usize / 88 > csize)
    throw InputError(fmt::format("{}: byte offset {}: a compressed block of {} bytes cannot hold {} bytes", file,
                                 offset_, csize, usize));
  std::vector<unsigned char> c(csize);
  in_.read(reinterpret_cast<char*>(c.data()), static_cast<std::streamsize>(csize));
  if (static_cast<std::uint32_t>(in_.gcount()) != csize)
    throw InputError(
        fmt::format("{}: truncated at byte offset {}: compressed block declares {} bytes, the file holds {}", file,
                    offset_ + 8 + static_cast<std::uint64_t>(in_.gcount()), csize, in_.gcount()));
  soa_ = lzf_decompress(c, usize, fmt::format("{}: binary_compressed block at byte offset {}", file, offset_ + 8));
}

bool PcdReader::read_point(Point& p) {
  if (index_ >= info_.points) return false;
  const std::string file = path_.string();
  Value v[kRoles];
  if (info_.encoding == PcdEncoding::ascii) {
    std::string line;
    std::vector<std::string> w;
    do {
      const std::uint64_t at = offset_;
      if (!std::getline(in_, line))
        throw InputError(
            fmt::format("{}: truncated at byte offset {} (line {}): header declares {} points, the file "
                        "holds {}",
                        file, at, line_no_ + 1, info_.points, index_));
      ++line_no_;
      offset_ += line.size() + 1;
      w = split_ws(line);
    } while (w.empty());
    if (w.size() != columns_)
      throw InputError(fmt::format("{}: line {} (byte offset {}, point {}): expected {} values, got {}", file, line_no_,
                                   offset_ - line.size() - 1, index_, columns_, w.size()));
    for (int r = 0; r < kRoles; ++r) {
      if (role_[r] < 0) continue;
      const Field& f = fields_[static_cast<std::size_t>(role_[r])];
      const auto x = parse_value(w[f.column], f);
      if (!x)
        throw InputError(fmt::format("{}: line {} (byte offset {}, point {}): field '{}': not a {}{}: '{}'", file,
                                     line_no_, offset_ - line.size() - 1, index_, printable(f.name), f.type, f.size,
                                     printable(w[f.column])));
      v[r] = *x;
    }
  } else if (info_.encoding == PcdEncoding::binary) {
    unsigned char stack[256];
    std::vector<unsigned char> heap;
    unsigned char* rec = stack;
    if (record_size_ > sizeof(stack)) {
      heap.resize(record_size_);
      rec = heap.data();
    }
    in_.read(reinterpret_cast<char*>(rec), static_cast<std::streamsize>(record_size_));
    const auto got = static_cast<std::size_t>(in_.gcount());
    if (got < record_size_) {
      if (got == 0)
        throw InputError(fmt::format("{}: truncated at byte offset {}: header declares {} points, the file holds {}",
                                     file, offset_, info_.points, index_));
      throw InputError(fmt::format("{}: truncated at byte offset {}: point {} of {} is incomplete ({} of {} bytes)",
                                   file, offset_ + got, index_, info_.points, got, record_size_));
    }
    offset_ += record_size_;
    for (int r = 0; r < kRoles; ++r)
      if (role_[r] >= 0) {
        const Field& f = fields_[static_cast<std::size_t>(role_[r])];
        v[r] = decode(rec + f.offset, f);
      }
  } else {
    if (soa_.empty() && info_.points > 0) decompress();
    for (int r = 0; r < kRoles; ++r) {
      if (role_[r] < 0) continue;
      const Field& f = fields_[static_cast<std::size_t>(role_[r])];
      // Column-wise: all points' values of a field lie together, fields in header order.
      v[r] = decode(soa_.data() + f.offset * info_.points + index_ * f.size, f);
    }
  }
  for (int k = 0; k < 3; ++k) p.xyz[k] = static_cast<float>(v[k].d);
  p.intensity = role_[kIntensity] >= 0 ? static_cast<float>(v[kIntensity].d) : 0.f;
  p.tag = role_[kTag] >= 0 ? to_u8(v[kTag].d) : 0;
  const SensorModel model = info_.sensor.value_or(timing_);
  p.line = role_[kLine] >= 0 ? to_u8(v[kLine].d) : role_[kTime] < 0 ? synthetic_line(index_, model) : 0;
  if (role_[kTime] < 0) {
    const auto t = add_ns(info_.time_base_ns, synthetic_point_time(index_, model));
    if (!t) throw InputError(fmt::format("{}: time_base_ns {} is not a usable time base", file, info_.time_base_ns));
    p.t = *t;
  } else {
    const Field& f = fields_[static_cast<std::size_t>(role_[kTime])];
    const Value& tv = v[kTime];
    if (!std::isfinite(tv.d))
      throw InputError(fmt::format("{}: point {}: time field '{}' is {}", file, index_, f.name, tv.d));
    if (!time_decided_) {
      time_in_ns_ = f.type != 'F' || std::abs(tv.d) >= kFloatNsThreshold;
      time_absolute_ = (time_in_ns_ ? tv.d : tv.d * 1e9) > kAbsoluteThresholdNs;
      if (time_absolute_ && f.type == 'F' && f.size == 4)
        throw InputError(
            fmt::format("{}: time field '{}' is float32 holding absolute times ({} {}): float32 cannot "
                        "resolve the points (use float64 or integer ns)",
                        file, f.name, tv.d, time_in_ns_ ? "ns" : "s"));
      time_decided_ = true;
    }
    TimeNs t = 0;
    if (f.type != 'F')
      t = tv.i;
    else if (time_in_ns_)
      t = std::llround(tv.d);
    else if (std::abs(tv.d) < 9e9)
      t = std::llround(tv.d * 1e9);
    else
      throw InputError(fmt::format("{}: point {}: time {} s is not a usable time stamp", file, index_, tv.d));
    const auto abs_t = time_absolute_ ? std::optional<TimeNs>(t) : add_ns(info_.time_base_ns, t);
    if (!abs_t)
      throw InputError(fmt::format("{}: point {}: time {} plus time_base_ns {} does not fit a 64-bit ns time stamp",
                                   file, index_, t, info_.time_base_ns));
    p.t = *abs_t;
  }
  ++index_;
  return true;
}

bool PcdReader::next(PointChunk& chunk) {
  return batcher_.next(chunk, chunk_points_, [&](Point& p) { return read_point(p); });
}

// ---------------------------------------------------------------------------------------------
// Writer

void write_pcd(const std::filesystem::path& path, std::span<const Point> points, PcdEncoding encoding,
               const PcdInfo& info) {
  const std::string file = path.string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", file));
  std::vector<double> secs(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TimeNs d = points[i].t - info.time_base_ns;
    if (d > kMaxRelativeNs || d < -kMaxRelativeNs)
      throw std::out_of_range(
          fmt::format("{}: point time {} ns too far from the time base {} ns", file, points[i].t, info.time_base_ns));
    secs[i] = static_cast<double>(d) / 1e9;
  }
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\n";
  h += fmt::format("# mavtrack time_base_ns {}\n", info.time_base_ns);
  if (info.sensor) h += fmt::format("# mavtrack sensor {}\n", to_string(*info.sensor));
  if (info.sensor_pose) {
    const SensorPose& p = *info.sensor_pose;
    h += fmt::format("# mavtrack sensor_pose {} {} {} {:.12g} {:.12g} {:.12g}\n", p.position.x(), p.position.y(),
                     p.position.z(), rad_to_deg(p.roll), rad_to_deg(p.pitch), rad_to_deg(p.yaw));
  }
  const char* data = encoding == PcdEncoding::ascii    ? "ascii"
                     : encoding == PcdEncoding::binary ? "binary"
                                                       : "binary_compressed";
  h += fmt::format(
      "VERSION 0.7\nFIELDS x y z intensity tag line timestamp\nSIZE 4 4 4 4 1 1 8\nTYPE F F F F U U F\n"
      "COUNT 1 1 1 1 1 1 1\nWIDTH {0}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {0}\nDATA {1}\n",
      points.size(), data);
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  constexpr std::size_t kRec = 4 * 4 + 1 + 1 + 8;
  if (encoding == PcdEncoding::ascii) {
    std::string body;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      // Shortest round-trip representations: parsing gives the same bits back.
      body +=
          fmt::format("{} {} {} {} {} {} {}\n", p.xyz.x(), p.xyz.y(), p.xyz.z(), p.intensity, p.tag, p.line, secs[i]);
      if (body.size() > 1 << 20) {
        out.write(body.data(), static_cast<std::streamsize>(body.size()));
        body.clear();
      }
    }
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
  } else {
    std::vector<unsigned char> buf(points.size() * kRec);
    const std::size_t n = points.size();
    // Field offsets within a record (binary) and column starts (compressed: base x n).
    const std::size_t off[7] = {0, 4, 8, 12, 16, 17, 18}, size[7] = {4, 4, 4, 4, 1, 1, 8};
    for (std::size_t i = 0; i < n; ++i) {
      const Point& p = points[i];
      const std::uint64_t vals[7] = {std::bit_cast<std::uint32_t>(p.xyz.x()),
                                     std::bit_cast<std::uint32_t>(p.xyz.y()),
                                     std::bit_cast<std::uint32_t>(p.xyz.z()),
                                     std::bit_cast<std::uint32_t>(p.intensity),
                                     p.tag,
                                     p.line,
                                     std::bit_cast<std::uint64_t>(secs[i])};
      for (int f = 0; f < 7; ++f) {
        unsigned char* dst =
            encoding == PcdEncoding::binary ? buf.data() + i * kRec + off[f] : buf.data() + off[f] * n + i * size[f];
        for (std::size_t k = 0; k < size[f]; ++k) dst[k] = static_cast<unsigned char>((vals[f] >> (8 * k)) & 0xff);
      }
    }
    if (encoding == PcdEncoding::binary) {
      out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    } else {
      const std::vector<unsigned char> c = lzf_compress(buf);
      unsigned char sz[8];
      for (int k = 0; k < 4; ++k) {
        sz[k] = static_cast<unsigned char>((c.size() >> (8 * k)) & 0xff);
        sz[4 + k] = static_cast<unsigned char>((buf.size() >> (8 * k)) & 0xff);
      }
      out.write(reinterpret_cast<const char*>(sz), 8);
      out.write(reinterpret_cast<const char*>(c.data()), static_cast<std::streamsize>(c.size()));
    }
  }
  out.close();
  if (!out) throw InputError(fmt::format("{}: write failed", file));
}

}  // namespace mavtrack
