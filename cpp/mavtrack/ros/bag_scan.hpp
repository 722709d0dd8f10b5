// Reading a ROS 1 bag whose index is missing: a recording that was cut (disk full, crash) or never
// finished (a `rosbag record` .bag.active file). rosbag_storage needs the index at the end of the
// file, so this scanner walks the records from the start instead and yields every complete
// message in file order, then reports where and why the file ends. Uncompressed chunks only
// (the rosbag record default).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mavtrack/ros/bridge.hpp"

namespace mavtrack {

class BagScanner {
 public:
  /// Scans the whole file once (message data are skipped). Throws InputError when the file is not
  /// a ROS bag 2.0.
  explicit BagScanner(const std::filesystem::path& path);

  /// Topics with their complete messages.
  std::vector<rosbridge::TopicInfo> topics() const;
  /// Where the readable part ends and why ("truncated record at byte N"), if it does before the
  /// end of a well-formed file.
  const std::optional<std::string>& damage() const { return damage_; }
  /// The bag header points at an index inside the file and every record up to the end is intact.
  bool complete() const { return !damage_ && index_pos_ > 0 && index_pos_ < file_size_; }
  /// A chunk is compressed (bz2, lz4): the scan stops there.
  bool compressed() const { return compressed_; }
  /// Iterates the messages of `topic` in file order.
  void select(const std::string& topic);
  bool next(rosbridge::RawMessage& m);

 private:
  struct Connection {
    std::string topic, datatype;
  };
  struct Entry {
    std::uint32_t conn;
    std::int64_t time_ns;
    std::uint64_t offset, size;
  };
  void scan_records(std::uint64_t begin, std::uint64_t end, bool inside_chunk);

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  std::map<std::uint32_t, Connection> connections_;
  std::vector<Entry> entries_;
  std::optional<std::string> damage_;
  std::uint64_t index_pos_ = 0;
  bool compressed_ = false;
  std::vector<std::uint32_t> selected_;
  std::size_t next_ = 0;
};

}  // namespace mavtrack
