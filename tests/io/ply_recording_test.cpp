#include "mavtrack/io/ply_recording.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"
#include "support/points.hpp"

using namespace mavtrack;
using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using test::read_all;
using test::temp_file;
using test::write_bytes;

Scenario short_scenario() {
  Scenario sc;
  sc.seed = 3;
  sc.duration = 0.05;
  sc.sensor.model = SensorModel::avia;
  sc.sensor.pose.position = Eigen::Vector3d(0, 0, 0.5);
  sc.sensor.pose.pitch = deg_to_rad(10);
  sc.scene.ground_z = 0.0;
  sc.scene.boxes.push_back({Eigen::Vector3d(6, 0, 1.5), Eigen::Vector3d(0.3, 8, 3), 0, 0.5});
  sc.target.shape = make_tello_shape(0.1);
  sc.target.trajectory = make_line(Eigen::Vector3d(3, 0, 1.2), Eigen::Vector3d(4, 0, 1.2), 1.0, 0.0);
  return sc;
}

std::string error_reading(const fs::path& p, std::vector<Point>* got = nullptr) {
  try {
    PlyRecordingReader r(p, 7);
    PointChunk c;
    while (r.next(c))
      if (got) got->insert(got->end(), c.points.begin(), c.points.end());
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError reading " << p;
  return "";
}

}  // namespace

TEST(PlyRecording, SimulatorRoundTripIsBitExact) {
  const Scenario sc = short_scenario();
  Simulator sim(sc);
  const fs::path path = temp_file("roundtrip.ply");
  PlyRecordingInfo info;
  info.time_base_ns = 1690461928463467594LL;  // an absolute clock, as real recordings have
  info.sensor = sc.sensor.model;
  info.sensor_pose = sc.sensor.pose;
  std::vector<Point> written;
  {
    PlyRecordingWriter w(path, info, 1000);
    PointChunk c;
    while (sim.next(c)) {
      for (Point& p : c.points) {
        p.t += info.time_base_ns;
        p.tag = static_cast<std::uint8_t>(written.size() % 7);
      }
      w.write(c);
      written.insert(written.end(), c.points.begin(), c.points.end());
    }
    w.close();
    EXPECT_EQ(w.points_written(), written.size());
  }
  ASSERT_GT(written.size(), 10000u);  // 0.05 s at 240 kpts/s
  std::size_t returns = 0;
  for (const Point& p : written) returns += !p.is_no_return();
  EXPECT_GT(returns, 1000u);
  EXPECT_EQ(fs::file_size(path), test::slurp(path).find("end_header\n") + 11 + 26 * written.size());

  PlyRecordingReader r(path, 333);
  EXPECT_EQ(r.point_count(), written.size());
  EXPECT_EQ(r.info().time_base_ns, info.time_base_ns);
  ASSERT_TRUE(r.info().sensor);
  EXPECT_EQ(*r.info().sensor, SensorModel::avia);
  ASSERT_TRUE(r.info().sensor_pose);
  EXPECT_TRUE(r.info().sensor_pose->position.isApprox(sc.sensor.pose.position));
  EXPECT_NEAR(r.info().sensor_pose->pitch, sc.sensor.pose.pitch, 1e-12);
  PointChunk c;
  std::vector<Point> read;
  while (r.next(c)) {
    EXPECT_LE(c.points.size(), 333u);
    read.insert(read.end(), c.points.begin(), c.points.end());
  }
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_EQ(std::memcmp(read[i].xyz.data(), written[i].xyz.data(), 12), 0) << i;
    ASSERT_EQ(read[i].t, written[i].t) << i;
    ASSERT_EQ(read[i], written[i]) << i;
  }
  EXPECT_FALSE(r.next(c));
  fs::remove(path);
}

TEST(PlyRecording, TimesRoundTripExactlyOverLongSpans) {
  const fs::path path = temp_file("times.ply");
  std::vector<Point> pts;
  // Up to 11.5 days from the base, odd nanoseconds included, and times before the base.
  for (TimeNs d : {TimeNs{0}, TimeNs{1}, TimeNs{-1}, TimeNs{4'166'667}, TimeNs{86'399'999'999'999},
                   TimeNs{999'999'999'999'999}, TimeNs{-123'456'789'012'345}}) {
    Point p;
    p.t = 1'700'000'000'000'000'000 + d;
    pts.push_back(p);
  }
  for (std::int64_t i = 0; i < 20000; ++i) {
    Point p;
    p.t = 1'700'000'000'000'000'000 + i * 7'777'777'777 + (i % 13);
    pts.push_back(p);
  }
  {
    PlyRecordingWriter w(path, {1'700'000'000'000'000'000, std::nullopt, std::nullopt});
    w.write(pts);
    Point far;
    far.t = 1'700'000'000'000'000'000 + 2'000'000'000'000'000;
    EXPECT_THROW(w.write(std::span<const Point>(&far, 1)), std::out_of_range);
  }
  PlyRecordingReader r(path);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), pts.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].t, pts[i].t) << i;
  fs::remove(path);
}

