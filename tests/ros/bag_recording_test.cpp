// Bag recordings: bit-exact round trips in both layouts, the tracker on a bag against the
// in-memory simulation, topic selection and damaged files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/eval/run.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/ros/bag_recording.hpp"
#include "mavtrack/ros/bridge.hpp"
#include "mavtrack/ros/point_cloud2.hpp"
#include "mavtrack/ros/track_bag.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "support/files.hpp"
#include "support/flight.hpp"
#include "support/points.hpp"

using namespace mavtrack;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

// The command-line tests' short Horizon flight: a Tello on a line 3 -> 6 m.
using test::read_all;
using test::short_flight;
using test::simulate_all;

class Bag : public test::TempDirTest<> {};

}  // namespace

class BagRoundTrip : public Bag, public ::testing::WithParamInterface<BagCloudFormat> {};

TEST_P(BagRoundTrip, IsBitExactWithTimesAndMetadata) {
  const Scenario sc = short_flight(1.0);
  const std::vector<Point> pts = simulate_all(sc);
  ASSERT_EQ(pts.size(), 240000u);
  BagWriterOptions opt;
  opt.format = GetParam();
  {
    BagRecordingWriter w(dir_ / "rec.bag", opt, {sc.sensor.model, sc.sensor.pose});
    for (std::size_t i = 0; i < pts.size(); i += 777)
      w.write(std::span<const Point>(pts).subspan(i, std::min<std::size_t>(777, pts.size() - i)));
    w.write_ground_truth(sc.target.trajectory, 0.0, sc.duration, 100.0);
    w.close();
    EXPECT_EQ(w.messages_written(), 10u);  // 10 Hz
    EXPECT_EQ(w.points_written(), pts.size());
  }
  BagRecordingReader r(dir_ / "rec.bag");
  EXPECT_EQ(r.topic(), "/livox/lidar");
  EXPECT_EQ(r.datatype(),
            GetParam() == BagCloudFormat::driver2 ? "sensor_msgs/PointCloud2" : "livox_ros_driver/CustomMsg");
  ASSERT_TRUE(r.info().sensor);
  EXPECT_EQ(*r.info().sensor, SensorModel::horizon);
  ASSERT_TRUE(r.info().sensor_pose);
  EXPECT_NEAR(r.info().sensor_pose->pitch, sc.sensor.pose.pitch, 1e-12);
  std::size_t chunks = 0;
  const std::vector<Point> back = read_all(r, nullptr, &chunks);
  EXPECT_EQ(chunks, 10u);
  ASSERT_EQ(back.size(), pts.size());
  EXPECT_TRUE(back == pts);  // every field, times included

  rosbridge::BagReader raw((dir_ / "rec.bag").string());
  std::size_t gt = 0;
  for (const auto& t : raw.topics())
    if (t.topic == "/ground_truth") {
      EXPECT_EQ(t.datatype, "geometry_msgs/PoseStamped");
      gt = t.messages;
    }
  EXPECT_EQ(gt, 101u);
}

INSTANTIATE_TEST_SUITE_P(Formats, BagRoundTrip, ::testing::Values(BagCloudFormat::driver2, BagCloudFormat::custommsg),
                         [](const auto& info) {
                           return info.param == BagCloudFormat::driver2 ? "driver2" : "custommsg";
                         });

TEST_F(Bag, TrackerGivesTheInMemoryTrajectory) {
  const Scenario sc = short_flight(2.0);
  {
    BagWriterOptions opt;
    opt.format = BagCloudFormat::custommsg;
    BagRecordingWriter w(dir_ / "rec.bag", opt);
    Simulator sim(sc);
    PointChunk c;
    while (sim.next(c)) w.write(c);
  }
  const EvalResult ref = evaluate(sc, TrackerConfig{});

  BagRecordingReader reader(dir_ / "rec.bag");
  Tracker tracker(config_for_scenario(sc, TrackerConfig{}));
  std::vector<Estimate> est;
  TrackSink sink;
  sink.estimate = [&](const Estimate& e) { est.push_back(e); };
  run_tracker(reader, tracker, sink, start_for_scenario(sc, false));
  ASSERT_GT(ref.estimates.size(), 50u);
  ASSERT_EQ(est.size(), ref.estimates.size());
  for (std::size_t i = 0; i < est.size(); ++i) {
    EXPECT_EQ(est[i].t, ref.estimates[i].t) << i;
    EXPECT_EQ(est[i].p, ref.estimates[i].p) << i;
    EXPECT_EQ(est[i].status, ref.estimates[i].status) << i;
  }
  EXPECT_LT(ref.metrics.ate_rmse_m, 0.05);
}

TEST_F(Bag, TopicSelection) {
  const std::vector<Point> pts = simulate_all(short_flight(0.2));
  {
    BagWriterOptions a, b;
    a.topic = "/livox/lidar";
    b.topic = "/livox/custom";
    b.format = BagCloudFormat::custommsg;
    BagRecordingWriter wa(dir_ / "a.bag", a), wb(dir_ / "b.bag", b);
    wa.write(pts);
  }
  // Two topics in one bag: written through the raw writer.
  {
    rosbridge::BagWriter w((dir_ / "two.bag").string());
    rosbridge::BagReader ra((dir_ / "a.bag").string());
    ra.select("/livox/lidar");
    rosbridge::RawMessage m;
    const auto type = rosbridge::point_cloud2_type();
    while (ra.next(m)) {
      w.write_raw("/left/points", m.time_ns, type, m.bytes);
      w.write_raw("/right/points", m.time_ns, type, m.bytes);
    }
  }
  try {
    BagRecordingReader r(dir_ / "two.bag");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("two.bag"));
    EXPECT_THAT(e.what(), HasSubstr("--topic"));
    EXPECT_THAT(e.what(), HasSubstr("/left/points"));
    EXPECT_THAT(e.what(), HasSubstr("/right/points"));
  }
  BagRecordingReader r(dir_ / "two.bag", "/right/points");
  EXPECT_EQ(read_all(r), pts);
  EXPECT_THROW(BagRecordingReader(dir_ / "two.bag", "/nope"), InputError);
  EXPECT_EQ(bag_point_cloud_topics(dir_ / "two.bag").size(), 2u);
}

