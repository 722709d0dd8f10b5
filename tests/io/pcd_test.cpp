#include "mavtrack/io/pcd.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/recording.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"
#include "support/points.hpp"

using namespace mavtrack;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

// Per process (test::temp_file): ctest runs the parameterised round trips in parallel processes.
using test::read_all;
using test::temp_file;
using test::write_bytes;

std::vector<Point> simulated_points() {
  Scenario sc;
  sc.seed = 4;
  sc.duration = 0.03;
  sc.sensor.model = SensorModel::horizon;
  sc.sensor.pose.position = Eigen::Vector3d(0, 0, 0.5);
  sc.scene.ground_z = 0.0;
  sc.scene.boxes.push_back({Eigen::Vector3d(6, 0, 1.5), Eigen::Vector3d(0.3, 8, 3), 0, 0.5});
  sc.target.shape = make_tello_shape(0.1);
  sc.target.trajectory = make_line(Eigen::Vector3d(3, 0, 1.2), Eigen::Vector3d(4, 0, 1.2), 1.0, 0.0);
  return test::simulate_all(sc);
}

std::vector<Point> read_file(const fs::path& p, std::string* error = nullptr) {
  PcdReader r(p, 5);
  return read_all(r, error);
}

std::string header(const std::string& fields, const std::string& size, const std::string& type, int n,
                   const std::string& data, const std::string& extra = "") {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\n"
    << extra << "VERSION 0.7\nFIELDS " << fields << "\nSIZE " << size << "\nTYPE " << type << "\nWIDTH " << n
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA " << data << "\n";
  return h.str();
}

std::string header_error(const std::string& content) {
  const fs::path p = temp_file("bad_header.pcd");
  write_bytes(p, content);
  try {
    PcdReader r(p);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for\n" << content;
  return "";
}

template <typename T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

}  // namespace

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, SimulatedPointsAreBitExactTimesIncluded) {
  std::vector<Point> pts = simulated_points();
  ASSERT_GT(pts.size(), 5000u);
  // An absolute epoch clock, as real recordings have.
  const TimeNs base = 1'690'461'928'463'467'594;
  for (Point& p : pts) p.t += base;
  PcdInfo info;
  info.time_base_ns = base;
  info.sensor = SensorModel::horizon;
  info.sensor_pose = SensorPose{Eigen::Vector3d(0, 0, 0.5), 0, deg_to_rad(15), deg_to_rad(50)};
  const fs::path path = temp_file("roundtrip.pcd");
  write_pcd(path, pts, GetParam(), info);
  PcdReader r(path, 777);
  EXPECT_EQ(r.info().encoding, GetParam());
  EXPECT_EQ(r.info().points, pts.size());
  EXPECT_EQ(r.info().time_field, "timestamp");
  ASSERT_TRUE(r.info().sensor);
  EXPECT_EQ(*r.info().sensor, SensorModel::horizon);
  ASSERT_TRUE(r.info().sensor_pose);
  EXPECT_NEAR(r.info().sensor_pose->pitch, deg_to_rad(15), 1e-12);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(got[i], pts[i]) << "point " << i;
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdRoundTrip,
                         ::testing::Values(PcdEncoding::ascii, PcdEncoding::binary, PcdEncoding::binary_compressed));

