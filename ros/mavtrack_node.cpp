// mavtrack_node: the tracker on a live Livox stream (docs/ROS.md). Point clouds arrive on the
// spinner thread and wait in a bounded queue; one worker thread tracks and publishes. When the
// tracker falls behind, the newest message is dropped and counted (memory never grows); messages
// lost before they reach the node show as gaps in header.seq (or in the messages' stamps) and are
// counted too. Every point passes the same input checks as in `mavtrack track` (GuardedTracker).
// Every output is stamped with the sensor's point times, never the wall clock.
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/track_output.hpp"
#include "mavtrack/io/tracker_config_yaml.hpp"
#include "mavtrack/ros/bag_recording.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"
#include "mavtrack/ros/point_cloud2.hpp"
#include "mavtrack/ros/track_bag.hpp"
#include "mavtrack/tracker/guarded_tracker.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "node_ros.hpp"

namespace mavtrack {
namespace {

using rosnode::InputMessage;
using Clock = std::chrono::steady_clock;

/// Fixed-capacity queue: push() refuses (the caller counts a drop) instead of growing.
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {}
  bool push(InputMessage&& m) {
    {
      std::lock_guard lock(mutex_);
      if (closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(m));
    }
    cv_.notify_one();
    return true;
  }
  /// Blocks until an item arrives or the queue is closed (then nullopt).
  std::optional<InputMessage> pop() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    InputMessage m = std::move(items_.front());
    items_.pop_front();
    return m;
  }
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<InputMessage> items_;
  bool closed_ = false;
};

/// Messages missing before each one that arrives, from its header: a jump in header.seq, or for
/// drivers that leave seq constant, a gap in header.stamp of more than 1.5 message periods (the
/// shortest interval seen so far).
class SequenceWatch {
 public:
  std::uint64_t missing_before(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 12) return 0;  // header: uint32 seq, uint32 sec, uint32 nsec (both types)
    std::uint32_t seq = 0, sec = 0, nsec = 0;
    std::memcpy(&seq, bytes.data(), 4);
    std::memcpy(&sec, bytes.data() + 4, 4);
    std::memcpy(&nsec, bytes.data() + 8, 4);
    const TimeNs stamp = static_cast<TimeNs>(sec) * 1'000'000'000 + nsec;
    std::uint64_t missing = 0;
    if (seen_) {
      const std::uint32_t step = seq - seq_;  // wraps at 2^32
      const TimeNs dt = stamp - stamp_;
      if (step == 0 && dt > 0) {  // seq not maintained: the stamps tell
        if (period_ && dt * 2 > 3 * *period_)
          missing = static_cast<std::uint64_t>(std::llround(double(dt) / *period_)) - 1;
        if (!period_ || dt < *period_) period_ = dt;
      } else if (step > 0 && step < 0x80000000u) {
        missing = step - 1;
      }  // else seq went back (a publisher restarted): nothing to count
    }
    seen_ = true;
    seq_ = seq;
    stamp_ = stamp;
    return missing;
  }

 private:
  bool seen_ = false;
  std::uint32_t seq_ = 0;
  TimeNs stamp_ = 0;
  std::optional<TimeNs> period_;
};

struct Counters {
  std::atomic<std::uint64_t> received{0}, queue_dropped{0}, missing{0};
  std::atomic<std::int64_t> last_receive_ns{0};  // steady clock of the latest message (0: none yet)
  std::uint64_t processed = 0, malformed = 0, wrong_type = 0, before_init = 0, estimates = 0;
  std::uint64_t dropped() const { return queue_dropped.load() + missing.load(); }
};

TrackerConfig node_config(const rosnode::NodeParams& p) {
  TrackerConfig cfg = p.config.empty() ? TrackerConfig{} : load_tracker_config(p.config);
  if (!p.mode.empty()) {
    const auto mode = parse_mode(p.mode);
    if (!mode) throw InputError("~mode: expected adaptive or fixed:HZ with 0 < HZ <= 1000, got '" + p.mode + "'");
    cfg.mode = mode->first;
    if (cfg.mode == TrackerMode::fixed) cfg.fixed_hz = mode->second;
  }
  if (const auto bad = validate(cfg); !bad.empty()) throw InputError("tracker configuration: " + describe(bad));
  if (!p.init.empty() && p.init.size() != 3) throw InputError("~init: expected [x, y, z]");
  if (p.input_type != "auto" && p.input_type != "pointcloud2" && p.input_type != "custommsg")
    throw InputError("~input_type: expected auto, pointcloud2 or custommsg, got '" + p.input_type + "'");
  return cfg;
}