TEST_F(Bag, DamagedFilesNameTheFileAndKeepWhatWasRead) {
  EXPECT_THROW(BagRecordingReader(dir_ / "missing.bag"), InputError);
  std::ofstream(dir_ / "junk.bag") << "not a bag at all";
  try {
    BagRecordingReader r(dir_ / "junk.bag");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("junk.bag"));
  }

  // A cut bag has lost its index (at its end): its records are scanned instead, every complete
  // message is delivered, then the error names the file and where it ends.
  const std::vector<Point> cut_pts = simulate_all(short_flight(0.5));
  {
    BagRecordingWriter w(dir_ / "cut.bag", BagWriterOptions{});
    w.write(cut_pts);
  }
  fs::resize_file(dir_ / "cut.bag", fs::file_size(dir_ / "cut.bag") / 2);
  {
    BagRecordingReader r(dir_ / "cut.bag");
    std::vector<Point> got;
    PointChunk c;
    try {
      while (r.next(c)) got.insert(got.end(), c.points.begin(), c.points.end());
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("cut.bag: truncated"));
      EXPECT_THAT(e.what(), HasSubstr("the 2 complete messages"));
    }
    ASSERT_EQ(got.size(), 2 * 24000u);  // 2 of 5 messages of 0.1 s (240000 points/s)
    EXPECT_TRUE(std::equal(got.begin(), got.end(), cut_pts.begin()));
  }

  // A message whose cloud data are shorter than its header declares: the messages before it and
  // its complete points are delivered, then the error names the message.
  const std::vector<Point> pts = simulate_all(short_flight(0.3));
  {
    rosbridge::BagWriter w((dir_ / "short.bag").string());
    const auto type = rosbridge::point_cloud2_type();
    const std::size_t third = pts.size() / 3;
    for (int k = 0; k < 3; ++k) {
      const std::span<const Point> part(pts.data() + k * third, third);
      auto msg = make_driver2_cloud(part, "livox_frame", static_cast<std::uint32_t>(k));
      if (k == 1) msg.data.resize(26 * 100 + 5);
      w.write_raw("/livox/lidar", part.back().t, type, serialize_cloud(msg));
    }
  }
  BagRecordingReader r(dir_ / "short.bag");
  std::vector<Point> got;
  PointChunk c;
  try {
    while (r.next(c)) got.insert(got.end(), c.points.begin(), c.points.end());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("short.bag: message 1 on /livox/lidar"));
    EXPECT_THAT(e.what(), HasSubstr("point 100 of"));
  }
  ASSERT_EQ(got.size(), pts.size() / 3 + 100);
  EXPECT_TRUE(std::equal(got.begin(), got.end(), pts.begin()));
  EXPECT_FALSE(r.next(c));
}

TEST_F(Bag, TrackOutputBagHoldsTheTopics) {
  TrackerConfig cfg;
  {
    TrackBagWriter w(dir_ / "track.bag", cfg);
    for (int i = 0; i < 20; ++i) {
      Estimate e;
      e.t = 1'000'000'000LL + i * 20'000'000LL;
      e.p = {3.0 + 0.02 * i, 0.0, 1.0};
      e.v = {1.0, 0.0, 0.0};
      e.cov_p = Eigen::Matrix3d::Identity() * 1e-4;
      e.sigma = 0.01;
      e.status = i < 18 ? TrackStatus::tracking : TrackStatus::lost;
      w.write(e);
      w.write_yaw_rate(e.t, 0.1);
    }
    ValidationResult v;
    v.valid = true;
    w.write(v);
    w.close();
  }
  rosbridge::BagReader raw((dir_ / "track.bag").string());
  std::map<std::string, std::pair<std::string, std::uint64_t>> topics;
  for (const auto& t : raw.topics()) topics[t.topic] = {t.datatype, t.messages};
  EXPECT_EQ(topics["/mavtrack/pose"], std::make_pair(std::string("geometry_msgs/PoseStamped"), std::uint64_t{18}));
  EXPECT_EQ(topics["/mavtrack/point"], std::make_pair(std::string("geometry_msgs/PointStamped"), std::uint64_t{18}));
  EXPECT_EQ(topics["/mavtrack/odometry"], std::make_pair(std::string("nav_msgs/Odometry"), std::uint64_t{18}));
  EXPECT_EQ(topics["/mavtrack/markers"],
            std::make_pair(std::string("visualization_msgs/MarkerArray"), std::uint64_t{20}));
  EXPECT_EQ(topics["/mavtrack/yaw_rate"], std::make_pair(std::string("geometry_msgs/Twist"), std::uint64_t{20}));
  // The first pose message carries the estimate's sensor time.
  raw.select("/mavtrack/pose");
  rosbridge::RawMessage m;
  ASSERT_TRUE(raw.next(m));
  EXPECT_EQ(m.time_ns, 1'000'000'000LL);
}
