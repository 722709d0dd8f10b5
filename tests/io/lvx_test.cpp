#include "mavtrack/io/lvx.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/recording.hpp"
#include "support/files.hpp"
#include "support/points.hpp"

using namespace mavtrack;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

using test::read_all;
using test::temp_file;
using test::write_bytes;

template <typename T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

// Headers of an LVX file with the given device types (v1: 59-byte device blocks, v2: 63).
std::string lvx_header(int version, const std::vector<int>& device_types, bool extrinsic = false) {
  std::string h("livox_tech", 10);
  h.append(6, '\0');
  h += version == 1 ? std::string("\x01\x01\x00\x00", 4) : std::string("\x02\x00\x00\x00", 4);
  append(h, std::uint32_t{0xAC0EA767});
  append(h, std::uint32_t{50});
  append(h, static_cast<std::uint8_t>(device_types.size()));
  for (std::size_t k = 0; k < device_types.size(); ++k) {
    std::string sn = "SN" + std::to_string(k);
    sn.resize(16, '\0');
    h += sn + std::string(16, '\0');
    if (version == 1) {
      append(h, static_cast<std::uint8_t>(k));
    } else {
      append(h, static_cast<std::uint32_t>(100 + k));
      append(h, std::uint8_t{8});
    }
    append(h, static_cast<std::uint8_t>(device_types[k]));
    append(h, static_cast<std::uint8_t>(extrinsic));
    for (float v : {1.f, -10.f, 30.f, 0.5f, 0.25f, 1.5f}) append(h, v);  // roll pitch yaw x y z
  }
  return h;
}

std::string v1_package(int device, int data_type, std::uint64_t stamp, const std::string& points) {
  std::string p;
  append(p, static_cast<std::uint8_t>(device));
  p += std::string("\x05\x00\x01\x00", 4);
  append(p, std::uint32_t{0});
  append(p, std::uint8_t{1});
  append(p, static_cast<std::uint8_t>(data_type));
  append(p, stamp);
  return p + points;
}

std::string v2_package(std::uint32_t lidar_id, int data_type, std::uint64_t stamp, const std::string& points,
                       std::uint32_t length_override = 0) {
  std::string p;
  append(p, std::uint8_t{0});
  append(p, lidar_id);
  append(p, std::uint8_t{8});
  append(p, std::uint8_t{1});
  append(p, stamp);
  append(p, std::uint16_t{0});
  append(p, static_cast<std::uint8_t>(data_type));
  append(p, length_override ? length_override : static_cast<std::uint32_t>(points.size()));
  append(p, std::uint8_t{0});
  append(p, std::uint32_t{0});
  return p + points;
}

// A frame at file offset `at` holding `packages`.
std::string frame(std::uint64_t at, std::uint64_t index, const std::vector<std::string>& packages) {
  std::string body;
  for (const std::string& p : packages) body += p;
  std::string f;
  append(f, at);
  append(f, at + 24 + body.size());
  append(f, index);
  return f + body;
}

std::string cart(std::int32_t x, std::int32_t y, std::int32_t z, std::uint8_t r, int tag = -1) {
  std::string s;
  append(s, x);
  append(s, y);
  append(s, z);
  append(s, r);
  if (tag >= 0) append(s, static_cast<std::uint8_t>(tag));
  return s;
}

std::vector<Point> read_file(const fs::path& p, std::string* error = nullptr, const std::string& device = "") {
  LvxReader r(p, 50, device);
  return read_all(r, error);
}

// Points at the formats' resolution: mm coordinates, integer reflectivity, consecutive times
// one point interval apart.
std::vector<Point> mm_points(std::size_t n, TimeNs start, TimeNs interval, int lasers) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> mm(-200000, 200000), refl(0, 255), tag(0, 63);
  std::vector<Point> pts(n);
  for (std::size_t k = 0; k < n; ++k) {
    Point& p = pts[k];
    if (k % 7 != 3)  // some no-returns, as the drivers emit them
      for (int c = 0; c < 3; ++c) p.xyz[c] = static_cast<float>(mm(rng) / 1000.0);
    p.intensity = static_cast<float>(refl(rng));
    p.tag = static_cast<std::uint8_t>(tag(rng));
    p.t = start + static_cast<TimeNs>(k) * interval;
    p.line = static_cast<std::uint8_t>(k % 96 % static_cast<std::size_t>(lasers));
  }
  return pts;
}

}  // namespace

