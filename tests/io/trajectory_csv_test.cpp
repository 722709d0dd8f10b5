#include "mavtrack/io/trajectory_csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "mavtrack/core/error.hpp"

using namespace mavtrack;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

MocapSamples parse(const std::string& text) {
  std::istringstream in(text);
  return parse_trajectory_csv(in, "flight.csv");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

}  // namespace

TEST(TrajectoryCsv, ReadsRosbagExport) {
  const MocapSamples s = parse(
      "rosbagTimestamp,header,seq,stamp,secs,nsecs,frame_id,pose,position,x,y,z\r\n"
      "1690461928463467594,,812,,1690461928,463403815,\"\"\"world\"\"\",,,3.365217685699463,13.2004508,-0.021084\r\n"
      "1690461928473490210,,813,,1690461928,473439537,\"\"\"world\"\"\",,,3.4,13.3,-0.02\r\n"
      "1690461928473491000,,814,,1690461928,483439537,\"\"\"world\"\"\",,,3.5,13.4,-0.01\r\n");
  EXPECT_EQ(s.format, TrajectoryCsvFormat::rosbag_ns);
  EXPECT_EQ(s.time_base_ns, 1690461928463467594LL);
  ASSERT_EQ(s.t.size(), 3u);
  EXPECT_DOUBLE_EQ(s.t[0], 0.0);
  // Relative nanoseconds keep their full precision: 10022616 ns and 10023406 ns.
  EXPECT_DOUBLE_EQ(s.t[1], 10022616e-9);
  EXPECT_DOUBLE_EQ(s.t[2], 10023406e-9);
  EXPECT_DOUBLE_EQ(s.p[0].x(), 3.365217685699463);
  EXPECT_DOUBLE_EQ(s.p[0].z(), -0.021084);
  EXPECT_DOUBLE_EQ(s.p[2].y(), 13.4);
  EXPECT_EQ(s.seq, (std::vector<std::int64_t>{812, 813, 814}));
}

TEST(TrajectoryCsv, ReadsPlainSecondsAnyColumnOrder) {
  const MocapSamples s = parse("# exported flight\n\nz, t, x, y\n1.5, 0.0, 1, 2\n1.6, 0.5, 1.1, 2.1\n");
  EXPECT_EQ(s.format, TrajectoryCsvFormat::plain_s);
  EXPECT_EQ(s.time_base_ns, 0);
  ASSERT_EQ(s.t.size(), 2u);
  EXPECT_DOUBLE_EQ(s.t[1], 0.5);
  EXPECT_TRUE(s.p[1].isApprox(Eigen::Vector3d(1.1, 2.1, 1.6)));
  EXPECT_DOUBLE_EQ(s.span(), 0.5);
}

TEST(TrajectoryCsv, RestoresBatchedStamps) {
  MocapSamples s;
  s.seq = {10, 11, 12, 13, 14, 15, 16, 17};
  // A stall after seq 12: 13..16 arrive together at 0.061 s, then normal 10 ms spacing.
  s.t = {0.00, 0.01, 0.02, 0.06100, 0.06101, 0.06102, 0.06103, 0.07103};
  s.p.assign(8, Eigen::Vector3d::Zero());
  const MocapSamples r = restore_sequence_times(s);
  const double period = 0.97 * 0.01;
  EXPECT_DOUBLE_EQ(r.t[7], 0.07103);
  EXPECT_DOUBLE_EQ(r.t[6], 0.06103);
  EXPECT_NEAR(r.t[5], 0.06103 - period, 1e-12);
  EXPECT_NEAR(r.t[3], 0.06103 - 3 * period, 1e-12);
  // Normally stamped samples stay where they are.
  EXPECT_DOUBLE_EQ(r.t[2], 0.02);
  EXPECT_DOUBLE_EQ(r.t[0], 0.0);
  // Without sequence numbers nothing changes.
  MocapSamples plain = s;
  plain.seq.clear();
  EXPECT_EQ(restore_sequence_times(plain).t, s.t);
}

