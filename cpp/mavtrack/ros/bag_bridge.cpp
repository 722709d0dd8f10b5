// C++17 (see bridge.hpp): rosbag_storage and the generated message types.
#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mavtrack/ros/bridge.hpp"
#include "mavtrack/ros/track_msgs.hpp"

namespace mavtrack::rosbridge {

// A message given as its serialised bytes, with the type of the codec that produced them.
struct RawOut {
  const std::vector<std::uint8_t>* bytes;
  const TypeInfo* type;
};

}  // namespace mavtrack::rosbridge

namespace ros::message_traits {
template <>
struct MD5Sum<mavtrack::rosbridge::RawOut> {
  static const char* value(const mavtrack::rosbridge::RawOut& m) { return m.type->md5.c_str(); }
};
template <>
struct DataType<mavtrack::rosbridge::RawOut> {
  static const char* value(const mavtrack::rosbridge::RawOut& m) { return m.type->datatype.c_str(); }
};
template <>
struct Definition<mavtrack::rosbridge::RawOut> {
  static const char* value(const mavtrack::rosbridge::RawOut& m) { return m.type->definition.c_str(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<mavtrack::rosbridge::RawOut> {
  template <class Stream>
  static void write(Stream& stream, const mavtrack::rosbridge::RawOut& m) {
    const auto n = static_cast<std::uint32_t>(m.bytes->size());
    if (n) std::memcpy(stream.advance(n), m.bytes->data(), n);
  }
  static std::uint32_t serializedLength(const mavtrack::rosbridge::RawOut& m) {
    return static_cast<std::uint32_t>(m.bytes->size());
  }
};
}  // namespace ros::serialization

namespace mavtrack::rosbridge {
namespace {
ros::Time bag_time(std::int64_t t) { return to_ros_time(std::max<std::int64_t>(t, 1)); }  // ros::TIME_MIN
}  // namespace

TypeInfo tf_message_type() {
  // tf2_msgs is not packaged with the other message headers; its message is an array of
  // TransformStamped, whose traits are.
  using T = geometry_msgs::TransformStamped;
  return {"tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec",
          std::string("geometry_msgs/TransformStamped[] transforms\n\n"
                      "================================================================================\n"
                      "MSG: geometry_msgs/TransformStamped\n") +
              ros::message_traits::definition<T>()};
}

std::vector<TransformData> decode_tf_message(const std::vector<std::uint8_t>& bytes) {
  std::vector<geometry_msgs::TransformStamped> transforms;
  try {
    ros::serialization::IStream in(const_cast<std::uint8_t*>(bytes.data()), static_cast<std::uint32_t>(bytes.size()));
    ros::serialization::deserialize(in, transforms);
  } catch (const ros::Exception& e) {
    throw std::runtime_error(std::string("malformed tf2_msgs/TFMessage: ") + e.what());
  }
  std::vector<TransformData> out;
  for (const geometry_msgs::TransformStamped& t : transforms) {
    TransformData d;
    d.parent = t.header.frame_id;
    d.child = t.child_frame_id;
    d.stamp = static_cast<std::int64_t>(t.header.stamp.toNSec());
    d.translation = {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z};
    d.rotation = {t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w};
    out.push_back(d);
  }
  return out;
}

TypeInfo point_cloud2_type() {
  using M = sensor_msgs::PointCloud2;
  return {ros::message_traits::datatype<M>(), ros::message_traits::md5sum<M>(), ros::message_traits::definition<M>()};
}

// ---------------------------------------------------------------------------------------------
struct BagReader::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Read);
}
BagReader::~BagReader() = default;

std::vector<TopicInfo> BagReader::topics() const {
  std::vector<TopicInfo> out;
  rosbag::View view(impl_->bag);
  for (const rosbag::ConnectionInfo* c : view.getConnections())
    if (std::none_of(out.begin(), out.end(), [&](const TopicInfo& t) { return t.topic == c->topic; }))
      out.push_back({c->topic, c->datatype, 0});
  for (TopicInfo& t : out) {
    rosbag::View v(impl_->bag, rosbag::TopicQuery(t.topic));
    t.messages = v.size();
    if (t.messages > 0) {
      t.begin_ns = static_cast<std::int64_t>(v.getBeginTime().toNSec());
      t.end_ns = static_cast<std::int64_t>(v.getEndTime().toNSec());
    }
  }
  return out;
}

std::vector<std::string> BagReader::strings(const std::string& topic) const {
  std::vector<std::string> out;
  for (const rosbag::MessageInstance& m : rosbag::View(impl_->bag, rosbag::TopicQuery(topic)))
    if (auto s = m.instantiate<std_msgs::String>()) out.push_back(s->data);
  return out;
}

void BagReader::select(const std::string& topic) {
  impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(topic));
  impl_->it = impl_->view->begin();
}

bool BagReader::next(RawMessage& m) {
  if (!impl_->view || impl_->it == impl_->view->end()) return false;
  const rosbag::MessageInstance& msg = *impl_->it;
  m.datatype = msg.getDataType();
  m.time_ns = static_cast<std::int64_t>(msg.getTime().toNSec());
  m.bytes.resize(msg.size());
  ros::serialization::OStream s(m.bytes.data(), static_cast<std::uint32_t>(m.bytes.size()));
  msg.write(s);
  ++impl_->it;
  return true;
}

// ---------------------------------------------------------------------------------------------
struct BagWriter::Impl {
  rosbag::Bag bag;
  TrackTopics topics;
  TrackMarkers markers;
  bool closed = false;
};

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Write);
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; close() explicitly to see errors
  }
}

