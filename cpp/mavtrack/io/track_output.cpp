#include "mavtrack/io/track_output.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "mavtrack/core/error.hpp"
#include "mavtrack/eval/run.hpp"

namespace mavtrack {

std::string_view to_string(TrackStatus s) {
  switch (s) {
    case TrackStatus::tracking: return "tracking";
    case TrackStatus::coasting: return "coasting";
    case TrackStatus::lost: return "lost";
  }
  return "unknown";
}

std::string_view to_string(StreamId s) {
  switch (s) {
    case StreamId::hf: return "hf";
    case StreamId::mf: return "mf";
    case StreamId::lf: return "lf";
  }
  return "unknown";
}

TrackWriter::TrackWriter(const std::filesystem::path& dir)
    : tum_(dir / "trajectory.tum"),
      csv_(dir / "estimates.csv"),
      validations_(dir / "validations.csv"),
      csv_path_(dir / "estimates.csv"),
      validations_path_(dir / "validations.csv") {
  if (!csv_) throw InputError(fmt::format("{}: cannot open for writing", csv_path_.string()));
  if (!validations_) throw InputError(fmt::format("{}: cannot open for writing", validations_path_.string()));
  csv_ << "t,x,y,z,vx,vy,vz,sigma,stream,points,integration_s,status,confidence,failed_validations\n";
  validations_
      << "t_begin,t_end,iou,dimensions_ok,oversized,valid,observed_voxels,expected_voxels,extent_x,extent_y,extent_z,"
         "observed_points,expected_points,allowed_x,allowed_y\n";
  check_written(csv_, csv_path_, csv_good_);
  check_written(validations_, validations_path_, validations_good_);
}

void TrackWriter::write(const Estimate& e) {
  if (e.status != TrackStatus::lost) tum_.write(TumPose{ns_to_s(e.t), e.p, Eigen::Quaterniond::Identity()});
  csv_ << fmt::format("{:.9f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f},{:.5f},{:.5f},{},{},{:.4f},{},{:.3f},{}\n",
                      ns_to_s(e.t), e.p.x(), e.p.y(), e.p.z(), e.v.x(), e.v.y(), e.v.z(), e.sigma, to_string(e.stream),
                      e.points, e.integration_s, to_string(e.status), e.confidence, e.failed_validations);
  check_written(csv_, csv_path_, csv_good_);
}

void TrackWriter::write(const ValidationResult& v) {
  validations_ << fmt::format("{:.6f},{:.6f},{:.4f},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{},{:.2f},{:.4f},{:.4f}\n",
                              ns_to_s(v.t_begin), ns_to_s(v.t_end), v.iou, v.dimensions_ok ? 1 : 0, v.oversized ? 1 : 0,
                              v.valid ? 1 : 0, v.observed_voxels, v.expected_voxels, v.observed_extent.x(),
                              v.observed_extent.y(), v.observed_extent.z(), v.observed_points, v.expected_points,
                              v.allowed_extent.x(), v.allowed_extent.y());
  check_written(validations_, validations_path_, validations_good_);
}

void TrackWriter::write(const Demotion& d) {
  tum_.comment(fmt::format(
      "demoted at {:.6f}: the LF validation found the cloud larger than the MAV in {} windows in a row since {:.6f}",
      ns_to_s(d.t), d.failed, ns_to_s(d.since)));
}

nlohmann::json demotions_json(const std::vector<Demotion>& demotions) {
  nlohmann::json j = nlohmann::json::array();
  for (const Demotion& d : demotions)
    j.push_back({{"t", ns_to_s(d.t)},
                 {"since", ns_to_s(d.since)},
                 {"failed", d.failed},
                 {"x", d.p.x()},
                 {"y", d.p.y()},
                 {"z", d.p.z()}});
  return j;
}

nlohmann::json input_json(const InputReport& input) {
  nlohmann::json rejected = nlohmann::json::object();
  for (int r = 0; r < kRejectReasons; ++r)
    rejected[std::string(to_string(static_cast<RejectReason>(r)))] = input.counts.rejected[r];
  nlohmann::json resets = nlohmann::json::array();
  for (const ClockReset& c : input.resets)
    resets.push_back({{"last_t", ns_to_s(c.last_t)}, {"first_t", ns_to_s(c.first_t)}});
  return {{"points_read", input.counts.read},    {"points_processed", input.counts.passed},
          {"points_rejected", rejected},         {"points_reordered", input.counts.reordered},
          {"clock_resets", input.resets.size()}, {"clock_reset_list", resets}};
}

std::string input_summary(const InputReport& input) {
  std::string s;
  if (input.counts.rejected_total() > 0) {
    std::string reasons;
    for (int r = 0; r < kRejectReasons; ++r)
      if (input.counts.rejected[r] > 0)
        reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", to_string(static_cast<RejectReason>(r)),
                               input.counts.rejected[r]);
    s = fmt::format("{} of {} points rejected ({})", input.counts.rejected_total(), input.counts.read, reasons);
  }
  if (!input.resets.empty()) {
    s += fmt::format("{}{} clock reset{}:", s.empty() ? "" : "; ", input.resets.size(),
                     input.resets.size() == 1 ? "" : "s");
    constexpr std::size_t kListed = 3;
    for (std::size_t i = 0; i < std::min(input.resets.size(), kListed); ++i)
      s += fmt::format(" {:.6f} s back to {:.6f} s", ns_to_s(input.resets[i].last_t), ns_to_s(input.resets[i].first_t));
    if (input.resets.size() > kListed) s += fmt::format(" ... (summary.json lists all)");
  }
  return s;
}

