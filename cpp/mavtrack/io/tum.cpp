#include "mavtrack/io/tum.hpp"

#include <fmt/format.h>

#include <cmath>

#include "mavtrack/core/error.hpp"

namespace mavtrack {

TumWriter::TumWriter(const std::filesystem::path& path) : path_(path), out_(path) {
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
}

void TumWriter::write(const TumPose& pose) {
  out_ << fmt::format("{:.9f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", pose.t, pose.p.x(), pose.p.y(),
                      pose.p.z(), pose.q.x(), pose.q.y(), pose.q.z(), pose.q.w());
  out_.flush();
}

void TumWriter::comment(const std::string& text) {
  out_ << "# " << text << "\n";
  out_.flush();
}

void write_ground_truth_tum(const Trajectory& truth, double t_begin, double t_end, double rate_hz,
                            const std::filesystem::path& path) {
  TumWriter out(path);
  const auto n = static_cast<long>(std::floor((t_end - t_begin) * rate_hz + 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double t = t_begin + static_cast<double>(i) / rate_hz;
    if (!truth.available(t)) continue;
    out.write(
        TumPose{t, truth.position(t), Eigen::Quaterniond(Eigen::AngleAxisd(truth.yaw(t), Eigen::Vector3d::UnitZ()))});
  }
}

}  // namespace mavtrack