TEST(Lzf, DecodesAHandMadeStreamAndRoundTrips) {
  // Literal "a", then a back reference of 9 bytes at distance 1 (overlapping copy).
  const std::vector<unsigned char> hand = {0x00, 'a', 0xE0, 0x00, 0x00};
  const std::vector<unsigned char> out = lzf_decompress(hand, 10, "hand");
  EXPECT_EQ(std::string(out.begin(), out.end()), "aaaaaaaaaa");
  // Literal "abc" + reference of 3 at distance 3: "abcabc".
  const std::vector<unsigned char> hand2 = {0x02, 'a', 'b', 'c', 0x20, 0x02};
  const std::vector<unsigned char> out2 = lzf_decompress(hand2, 6, "hand2");
  EXPECT_EQ(std::string(out2.begin(), out2.end()), "abcabc");

  std::vector<unsigned char> data;
  for (int i = 0; i < 50000; ++i)
    data.push_back(static_cast<unsigned char>(i % 1000 == 0 ? i / 1000 : (i % 97) * (i % 13)));
  const std::vector<unsigned char> c = lzf_compress(data);
  EXPECT_LT(c.size(), data.size() / 2);  // repetitive input compresses
  EXPECT_EQ(lzf_decompress(c, data.size(), "x"), data);

  EXPECT_THAT(
      [] {
        lzf_decompress(std::vector<unsigned char>{0x20, 0x05}, 7, "bad");
      },
      ::testing::ThrowsMessage<InputError>(HasSubstr("before the start")));
  EXPECT_THAT([&] { lzf_decompress(hand, 11, "short"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("declares 11")));
}

TEST(Pcd, BinaryCompressedStoresFieldsColumnWise) {
  // Built by hand: the x column of all points, then y, then intensity (U1), then z.
  const int n = 4;
  std::string soa;
  for (int i = 0; i < n; ++i) append(soa, 1.0f + static_cast<float>(i));
  for (int i = 0; i < n; ++i) append(soa, 10.0f + static_cast<float>(i));
  for (int i = 0; i < n; ++i) append(soa, static_cast<std::uint8_t>(100 + i));
  for (int i = 0; i < n; ++i) append(soa, -1.0 - i);  // z as F8
  const std::vector<unsigned char> raw(soa.begin(), soa.end());
  const std::vector<unsigned char> c = lzf_compress(raw);
  std::string body;
  append(body, static_cast<std::uint32_t>(c.size()));
  append(body, static_cast<std::uint32_t>(raw.size()));
  body.append(c.begin(), c.end());
  const fs::path path = temp_file("soa.pcd");
  write_bytes(path, header("x y intensity z", "4 4 1 8", "F F U F", n, "binary_compressed") + body);
  const std::vector<Point> got = read_file(path);
  ASSERT_EQ(got.size(), 4u);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)].xyz, Eigen::Vector3f(1.0f + i, 10.0f + i, -1.0f - i));
    EXPECT_EQ(got[static_cast<std::size_t>(i)].intensity, 100 + i);
  }
  fs::remove(path);
}

TEST(Pcd, BinaryWithPaddingCountsAndOtherTypes) {
  // PCL-style layout: x y z F4, a 4-byte padding field, reflectivity U2, ring U2, rgb COUNT 3.
  std::string body;
  for (int i = 0; i < 3; ++i) {
    append(body, 0.5f * i);
    append(body, -0.25f);
    append(body, 2.0f);
    append(body, 0u);
    append(body, static_cast<std::uint16_t>(40 + i));
    append(body, static_cast<std::uint16_t>(i % 2));
    for (int k = 0; k < 3; ++k) append(body, static_cast<std::int8_t>(-k));
  }
  const fs::path path = temp_file("layout.pcd");
  std::string h = header("x y z _ reflectivity ring rgb", "4 4 4 4 2 2 1", "F F F U U U I", 3, "binary");
  h.insert(h.find("WIDTH"), "COUNT 1 1 1 1 1 1 3\n");
  write_bytes(path, h + body);
  PcdReader r(path, 10, SensorModel::mid40);
  EXPECT_EQ(r.info().time_field, "");
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const Point& p = got[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.xyz, Eigen::Vector3f(0.5f * i, -0.25f, 2.0f));
    EXPECT_EQ(p.intensity, 40 + i);
    EXPECT_EQ(p.line, i % 2);
    EXPECT_EQ(p.t, i * 10000);  // synthetic: Mid-40 at 100 kpts/s
  }
  fs::remove(path);
}