std::string_view status_name(TrackStatus s) {
  return s == TrackStatus::tracking ? "tracking" : s == TrackStatus::coasting ? "coasting" : "lost";
}

/// The sensor pose of a TF transform world <- sensor frame (R = Rz(yaw) Ry(-pitch) Rx(roll)).
SensorPose pose_from_tf(const rosnode::FrameTransform& tf) {
  const auto& q = tf.rotation;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  SensorPose p;
  p.position = {tf.translation[0], tf.translation[1], tf.translation[2]};
  p.pitch = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  p.roll = std::atan2(R(2, 1), R(2, 2));
  p.yaw = std::atan2(R(1, 0), R(0, 0));
  return p;
}

std::string describe(const SensorPose& p) {
  return fmt::format("position ({:.3f}, {:.3f}, {:.3f}) m, roll {:.2f} pitch {:.2f} yaw {:.2f} deg", p.position.x(),
                     p.position.y(), p.position.z(), rad_to_deg(p.roll), rad_to_deg(p.pitch), rad_to_deg(p.yaw));
}

class Worker {
 public:
  Worker(rosnode::RosNode& node, const rosnode::NodeParams& params, const TrackerConfig& cfg, BoundedQueue& queue,
         Counters& counters)
      : node_(node), params_(params), cfg_(cfg), queue_(queue), c_(counters) {
    if (!params.init.empty()) init_ = Eigen::Vector3d(params.init[0], params.init[1], params.init[2]);
  }
  void set_init(const Eigen::Vector3d& p) {
    std::lock_guard lock(mutex_);
    init_ = p;
  }
  void set_recording_info(const std::string& text) {
    std::lock_guard lock(mutex_);
    recording_info_ = parse_recording_info(text);
  }
  void run() {
    while (auto msg = queue_.pop()) handle(*msg);
  }
  /// Wall-clock check (spinner thread): a topic silent for 2 s is reported.
  void watch(Clock::time_point started) {
    const std::int64_t last = c_.last_receive_ns.load();
    const auto since = Clock::now() - (last ? Clock::time_point(Clock::duration(last)) : started);
    const double silent_s = std::chrono::duration<double>(since).count();
    if (silent_s < 2.0) {
      silent_reported_ = false;
      return;
    }
    if (silent_reported_) return;
    silent_reported_ = true;
    const std::string text =
        last ? fmt::format("no message on {} for {:.1f} s", params_.input_topic, silent_s)
             : fmt::format("no message on {} in the {:.1f} s since the start", params_.input_topic, silent_s);
    node_.warn(text);
    node_.publish_status(0, 1, text, {{"status", "no data"}, {"input_topic", params_.input_topic}});
  }

