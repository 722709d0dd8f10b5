// mavtrack_node: the tracker on a live Livox stream (docs/ROS.md). Point clouds arrive on the
// spinner thread and wait in a bounded queue; one worker thread tracks and publishes. When the
// tracker falls behind, the newest message is dropped and counted (memory never grows). Every
// output is stamped with the sensor's point times, never the wall clock.
#include <fmt/format.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/tracker_config_yaml.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"
#include "mavtrack/ros/point_cloud2.hpp"
#include "mavtrack/ros/track_bag.hpp"
#include "mavtrack/tracker/tracker.hpp"
#include "node_ros.hpp"

namespace mavtrack {
namespace {

using rosnode::InputMessage;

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

struct Counters {
  std::atomic<std::uint64_t> received{0}, dropped{0};
  std::uint64_t processed = 0, malformed = 0, wrong_type = 0, out_of_order = 0, before_init = 0, points = 0,
                estimates = 0;
};

TrackerConfig node_config(const rosnode::NodeParams& p) {
  TrackerConfig cfg = p.config.empty() ? TrackerConfig{} : load_tracker_config(p.config);
  if (p.mode == "adaptive") {
    cfg.mode = TrackerMode::adaptive;
  } else if (p.mode.rfind("fixed:", 0) == 0) {
    try {
      cfg.fixed_hz = std::stod(p.mode.substr(6));
    } catch (const std::exception&) {
      cfg.fixed_hz = 0;
    }
    if (!(cfg.fixed_hz > 0)) throw InputError("~mode: expected fixed:HZ with HZ > 0, got '" + p.mode + "'");
    cfg.mode = TrackerMode::fixed;
  } else if (!p.mode.empty()) {
    throw InputError("~mode: expected adaptive or fixed:HZ, got '" + p.mode + "'");
  }
  if (!p.init.empty() && p.init.size() != 3) throw InputError("~init: expected [x, y, z]");
  if (p.input_type != "auto" && p.input_type != "pointcloud2" && p.input_type != "custommsg")
    throw InputError("~input_type: expected auto, pointcloud2 or custommsg, got '" + p.input_type + "'");
  return cfg;
}

std::string_view status_name(TrackStatus s) {
  return s == TrackStatus::tracking ? "tracking" : s == TrackStatus::coasting ? "coasting" : "lost";
}

class Worker {
 public:
  Worker(rosnode::RosNode& node, const rosnode::NodeParams& params, const TrackerConfig& cfg, BoundedQueue& queue,
         Counters& counters)
      : node_(node), params_(params), cfg_(cfg), tracker_(cfg), queue_(queue), c_(counters) {
    if (!params.init.empty()) init_ = Eigen::Vector3d(params.init[0], params.init[1], params.init[2]);
  }
  void set_init(const Eigen::Vector3d& p) {
    std::lock_guard lock(init_mutex_);
    init_ = p;
  }
  void run() {
    while (auto msg = queue_.pop()) handle(*msg);
  }