TEST(TrajectoryCsv, ErrorsNameFileAndLine) {
  EXPECT_THAT(error_of(""), AllOf(HasSubstr("flight.csv"), HasSubstr("empty")));
  EXPECT_THAT(error_of("t,x,y,z\n"), AllOf(HasSubstr("flight.csv"), HasSubstr("no samples")));
  EXPECT_THAT(error_of("t,x,y\n0,1,2\n"), AllOf(HasSubstr("flight.csv:1"), HasSubstr("z")));
  EXPECT_THAT(error_of("time,x,y,z\n0,1,2,3\n0.1,1,2\n"), AllOf(HasSubstr("flight.csv:3"), HasSubstr("cells")));
  EXPECT_THAT(error_of("t,x,y,z\n0,1,2,3\n0.1,1,2,3x\n"),
              AllOf(HasSubstr("flight.csv:3"), HasSubstr("column 'z'"), HasSubstr("3x")));
  EXPECT_THAT(error_of("rosbagTimestamp,x,y,z\n1.5e18,1,2,3\n"),
              AllOf(HasSubstr("flight.csv:2"), HasSubstr("rosbagTimestamp")));
  EXPECT_THAT(error_of("t,x,y,z\n0,nan,2,3\n"), HasSubstr("flight.csv:2"));
  EXPECT_THROW(read_trajectory_csv("/nonexistent/flight.csv"), InputError);
}

// The eight real flights: the cleaned trajectory must be physically plausible, mark the mocap
// holes and span the recording.
TEST(TrajectoryCsv, SharedFlightsCleanUp) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(MAVTRACK_SHARED_DIR) / "data" / "trajectories";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "shared reference data not found at " << dir;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    ++files;
    SCOPED_TRACE(entry.path().filename().string());
    const MocapSamples file = read_trajectory_csv(entry.path());
    EXPECT_EQ(file.format, TrajectoryCsvFormat::rosbag_ns);
    ASSERT_GT(file.t.size(), 1000u);
    ASSERT_EQ(file.seq.size(), file.t.size());
    const MocapSamples raw = restore_sequence_times(file);
    // Restoring only moves stamps earlier, and never by more than a recorder stall (0.3 s).
    for (std::size_t i = 0; i < raw.t.size(); ++i) {
      ASSERT_LE(raw.t[i], file.t[i]);
      ASSERT_GT(raw.t[i], file.t[i] - 0.3);
    }
    std::vector<double> ts = raw.t;
    std::sort(ts.begin(), ts.end());
    const Trajectory tr = load_mocap_trajectory(entry.path());
    EXPECT_DOUBLE_EQ(tr.start(), 0.0);
    EXPECT_NEAR(tr.duration(), ts.back() - ts.front(), 0.05);

    // No implied speed above 20 m/s between consecutive cleaned samples, nor anywhere in between.
    const std::vector<double>& st = tr.sample_times();
    double vmax = 0;
    for (std::size_t i = 1; i < st.size(); ++i)
      vmax = std::max(vmax, (tr.position(st[i]) - tr.position(st[i - 1])).norm() / (st[i] - st[i - 1]));
    for (double t = 0; t < tr.end(); t += 0.005) vmax = std::max(vmax, tr.velocity(t).norm());
    EXPECT_LT(vmax, 20.0);

    // Every hole longer than 0.5 s in the raw stamps is marked unavailable, shorter ones are not.
    const double t0 = ts.front();
    std::size_t long_holes = 0;
    for (std::size_t i = 1; i < ts.size(); ++i) {
      const double a = ts[i - 1] - t0, b = ts[i] - t0;
      if (b - a > 0.5) {
        ++long_holes;
        EXPECT_FALSE(tr.available(0.5 * (a + b))) << "hole " << a << ".." << b;
      } else if (b - a > 0.1) {
        EXPECT_TRUE(tr.available(0.5 * (a + b))) << "short hole " << a << ".." << b;
      }
    }
    EXPECT_EQ(tr.gaps().size(), long_holes);
    // Standing on the ground before take-off: the cleaned start stays at the raw resting height.
    EXPECT_NEAR(tr.position(0.0).z(), raw.p.front().z(), 0.01);
  }
  EXPECT_EQ(files, 8);
}
