// Motion-capture trajectory files: the ROS-bag CSV export of a geometry_msgs/PoseStamped topic
// (header "rosbagTimestamp,...,x,y,z", time stamps in nanoseconds) and plain "t,x,y,z" (seconds).
// The format is detected from the header line; columns are found by name.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/trajectory.hpp"

namespace mavtrack {

enum class TrajectoryCsvFormat {
  rosbag_ns,  ///< rosbagTimestamp (ns) plus x, y, z columns
  plain_s,    ///< t (seconds), x, y, z
};

/// Raw samples as stored in the file, in file order (no cleaning, no sorting).
struct MocapSamples {
  TrajectoryCsvFormat format = TrajectoryCsvFormat::plain_s;
  /// Absolute time of `t == 0`: the first sample's time stamp for rosbag_ns files (so that the
  /// seconds keep full precision), 0 for plain_s files.
  TimeNs time_base_ns = 0;
  std::vector<double> t;           ///< seconds since time_base_ns
  std::vector<Eigen::Vector3d> p;  ///< metres
  /// Message sequence numbers (the `seq` column of rosbag_ns files; empty otherwise).
  std::vector<std::int64_t> seq;

  double span() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

/// Parses CSV text; `source_name` names the input in error messages. Throws InputError naming
/// the source and line for an empty input, missing columns, short rows or non-numeric cells.
MocapSamples parse_trajectory_csv(std::istream& in, const std::string& source_name);
/// Reads a trajectory CSV file (see parse_trajectory_csv).
MocapSamples read_trajectory_csv(const std::filesystem::path& path);
/// Undoes the recorder's batching of rosbag time stamps. After a stall the recorder stamps a
/// backlog of messages within microseconds, although they were published one period apart. A
/// stamp is an upper bound of the publication time, and messages `k` sequence numbers apart
/// were published at least `k` periods apart; walking backwards from the last sample,
/// t[i] = min(t[i], t[i+1] - (seq[i+1] - seq[i]) * period) restores the spacing, with
/// `period` = 0.97 x the median spacing of consecutive messages (conservative: a normally
/// stamped sample is never moved). No-op without sequence numbers.
MocapSamples restore_sequence_times(MocapSamples samples);
/// Reads a file, restores the sequence times and cleans it with make_from_mocap (result starts
/// at t = 0).
Trajectory load_mocap_trajectory(const std::filesystem::path& path, const MocapCleaning& cleaning = {});

}  // namespace mavtrack
