// Message codecs: CustomMsg bytes and PointCloud2 layouts (driver2, Ouster, generic times).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "mavtrack/core/error.hpp"
#include "mavtrack/ros/livox_custom_msg.hpp"
#include "mavtrack/ros/point_cloud2.hpp"

using namespace mavtrack;
using ::testing::HasSubstr;

namespace {

std::vector<Point> sample_points(TimeNs t0, int n) {
  std::vector<Point> pts;
  for (int i = 0; i < n; ++i) {
    Point p;
    p.xyz = {0.1f * static_cast<float>(i) + 1e-7f, -2.5f + static_cast<float>(i) / 3.f,
             1.f / static_cast<float>(i + 1)};
    if (i % 5 == 0) p.xyz = {0.f, 0.f, 0.f};  // no-return
    p.t = t0 + 4167 * i + (i % 3);
    p.intensity = static_cast<float>((i * 37) % 151);
    p.line = static_cast<std::uint8_t>(i % 6);
    p.tag = static_cast<std::uint8_t>(i % 4 == 0 ? 0x10 : 0);
    pts.push_back(p);
  }
  return pts;
}

PointFieldDesc field(const char* name, std::uint32_t offset, int type) {
  return {name, offset, static_cast<PointFieldType>(type), 1};
}

// Serialises and parses again, as a bag or a subscriber delivers the message.
std::vector<Point> via_bytes(const PointCloud2Msg& msg) {
  std::vector<Point> out;
  decode_cloud_bytes(serialize_cloud(msg), out, "test");
  return out;
}

}  // namespace

TEST(CustomMsg, RoundTripIsBitExact) {
  const auto pts = sample_points(1'700'000'000'123'456'789LL, 300);
  const auto bytes = encode_custom_msg(pts, "livox_frame", 7, 3);
  EXPECT_EQ(bytes.size(), 4u + 8u + 4u + 11u + 8u + 4u + 1u + 3u + 4u + 300u * 19u);
  std::vector<Point> out;
  const CustomMsgHeader h = decode_custom_msg(bytes, out, "test");
  EXPECT_EQ(h.seq, 7u);
  EXPECT_EQ(h.lidar_id, 3);
  EXPECT_EQ(h.frame_id, "livox_frame");
  EXPECT_EQ(h.timebase, pts.front().t);
  EXPECT_EQ(h.stamp, pts.front().t);
  EXPECT_EQ(out, pts);
}

TEST(CustomMsg, TruncatedBytesKeepTheCompletePointsAndNameTheOffset) {
  const auto pts = sample_points(1000, 50);
  auto bytes = encode_custom_msg(pts, "f");
  bytes.resize(bytes.size() - 19 * 10 - 5);  // 39 complete points and a partial one
  std::vector<Point> out;
  try {
    decode_custom_msg(bytes, out, "rec.bag: message 4");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rec.bag: message 4"));
    EXPECT_THAT(e.what(), HasSubstr("byte"));
    EXPECT_THAT(e.what(), HasSubstr("point 39 of 50"));
  }
  ASSERT_EQ(out.size(), 39u);
  EXPECT_TRUE(std::equal(out.begin(), out.end(), pts.begin()));
}

TEST(CustomMsg, MismatchingPointCountIsAnError) {
  auto bytes = encode_custom_msg(sample_points(0, 3), "f");
  bytes[4 + 8 + 4 + 1 + 8] = 9;  // point_num
  std::vector<Point> out;
  EXPECT_THROW(decode_custom_msg(bytes, out, "x"), InputError);
  std::vector<Point> wide = sample_points(0, 2);
  wide[1].t = TimeNs{1} << 33;  // beyond the uint32 offset
  EXPECT_THROW(encode_custom_msg(wide, "f"), std::invalid_argument);
}

TEST(PointCloud2, Driver2LayoutRoundTripIsBitExact) {
  const auto pts = sample_points(123'456'789, 200);
  const auto msg = make_driver2_cloud(pts, "livox_frame", 2);
  EXPECT_EQ(msg.point_step, 26u);
  EXPECT_EQ(msg.data.size(), 200u * 26u);
  ASSERT_EQ(msg.fields.size(), 7u);
  EXPECT_EQ(msg.fields[6].name, "timestamp");
  EXPECT_EQ(msg.fields[6].offset, 18u);
  EXPECT_EQ(msg.stamp, pts.front().t);
  EXPECT_EQ(via_bytes(msg), pts);
}

