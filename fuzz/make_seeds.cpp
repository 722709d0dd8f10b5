// Writes the seed corpora (fuzz/corpus/<target>/) with mavtrack's own writers and simulator:
// small, valid files of every format and layout, so that the fuzzers start deep in the data.
//   make_seeds <corpus dir> <source dir>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "mavtrack/io/kitti_bin.hpp"
#include "mavtrack/io/lvx.hpp"
#include "mavtrack/io/pcd.hpp"
#include "mavtrack/io/ply_recording.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/sim/simulator.hpp"
#include "mavtrack/sim/trajectory.hpp"
#ifdef MAVTRACK_HAVE_ROS
#include "mavtrack/ros/bag_recording.hpp"
#endif
#include "mavtrack/ros/livox_custom_msg.hpp"
#include "mavtrack/ros/point_cloud2.hpp"

namespace fs = std::filesystem;
using namespace mavtrack;

namespace {

constexpr TimeNs kTimeBase = 1700000000000000000;

// The first `n` returns of a short simulated Horizon recording (a Tello in front of the sensor),
// plus the special points every reader must carry: a no-return and non-finite coordinates.
std::vector<Point> simulated_points(std::size_t n) {
  const Scenario s = parse_scenario(R"(seed: 11
duration: 0.2
sensor: {model: horizon, position: [0, 0, 0.5], emit_no_returns: true}
target: {model: tello, reflectivity: 0.3}
trajectory: {type: line, from: [4, 0, 1.0], to: [5, 0, 1.0], speed: 1.0}
)",
                                    ".", "seed.yaml");
  Simulator sim(s);
  std::vector<Point> points;
  for (PointChunk c; points.size() < n && sim.next(c);)
    for (const Point& p : c.points)
      if (points.size() < n) {
        points.push_back(p);
        points.back().t += kTimeBase;  // a recording's absolute clock
      }
  if (points.size() > 4) {
    points[1].xyz = Eigen::Vector3f::Zero();
    points[2].xyz.x() = std::numeric_limits<float>::quiet_NaN();
    points[3].xyz.y() = std::numeric_limits<float>::infinity();
  }
  return points;
}

