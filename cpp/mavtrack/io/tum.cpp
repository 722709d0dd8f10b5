#include "mavtrack/io/tum.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "mavtrack/core/error.hpp"

namespace mavtrack {

void check_written(std::ofstream& out, const std::filesystem::path& path, std::streamoff& good) {
  if (out.flush()) {
    good = out.tellp();
    return;
  }
  const int e = errno;
  out.close();
  std::error_code ec;
  std::filesystem::resize_file(path, static_cast<std::uintmax_t>(std::max<std::streamoff>(good, 0)), ec);
  throw InputError(fmt::format("{}: write failed ({})", path.string(), e ? std::strerror(e) : "stream error"));
}

TumWriter::TumWriter(const std::filesystem::path& path) : path_(path), out_(path) {
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
}

TumWriter::~TumWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; close() explicitly to see errors
  }
}

void TumWriter::put(const TumPose& pose) {
  out_ << fmt::format("{:.9f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", pose.t, pose.p.x(), pose.p.y(),
                      pose.p.z(), pose.q.x(), pose.q.y(), pose.q.z(), pose.q.w());
  check_written(out_, path_, good_);
}

void TumWriter::write(const TumPose& pose) {
  if (held_ && held_->t != pose.t) put(*held_);
  held_ = pose;
}

void TumWriter::comment(const std::string& text) {
  close();
  out_ << "# " << text << "\n";
  check_written(out_, path_, good_);
}

void TumWriter::close() {
  if (!held_) return;
  const TumPose pose = *held_;
  held_.reset();
  put(pose);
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
  out.close();
}

std::vector<TumPose> read_tum(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::vector<TumPose> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    TumPose p;
    double qx, qy, qz, qw;
    if (!(ss >> p.t >> p.p.x() >> p.p.y() >> p.p.z() >> qx >> qy >> qz >> qw))
      throw InputError(fmt::format("{}:{}: expected 8 numbers 't x y z qx qy qz qw'", path.string(), n));
    p.q = Eigen::Quaterniond(qw, qx, qy, qz);
    poses.push_back(p);
  }
  return poses;
}

}  // namespace mavtrack