void write_track_tum(const std::vector<Estimate>& estimates, const std::filesystem::path& path) {
  TumWriter tum(path);
  for (const Estimate& e : estimates)
    if (e.status != TrackStatus::lost) tum.write(TumPose{ns_to_s(e.t), e.p, Eigen::Quaterniond::Identity()});
  tum.close();
}

nlohmann::json ground_json(const std::optional<GroundPlane>& plane) {
  if (!plane) return {{"source", "local"}};
  nlohmann::json j = {{"source", plane->inliers > 0 ? "estimated" : "given"},
                      {"height_m", plane->height},
                      {"slope_x", plane->slope_x},
                      {"slope_y", plane->slope_y},
                      {"tilt_deg", plane->tilt_deg()}};
  if (plane->inliers > 0) {
    j["inliers"] = plane->inliers;
    j["rms_m"] = plane->rms_m;
    j["extent_m"] = plane->extent_m;
  }
  return j;
}

nlohmann::json metrics_json(const EvalResult& r) {
  const Metrics& m = r.metrics;
  nlohmann::json j = {{"ate_rmse_m", m.ate_rmse_m},
                      {"max_error_m", m.max_error_m},
                      {"mean_error_m", m.mean_error_m},
                      {"persistence", m.persistence},
                      {"track_losses", m.track_losses},
                      {"validated_fraction", r.validated_fraction},
                      {"gt_duration_s", m.gt_duration_s},
                      {"estimates", m.estimates},
                      {"first_lock_s", m.first_lock_s},
                      {"false_track_s", m.false_track_s},
                      {"smoothed_ate_rmse_m", r.smoothed_metrics.ate_rmse_m},
                      {"smoothed_max_error_m", r.smoothed_metrics.max_error_m},
                      {"smoothed_persistence", r.smoothed_metrics.persistence},
                      {"returns_on_mav", r.return_bound.returns},
                      {"longest_return_gap_s", r.return_bound.longest_gap_s},
                      {"oracle_persistence", r.return_bound.oracle_persistence},
                      {"points_processed", r.stats.points_processed},
                      {"processing_s", r.stats.processing_s},
                      {"total_s", r.stats.total_s},
                      {"ground", ground_json(r.ground)},
                      {"demotions", r.demotions.size()}};
  // The simulator's stream passes the input checks whole; the counts say so.
  j.update(input_json(r.stats.input));
  return j;
}

void write_json(const nlohmann::json& j, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  out << j.dump(2) << "\n";
  std::streamoff good = 0;
  check_written(out, path, good);
}

}  // namespace mavtrack