TEST(Pcd, TimeFieldUnitsAndOrigins) {
  const fs::path path = temp_file("times.pcd");
  auto times = [&](const std::string& field, const std::string& size, const std::string& type,
                   const std::vector<std::string>& values, const std::string& extra = "") {
    std::string s =
        header("x y z " + field, "4 4 4 " + size, "F F F " + type, static_cast<int>(values.size()), "ascii", extra);
    for (const std::string& v : values) s += "1 2 3 " + v + "\n";
    write_bytes(path, s);
    std::vector<TimeNs> out;
    for (const Point& p : read_file(path)) out.push_back(p.t);
    return out;
  };
  using V = std::vector<TimeNs>;
  // Integer fields: nanoseconds, relative (plus the time base when the file gives one).
  EXPECT_EQ(times("t", "4", "U", {"0", "1000", "2500"}), (V{0, 1000, 2500}));
  EXPECT_EQ(times("offset_time", "4", "U", {"0", "4167"}, "# mavtrack time_base_ns 1700000000000000000\n"),
            (V{1'700'000'000'000'000'000, 1'700'000'000'000'004'167}));
  // Integer absolute ns (beyond 1e9 s): exact, the base does not apply.
  EXPECT_EQ(times("timestamp", "8", "U", {"1690000000123456789", "1690000000123460956"}, "# mavtrack time_base_ns 5\n"),
            (V{1'690'000'000'123'456'789, 1'690'000'000'123'460'956}));
  // Float fields: seconds, relative.
  EXPECT_EQ(times("time", "4", "F", {"0", "0.001", "0.0025"}), (V{0, 1'000'000, 2'500'000}));
  EXPECT_EQ(times("time", "8", "F", {"0.5", "1e-6"}, "# mavtrack time_base_ns 1000\n"), (V{500'001'000, 2000}));
  // Float seconds, absolute (beyond 1e9 s): the double's own resolution (~0.2 us).
  const V abs_s = times("timestamp", "8", "F", {"1690000000.25", "1690000000.5"});
  ASSERT_EQ(abs_s.size(), 2u);
  EXPECT_NEAR(static_cast<double>(abs_s[0] - 1'690'000'000'000'000'000), 250'000'000, 256);
  EXPECT_NEAR(static_cast<double>(abs_s[1] - abs_s[0]), 250'000'000, 512);
  // Float with a magnitude >= 1e12: nanoseconds (livox_ros_driver2 stores absolute ns as float64).
  const V abs_ns = times("timestamp", "8", "F", {"1.690000000123e18", "1.690000000124e18"});
  ASSERT_EQ(abs_ns.size(), 2u);
  EXPECT_NEAR(static_cast<double>(abs_ns[1] - abs_ns[0]), 1'000'000, 256);
  EXPECT_NEAR(static_cast<double>(abs_ns[0]), 1.690000000123e18, 256);
  // float32 cannot hold absolute times to any useful resolution.
  std::string err;
  write_bytes(path, header("x y z time", "4 4 4 4", "F F F F", 1, "ascii") + "1 2 3 1690000000\n");
  read_file(path, &err);
  EXPECT_THAT(err, HasSubstr("float32"));
  EXPECT_THAT(err, HasSubstr(path.string()));
  // A relative time that overflows the 64-bit clock once the base is added: an error after the
  // points before it, never a wrapped time stamp.
  err.clear();
  write_bytes(path,
              header("x y z t", "4 4 4 8", "F F F U", 2, "ascii", "# mavtrack time_base_ns 1700000000000000000\n") +
                  "1 2 3 0\n1 2 3 8589934592000000000\n");
  const std::vector<Point> kept = read_file(path, &err);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].t, 1'700'000'000'000'000'000);
  EXPECT_THAT(err, HasSubstr("point 1: time 8589934592000000000 plus time_base_ns 1700000000000000000 does not fit"));
  EXPECT_THAT(err, HasSubstr(path.string()));
  fs::remove(path);
}

TEST(Pcd, AsciiErrorsNameLineAndOffsetAfterTheCompletePoints) {
  const fs::path path = temp_file("bad_ascii.pcd");
  const std::string h = header("x y z", "4 4 4", "F F F", 4, "ascii");
  write_bytes(path, h + "1 2 3\nnan 5 6\n7 eight 9\n1 1 1\n");
  std::string err;
  const std::vector<Point> got = read_file(path, &err);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(std::isnan(got[1].xyz.x()));  // delivered as-is, for the tracker to reject
  EXPECT_THAT(err, HasSubstr(path.string()));
  EXPECT_THAT(err, HasSubstr("line 13"));
  EXPECT_THAT(err, HasSubstr(fmt::format("byte offset {}", h.size() + 14)));
  EXPECT_THAT(err, HasSubstr("'eight'"));

  write_bytes(path, h + "1 2 3\n4 5\n");
  err.clear();
  EXPECT_EQ(read_file(path, &err).size(), 1u);
  EXPECT_THAT(err, HasSubstr("expected 3 values, got 2"));

  write_bytes(path, h + "1 2 3\n");
  err.clear();
  EXPECT_EQ(read_file(path, &err).size(), 1u);
  EXPECT_THAT(err, HasSubstr("truncated"));
  EXPECT_THAT(err, HasSubstr("declares 4 points"));
  fs::remove(path);
}