 private:
  /// The sensor's mounting: TF (frame_id <- the cloud's frame) when it connects them, else the
  /// recording info of a mavtrack bag, else the configuration's (loudly when that is the
  /// identity without a ~config).
  void resolve_mounting(const std::string& cloud_frame) {
    // TF and the recording info are published latched at the start of a bag or with the driver:
    // give them a moment to arrive.
    const auto deadline = Clock::now() + std::chrono::milliseconds(500);
    std::optional<rosnode::FrameTransform> tf;
    std::optional<BagRecordingInfo> info;
    for (;;) {
      tf = node_.lookup(params_.frame_id, cloud_frame);
      {
        std::lock_guard lock(mutex_);
        info = recording_info_;
      }
      if (tf || info || Clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (info && info->sensor) cfg_.sensor.model = *info->sensor;
    if (tf) {
      cfg_.sensor.pose = pose_from_tf(*tf);
      mounting_ = fmt::format("TF {} <- {}", params_.frame_id, cloud_frame);
    } else if (info && info->sensor_pose) {
      cfg_.sensor.pose = *info->sensor_pose;
      mounting_ = "recording info";
    } else if (!params_.config.empty()) {
      mounting_ = "configuration";
    } else {
      mounting_ = "identity (assumed)";
      node_.warn(fmt::format(
          "NO SENSOR MOUNTING: no TF from {} to the clouds' frame '{}', no {} and no ~config: assuming the sensor "
          "sits at the world origin, level and facing +x (identity). Publish the mounting on /tf_static or give it "
          "in ~config (sensor.position, roll_deg, pitch_deg, yaw_deg)",
          params_.frame_id, cloud_frame, kRecordingInfoTopic));
    }
    node_.info(fmt::format("sensor {}, mounting from {}: {}", to_string(cfg_.sensor.model), mounting_,
                           describe(cfg_.sensor.pose)));
  }

  void handle(const InputMessage& msg) {
    const bool custom = is_custom_msg_type(msg.datatype);
    if ((!custom && msg.datatype != "sensor_msgs/PointCloud2") || (params_.input_type == "custommsg" && !custom) ||
        (params_.input_type == "pointcloud2" && custom)) {
      if (c_.wrong_type++ == 0)
        node_.warn(fmt::format("{}: ignoring messages of type {}", params_.input_topic, msg.datatype));
      return;
    }
    const std::string context = fmt::format("{}: message {}", params_.input_topic, c_.processed + c_.before_init);
    chunk_.points.clear();
    chunk_.message_start.reset();
    std::string frame;
    try {
      if (custom) {
        const CustomMsgHeader h = decode_custom_msg(msg.bytes, chunk_.points, context);
        chunk_.message_start = h.timebase;
        frame = h.frame_id;
      } else {
        const CloudHeader h = decode_cloud_bytes(msg.bytes, chunk_.points, context);
        chunk_.message_start = h.stamp;
        frame = h.frame_id;
      }
    } catch (const InputError& e) {  // the complete points before the problem are still tracked
      if (c_.malformed++ < 5) node_.warn(e.what());
    }
    if (chunk_.points.empty()) return;
    if (!guarded_) {
      std::optional<Eigen::Vector3d> init;
      {
        std::lock_guard lock(mutex_);
        init = init_;
      }
      if (!init && !params_.auto_init) {
        ++c_.before_init;
        return;
      }
      resolve_mounting(frame);
      tracker_.emplace(cfg_);
      guarded_.emplace(*tracker_, cfg_.input, init);
      if (init)
        node_.info(fmt::format("tracking from ({:.3f}, {:.3f}, {:.3f}) at the first point from sensor time {:.6f} s",
                               init->x(), init->y(), init->z(), ns_to_s(chunk_.points.front().t)));
      else
        node_.info(fmt::format("searching for the MAV from sensor time {:.6f} s", ns_to_s(chunk_.points.front().t)));
    }
    const bool was_searching = !guarded_->started() || tracker_->acquiring();
    guarded_->process(chunk_);
    ++c_.processed;
    if (!guarded_->started()) return;  // the first points wait for the next message's start
    if (!next_status_) next_status_ = guarded_->report().segments.front().first_t;
    if (was_searching && tracker_->lock_time())
      node_.info(fmt::format("found the MAV at sensor time {:.6f} s",
                             ns_to_s(guarded_->report().to_sensor(*tracker_->lock_time()))));
    for (const ValidationResult& v : guarded_->take_validations())
      node_.publish(rosbridge::ValidationData{v.valid, v.iou, v.observed_points});
    for (const Estimate& e : guarded_->take_estimates()) {
      node_.publish(to_estimate_data(e, cfg_));
      ++c_.estimates;
    }
    guarded_->take_decisions();
    guarded_->take_demotions();
    node_.publish_yaw_rate(tracker_->yaw_rate_command());
    const InputReport& input = guarded_->report();
    if (input.resets.size() > resets_reported_) {
      for (; resets_reported_ < input.resets.size(); ++resets_reported_)
        node_.warn(fmt::format("{}: the sensor clock jumped back from {:.6f} s to {:.6f} s: the track restarts there",
                               params_.input_topic, ns_to_s(input.resets[resets_reported_].last_t),
                               ns_to_s(input.resets[resets_reported_].first_t)));
    }
    last_t_ = input.segments.back().last_t;
    // Once per second of sensor time, and at once after a clock reset.
    if (last_t_ >= *next_status_ || last_t_ + 1'000'000'000 < *next_status_) {
      publish_status();
      next_status_ = last_t_ + 1'000'000'000;
    }
  }

  void publish_status() {
    const InputReport& input = guarded_->report();
    const TrackStatus s = tracker_->status();
    std::string problems;
    const auto note = [&](std::uint64_t n, std::string_view what) {
      if (n > 0) problems += fmt::format("{}{} {}", problems.empty() ? "" : ", ", n, what);
    };
    note(c_.dropped(), "messages dropped");
    note(c_.malformed, "messages malformed");
    note(static_cast<std::uint64_t>(input.counts.rejected_total()), "points rejected");
    note(input.resets.size(), "clock resets");
    const bool warn = !problems.empty() || s == TrackStatus::lost;
    const std::string message = std::string(status_name(s)) + (problems.empty() ? "" : "; " + problems);
    rosnode::KeyValues values = {{"status", std::string(status_name(s))},
                                 {"messages_received", std::to_string(c_.received.load())},
                                 {"messages_dropped", std::to_string(c_.dropped())},
                                 {"messages_dropped_queue", std::to_string(c_.queue_dropped.load())},
                                 {"messages_missing", std::to_string(c_.missing.load())},
                                 {"messages_processed", std::to_string(c_.processed)},
                                 {"messages_malformed", std::to_string(c_.malformed)},
                                 {"messages_wrong_type", std::to_string(c_.wrong_type)},
                                 {"messages_before_init", std::to_string(c_.before_init)},
                                 {"points_read", std::to_string(input.counts.read)},
                                 {"points_processed", std::to_string(input.counts.passed)},
                                 {"points_reordered", std::to_string(input.counts.reordered)}};
    for (int r = 0; r < kRejectReasons; ++r)
      values.emplace_back(fmt::format("points_rejected_{}", to_string(static_cast<RejectReason>(r))),
                          std::to_string(input.counts.rejected[r]));
    values.emplace_back("clock_resets", std::to_string(input.resets.size()));
    values.emplace_back("estimates", std::to_string(c_.estimates));
    values.emplace_back("queue_depth", std::to_string(queue_.size()));
    values.emplace_back("mounting", mounting_);
    values.emplace_back("sensor_time_s", fmt::format("{:.6f}", ns_to_s(last_t_)));
    node_.publish_status(last_t_, warn ? 1 : 0, message, values);
  }

 public:
  /// The final counters (after the worker has stopped).
  std::string summary() {
    std::string s =
        fmt::format("{} messages received, {} dropped ({} by the queue, {} missing upstream), {} processed",
                    c_.received.load(), c_.dropped(), c_.queue_dropped.load(), c_.missing.load(), c_.processed);
    if (guarded_) {
      guarded_->finish();
      const InputReport& input = guarded_->report();
      s += fmt::format(", {} points, {} estimates", input.counts.passed, c_.estimates);
      const std::string checks = input_summary(input);
      if (!checks.empty()) s += "; " + checks;
    }
    return s;
  }

 private:
  rosnode::RosNode& node_;
  const rosnode::NodeParams& params_;
  TrackerConfig cfg_;
  std::optional<Tracker> tracker_;
  std::optional<GuardedTracker> guarded_;
  BoundedQueue& queue_;
  Counters& c_;
  std::mutex mutex_;
  std::optional<Eigen::Vector3d> init_;
  std::optional<BagRecordingInfo> recording_info_;
  std::string mounting_;
  TimeNs last_t_ = 0;
  std::optional<TimeNs> next_status_;
  std::size_t resets_reported_ = 0;
  bool silent_reported_ = false;
  PointChunk chunk_;
};

}  // namespace
}  // namespace mavtrack