void BagWriter::write_raw(const std::string& topic, std::int64_t t, const TypeInfo& type,
                          const std::vector<std::uint8_t>& bytes) {
  impl_->bag.write(topic, bag_time(t), RawOut{&bytes, &type});
}

namespace {
// A connection header that rosbag play advertises latched.
boost::shared_ptr<ros::M_string> latched_header(const TypeInfo& type) {
  auto h = boost::make_shared<ros::M_string>();
  (*h)["type"] = type.datatype;
  (*h)["md5sum"] = type.md5;
  (*h)["message_definition"] = type.definition;
  (*h)["latching"] = "1";
  (*h)["callerid"] = "/mavtrack";
  return h;
}
}  // namespace

void BagWriter::write_string(const std::string& topic, std::int64_t t, const std::string& data, bool latched) {
  std_msgs::String s;
  s.data = data;
  if (!latched) return impl_->bag.write(topic, bag_time(t), s);
  using M = std_msgs::String;
  const TypeInfo type{ros::message_traits::datatype<M>(), ros::message_traits::md5sum<M>(),
                      ros::message_traits::definition<M>()};
  impl_->bag.write(topic, bag_time(t), s, latched_header(type));
}

void BagWriter::write_tf_static(std::int64_t t, const std::string& parent, const std::string& child,
                                const std::array<double, 3>& translation, const std::array<double, 4>& rotation) {
  std::vector<geometry_msgs::TransformStamped> transforms(1);
  geometry_msgs::TransformStamped& x = transforms[0];
  x.header.stamp = bag_time(t);
  x.header.frame_id = parent;
  x.child_frame_id = child;
  x.transform.translation.x = translation[0];
  x.transform.translation.y = translation[1];
  x.transform.translation.z = translation[2];
  x.transform.rotation.x = rotation[0];
  x.transform.rotation.y = rotation[1];
  x.transform.rotation.z = rotation[2];
  x.transform.rotation.w = rotation[3];
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(transforms));
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(out, transforms);
  const TypeInfo type = tf_message_type();
  impl_->bag.write("/tf_static", bag_time(t), RawOut{&bytes, &type}, latched_header(type));
}

void BagWriter::write_pose(const std::string& topic, std::int64_t t, const std::string& frame_id, std::uint32_t seq,
                           const std::array<double, 3>& p, double yaw) {
  geometry_msgs::PoseStamped pose;
  pose.header.seq = seq;
  pose.header.frame_id = frame_id;
  pose.header.stamp = to_ros_time(t);
  pose.pose.position.x = p[0];
  pose.pose.position.y = p[1];
  pose.pose.position.z = p[2];
  pose.pose.orientation.z = std::sin(yaw / 2);
  pose.pose.orientation.w = std::cos(yaw / 2);
  impl_->bag.write(topic, bag_time(t), pose);
}

void BagWriter::write_estimate(const EstimateData& e, const std::string& frame_id) {
  Impl& m = *impl_;
  const ros::Time t = bag_time(e.t);
  if (e.status != 2) {
    m.bag.write(m.topics.pose, t, to_pose_msg(e, frame_id));
    m.bag.write(m.topics.point, t, to_point_msg(e, frame_id));
    m.bag.write(m.topics.odometry, t, to_odometry_msg(e, frame_id));
  }
  m.bag.write(m.topics.markers, t, m.markers.update(e, frame_id));
}

void BagWriter::write_validation(const ValidationData& v) { impl_->markers.add(v); }

void BagWriter::write_yaw_rate(std::int64_t t, double yaw_rate) {
  impl_->bag.write(impl_->topics.yaw_rate, bag_time(t), to_yaw_rate_msg(yaw_rate));
}

void BagWriter::close() {
  if (impl_->closed) return;
  impl_->closed = true;
  impl_->bag.close();
}

}  // namespace mavtrack::rosbridge
