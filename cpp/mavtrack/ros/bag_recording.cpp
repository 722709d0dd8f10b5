#include "mavtrack/ros/bag_recording.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/bag_scan.hpp"
#include "mavtrack/ros/bridge.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"
#include "mavtrack/ros/point_cloud2.hpp"

namespace mavtrack {
namespace {

bool is_cloud_type(const std::string& datatype) {
  return datatype == "sensor_msgs/PointCloud2" || is_custom_msg_type(datatype);
}

// The record scanner for uncompressed bags, complete, cut or unfinished: it checks every record
// and header-field length against the file before reading (rosbag_storage 1.15 reads past its
// buffers on some damaged headers, docs/RELIABILITY.md). rosbag_storage only for bags with
// compressed chunks, which the scanner cannot read.
class RawBag {
 public:
  explicit RawBag(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("{}: no such file", path.string()));
    // Nothing without the exact bag 2.0 magic reaches rosbag_storage (it accepts variants).
    if (!is_ros_bag(path))
      throw InputError(fmt::format("{}: not a ROS bag 2.0 (no '#ROSBAG V2.0' line)", path.string()));
    auto scan = std::make_unique<BagScanner>(path);
    if (!scan->compressed()) {
      scanner_ = std::move(scan);
      return;
    }
    try {
      indexed_ = std::make_unique<rosbridge::BagReader>(path.string());
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: cannot read the bag: {}", path.string(), e.what()));
    }
  }
  std::vector<rosbridge::TopicInfo> topics() const { return indexed_ ? indexed_->topics() : scanner_->topics(); }
  std::vector<std::string> strings(const std::string& topic) {
    if (indexed_) return indexed_->strings(topic);
    std::vector<std::string> out;
    scanner_->select(topic);
    for (rosbridge::RawMessage m; scanner_->next(m);) {
      std::uint32_t n = 0;  // std_msgs/String: uint32 length + bytes
      if (m.bytes.size() < 4) continue;
      std::memcpy(&n, m.bytes.data(), 4);
      if (m.bytes.size() - 4 >= n) out.emplace_back(reinterpret_cast<const char*>(m.bytes.data() + 4), n);
    }
    return out;
  }
  void select(const std::string& topic) { indexed_ ? indexed_->select(topic) : scanner_->select(topic); }
  bool next(rosbridge::RawMessage& m) { return indexed_ ? indexed_->next(m) : scanner_->next(m); }
  /// Why a scanned bag ends early.
  std::optional<std::string> damage() const {
    if (!scanner_ || scanner_->complete()) return std::nullopt;
    return scanner_->damage().value_or("no index (unfinished recording)");
  }

 private:
  std::unique_ptr<rosbridge::BagReader> indexed_;
  std::unique_ptr<BagScanner> scanner_;
};

std::unique_ptr<RawBag> open_bag(const std::filesystem::path& path) { return std::make_unique<RawBag>(path); }

std::vector<BagTopic> cloud_topics(const RawBag& bag) {
  std::vector<BagTopic> out;
  for (const rosbridge::TopicInfo& t : bag.topics())
    if (is_cloud_type(t.datatype))
      out.push_back({t.topic, t.datatype, t.messages, 1e-9 * double(t.end_ns - t.begin_ns)});
  return out;
}

std::string list(const std::vector<BagTopic>& topics) {
  std::string s;
  for (const BagTopic& t : topics) s += fmt::format("\n  {} ({}, {} messages)", t.topic, t.datatype, t.messages);
  return s;
}

}  // namespace

BagRecordingInfo parse_recording_info(const std::string& text) {
  BagRecordingInfo info;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "sensor") {
      std::string model;
      ls >> model;
      info.sensor = parse_sensor_model(model);
    } else if (key == "sensor_pose") {
      double v[6];
      bool ok = true;
      for (double& x : v) ok = ok && static_cast<bool>(ls >> x);
      if (ok) info.sensor_pose = SensorPose{{v[0], v[1], v[2]}, deg_to_rad(v[3]), deg_to_rad(v[4]), deg_to_rad(v[5])};
    }
  }
  return info;
}

std::vector<BagTopic> bag_point_cloud_topics(const std::filesystem::path& path) {
  const auto bag = open_bag(path);
  try {
    return cloud_topics(*bag);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot read the bag: {}", path.string(), e.what()));
  }
}

