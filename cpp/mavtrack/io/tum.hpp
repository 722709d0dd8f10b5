// TUM trajectory format: one line per pose, "t x y z qx qy qz qw", time in seconds.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mavtrack/core/point.hpp"
#include "mavtrack/sim/trajectory.hpp"

namespace mavtrack {

struct TumPose {
  double t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

/// Writes poses line by line, flushing each so that an interrupted run keeps what it wrote.
class TumWriter {
 public:
  explicit TumWriter(const std::filesystem::path& path);
  void write(const TumPose& pose);
  /// A "# text" line (TUM readers skip them).
  void comment(const std::string& text);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

/// Writes the ground truth sampled at `rate_hz` over [t_begin, t_end] seconds, heading as the
/// orientation; times where the truth is unavailable (gaps in the source data) are left out.
void write_ground_truth_tum(const Trajectory& truth, double t_begin, double t_end, double rate_hz,
                            const std::filesystem::path& path);

}  // namespace mavtrack
