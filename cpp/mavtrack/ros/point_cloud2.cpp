#include "mavtrack/ros/point_cloud2.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/byte_codec.hpp"

namespace mavtrack {
namespace {

using rosbytes::put;
using T = PointFieldType;

std::size_t type_size(T type) {
  switch (type) {
    case T::int8:
    case T::uint8: return 1;
    case T::int16:
    case T::uint16: return 2;
    case T::int32:
    case T::uint32:
    case T::float32: return 4;
    case T::float64: return 8;
  }
  return 0;
}

bool is_float(T type) { return type == T::float32 || type == T::float64; }

template <class V>
V load(const std::uint8_t* p) {
  V v;
  std::memcpy(&v, p, sizeof(V));  // fields of packed layouts are unaligned
  return v;
}

double load_double(const std::uint8_t* p, T type) {
  switch (type) {
    case T::int8: return load<std::int8_t>(p);
    case T::uint8: return load<std::uint8_t>(p);
    case T::int16: return load<std::int16_t>(p);
    case T::uint16: return load<std::uint16_t>(p);
    case T::int32: return load<std::int32_t>(p);
    case T::uint32: return load<std::uint32_t>(p);
    case T::float32: return load<float>(p);
    case T::float64: return load<double>(p);
  }
  return 0;
}

std::int64_t load_int(const std::uint8_t* p, T type) {
  if (type == T::uint32) return load<std::uint32_t>(p);
  if (type == T::int32) return load<std::int32_t>(p);
  // A float field read as an integer (a float `line`): NaN and out-of-range values give 0, where
  // the conversion would be undefined.
  const double v = load_double(p, type);
  return std::abs(v) < 9.2e18 ? static_cast<std::int64_t>(v) : 0;
}

struct Field {
  std::uint32_t offset = 0;
  T type = T::float32;
};

std::optional<Field> find(const PointCloud2Msg& msg, std::initializer_list<const char*> names,
                          const std::string& context) {
  for (const char* name : names)
    for (const PointFieldDesc& f : msg.fields)
      if (f.name == name) {
        const std::size_t size = type_size(f.datatype);
        if (static_cast<std::size_t>(f.offset) + size > msg.point_step)
          throw InputError(fmt::format("{}: field '{}' (offset {}, {} bytes) lies beyond the point step {}", context,
                                       f.name, f.offset, size, msg.point_step));
        return Field{f.offset, f.datatype};
      }
  return std::nullopt;
}

}  // namespace

std::vector<std::uint8_t> serialize_cloud(const PointCloud2Msg& msg) {
  std::vector<std::uint8_t> out;
  out.reserve(64 + msg.frame_id.size() + msg.fields.size() * 24 + msg.data.size());
  rosbytes::put_header(out, msg.seq, msg.stamp, msg.frame_id);
  put<std::uint32_t>(out, msg.height);
  put<std::uint32_t>(out, msg.width);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(msg.fields.size()));
  for (const PointFieldDesc& f : msg.fields) {
    rosbytes::put_string(out, f.name);
    put<std::uint32_t>(out, f.offset);
    put<std::uint8_t>(out, static_cast<std::uint8_t>(f.datatype));
    put<std::uint32_t>(out, f.count);
  }
  put<std::uint8_t>(out, msg.is_bigendian);
  put<std::uint32_t>(out, msg.point_step);
  put<std::uint32_t>(out, msg.row_step);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(msg.data.size()));
  const std::size_t at = out.size();
  out.resize(at + msg.data.size());
  if (!msg.data.empty()) std::memcpy(out.data() + at, msg.data.data(), msg.data.size());
  put<std::uint8_t>(out, msg.is_dense);
  return out;
}