TEST(PointCloud2, OusterRelativeNanoseconds) {
  PointCloud2Msg msg;
  msg.stamp = 1'700'000'000'000'000'005LL;
  msg.fields = {field("x", 0, 7),          field("y", 4, 7),  field("z", 8, 7),
                field("intensity", 16, 7), field("t", 20, 6), field("reflectivity", 24, 4),
                field("ring", 26, 2)};
  msg.height = 2;
  msg.width = 2;
  msg.point_step = 48;
  msg.row_step = 96;
  msg.data.assign(192, 0);
  for (std::uint32_t i = 0; i < 4; ++i) {
    const float xyz[3] = {1.f + static_cast<float>(i), 2.f, 3.f}, in = 42.f;
    const std::uint32_t t = 1000u * i;
    std::memcpy(&msg.data[i * 48], xyz, 12);
    std::memcpy(&msg.data[i * 48 + 16], &in, 4);
    std::memcpy(&msg.data[i * 48 + 20], &t, 4);
    msg.data[i * 48 + 26] = static_cast<std::uint8_t>(i);
  }
  const std::vector<Point> out = via_bytes(msg);
  ASSERT_EQ(out.size(), 4u);
  for (std::uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(out[i].t, 1'700'000'000'000'000'005LL + 1000 * i);
    EXPECT_EQ(out[i].xyz.x(), 1.f + static_cast<float>(i));
    EXPECT_EQ(out[i].intensity, 42.f);
    EXPECT_EQ(out[i].line, i);
  }
}

TEST(PointCloud2, FloatTimesInSecondsRelativeOrAbsolute) {
  PointCloud2Msg msg;
  msg.stamp = 100'000'000'000LL;
  msg.fields = {field("x", 0, 7), field("y", 4, 7), field("z", 8, 7), field("time", 12, 8)};
  msg.height = 1;
  msg.width = 2;
  msg.point_step = 20;
  msg.row_step = 40;
  msg.data.assign(40, 0);
  const auto set_times = [&](double a, double b) {
    std::memcpy(&msg.data[12], &a, 8);
    std::memcpy(&msg.data[32], &b, 8);
  };
  set_times(0.0, 0.05);  // relative seconds (Velodyne)
  auto out = via_bytes(msg);
  EXPECT_EQ(out[0].t, 100'000'000'000LL);
  EXPECT_EQ(out[1].t, 100'050'000'000LL);
  set_times(100.0, 100.05);  // absolute seconds (Hesai)
  out = via_bytes(msg);
  EXPECT_EQ(out[0].t, 100'000'000'000LL);
  EXPECT_EQ(out[1].t, 100'050'000'000LL);
}

TEST(PointCloud2, MalformedCloudsNameTheProblemAfterTheCompletePoints) {
  const auto pts = sample_points(5000, 10);
  auto msg = make_driver2_cloud(pts, "f");
  msg.data.resize(26 * 6 + 3);
  std::vector<Point> out;
  try {
    decode_cloud(msg, out, "rec.bag: message 2 on /livox/lidar");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rec.bag: message 2 on /livox/lidar"));
    EXPECT_THAT(e.what(), HasSubstr("point 6 of 10"));
  }
  EXPECT_EQ(out, std::vector<Point>(pts.begin(), pts.begin() + 6));

  auto bad = make_driver2_cloud(pts, "f");
  bad.fields[6].offset = 20;  // beyond the 26-byte point step
  out.clear();
  EXPECT_THROW(decode_cloud(bad, out, "x"), InputError);
  bad = make_driver2_cloud(pts, "f");
  bad.fields.erase(bad.fields.begin() + 1);  // no y
  EXPECT_THROW(decode_cloud(bad, out, "x"), InputError);
  EXPECT_TRUE(out.empty());

  // Serialised bytes cut inside the data array: the complete points, then the error.
  auto bytes = serialize_cloud(make_driver2_cloud(pts, "f"));
  bytes.resize(bytes.size() - 1 - 26 * 3 - 11);
  out.clear();
  EXPECT_THROW(decode_cloud_bytes(bytes, out, "x"), InputError);
  EXPECT_EQ(out, std::vector<Point>(pts.begin(), pts.begin() + 6));
}
