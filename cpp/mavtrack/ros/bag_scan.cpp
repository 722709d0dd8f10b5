#include "mavtrack/ros/bag_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpChunk = 0x05, kOpConnection = 0x07;

using Fields = std::map<std::string, std::string>;

// A record header: fields of (uint32 length, "name=value").
bool parse_fields(const std::string& bytes, Fields& out) {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4) return false;
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + pos, 4);
    pos += 4;
    if (bytes.size() - pos < len) return false;
    const std::string field = bytes.substr(pos, len);
    pos += len;
    const auto eq = field.find('=');
    if (eq == std::string::npos) return false;
    out[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return true;
}

template <class T>
std::optional<T> field_as(const Fields& f, const char* name) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != sizeof(T)) return std::nullopt;
  T v;
  std::memcpy(&v, it->second.data(), sizeof(T));
  return v;
}

}  // namespace

BagScanner::BagScanner(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::string magic(kMagic.size(), '\0');
  in_.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in_ || magic != kMagic) throw InputError(fmt::format("{}: not a ROS bag 2.0", path.string()));
  in_.seekg(0, std::ios::end);
  file_size_ = static_cast<std::uint64_t>(in_.tellg());
  scan_records(kMagic.size(), file_size_, false);
}

void BagScanner::scan_records(std::uint64_t begin, std::uint64_t end, bool inside_chunk) {
  std::uint64_t pos = begin;
  const auto fail = [&](const std::string& why) { damage_ = fmt::format("{} at byte {} of {}", why, pos, file_size_); };
  while (pos < end && !damage_) {
    std::uint32_t header_len = 0, data_len = 0;
    if (end - pos < 4) return fail("truncated record");
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(reinterpret_cast<char*>(&header_len), 4);
    if (!in_ || end - pos - 4 < header_len + 4ull) return fail("truncated record");
    std::string header(header_len, '\0');
    in_.read(header.data(), header_len);
    in_.read(reinterpret_cast<char*>(&data_len), 4);
    Fields f;
    if (!in_ || !parse_fields(header, f)) return fail("malformed record header");
    const std::uint64_t data_pos = pos + 8 + header_len;
    const auto op = field_as<std::uint8_t>(f, "op");
    if (!op) return fail("record without op");
    if (*op == kOpChunk) {
      if (inside_chunk) return fail("chunk inside a chunk");
      const auto c = f.find("compression");
      compressed_ = compressed_ || (c != f.end() && c->second != "none");
      if (c == f.end() || c->second != "none")
        return fail(fmt::format("{}-compressed chunk (only uncompressed chunks are scanned)",
                                c == f.end() ? "unknown" : c->second));
      // A cut chunk still holds complete messages up to the cut.
      scan_records(data_pos, std::min<std::uint64_t>(data_pos + data_len, end), true);
      if (!damage_ && end - data_pos < data_len) {
        pos = end;
        return fail("truncated chunk");
      }
    } else if (end - data_pos < data_len) {
      return fail("truncated record");
    } else if (*op == kOpBagHeader) {
      if (const auto index = field_as<std::uint64_t>(f, "index_pos")) index_pos_ = *index;
    } else if (*op == kOpConnection) {
      const auto conn = field_as<std::uint32_t>(f, "conn");
      std::string data(data_len, '\0');
      in_.read(data.data(), data_len);
      Fields h;
      if (!conn || !in_ || !parse_fields(data, h)) return fail("malformed connection record");
      connections_[*conn] = {f["topic"], h["type"]};
    } else if (*op == kOpMessage) {
      const auto conn = field_as<std::uint32_t>(f, "conn");
      const auto time = field_as<std::uint64_t>(f, "time");
      if (!conn || !time) return fail("malformed message record");
      const std::int64_t t =
          static_cast<std::int64_t>(*time & 0xffffffffu) * 1000000000 + static_cast<std::int64_t>(*time >> 32);
      entries_.push_back({*conn, t, data_pos, data_len});
    }
    pos = data_pos + data_len;
  }
}

std::vector<rosbridge::TopicInfo> BagScanner::topics() const {
  std::vector<rosbridge::TopicInfo> out;
  for (const auto& kv : connections_) {
    const std::uint32_t id = kv.first;
    const Connection& c = kv.second;
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& t) { return t.topic == c.topic; });
    if (it == out.end()) {
      out.push_back({c.topic, c.datatype, 0});
      it = out.end() - 1;
    }
    // Message counts and the bag times of the first and last (the recording's length).
    for (const Entry& e : entries_) {
      if (e.conn != id) continue;
      it->begin_ns = it->messages ? std::min(it->begin_ns, e.time_ns) : e.time_ns;
      it->end_ns = it->messages ? std::max(it->end_ns, e.time_ns) : e.time_ns;
      ++it->messages;
    }
  }
  return out;
}

void BagScanner::select(const std::string& topic) {
  selected_.clear();
  for (const auto& [id, c] : connections_)
    if (c.topic == topic) selected_.push_back(id);
  next_ = 0;
}

bool BagScanner::next(rosbridge::RawMessage& m) {
  while (next_ < entries_.size()) {
    const Entry& e = entries_[next_++];
    if (std::find(selected_.begin(), selected_.end(), e.conn) == selected_.end()) continue;
    const auto c = connections_.find(e.conn);
    m.datatype = c == connections_.end() ? "" : c->second.datatype;
    m.time_ns = e.time_ns;
    m.bytes.resize(e.size);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(e.offset));
    in_.read(reinterpret_cast<char*>(m.bytes.data()), static_cast<std::streamsize>(e.size));
    if (!in_) throw InputError(fmt::format("{}: cannot read message data at byte {}", path_.string(), e.offset));
    return true;
  }
  return false;
}

}  // namespace mavtrack
