#include "mavtrack/io/kitti_bin.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/recording.hpp"
#include "support/files.hpp"

using namespace mavtrack;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using test::temp_file;

std::vector<Point> some_points(int n) {
  std::vector<Point> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    pts[static_cast<std::size_t>(i)].xyz = Eigen::Vector3f(0.1f * static_cast<float>(i), -2.5f, 1.0f / 3.0f);
    pts[static_cast<std::size_t>(i)].intensity = 0.25f * static_cast<float>(i % 4);
  }
  return pts;
}

}  // namespace

TEST(KittiBin, ReadsRecordsWithSyntheticTimesAndLines) {
  const fs::path path = temp_file("scan.bin");
  const std::vector<Point> pts = some_points(25);
  write_kitti_bin(path, pts);
  EXPECT_EQ(fs::file_size(path), 25u * 16);
  KittiBinReader r(path, 7, SensorModel::avia);
  EXPECT_EQ(r.point_count(), 25u);
  std::vector<Point> got;
  PointChunk c;
  int chunks = 0;
  while (r.next(c)) {
    EXPECT_LE(c.points.size(), 7u);
    got.insert(got.end(), c.points.begin(), c.points.end());
    ++chunks;
  }
  EXPECT_EQ(chunks, 4);
  ASSERT_EQ(got.size(), pts.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].xyz, pts[i].xyz);
    EXPECT_EQ(got[i].intensity, pts[i].intensity);
    // Avia: 240 kpts/s, 6 lasers round-robin.
    EXPECT_EQ(got[i].t, std::llround(static_cast<double>(i) * 1e9 / 240000.0));
    EXPECT_EQ(got[i].line, i % 6);
  }
  fs::remove(path);
}

TEST(KittiBin, NanCoordinatesAreDeliveredAsIs) {
  const fs::path path = temp_file("nan.bin");
  std::vector<Point> pts = some_points(3);
  pts[1].xyz.x() = std::numeric_limits<float>::quiet_NaN();
  write_kitti_bin(path, pts);
  Recording rec = open_recording(path);
  EXPECT_EQ(rec.info.format, "kitti");
  PointChunk c;
  ASSERT_TRUE(rec.source->next(c));
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_TRUE(std::isnan(c.points[1].xyz.x()));
  EXPECT_EQ(c.points[2].xyz, pts[2].xyz);
  fs::remove(path);
}

TEST(KittiBin, IncompleteRecordThrowsAfterTheCompleteOnes) {
  const fs::path path = temp_file("cut.bin");
  write_kitti_bin(path, some_points(10));
  fs::resize_file(path, 5 * 16 + 7);
  KittiBinReader r(path, 3);
  std::vector<Point> got;
  PointChunk c;
  std::string error;
  try {
    while (r.next(c)) got.insert(got.end(), c.points.begin(), c.points.end());
  } catch (const InputError& e) {
    error = e.what();
  }
  EXPECT_EQ(got.size(), 5u);
  EXPECT_THAT(error, HasSubstr(path.string()));
  EXPECT_THAT(error, HasSubstr("byte offset 80"));
  EXPECT_THAT(error, HasSubstr("7 trailing bytes"));
  EXPECT_FALSE(r.next(c));  // reported once, then the stream is over
  fs::remove(path);
}