std::optional<BagCloudFormat> parse_bag_cloud_format(const std::string& name) {
  if (name == "driver2") return BagCloudFormat::driver2;
  if (name == "custommsg") return BagCloudFormat::custommsg;
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
struct BagRecordingReader::Impl {
  std::filesystem::path path;
  std::unique_ptr<RawBag> bag;
  std::string topic, datatype;
  BagRecordingInfo info;
  std::uint64_t index = 0;
  bool done = false;
  std::optional<InputError> pending;
  rosbridge::RawMessage msg;
};

BagRecordingReader::BagRecordingReader(const std::filesystem::path& path, const std::string& topic)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.bag = open_bag(path);
  try {
    const std::vector<BagTopic> topics = cloud_topics(*m.bag);
    // A bag cut before its first complete message has no topics to list: say where it ends.
    if (topics.empty())
      if (const auto damage = m.bag->damage())
        throw InputError(fmt::format("{}: {}; no point-cloud message is complete before it", path.string(), *damage));
    if (topic.empty()) {
      if (topics.size() != 1)
        throw InputError(fmt::format("{}: {} point-cloud topics; choose one with --topic{}", path.string(),
                                     topics.empty() ? "no" : "several", list(topics)));
      m.topic = topics.front().topic;
      m.datatype = topics.front().datatype;
      m.info.duration_s = topics.front().duration_s;
    } else {
      auto t = std::find_if(topics.begin(), topics.end(), [&](const BagTopic& b) { return b.topic == topic; });
      if (t == topics.end())
        throw InputError(
            fmt::format("{}: no point-cloud topic '{}'; point-cloud topics:{}", path.string(), topic, list(topics)));
      m.topic = t->topic;
      m.datatype = t->datatype;
      m.info.duration_s = t->duration_s;
    }
    for (const std::string& s : m.bag->strings(kRecordingInfoTopic)) {
      const BagRecordingInfo parsed = parse_recording_info(s);
      m.info.sensor = parsed.sensor;
      m.info.sensor_pose = parsed.sensor_pose;
    }
    m.bag->select(m.topic);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot read the bag: {}", path.string(), e.what()));
  }
}

BagRecordingReader::~BagRecordingReader() = default;

bool BagRecordingReader::next(PointChunk& chunk) {
  Impl& m = *impl_;
  chunk.points.clear();
  chunk.message_start.reset();
  if (m.pending) {
    const InputError e = *m.pending;
    m.pending.reset();
    m.done = true;
    throw e;
  }
  while (!m.done) {
    std::string context = fmt::format("{}: message {} on {}", m.path.string(), m.index, m.topic);
    try {
      if (!m.bag->next(m.msg)) {
        m.done = true;
        if (const auto damage = m.bag->damage())
          throw InputError(fmt::format("{}: {}; the {} complete messages on {} before it were read", m.path.string(),
                                       *damage, m.index, m.topic));
        return false;
      }
      context += fmt::format(" at {}.{:09d} s", m.msg.time_ns / 1000000000, m.msg.time_ns % 1000000000);
      // The message's start (the base of its points' times) lets the input checks judge them.
      if (is_custom_msg_type(m.msg.datatype))
        chunk.message_start = decode_custom_msg(m.msg.bytes, chunk.points, context).timebase;
      else if (m.msg.datatype == "sensor_msgs/PointCloud2")
        chunk.message_start = decode_cloud_bytes(m.msg.bytes, chunk.points, context).stamp;
      else
        throw InputError(fmt::format("{}: unexpected message type {}", context, m.msg.datatype));
      ++m.index;
    } catch (const InputError& e) {
      m.done = true;
      if (chunk.points.empty()) throw;
      m.pending = e;  // deliver the complete points first
      return true;
    } catch (const std::exception& e) {
      // rosbag errors: corrupt chunks, truncated records
      m.done = true;
      throw InputError(fmt::format("{}: {}", context, e.what()));
    }
    if (!chunk.points.empty()) return true;
  }
  return false;
}

const std::string& BagRecordingReader::topic() const { return impl_->topic; }
const std::string& BagRecordingReader::datatype() const { return impl_->datatype; }
const BagRecordingInfo& BagRecordingReader::info() const { return impl_->info; }

Recording open_bag_recording(const std::filesystem::path& path, const std::string& topic) {
  auto reader = std::make_unique<BagRecordingReader>(path, topic);
  RecordingInfo info{"bag", reader->info().sensor, reader->info().sensor_pose, reader->info().duration_s};
  return Recording{std::move(reader), std::move(info)};
}