TEST(Pcd, TruncatedBinaryThrowsAfterTheCompletePoints) {
  const fs::path path = temp_file("cut.pcd");
  std::vector<Point> pts(10);
  for (int i = 0; i < 10; ++i) pts[static_cast<std::size_t>(i)].xyz = Eigen::Vector3f(1, 2, static_cast<float>(i));
  write_pcd(path, pts, PcdEncoding::binary);
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 26 * 3 - 5);  // 6 complete points and 21 bytes of the 7th
  std::string err;
  const std::vector<Point> got = read_file(path, &err);
  ASSERT_EQ(got.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(got[i], pts[i]);
  EXPECT_THAT(err, HasSubstr(path.string()));
  EXPECT_THAT(err, HasSubstr(fmt::format("byte offset {}", size - 26 * 3 - 5)));
  EXPECT_THAT(err, HasSubstr("point 6 of 10 is incomplete (21 of 26 bytes)"));

  write_pcd(path, pts, PcdEncoding::binary_compressed);
  fs::resize_file(path, fs::file_size(path) - 3);
  err.clear();
  EXPECT_TRUE(read_file(path, &err).empty());  // column-wise: no point is complete
  EXPECT_THAT(err, HasSubstr("truncated"));
  fs::remove(path);
}

TEST(Pcd, MalformedHeaders) {
  EXPECT_THAT(header_error("VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n"),
              HasSubstr("lacks one of x, y, z"));
  EXPECT_THAT(header_error(header("x y z", "4 4 4", "F F F", 1, "zipped")), HasSubstr("unknown DATA encoding"));
  EXPECT_THAT(header_error(header("x y z", "4 4", "F F F", 1, "ascii")), HasSubstr("SIZE 2"));
  EXPECT_THAT(header_error(header("x y z", "4 4 3", "F F F", 1, "ascii")), HasSubstr("unsupported TYPE F SIZE 3"));
  EXPECT_THAT(header_error("VERSION 0.7\nFIELDS x y z\n"), HasSubstr("no DATA line"));
  EXPECT_THAT(header_error("VERSION 0.7\nBOGUS 1\n"), HasSubstr("header line 2: unknown keyword 'BOGUS'"));
  // A count that asks for an absurd record (found by the fuzzer: it was allocated per point), or
  // one whose size x count overflows.
  for (const char* count : {"170000000000000401", "18446744073709551615"})
    EXPECT_THAT(header_error(std::string("VERSION 0.7\nFIELDS x y z pad\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 ") +
                             count + "\nWIDTH 1\nPOINTS 1\nDATA binary\n"),
                HasSubstr("field 'pad' with COUNT " + std::string(count) + " makes a point record of more than"));
}

// 2^60 points of 16 bytes overflow 64 bits to 0, which an empty block matched: the reader then
// indexed the empty block by the declared count.
TEST(Pcd, CompressedBlockSizeIsComparedWithoutOverflow) {
  const fs::path path = temp_file("overflow.pcd");
  std::string body = header("x y z w", "4 4 4 4", "F F F F", 1, "binary_compressed");
  body.replace(body.find("POINTS 1"), 8, "POINTS 1152921504606846976");
  append<std::uint32_t>(body, 0);
  append<std::uint32_t>(body, 0);
  write_bytes(path, body);
  std::string err;
  EXPECT_TRUE(read_file(path, &err).empty());
  EXPECT_THAT(err, HasSubstr("binary_compressed block holds 0 bytes, 1152921504606846976 points x 16 bytes declared"));
  fs::remove(path);
}

TEST(Pcd, RealHorizonFrameGetsSyntheticTimes) {
  const fs::path path = fs::path(MAVTRACK_SHARED_DIR) / "data/livox/horizon_scan_0.1s.pcd";
  if (!fs::exists(path)) GTEST_SKIP() << "reference data absent: " << path;
  Recording rec = open_recording(path);
  EXPECT_EQ(rec.info.format, "pcd");
  std::vector<Point> pts;
  PointChunk c;
  while (rec.source->next(c)) pts.insert(pts.end(), c.points.begin(), c.points.end());
  ASSERT_EQ(pts.size(), 23986u);
  std::size_t no_return = 0;
  for (const Point& p : pts) no_return += p.is_no_return();
  EXPECT_EQ(no_return, 8619u);
  EXPECT_EQ(pts[0].xyz, Eigen::Vector3f(19.003f, -6.559f, 1.052f));
  EXPECT_EQ(pts[0].intensity, 3.f);
  // Horizon timing: 240 kpts/s, 6 lines round-robin; the frame spans 0.1 s.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(pts[i].t, std::llround(static_cast<double>(i) * 1e9 / 240000.0));
    ASSERT_EQ(pts[i].line, i % 6);
  }
  EXPECT_NEAR(ns_to_s(pts.back().t), 0.1, 0.001);
}