PointCloud2Msg parse_cloud(std::span<const std::uint8_t> bytes, const std::string& context, bool& truncated) {
  rosbytes::Cursor c(bytes, context, "PointCloud2");
  PointCloud2Msg m;
  truncated = false;
  m.seq = c.get<std::uint32_t>("header.seq");
  const auto sec = c.get<std::uint32_t>("header.stamp"), nsec = c.get<std::uint32_t>("header.stamp");
  m.stamp = static_cast<TimeNs>(sec) * 1000000000 + nsec;
  m.frame_id = c.get_string("header.frame_id");
  m.height = c.get<std::uint32_t>("height");
  m.width = c.get<std::uint32_t>("width");
  const auto nfields = c.get<std::uint32_t>("fields length");
  for (std::uint32_t i = 0; i < nfields; ++i) {
    PointFieldDesc f;
    f.name = c.get_string("field name");
    f.offset = c.get<std::uint32_t>("field offset");
    const auto type = c.get<std::uint8_t>("field datatype");
    if (type < 1 || type > 8)
      throw InputError(fmt::format("{}: PointCloud2 field '{}' has unknown datatype {}", context, f.name, type));
    f.datatype = static_cast<PointFieldType>(type);
    f.count = c.get<std::uint32_t>("field count");
    m.fields.push_back(std::move(f));
  }
  m.is_bigendian = c.get<std::uint8_t>("is_bigendian") != 0;
  m.point_step = c.get<std::uint32_t>("point_step");
  m.row_step = c.get<std::uint32_t>("row_step");
  const auto n = c.get<std::uint32_t>("data length");
  const std::size_t have = std::min<std::size_t>(n, c.remaining());
  m.data.assign(c.here(), c.here() + have);
  c.skip(have, "data");
  if (have < n) {
    truncated = true;
    return m;
  }
  m.is_dense = c.get<std::uint8_t>("is_dense") != 0;
  if (c.remaining() != 0)
    throw InputError(fmt::format("{}: PointCloud2 has {} unexpected bytes at its end", context, c.remaining()));
  return m;
}

PointCloud2Msg make_driver2_cloud(std::span<const Point> points, const std::string& frame_id, std::uint32_t seq) {
  PointCloud2Msg msg;
  msg.seq = seq;
  msg.frame_id = frame_id;
  msg.stamp = points.empty() ? 0 : points.front().t;
  msg.fields = {{"x", 0, T::float32, 1},          {"y", 4, T::float32, 1},  {"z", 8, T::float32, 1},
                {"intensity", 12, T::float32, 1}, {"tag", 16, T::uint8, 1}, {"line", 17, T::uint8, 1},
                {"timestamp", 18, T::float64, 1}};
  msg.height = 1;
  msg.width = static_cast<std::uint32_t>(points.size());
  msg.point_step = 26;
  msg.row_step = msg.point_step * msg.width;
  msg.data.resize(static_cast<std::size_t>(msg.row_step));
  std::uint8_t* d = msg.data.data();
  for (const Point& p : points) {
    const float xyzi[4] = {p.xyz.x(), p.xyz.y(), p.xyz.z(), p.intensity};
    std::memcpy(d, xyzi, sizeof xyzi);
    d[16] = p.tag;
    d[17] = p.line;
    const double t = static_cast<double>(p.t);
    std::memcpy(d + 18, &t, sizeof t);
    d += 26;
  }
  return msg;
}