// ---------------------------------------------------------------------------------------------
struct BagRecordingWriter::Impl {
  std::filesystem::path path;
  BagWriterOptions options;
  std::unique_ptr<rosbridge::BagWriter> bag;
  rosbridge::TypeInfo type;
  std::vector<Point> pending;
  bool started = false, closed = false;
  TimeNs origin = 0, period = 0, window_end = 0;
  std::uint64_t points = 0, messages = 0;

  void flush() {
    if (pending.empty()) return;
    const auto seq = static_cast<std::uint32_t>(messages);
    const auto bytes = options.format == BagCloudFormat::driver2
                           ? serialize_cloud(make_driver2_cloud(pending, options.frame_id, seq))
                           : encode_custom_msg(pending, options.frame_id, seq);
    bag->write_raw(options.topic, pending.back().t, type, bytes);
    points += pending.size();
    ++messages;
    pending.clear();
  }
};

BagRecordingWriter::BagRecordingWriter(const std::filesystem::path& path, const BagWriterOptions& options,
                                       const BagRecordingInfo& info)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.options = options;
  if (!(options.message_period_s > 0 && options.message_period_s <= 4.0))
    throw InputError(
        fmt::format("{}: message period {} s must lie in (0, 4] s", path.string(), options.message_period_s));
  m.period = std::max<TimeNs>(1, s_to_ns(options.message_period_s));
  m.type = options.format == BagCloudFormat::driver2
               ? rosbridge::point_cloud2_type()
               : rosbridge::TypeInfo{std::string(kCustomMsgType), std::string(custom_msg_md5()),
                                     std::string(custom_msg_definition())};
  try {
    m.bag = std::make_unique<rosbridge::BagWriter>(path.string());
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: cannot create the bag: {}", path.string(), e.what()));
  }
  if (info.sensor || info.sensor_pose) {
    std::string s;
    if (info.sensor) s += fmt::format("sensor {}\n", to_string(*info.sensor));
    if (const auto& p = info.sensor_pose)
      s += fmt::format("sensor_pose {} {} {} {} {} {}\n", p->position.x(), p->position.y(), p->position.z(),
                       rad_to_deg(p->roll), rad_to_deg(p->pitch), rad_to_deg(p->yaw));
    m.bag->write_string(kRecordingInfoTopic, 0, s, true);
  }
  // The mounting for ROS tools and the node: the sensor frame in the world frame, on /tf_static.
  if (const auto& p = info.sensor_pose) {
    const Eigen::Quaterniond q(rotation_from_rpy(p->roll, p->pitch, p->yaw));
    m.bag->write_tf_static(0, "world", options.frame_id, {p->position.x(), p->position.y(), p->position.z()},
                           {q.x(), q.y(), q.z(), q.w()});
  }
}

BagRecordingWriter::~BagRecordingWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; close() explicitly to see errors
  }
}

void BagRecordingWriter::write(std::span<const Point> points) {
  Impl& m = *impl_;
  if (m.closed) throw std::logic_error("BagRecordingWriter: write after close");
  for (const Point& p : points) {
    if (p.t < 0) throw std::invalid_argument("BagRecordingWriter: negative point time");
    if (!m.started) {
      m.origin = p.t;
      m.window_end = p.t + m.period;
      m.started = true;
    }
    if (p.t >= m.window_end) {
      m.flush();
      m.window_end = m.origin + ((p.t - m.origin) / m.period + 1) * m.period;
    }
    m.pending.push_back(p);
  }
}

void BagRecordingWriter::write_ground_truth(const Trajectory& truth, double t_begin, double t_end, double rate_hz,
                                            const std::string& topic, const std::string& frame_id) {
  const auto n = static_cast<long>(std::floor((t_end - t_begin) * rate_hz + 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double t = t_begin + static_cast<double>(i) / rate_hz;
    if (!truth.available(t)) continue;
    const Eigen::Vector3d p = truth.position(t);
    impl_->bag->write_pose(topic, s_to_ns(t), frame_id, static_cast<std::uint32_t>(i), {p.x(), p.y(), p.z()},
                           truth.yaw(t));
  }
}

void BagRecordingWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  m.flush();
  m.bag->close();
}

std::uint64_t BagRecordingWriter::points_written() const { return impl_->points + impl_->pending.size(); }
std::uint64_t BagRecordingWriter::messages_written() const { return impl_->messages; }

}  // namespace mavtrack