void text(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

void bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The first `keep` bytes of `from` (a file cut mid-record).
void cut(const fs::path& from, const fs::path& to, double keep) {
  std::ifstream in(from, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text(to, s.substr(0, static_cast<std::size_t>(keep * static_cast<double>(s.size()))));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    fmt::print(stderr, "usage: make_seeds <corpus dir> <source dir>\n");
    return 1;
  }
  const fs::path out(argv[1]), src(argv[2]);
  auto dir = [&](const char* name) {
    fs::create_directories(out / name);
    return out / name;
  };
  const std::vector<Point> pts = simulated_points(40);
  const SensorPose pose{Eigen::Vector3d(0.1, -0.2, 0.5), 0.01, deg_to_rad(5), 0.2};

  // PLY: the writer's binary little-endian layout, a cut file, ASCII and big-endian layouts.
  const fs::path ply = dir("ply_recording");
  {
    PlyRecordingWriter w(ply / "horizon.ply", PlyRecordingInfo{kTimeBase, SensorModel::horizon, pose}, 16);
    w.write(std::span(pts));
    w.close();
  }
  cut(ply / "horizon.ply", ply / "cut.ply", 0.7);
  text(ply / "ascii.ply",
       "ply\nformat ascii 1.0\ncomment mavtrack sensor mid360\nelement vertex 4\nproperty float x\n"
       "property float y\nproperty float z\nproperty uchar intensity\nproperty double timestamp\n"
       "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
       "1 2 3 10 0.0\n0 0 0 0 0.001\nnan 1 1 5 0.001\n4.5 -1 0.25 255 0.0005\n");
  {
    std::string be =
        "ply\nformat binary_big_endian 1.0\nelement point 2\nproperty float x\nproperty float y\n"
        "property float z\nproperty ushort line\nproperty uint time\nend_header\n";
    const unsigned char rec[] = {0x40, 0x80, 0, 0, 0x3f, 0x80, 0, 0, 0xbf, 0,    0, 0, 0, 3, 0, 0, 0, 0,
                                 0x40, 0x40, 0, 0, 0x3f, 0,    0, 0, 0x3e, 0x80, 0, 0, 0, 1, 0, 0, 0, 2};
    be.append(reinterpret_cast<const char*>(rec), sizeof(rec));
    text(ply / "big_endian.ply", be);
  }

  // PCD: every encoding, and a header without times.
  const fs::path pcd = dir("pcd");
  PcdInfo info;
  info.time_base_ns = kTimeBase;
  info.sensor = SensorModel::avia;
  info.sensor_pose = pose;
  write_pcd(pcd / "ascii.pcd", std::span(pts).first(12), PcdEncoding::ascii, info);
  write_pcd(pcd / "binary.pcd", std::span(pts), PcdEncoding::binary, info);
  write_pcd(pcd / "compressed.pcd", std::span(pts), PcdEncoding::binary_compressed, info);
  cut(pcd / "binary.pcd", pcd / "cut.pcd", 0.8);
  text(pcd / "xyz_ring.pcd",
       "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z ring offset_time\nSIZE 4 4 4 2 4\nTYPE F F F U U\n"
       "COUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
       "1 2 3 0 0\n4 5 6 1 1000\n0 0 0 2 2000\n");

  // LVX v1.1 (data type 2) and LVX2 (data type 1), and a cut file.
  const fs::path lvx = dir("lvx");
  for (int version : {1, 2}) {
    LvxWriterOptions o;
    o.version = version;
    o.sensor = version == 1 ? SensorModel::horizon : SensorModel::mid360;
    o.sensor_pose = pose;
    LvxWriter w(lvx / fmt::format("v{}.lvx", version), o);
    w.write(std::span(pts).first(version == 1 ? 20 : 40));
    w.close();
  }
  cut(lvx / "v2.lvx", lvx / "cut.lvx", 0.6);

  // open_recording: a KITTI scan (80 bytes: the target sends sizes ending in 0-4 to .bin) and
  // one file of each other format.
  const fs::path rec = dir("recording");
  write_kitti_bin(rec / "scan.bin", std::span(pts).first(5));
  for (const auto& [from, name] : {std::pair{ply / "ascii.ply", "a.ply"}, std::pair{pcd / "ascii.pcd", "a.pcd"},
                                   std::pair{lvx / "v1.lvx", "a.lvx"}})
    fs::copy_file(from, rec / name, fs::copy_options::overwrite_existing);

  // Scenario and tracker configuration files: the repository's own.
  const fs::path scen = dir("scenario_yaml");
  for (const auto& e : fs::directory_iterator(src / "config" / "scenarios"))
    if (e.path().extension() == ".yaml")
      fs::copy_file(e.path(), scen / e.path().filename(), fs::copy_options::overwrite_existing);
  text(scen / "mocap.yaml",
       "seed: 2\nduration: 1\nsensor: {model: mid360, position: [0, 0, 0.3], return_mode: strongest}\n"
       "target: {model: tello, reflectivity: 0.2}\ntrajectory: {type: csv, file: flight.csv, offset: [0, 0, 1]}\n"
       "distractors:\n  - {model: person, trajectory: {type: line, from: [2, 2, 0], to: [3, 2, 0], speed: 0.5}}\n");
  const fs::path cfg = dir("tracker_config_yaml");
  fs::copy_file(src / "config" / "tracker.yaml", cfg / "tracker.yaml", fs::copy_options::overwrite_existing);
  text(cfg / "small.yaml", "mode: fixed\nfixed_hz: 20\nsensor: avia\nstreams:\n  hf: {min_points: 5}\n");

  // Motion-capture CSV: both formats, sampled from a simulated flight.
  const fs::path csv = dir("trajectory_csv");
  {
    const Trajectory traj = make_line({3, 0, 1}, {4, 0.5, 1.2}, 1.0, 0.3);
    std::ostringstream plain, ros;
    plain << "t,x,y,z\n";
    ros << "rosbagTimestamp,header,seq,stamp,secs,nsecs,frame_id,pose,position,x,y,z,orientation,x,y,z,w\n";
    for (int i = 0; i < 30; ++i) {
      const double t = 0.01 * i;
      const Eigen::Vector3d p = traj.position(t);
      plain << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f}\n", t, p.x(), p.y(), p.z());
      const std::int64_t ns = 1700000000000000000 + static_cast<std::int64_t>(t * 1e9) + (i == 7 ? 9000000 : 0);
      ros << fmt::format("{},,{},,{},{},\"world\",,,{:.4f},{:.4f},{:.4f},,0,0,0,1\n", ns, 100 + i, ns / 1000000000,
                         ns % 1000000000, p.x(), p.y(), p.z());
    }
    text(csv / "plain.csv", plain.str());
    text(csv / "rosbag.csv", ros.str());
  }

  // ROS messages: a CustomMsg and two PointCloud2 layouts (livox_ros_driver2, Velodyne-like).
  bytes(dir("custom_msg") / "custom.bin", encode_custom_msg(std::span(pts).first(20), "livox_frame", 7));
  const fs::path pc2 = dir("point_cloud2");
  bytes(pc2 / "driver2.bin", serialize_cloud(make_driver2_cloud(std::span(pts).first(20), "livox_frame", 3)));
  {
    PointCloud2Msg m;
    m.stamp = kTimeBase;
    m.frame_id = "velodyne";
    m.fields = {{"x", 0, PointFieldType::float32, 1},    {"y", 4, PointFieldType::float32, 1},
                {"z", 8, PointFieldType::float32, 1},    {"intensity", 12, PointFieldType::float32, 1},
                {"ring", 16, PointFieldType::uint16, 1}, {"time", 18, PointFieldType::float32, 1}};
    m.point_step = 22;
    m.width = 10;
    m.row_step = m.point_step * m.width;
    m.data.resize(m.row_step);
    for (std::uint32_t i = 0; i < m.width; ++i) {
      const float v[4] = {pts[i].xyz.x(), pts[i].xyz.y(), pts[i].xyz.z(), pts[i].intensity};
      const std::uint16_t ring = pts[i].line;
      const float t = 1e-5f * static_cast<float>(i);
      std::memcpy(&m.data[i * m.point_step], v, sizeof(v));
      std::memcpy(&m.data[i * m.point_step + 16], &ring, 2);
      std::memcpy(&m.data[i * m.point_step + 18], &t, 4);
    }
    bytes(pc2 / "velodyne.bin", serialize_cloud(m));
  }

#ifdef MAVTRACK_HAVE_ROS
  // Bags: both point-cloud formats with the recording info, and one cut (no index).
  const fs::path bag = dir("bag");
  for (auto format : {BagCloudFormat::driver2, BagCloudFormat::custommsg}) {
    BagWriterOptions o;
    o.format = format;
    o.message_period_s = 0.00005;
    BagRecordingWriter w(bag / (format == BagCloudFormat::driver2 ? "driver2.bag" : "custommsg.bag"), o,
                         {SensorModel::horizon, pose});
    w.write(std::span(pts).first(12));
    w.close();
  }
  cut(bag / "driver2.bag", bag / "cut.bag", 0.8);
#endif
  return 0;
}