TEST(PlyRecording, HeaderIsStandardPly) {
  const fs::path path = temp_file("header.ply");
  {
    PlyRecordingWriter w(
        path, {0, SensorModel::horizon, SensorPose{Eigen::Vector3d(1, 2, 3), 0, deg_to_rad(15), deg_to_rad(50)}});
    std::vector<Point> pts(3);
    w.write(pts);
  }
  const std::string s = test::slurp(path);
  const std::string header = s.substr(0, s.find("end_header\n") + 11);
  EXPECT_THAT(
      header,
      AllOf(HasSubstr("ply\nformat binary_little_endian 1.0\n"), HasSubstr("comment mavtrack time_base_ns 0\n"),
            HasSubstr("comment mavtrack sensor horizon\n"), HasSubstr("comment mavtrack sensor_pose 1 2 3 0 15 50\n"),
            HasSubstr("element point 00000000000000000003\n"),
            HasSubstr("property float x\nproperty float y\nproperty float z\nproperty float intensity\n"
                      "property uchar line\nproperty uchar tag\nproperty double time\nend_header\n")));
  fs::remove(path);
}

TEST(PlyRecording, InterruptedWriterLeavesValidPrefix) {
  const fs::path path = temp_file("crash.ply"), copy = temp_file("crash_copy.ply");
  std::vector<Point> pts(2500);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].xyz = Eigen::Vector3f(static_cast<float>(i), 1, 2);
    pts[i].t = static_cast<TimeNs>(i) * 4167;
  }
  {
    PlyRecordingWriter w(path, {}, 1000);
    w.write(std::span<const Point>(pts));
    // What a crash now leaves on disk: the count covers the 2000 flushed points.
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
  }
  PlyRecordingReader r(copy);
  EXPECT_EQ(r.point_count(), 2000u);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), 2000u);
  EXPECT_EQ(got[1999], pts[1999]);
  PlyRecordingReader full(path);
  EXPECT_EQ(read_all(full).size(), 2500u);
  fs::remove(path);
  fs::remove(copy);
}

TEST(PlyRecording, TruncatedFileThrowsAfterCompletePoints) {
  const fs::path path = temp_file("trunc.ply");
  std::vector<Point> pts(100);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].xyz = Eigen::Vector3f(1.f + static_cast<float>(i), 2, 3);
    pts[i].t = static_cast<TimeNs>(i) * 1000;
  }
  {
    PlyRecordingWriter w(path, {});
    w.write(std::span<const Point>(pts));
  }
  const std::string bytes = test::slurp(path);
  const std::size_t data = bytes.find("end_header\n") + 11;
  // Cut inside point 40 (10 bytes of it remain).
  write_bytes(path, bytes.substr(0, data + 40 * 26 + 10));
  std::vector<Point> got;
  const std::string e = error_reading(path, &got);
  EXPECT_THAT(e, AllOf(HasSubstr(path.string()), HasSubstr("byte offset " + std::to_string(data + 40 * 26 + 10)),
                       HasSubstr("point 40"), HasSubstr("truncated")));
  ASSERT_EQ(got.size(), 40u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], pts[i]);
  // Cut exactly at a point boundary.
  write_bytes(path, bytes.substr(0, data + 55 * 26));
  got.clear();
  EXPECT_THAT(error_reading(path, &got), AllOf(HasSubstr("declares 100 points"), HasSubstr("holds 55")));
  EXPECT_EQ(got.size(), 55u);
  fs::remove(path);
}

TEST(PlyRecording, ReadsAsciiWithOtherLayouts) {
  const fs::path path = temp_file("ascii.ply");
  write_bytes(path,
              "ply\nformat ascii 1.0\ncomment made elsewhere\nelement camera 1\nproperty float fov\n"
              "element vertex 3\nproperty double time\nproperty uchar red\nproperty double z\nproperty double y\n"
              "property double x\nproperty ushort reflectivity\nend_header\n"
              "45\n"
              "0.5 255 3 2 1 77\n"
              "\n"
              "0.000000001 0 -1.5 0 0.25 0\n"
              "1e-3 10 0 0 0 300\n"
              "element_after_points_is_ignored\n");
  PlyRecordingReader r(path);
  EXPECT_EQ(r.point_count(), 3u);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].xyz, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(got[0].t, 500'000'000);
  EXPECT_FLOAT_EQ(got[0].intensity, 77);
  EXPECT_EQ(got[1].xyz, Eigen::Vector3f(0.25f, 0, -1.5f));
  EXPECT_EQ(got[1].t, 1);
  EXPECT_EQ(got[2].t, 1'000'000);
  EXPECT_TRUE(got[2].is_no_return());
  fs::remove(path);
}

