#include "mavtrack/io/recording.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/kitti_bin.hpp"
#include "mavtrack/io/lvx.hpp"
#include "mavtrack/io/pcd.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"
#include "support/points.hpp"

using namespace mavtrack;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

class RecordingTest : public test::TempDirTest<> {};

using test::write_bytes;

std::vector<Point> three_points() {
  std::vector<Point> pts(3);
  for (int i = 0; i < 3; ++i) {
    pts[static_cast<std::size_t>(i)].xyz = Eigen::Vector3f(1.f + static_cast<float>(i), 2.f, 3.f);
    pts[static_cast<std::size_t>(i)].t = 4167 * i;
  }
  return pts;
}

std::string open_error(const fs::path& p, const RecordingOptions& o = {}) {
  try {
    open_recording(p, o);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError opening " << p;
  return "";
}

std::size_t count_points(PointSource& s) {
  std::size_t n = 0;
  PointChunk c;
  while (s.next(c)) n += c.points.size();
  return n;
}

}  // namespace

TEST_F(RecordingTest, DetectsTheFormatFromTheContentFirst) {
  const std::vector<Point> pts = three_points();
  // Misleading extensions: the magic bytes decide.
  write_pcd(dir_ / "cloud.txt", pts, PcdEncoding::binary);
  {
    PlyRecordingWriter w(dir_ / "cloud.pcd", {});
    w.write(pts);
  }
  {
    LvxWriter w(dir_ / "scan.bin", {});
    w.write(pts);
  }
  write_kitti_bin(dir_ / "velodyne.bin", pts);
  const std::pair<const char*, const char*> cases[] = {
      {"cloud.txt", "pcd"}, {"cloud.pcd", "ply"}, {"scan.bin", "lvx"}, {"velodyne.bin", "kitti"}};
  for (const auto& [file, format] : cases) {
    Recording r = open_recording(dir_ / file);
    EXPECT_EQ(r.info.format, format) << file;
    EXPECT_GE(count_points(*r.source), 3u) << file;
  }
  // PCD headers may start with comments or directly with VERSION or FIELDS.
  write_bytes(dir_ / "a",
              "# made elsewhere\nVERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n");
  write_bytes(dir_ / "b", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_EQ(open_recording(dir_ / "a").info.format, "pcd");
  EXPECT_EQ(open_recording(dir_ / "b").info.format, "pcd");
}

TEST_F(RecordingTest, SensorAndPoseComeFromTheFileElseTheOptions) {
  const std::vector<Point> pts = three_points();
  PcdInfo info;
  info.sensor = SensorModel::tele15;
  info.sensor_pose = SensorPose{Eigen::Vector3d(1, 2, 3), 0, 0, 0};
  write_pcd(dir_ / "with.pcd", pts, PcdEncoding::ascii, info);
  write_pcd(dir_ / "without.pcd", pts, PcdEncoding::ascii);
  RecordingOptions o;
  o.sensor = SensorModel::avia;
  const Recording with = open_recording(dir_ / "with.pcd", o);
  ASSERT_TRUE(with.info.sensor && with.info.sensor_pose);
  EXPECT_EQ(*with.info.sensor, SensorModel::tele15);
  EXPECT_EQ(with.info.sensor_pose->position, Eigen::Vector3d(1, 2, 3));
  const Recording without = open_recording(dir_ / "without.pcd", o);
  ASSERT_TRUE(without.info.sensor);
  EXPECT_EQ(*without.info.sensor, SensorModel::avia);
  EXPECT_FALSE(without.info.sensor_pose);
  EXPECT_FALSE(open_recording(dir_ / "without.pcd").info.sensor);

  // A frame without times gets the options' model timing (default: Horizon).
  write_kitti_bin(dir_ / "k.bin", pts);
  o.sensor = SensorModel::mid70;
  Recording k = open_recording(dir_ / "k.bin", o);
  PointChunk c;
  ASSERT_TRUE(k.source->next(c));
  EXPECT_EQ(c.points[2].t, 20000);
  Recording kd = open_recording(dir_ / "k.bin");
  ASSERT_TRUE(kd.source->next(c));
  EXPECT_EQ(c.points[2].t, 8333);

  // The chunk size is honoured.
  o.chunk_points = 2;
  Recording small = open_recording(dir_ / "with.pcd", o);
  ASSERT_TRUE(small.source->next(c));
  EXPECT_EQ(c.points.size(), 2u);
}

TEST_F(RecordingTest, RosBagsAndUnknownFormatsAreClearErrors) {
  write_bytes(dir_ / "flight.bag", std::string("#ROSBAG V2.0\n") + std::string(100, '\0'));
  EXPECT_TRUE(is_ros_bag(dir_ / "flight.bag"));
  EXPECT_THAT(open_error(dir_ / "flight.bag"),
              HasSubstr((dir_ / "flight.bag").string() +
                        ": is a ROS bag; this build has no ROS support (configure with -DMAVTRACK_ROS=ON)"));
  write_bytes(dir_ / "notes.txt", "hello\n");
  EXPECT_FALSE(is_ros_bag(dir_ / "notes.txt"));
  EXPECT_FALSE(is_ros_bag(dir_ / "missing"));
  const std::string unknown = open_error(dir_ / "notes.txt");
  EXPECT_THAT(unknown, HasSubstr((dir_ / "notes.txt").string() + ": unknown recording format"));
  for (const char* f : {"PLY", "PCD", "LVX", "LVX2", "KITTI"}) EXPECT_THAT(unknown, HasSubstr(f));
  EXPECT_THAT(open_error(dir_ / "missing.pcd"), HasSubstr("missing.pcd: no such file"));
  // A known extension with the wrong content gets that reader's own message.
  write_bytes(dir_ / "fake.lvx", "not a livox file at all, but long enough for the header");
  EXPECT_THAT(open_error(dir_ / "fake.lvx"), HasSubstr("bad magic"));
  write_bytes(dir_ / "fake.pcd", "hello\n");
  EXPECT_THAT(open_error(dir_ / "fake.pcd"), HasSubstr("fake.pcd: header line 1: unknown keyword 'hello'"));
}

TEST_F(RecordingTest, AsciiPlyRoundTripIsBitExact) {
  Scenario sc;
  sc.seed = 2;
  sc.duration = 0.01;
  sc.sensor.model = SensorModel::avia;
  sc.scene.ground_z = -1.0;
  sc.target.shape = make_tello_shape(0.1);
  sc.target.trajectory = make_line(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(4, 0, 0), 1.0, 0.0);
  Simulator sim(sc);
  std::vector<Point> pts;
  PointChunk c;
  while (sim.next(c)) pts.insert(pts.end(), c.points.begin(), c.points.end());
  const TimeNs base = 1'690'000'000'000'000'000;
  // ASCII PLY as other tools write it, shortest round-trip numbers, properties in another order.
  std::string text = fmt::format(
      "ply\nformat ascii 1.0\ncomment mavtrack time_base_ns {}\nelement vertex {}\nproperty double time\n"
      "property float x\nproperty float y\nproperty float z\nproperty uchar tag\nproperty float intensity\n"
      "property uchar line\nend_header\n",
      base, pts.size());
  for (const Point& p : pts)
    text += fmt::format("{} {} {} {} {} {} {}\n", static_cast<double>(p.t) / 1e9, p.xyz.x(), p.xyz.y(), p.xyz.z(),
                        p.tag, p.intensity, p.line);
  write_bytes(dir_ / "ascii.ply", text);
  Recording rec = open_recording(dir_ / "ascii.ply");
  EXPECT_EQ(rec.info.format, "ply");
  std::vector<Point> got;
  while (rec.source->next(c)) got.insert(got.end(), c.points.begin(), c.points.end());
  ASSERT_EQ(got.size(), pts.size());
  ASSERT_GT(got.size(), 2000u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Point want = pts[i];
    want.t += base;
    ASSERT_EQ(got[i], want) << "point " << i;
  }
}