TEST(Lvx, V1RoundTripIsExactAtTheFormatsResolution) {
  const fs::path path = temp_file("v1.lvx");
  const TimeNs base = 1'690'461'928'463'467'594;
  const std::vector<Point> pts = mm_points(96 * 150, base, 4167, 6);  // 60 ms: two 50 ms frames
  LvxWriterOptions opt;
  opt.sensor = SensorModel::horizon;
  opt.sensor_pose = SensorPose{Eigen::Vector3d(0.1, -0.2, 0.5), deg_to_rad(1), deg_to_rad(15), deg_to_rad(50)};
  {
    LvxWriter w(path, opt);
    w.write(std::span(pts).first(1000));
    w.write(std::span(pts).subspan(1000));
    w.close();
  }
  // 24 + 5 + 59 header bytes, 2 frames of 24 bytes, 150 packages of 19 + 96 x 14 bytes.
  EXPECT_EQ(fs::file_size(path), 88u + 2 * 24 + 150 * (19 + 96 * 14));
  Recording rec = open_recording(path);
  EXPECT_EQ(rec.info.format, "lvx");
  ASSERT_TRUE(rec.info.sensor);
  EXPECT_EQ(*rec.info.sensor, SensorModel::horizon);
  ASSERT_TRUE(rec.info.sensor_pose);
  EXPECT_NEAR(rec.info.sensor_pose->pitch, deg_to_rad(15), 1e-6);
  EXPECT_NEAR(rec.info.sensor_pose->yaw, deg_to_rad(50), 1e-6);
  EXPECT_NEAR(rec.info.sensor_pose->position.z(), 0.5, 1e-6);
  const std::vector<Point> got = read_all(*rec.source);
  ASSERT_EQ(got.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(got[i], pts[i]) << "point " << i;
  fs::remove(path);
}

TEST(Lvx, V1WriterRoundsToMillimetresAndPadsTheLastPackage) {
  const fs::path path = temp_file("v1_pad.lvx");
  std::vector<Point> pts(100);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    pts[k].xyz = Eigen::Vector3f(1.23456f, -0.0004f, 0.0006f);
    pts[k].t = static_cast<TimeNs>(k) * 4167;
  }
  LvxWriter w(path);
  w.write(pts);
  w.close();
  const std::vector<Point> got = read_file(path);
  ASSERT_EQ(got.size(), 192u);  // two packages of 96
  EXPECT_EQ(got[0].xyz, Eigen::Vector3f(1.235f, 0.f, 0.001f));
  EXPECT_EQ(got[99].t, 99 * 4167);
  EXPECT_TRUE(got[100].is_no_return());
  fs::remove(path);
}