 private:
  void handle(const InputMessage& msg) {
    const bool custom = is_custom_msg_type(msg.datatype);
    if ((!custom && msg.datatype != "sensor_msgs/PointCloud2") || (params_.input_type == "custommsg" && !custom) ||
        (params_.input_type == "pointcloud2" && custom)) {
      if (c_.wrong_type++ == 0)
        node_.warn(fmt::format("{}: ignoring messages of type {}", params_.input_topic, msg.datatype));
      return;
    }
    const std::string context = fmt::format("{}: message {}", params_.input_topic, c_.received.load());
    points_.clear();
    try {
      if (custom)
        decode_custom_msg(msg.bytes, points_, context);
      else
        decode_cloud_bytes(msg.bytes, points_, context);
    } catch (const InputError& e) {  // the complete points before the problem are still tracked
      if (c_.malformed++ < 5) node_.warn(e.what());
    }
    if (points_.empty()) return;
    if (last_t_ && points_.front().t < *last_t_) {  // e.g. a bag played again from its start
      if (c_.out_of_order++ == 0) node_.warn(context + ": older than the previous message; dropped");
      return;
    }
    if (!tracker_.initialized()) {
      std::optional<Eigen::Vector3d> init;
      {
        std::lock_guard lock(init_mutex_);
        init = init_;
      }
      if (init) {
        tracker_.initialize(points_.front().t, *init);
        node_.info(fmt::format("tracking from ({:.3f}, {:.3f}, {:.3f}) at sensor time {:.6f} s", init->x(), init->y(),
                               init->z(), ns_to_s(points_.front().t)));
      } else if (params_.auto_init) {
        tracker_.start_search(points_.front().t);
        node_.info(fmt::format("searching for the MAV from sensor time {:.6f} s", ns_to_s(points_.front().t)));
      } else {
        ++c_.before_init;
        return;
      }
      next_status_ = points_.front().t;
    }
    const bool was_searching = tracker_.acquiring();
    tracker_.process(points_);
    if (was_searching && tracker_.lock_time())
      node_.info(fmt::format("found the MAV at sensor time {:.6f} s", ns_to_s(*tracker_.lock_time())));
    last_t_ = points_.back().t;
    ++c_.processed;
    c_.points += points_.size();
    for (const ValidationResult& v : tracker_.take_validations())
      node_.publish(rosbridge::ValidationData{v.valid, v.iou, v.observed_points});
    for (const Estimate& e : tracker_.take_estimates()) {
      node_.publish(to_estimate_data(e, cfg_));
      ++c_.estimates;
    }
    tracker_.take_decisions();
    node_.publish_yaw_rate(tracker_.yaw_rate_command());
    if (*last_t_ >= next_status_) {
      publish_status();
      next_status_ = *last_t_ + 1'000'000'000;
    }
  }

  void publish_status() {
    const int level = c_.dropped || c_.malformed ? 1 : 0;
    const TrackStatus s = tracker_.status();
    node_.publish_status(*last_t_, level, std::string(status_name(s)),
                         {{"status", std::string(status_name(s))},
                          {"messages_received", std::to_string(c_.received.load())},
                          {"messages_dropped", std::to_string(c_.dropped.load())},
                          {"messages_processed", std::to_string(c_.processed)},
                          {"messages_malformed", std::to_string(c_.malformed)},
                          {"messages_wrong_type", std::to_string(c_.wrong_type)},
                          {"messages_out_of_order", std::to_string(c_.out_of_order)},
                          {"messages_before_init", std::to_string(c_.before_init)},
                          {"points_processed", std::to_string(c_.points)},
                          {"estimates", std::to_string(c_.estimates)},
                          {"queue_depth", std::to_string(queue_.size())},
                          {"sensor_time_s", fmt::format("{:.6f}", ns_to_s(*last_t_))}});
  }

  rosnode::RosNode& node_;
  const rosnode::NodeParams& params_;
  TrackerConfig cfg_;
  Tracker tracker_;
  BoundedQueue& queue_;
  Counters& c_;
  std::mutex init_mutex_;
  std::optional<Eigen::Vector3d> init_;
  std::optional<TimeNs> last_t_;
  TimeNs next_status_ = 0;
  std::vector<Point> points_;
};

}  // namespace
}  // namespace mavtrack

int main(int argc, char** argv) {
  using namespace mavtrack;
  rosnode::RosNode node(argc, argv);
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
  node.start(
      params,
      [&](InputMessage&& m) {
        ++counters.received;
        if (!queue.push(std::move(m))) ++counters.dropped;
      },
      [&](const std::array<double, 3>& p) {
        worker.set_init({p[0], p[1], p[2]});
      });
  node.info(fmt::format("mavtrack_node: {} on {}, {}", to_string(cfg.sensor.model), params.input_topic,
                        params.auto_init      ? std::string("searching for the MAV (~init auto)")
                        : params.init.empty() ? "waiting for an initial pose on " + params.init_topic
                                              : std::string("initial position from ~init")));
  node.spin();  // until SIGINT
  queue.close();
  thread.join();
  fmt::print("mavtrack_node: {} messages received, {} dropped, {} processed, {} points, {} estimates\n",
             counters.received.load(), counters.dropped.load(), counters.processed, counters.points,
             counters.estimates);
  return 0;
}
