// TUM trajectory format: one line per pose, "t x y z qx qy qz qw", time in seconds.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <optional>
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

/// Writes poses line by line, flushing each so that an interrupted run keeps what it wrote. TUM
/// readers expect strictly increasing times: a pose at the time of the one before replaces it
/// (one state per time, the latest), so each pose is written once a later time, a comment or
/// close() comes. A failed write throws InputError naming the file.
class TumWriter {
 public:
  explicit TumWriter(const std::filesystem::path& path);
  ~TumWriter();
  TumWriter(const TumWriter&) = delete;
  TumWriter& operator=(const TumWriter&) = delete;
  void write(const TumPose& pose);
  /// A "# text" line (TUM readers skip them).
  void comment(const std::string& text);
  /// Writes the pose held back; the destructor does too, without reporting errors.
  void close();
  const std::filesystem::path& path() const { return path_; }

 private:
  void put(const TumPose& pose);
  std::filesystem::path path_;
  std::ofstream out_;
  std::streamoff good_ = 0;
  std::optional<TumPose> held_;
};

/// Flushes `out`, a file written record by record; on failure (a full disk) cuts the file back to
/// the end of its last complete record (`good`, updated on success) and throws InputError naming
/// `path`.
void check_written(std::ofstream& out, const std::filesystem::path& path, std::streamoff& good);

/// Reads a TUM file; throws InputError naming the file and line on malformed input.
std::vector<TumPose> read_tum(const std::filesystem::path& path);

/// Writes the ground truth sampled at `rate_hz` over [t_begin, t_end] seconds, heading as the
/// orientation; times where the truth is unavailable (gaps in the source data) are left out.
void write_ground_truth_tum(const Trajectory& truth, double t_begin, double t_end, double rate_hz,
                            const std::filesystem::path& path);

}  // namespace mavtrack