TEST(PlyRecording, ReadsBigEndianAndIntegerTypesWithoutTime) {
  const fs::path path = temp_file("be.ply");
  std::string s =
      "ply\nformat binary_big_endian 1.0\ncomment mavtrack sensor mid40\ncomment mavtrack time_base_ns 1000\n"
      "element point 2\nproperty short x\nproperty int y\nproperty float z\nproperty uchar line\nend_header\n";
  auto be = [&](std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  for (int k = 0; k < 2; ++k) {
    be(static_cast<std::uint16_t>(static_cast<std::int16_t>(-3 + k)), 2);
    be(static_cast<std::uint32_t>(70000), 4);
    be(std::bit_cast<std::uint32_t>(0.125f), 4);
    be(static_cast<std::uint64_t>(k + 4), 1);
  }
  write_bytes(path, s);
  PlyRecordingReader r(path);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].xyz, Eigen::Vector3f(-2, 70000, 0.125f));
  EXPECT_EQ(got[1].line, 5);
  // No time property: the Mid-40's point interval (10 us) from the time base.
  EXPECT_EQ(got[0].t, 1000);
  EXPECT_EQ(got[1].t, 1000 + 10'000);
  fs::remove(path);
}

TEST(PlyRecording, RejectsMalformedFiles) {
  const fs::path path = temp_file("bad.ply");
  auto err = [&](const std::string& content) {
    write_bytes(path, content);
    return error_reading(path);
  };
  EXPECT_THAT(err("PLY\n"), AllOf(HasSubstr(path.string()), HasSubstr("not a PLY file")));
  EXPECT_THAT(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), HasSubstr("end_header"));
  EXPECT_THAT(err("ply\nformat binary_middle_endian 1.0\nend_header\n"),
              AllOf(HasSubstr("header line 2"), HasSubstr("binary_middle_endian")));
  EXPECT_THAT(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n"),
              HasSubstr("x, y, z"));
  EXPECT_THAT(err("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"),
              AllOf(HasSubstr("header line 4"), HasSubstr("float128")));
  EXPECT_THAT(err("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"),
              HasSubstr("no 'point' or 'vertex'"));
  EXPECT_THAT(err("ply\nformat ascii 1.0\ncomment mavtrack time_base_ns soon\nelement vertex 0\nend_header\n"),
              AllOf(HasSubstr("header line 3"), HasSubstr("time_base_ns")));
  const std::string ascii_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  std::vector<Point> got;
  EXPECT_THAT(error_reading((write_bytes(path, ascii_head + "1 2 3\n4 5 six\n7 8 9\n"), path), &got),
              AllOf(HasSubstr("line 9"), HasSubstr("point 1"), HasSubstr("'z'"), HasSubstr("six")));
  EXPECT_EQ(got.size(), 1u);
  got.clear();
  EXPECT_THAT(error_reading((write_bytes(path, ascii_head + "1 2 3\n4 5 6\n"), path), &got),
              AllOf(HasSubstr("truncated"), HasSubstr("declares 3 points")));
  EXPECT_EQ(got.size(), 2u);
  EXPECT_THAT(error_reading((write_bytes(path, ascii_head + "1 2\n"), path)), HasSubstr("expected 3 values"));
  EXPECT_THROW(PlyRecordingReader("/nonexistent/x.ply"), InputError);
  fs::remove(path);
}

// Same scenario and seed: byte-identical recordings; another seed: a different one.
TEST(PlyRecording, SameSeedGivesIdenticalFile) {
  auto record = [](std::uint64_t seed, const fs::path& path) {
    Scenario sc = short_scenario();
    sc.seed = seed;
    Simulator sim(sc);
    PlyRecordingWriter w(path, {0, sc.sensor.model, sc.sensor.pose});
    PointChunk c;
    while (sim.next(c)) w.write(c);
  };
  const fs::path a = temp_file("seed_a.ply"), b = temp_file("seed_b.ply"), c = temp_file("seed_c.ply");
  record(7, a);
  record(7, b);
  record(8, c);
  EXPECT_EQ(test::slurp(a), test::slurp(b));
  EXPECT_NE(test::slurp(a), test::slurp(c));
  fs::remove(a);
  fs::remove(b);
  fs::remove(c);
}