void decode_cloud(const PointCloud2Msg& msg, std::vector<Point>& out, const std::string& context) {
  if (msg.is_bigendian) throw InputError(fmt::format("{}: big-endian PointCloud2 is not supported", context));
  const auto x = find(msg, {"x"}, context), y = find(msg, {"y"}, context), z = find(msg, {"z"}, context);
  if (!x || !y || !z) throw InputError(fmt::format("{}: PointCloud2 without x, y and z fields", context));
  for (const auto& f : {*x, *y, *z})
    if (!is_float(f.type)) throw InputError(fmt::format("{}: x, y, z must be float32 or float64", context));
  const auto intensity = find(msg, {"intensity", "reflectivity"}, context);
  const auto tag = find(msg, {"tag"}, context);
  const auto line = find(msg, {"line", "ring"}, context);
  const auto time = find(msg, {"timestamp", "time", "t", "offset_time"}, context);
  if (msg.height > 0 && msg.width > 0 && static_cast<std::uint64_t>(msg.point_step) * msg.width > msg.row_step)
    throw InputError(fmt::format("{}: PointCloud2 row_step {} is smaller than width {} x point_step {}", context,
                                 msg.row_step, msg.width, msg.point_step));

  // Seconds for float times except the Livox layout, whose float64 timestamp counts ns.
  const double scale = time && is_float(time->type) && !(tag && line) ? 1e9 : 1.0;
  const std::size_t first = out.size();
  std::optional<TimeNs> min_t;
  std::optional<InputError> error;
  const std::uint64_t total = static_cast<std::uint64_t>(msg.width) * msg.height;
  // An empty row (width 0) ends the loop at once: a height of 2^32 alone would spin for seconds.
  for (std::uint32_t r = 0; r < msg.height && msg.width > 0 && !error; ++r)
    for (std::uint32_t c = 0; c < msg.width; ++c) {
      const std::size_t off = static_cast<std::size_t>(r) * msg.row_step + static_cast<std::size_t>(c) * msg.point_step;
      if (off + msg.point_step > msg.data.size()) {
        error.emplace(fmt::format("{}: PointCloud2 data ends after {} of {} bytes: point {} of {} is incomplete",
                                  context, msg.data.size(), static_cast<std::uint64_t>(msg.row_step) * msg.height,
                                  static_cast<std::uint64_t>(r) * msg.width + c, total));
        break;
      }
      const std::uint8_t* d = msg.data.data() + off;
      Point p;
      p.xyz = {static_cast<float>(load_double(d + x->offset, x->type)),
               static_cast<float>(load_double(d + y->offset, y->type)),
               static_cast<float>(load_double(d + z->offset, z->type))};
      if (intensity) p.intensity = static_cast<float>(load_double(d + intensity->offset, intensity->type));
      if (tag) p.tag = static_cast<std::uint8_t>(load_int(d + tag->offset, tag->type));
      if (line) p.line = static_cast<std::uint8_t>(load_int(d + line->offset, line->type));
      if (time) {
        // A float time beyond 2^62 ns (146 years) or NaN is corrupt: it would overflow below.
        const double ft = is_float(time->type) ? load_double(d + time->offset, time->type) * scale : 0.0;
        if (!(std::abs(ft) < 0x1p62)) {
          error.emplace(fmt::format("{}: PointCloud2 point {} of {} has an impossible time {}", context,
                                    static_cast<std::uint64_t>(r) * msg.width + c, total, ft));
          break;
        }
        p.t = is_float(time->type) ? std::llround(ft) : load_int(d + time->offset, time->type);
        min_t = min_t ? std::min(*min_t, p.t) : p.t;
      } else {
        p.t = msg.stamp;
      }
      out.push_back(p);
    }
  if (min_t && *min_t < msg.stamp / 2)
    for (std::size_t i = first; i < out.size(); ++i) {
      const auto t = add_ns(out[i].t, msg.stamp);
      if (!t) {
        // Keep the points before the impossible one, as for any other corrupt point.
        if (!error)
          error.emplace(
              fmt::format("{}: PointCloud2 point {} of {}: relative time {} ns plus the header stamp {} ns "
                          "does not fit a 64-bit ns time stamp",
                          context, i - first, total, out[i].t, msg.stamp));
        out.resize(i);
        break;
      }
      out[i].t = *t;
    }
  if (error) throw *error;
}

CloudHeader decode_cloud_bytes(std::span<const std::uint8_t> bytes, std::vector<Point>& out,
                               const std::string& context) {
  bool truncated = false;
  const PointCloud2Msg msg = parse_cloud(bytes, context, truncated);
  decode_cloud(msg, out, context);  // delivers the complete points and fails if the data are short
  if (truncated)
    throw InputError(fmt::format("{}: PointCloud2 truncated after {} bytes of data", context, msg.data.size()));
  return {msg.seq, msg.stamp, msg.frame_id};
}

}  // namespace mavtrack
