// Little-endian ROS 1 serialisation primitives for the message codecs (CustomMsg, PointCloud2):
// messages are handled as their raw bytes, so this side never includes the generated ROS
// headers (they do not compile as C++20).
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "mavtrack/core/error.hpp"

namespace mavtrack::rosbytes {

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}

inline void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  const std::size_t at = out.size();
  out.resize(at + s.size());
  if (!s.empty()) std::memcpy(out.data() + at, s.data(), s.size());
}

/// std_msgs/Header: seq, stamp (sec, nsec), frame_id.
inline void put_header(std::vector<std::uint8_t>& out, std::uint32_t seq, std::int64_t stamp_ns,
                       const std::string& frame_id) {
  put<std::uint32_t>(out, seq);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(stamp_ns / 1000000000));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(stamp_ns % 1000000000));
  put_string(out, frame_id);
}

/// Reads fields in order; a read past the end throws InputError naming `context`, the offset and
/// the field.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> bytes, const std::string& context, const char* type)
      : bytes_(bytes), context_(context), type_(type) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  void need(std::size_t n, const char* what) const {
    if (bytes_.size() - pos_ < n)
      throw InputError(fmt::format("{}: truncated {} at byte {} of {}: {} needs {} bytes", context_, type_, pos_,
                                   bytes_.size(), what, n));
  }
  void skip(std::size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }
  const std::uint8_t* here() const { return bytes_.data() + pos_; }
  std::size_t pos() const { return pos_; }
  std::size_t size() const { return bytes_.size(); }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  std::span<const std::uint8_t> bytes_;
  const std::string& context_;
  const char* type_;
  std::size_t pos_ = 0;
};

}  // namespace mavtrack::rosbytes