TEST(Lvx, V2RoundTripIsExactAtTheFormatsResolution) {
  const fs::path path = temp_file("v2.lvx2");
  const std::vector<Point> pts = mm_points(1000, 5'000'000'000, 5000, 4);  // not a multiple of 96
  LvxWriterOptions opt;
  opt.version = 2;
  opt.sensor = SensorModel::mid360;
  {
    LvxWriter w(path, opt);
    w.write(pts);
  }
  Recording rec = open_recording(path);
  EXPECT_EQ(rec.info.format, "lvx2");
  ASSERT_TRUE(rec.info.sensor);
  EXPECT_EQ(*rec.info.sensor, SensorModel::mid360);
  EXPECT_FALSE(rec.info.sensor_pose);
  const std::vector<Point> got = read_all(*rec.source);
  ASSERT_EQ(got.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(got[i], pts[i]) << "point " << i;
  EXPECT_THROW(LvxWriter(temp_file("bad.lvx"), LvxWriterOptions{1, SensorModel::mid360, {}, 50, "x"}),
               std::invalid_argument);
  fs::remove(path);
}

TEST(Lvx, DecodesEveryV1DataType) {
  // Mid-40 (device type 1): 10 us point interval, one laser.
  const std::uint64_t ts = 1'000'000;
  auto pad = [](std::string s, std::size_t size) {
    s.resize(size, '\0');
    return s;
  };
  std::string sph1, sph3, dual, dual_sph, triple, triple_sph;
  append(sph1, std::uint32_t{2000});  // depth mm, zenith 90 deg, azimuth 90 deg -> (0, 2, 0)
  append(sph1, std::uint16_t{9000});
  append(sph1, std::uint16_t{9000});
  append(sph1, std::uint8_t{11});
  append(sph3, std::uint32_t{1500});  // zenith 0 -> straight up the z axis
  append(sph3, std::uint16_t{0});
  append(sph3, std::uint16_t{4500});
  append(sph3, std::uint8_t{12});
  append(sph3, std::uint8_t{5});
  dual = cart(1000, 0, 0, 10, 1) + cart(2000, 0, 0, 20, 2);
  append(dual_sph, std::uint16_t{9000});  // zenith 90, azimuth 0: along x
  append(dual_sph, std::uint16_t{0});
  for (std::uint32_t d : {3000u, 4000u}) {
    append(dual_sph, d);
    append(dual_sph, std::uint8_t{30});
    append(dual_sph, std::uint8_t{3});
  }
  triple = cart(1, 2, 3, 1, 1) + cart(4, 5, 6, 2, 2) + cart(7, 8, 9, 3, 3);
  append(triple_sph, std::uint16_t{9000});
  append(triple_sph, std::uint16_t{18000});  // along -x
  for (std::uint32_t d : {1000u, 2000u, 3000u}) {
    append(triple_sph, d);
    append(triple_sph, std::uint8_t{40});
    append(triple_sph, std::uint8_t{4});
  }
  const std::vector<std::string> packages = {
      v1_package(0, 0, ts, pad(cart(1000, -2000, 3000, 50), 100 * 13)),
      v1_package(0, 1, ts + 1'000'000, pad(sph1, 100 * 9)),
      v1_package(0, 6, ts + 1'500'000, std::string(24, '\x7f')),  // IMU: skipped
      v1_package(0, 3, ts + 2'000'000, pad(sph3, 96 * 10)),
      v1_package(0, 4, ts + 3'000'000, pad(dual, 48 * 28)),
      v1_package(0, 5, ts + 4'000'000, pad(dual_sph, 48 * 16)),
      v1_package(0, 7, ts + 5'000'000, pad(triple, 30 * 42)),
      v1_package(0, 8, ts + 6'000'000, pad(triple_sph, 30 * 22)),
  };
  const std::string h = lvx_header(1, {1});
  const fs::path path = temp_file("types.lvx");
  write_bytes(path, h + frame(h.size(), 0, packages));
  LvxReader r(path, 64);
  ASSERT_TRUE(r.info().sensor);
  EXPECT_EQ(*r.info().sensor, SensorModel::mid40);
  EXPECT_EQ(r.info().point_interval_ns, 10000);
  const std::vector<Point> got = read_all(r);
  ASSERT_EQ(got.size(), 100u + 100 + 96 + 96 + 96 + 90 + 90);
  // Type 0: Cartesian mm.
  EXPECT_EQ(got[0].xyz, Eigen::Vector3f(1, -2, 3));
  EXPECT_EQ(got[0].intensity, 50);
  EXPECT_EQ(got[0].t, static_cast<TimeNs>(ts));
  EXPECT_EQ(got[1].t, static_cast<TimeNs>(ts) + 10000);
  EXPECT_TRUE(got[1].is_no_return());
  // Type 1: spherical.
  const Point& s1 = got[100];
  EXPECT_NEAR(s1.xyz.x(), 0, 1e-6);
  EXPECT_NEAR(s1.xyz.y(), 2, 1e-6);
  EXPECT_NEAR(s1.xyz.z(), 0, 1e-6);
  EXPECT_EQ(s1.intensity, 11);
  EXPECT_TRUE(got[101].is_no_return());  // depth 0
  // Type 3: spherical with tag.
  const Point& s3 = got[200];
  EXPECT_NEAR(s3.xyz.z(), 1.5, 1e-6);
  EXPECT_NEAR(s3.xyz.head<2>().norm(), 0, 1e-6);
  EXPECT_EQ(s3.tag, 5);
  EXPECT_EQ(s3.t, static_cast<TimeNs>(ts) + 2'000'000);
  // Type 4: dual returns share their shot's time.
  const std::size_t d = 296;
  EXPECT_EQ(got[d].xyz, Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(got[d + 1].xyz, Eigen::Vector3f(2, 0, 0));
  EXPECT_EQ(got[d + 1].tag, 2);
  EXPECT_EQ(got[d].t, got[d + 1].t);
  EXPECT_EQ(got[d + 2].t, got[d].t + 10000);
  // Type 5: dual spherical.
  EXPECT_NEAR(got[d + 96].xyz.x(), 3, 1e-6);
  EXPECT_NEAR(got[d + 97].xyz.x(), 4, 1e-6);
  EXPECT_EQ(got[d + 97].tag, 3);
  // Type 7: triple.
  const std::size_t t = d + 192;
  EXPECT_EQ(got[t + 2].xyz, Eigen::Vector3f(0.007f, 0.008f, 0.009f));
  EXPECT_EQ(got[t + 2].t, got[t].t);
  EXPECT_EQ(got[t + 3].t, got[t].t + 10000);
  // Type 8: triple spherical.
  EXPECT_NEAR(got[t + 92].xyz.x(), -3, 1e-6);
  EXPECT_NEAR(got[t + 92].xyz.y(), 0, 1e-6);
  EXPECT_EQ(got[t + 92].intensity, 40);
  fs::remove(path);
}

TEST(Lvx, V2DecodesCentimetreData) {
  std::string pts;
  append(pts, std::int16_t{150});  // cm
  append(pts, std::int16_t{-25});
  append(pts, std::int16_t{3});
  append(pts, std::uint8_t{77});
  append(pts, std::uint8_t{9});
  pts += pts;
  const std::string h = lvx_header(2, {9});
  const fs::path path = temp_file("cm.lvx2");
  write_bytes(path, h + frame(h.size(), 0, {v2_package(100, 2, 42, pts), v2_package(100, 0, 50, std::string(24, 0))}));
  const std::vector<Point> got = read_file(path);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].xyz, Eigen::Vector3f(1.5f, -0.25f, 0.03f));
  EXPECT_EQ(got[0].intensity, 77);
  EXPECT_EQ(got[0].tag, 9);
  EXPECT_EQ(got[1].t, 42 + 5000);  // Mid-360: 5 us
  EXPECT_EQ(got[1].line, 1);
  fs::remove(path);
}

TEST(Lvx, SelectsOneDevice) {
  const std::string h = lvx_header(1, {3, 7});
  const std::string p0 = v1_package(0, 2, 100, std::string(96 * 14, '\0'));
  const std::string p1 = v1_package(1, 2, 200, cart(5000, 0, 0, 1, 0) + std::string(95 * 14, '\0'));
  const fs::path path = temp_file("two.lvx");
  write_bytes(path, h + frame(h.size(), 0, {p0, p1, p0}));
  EXPECT_EQ(read_file(path).size(), 192u);  // the first device by default
  const std::vector<Point> second = read_file(path, nullptr, "1");
  ASSERT_EQ(second.size(), 96u);
  EXPECT_EQ(second[0].xyz.x(), 5.f);
  LvxReader by_sn(path, 10, "SN1");
  ASSERT_TRUE(by_sn.info().sensor);
  EXPECT_EQ(*by_sn.info().sensor, SensorModel::avia);
  EXPECT_THAT(
      [&] { LvxReader(path, 10, "nope"); },
      ::testing::ThrowsMessage<InputError>(HasSubstr("no device 'nope'; the file holds SN0 (id 0), SN1 (id 1)")));
  fs::remove(path);
}

TEST(Lvx, MalformedFilesNameTheOffsetAfterTheCompletePackages) {
  const fs::path path = temp_file("bad.lvx");
  const std::string h = lvx_header(1, {3});
  const std::string good = v1_package(0, 2, 1000, cart(1000, 2000, 3000, 4, 5) + std::string(95 * 14, '\0'));
  auto error = [&](const std::string& content, std::size_t expect_points) {
    write_bytes(path, content);
    std::string err;
    std::vector<Point> got;
    try {
      got = read_file(path, &err);
    } catch (const InputError& e) {  // header errors come from the constructor
      err = e.what();
    }
    EXPECT_EQ(got.size(), expect_points) << err;
    if (!got.empty()) {
      EXPECT_EQ(got[0].xyz, Eigen::Vector3f(1, 2, 3));
    }
    EXPECT_THAT(err, HasSubstr(path.string()));
    return err;
  };
  EXPECT_THAT(error("livox_tecX" + h.substr(10), 0), HasSubstr("byte offset 0: bad magic"));
  std::string bad_code = h;
  bad_code[20] = 0;
  EXPECT_THAT(error(bad_code, 0), HasSubstr("byte offset 20: bad magic code"));
  EXPECT_THAT(error(h.substr(0, 40), 0), HasSubstr("truncated at byte offset 29: device info block"));
  std::string v10 = h;
  v10[17] = 0;
  EXPECT_THAT(error(v10, 0), HasSubstr("unsupported LVX version 1.0.0.0"));

  // Truncated frame: the file ends inside the third package.
  const std::string f = frame(h.size(), 0, {good, good, good});
  EXPECT_THAT(
      error(h + f.substr(0, f.size() - 100), 192),
      HasSubstr(fmt::format("truncated at byte offset {}: package at byte offset {} needs 1344 bytes of points, "
                            "the file holds 1244",
                            h.size() + f.size() - 100, h.size() + 24 + 2 * 1363)));
  // Truncated frame header.
  EXPECT_THAT(error(h + frame(h.size(), 0, {good}) + std::string(10, '\0'), 96),
              HasSubstr(fmt::format("truncated at byte offset {}: frame header", h.size() + 24 + 1363)));
  // Unknown data type in the second package.
  std::string unknown = good;
  unknown[10] = 9;
  EXPECT_THAT(error(h + frame(h.size(), 0, {good, unknown}), 96),
              HasSubstr(fmt::format("byte offset {}: package has unknown data type 9", h.size() + 24 + 1363)));
  // Mismatching offsets in the second frame header.
  const std::string f1 = frame(h.size(), 0, {good});
  EXPECT_THAT(error(h + f1 + frame(12345, 1, {good}), 96), HasSubstr("current offset 12345: mismatching offsets"));
  // A frame whose declared end lies beyond the file.
  std::string long_frame = frame(h.size(), 0, {good});
  const std::uint64_t far = 1 << 20;
  std::memcpy(long_frame.data() + 8, &far, 8);
  EXPECT_THAT(error(h + long_frame, 96), HasSubstr("frame 0 declares its end at byte offset 1048576"));

  // LVX2: a package length beyond the end of the file.
  const std::string h2 = lvx_header(2, {9});
  const std::string good2 = v2_package(100, 1, 10, cart(1000, 2000, 3000, 4, 5));
  const std::string huge = v2_package(100, 1, 20, cart(1, 1, 1, 1, 1), 14 * 100000);
  EXPECT_THAT(error(h2 + frame(h2.size(), 0, {good2, huge}), 1),
              HasSubstr(fmt::format("package at byte offset {} needs 1400000 bytes of points", h2.size() + 24 + 41)));
  // LVX2: a length that is no multiple of the point size.
  const std::string odd = v2_package(100, 1, 20, cart(1, 1, 1, 1, 1) + "x");
  EXPECT_THAT(error(h2 + frame(h2.size(), 0, {good2, odd}), 1), HasSubstr("not a multiple of the 14-byte points"));
  fs::remove(path);
}