int main(int argc, char** argv) {
  using namespace mavtrack;
  rosnode::RosNode node(argc, argv);
  if (!node.connect()) {
    fmt::print(stderr, "mavtrack_node: error: no ROS master at {} (start roscore, or set ROS_MASTER_URI)\n",
               rosnode::RosNode::master_uri());
    return 2;
  }
  const rosnode::NodeParams params = node.params();
  TrackerConfig cfg;
  try {
    cfg = node_config(params);
  } catch (const InputError& e) {
    fmt::print(stderr, "mavtrack_node: error: {}\n", e.what());
    return 2;
  }
  BoundedQueue queue(static_cast<std::size_t>(std::max(1, params.queue_size)));
  Counters counters;
  Worker worker(node, params, cfg, queue, counters);
  std::thread thread([&] { worker.run(); });
  SequenceWatch sequence;  // spinner thread only
  node.start(
      params,
      [&](InputMessage&& m) {
        ++counters.received;
        counters.last_receive_ns = Clock::now().time_since_epoch().count();
        counters.missing += sequence.missing_before(m.bytes);
        if (!queue.push(std::move(m))) ++counters.queue_dropped;
      },
      [&](const std::array<double, 3>& p) {
        worker.set_init({p[0], p[1], p[2]});
      },
      [&](const std::string& info) { worker.set_recording_info(info); });
  const auto started = Clock::now();
  node.every(0.5, [&] { worker.watch(started); });
  node.info(fmt::format("mavtrack_node: {} on {}, {}", to_string(cfg.sensor.model), params.input_topic,
                        params.auto_init      ? std::string("searching for the MAV (~init auto)")
                        : params.init.empty() ? "waiting for an initial pose on " + params.init_topic
                                              : std::string("initial position from ~init")));
  node.spin();  // until SIGINT
  queue.close();
  thread.join();
  fmt::print("mavtrack_node: {}\n", worker.summary());
  return 0;
}
