#include "options.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <sstream>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/scan_table.hpp"
#include "mavtrack/io/svg_plot.hpp"
#include "mavtrack/io/track_output.hpp"
#include "mavtrack/io/tracker_config_yaml.hpp"
#include "mavtrack/io/tum.hpp"

namespace mavtrack::cli {

TrackerConfig make_config(const std::string& config_file, const std::string& mode) {
  TrackerConfig cfg = make_config_mode(config_file.empty() ? TrackerConfig{} : load_tracker_config(config_file), mode);
  if (const auto bad = validate(cfg); !bad.empty()) throw InputError("tracker configuration: " + describe(bad));
  return cfg;
}

TrackerConfig make_config_mode(TrackerConfig cfg, const std::string& mode) {
  if (mode.empty()) return cfg;
  const auto parsed = parse_mode(mode);
  if (!parsed)
    throw InputError(fmt::format("--mode '{}': expected 'adaptive' or 'fixed:HZ' with 0 < HZ <= 1000", mode));
  cfg.mode = parsed->first;
  if (cfg.mode == TrackerMode::fixed) cfg.fixed_hz = parsed->second;
  return cfg;
}

void use_scan_table(Scenario& scenario, const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(fmt::format("--pattern: file not found: {}", path));
  scenario.sensor.pattern_table = load_scan_table(path);
  scenario.sensor.pattern_file = path;
}

Eigen::Vector3d parse_vector3(const std::string& text, const std::string& option) {
  std::array<double, 3> v{};
  std::size_t pos = 0;
  const auto trim = [](std::string s) {  // "3, 0, 1.2" as well as "3,0,1.2"
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
    return s;
  };
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) break;
    const std::string part = trim(text.substr(pos, end - pos));
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v[k]);
    if (ec != std::errc() || ptr != part.data() + part.size() || part.empty() || !std::isfinite(v[k]))
      throw InputError(fmt::format("{} '{}': expected three numbers X,Y,Z in metres", option, text));
    pos = end + 1;
    if (k == 2) return {v[0], v[1], v[2]};
  }
  throw InputError(fmt::format("{} '{}': expected three numbers X,Y,Z in metres", option, text));
}

void make_output_dir(const std::filesystem::path& dir, const std::vector<std::string>& outputs) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(fmt::format("{}: cannot create output directory ({})", dir.string(), ec.message()));
  // A fresh set of outputs: none of a previous run's stays beside the new ones.
  for (const std::string& name : outputs) {
    const std::filesystem::path f = dir / name;
    if (std::filesystem::is_directory(std::filesystem::symlink_status(f, ec)))
      throw InputError(fmt::format("{}: is a directory; the output file of that name cannot be written", f.string()));
    // Only a previous run's regular file goes: a pipe or a device the user put there is written.
    const std::filesystem::file_status st = std::filesystem::symlink_status(f, ec);
    if (!std::filesystem::is_regular_file(st) && !std::filesystem::is_symlink(st)) continue;
    std::filesystem::remove(f, ec);
    if (ec) throw InputError(fmt::format("{}: cannot remove the previous run's file ({})", f.string(), ec.message()));
  }
}

void write_run_outputs(const EvalResult& r, const Scenario& scenario, const std::filesystem::path& dir) {
  std::vector<std::string> outputs = TrackWriter::file_names();
  outputs.insert(outputs.end(), {"trajectory_smoothed.tum", "ground_truth.tum", "trajectory.svg", "error.svg"});
  make_output_dir(dir, outputs);
  {
    TrackWriter writer(dir);
    std::size_t next = 0;  // demotions in time order, as `track` writes them
    for (const Estimate& e : r.estimates) {
      for (; next < r.demotions.size() && r.demotions[next].t <= e.t; ++next) writer.write(r.demotions[next]);
      writer.write(e);
    }
    for (; next < r.demotions.size(); ++next) writer.write(r.demotions[next]);
    for (const ValidationResult& v : r.validations) writer.write(v);
    writer.close();
  }
  write_track_tum(r.smoothed, dir / "trajectory_smoothed.tum");
  const Trajectory& truth = scenario.target.trajectory;
  write_ground_truth_tum(truth, 0.0, scenario.duration, 100.0, dir / "ground_truth.tum");

  // Top view: truth vs estimate (lost stretches break the line); and error over time.
  PlotSeries gt, est, err, serr;
  gt.label = "ground truth";
  gt.color = "#222";
  est.label = "estimate";
  est.color = "#d62728";
  err.label = "position error";
  err.color = "#d62728";
  serr.label = "smoothed offline";
  serr.color = "#1f77b4";
  for (double t = 0; t <= scenario.duration; t += 0.02) {
    const bool ok = truth.available(t);
    gt.x.push_back(ok ? truth.position(t).x() : NAN);
    gt.y.push_back(ok ? truth.position(t).y() : NAN);
  }
  for (const Estimate& e : r.estimates) {
    const bool ok = e.status != TrackStatus::lost;
    est.x.push_back(ok ? e.p.x() : NAN);
    est.y.push_back(ok ? e.p.y() : NAN);
    const double t = ns_to_s(e.t);
    err.x.push_back(t);
    err.y.push_back(ok && truth.available(t) ? 100.0 * (e.p - truth.position(t)).norm() : NAN);
  }
  for (const Estimate& e : r.smoothed) {
    const double t = ns_to_s(e.t);
    serr.x.push_back(t);
    serr.y.push_back(e.status != TrackStatus::lost && truth.available(t) ? 100.0 * (e.p - truth.position(t)).norm()
                                                                         : NAN);
  }
  est.width = 1.2;
  Plot top;
  top.title = "Trajectory (top view)";
  top.x_label = "x (m)";
  top.y_label = "y (m)";
  top.series = {gt, est};
  top.equal_aspect = true;
  top.height = 480;
  write_svg(top, dir / "trajectory.svg");
  Plot e;
  e.title = "Position error";
  e.x_label = "time (s)";
  e.y_label = "error (cm)";
  e.series = {err, serr};
  e.y_min = 0;
  write_svg(e, dir / "error.svg");
}

void print_eval_table(const EvalResult& r, double duration_s) {
  std::array<int, 3> per_stream{};  // hf, mf, lf (the LF stream validates, it emits no estimates)
  for (const Estimate& e : r.estimates)
    if (e.status != TrackStatus::lost) ++per_stream[static_cast<int>(e.stream)];
  int valid = 0;
  for (const ValidationResult& v : r.validations) valid += v.valid;
  const Metrics& m = r.metrics;
  fmt::print("  ATE RMSE            {:8.3f} m\n", m.ate_rmse_m);
  fmt::print("  max error           {:8.3f} m\n", m.max_error_m);
  fmt::print("  smoothed (offline)  {:8.3f} m ATE RMSE, {:.3f} m max error, persistence {:.3f}\n",
             r.smoothed_metrics.ate_rmse_m, r.smoothed_metrics.max_error_m, r.smoothed_metrics.persistence);
  fmt::print("  persistence         {:8.3f}   (ground truth {:.1f} s, {} loss(es))\n", m.persistence, m.gt_duration_s,
             m.track_losses);
  fmt::print("  estimates           HF {:.1f} Hz, MF {:.1f} Hz\n", per_stream[0] / duration_s,
             per_stream[1] / duration_s);
  fmt::print("  LF validation       {}/{} windows passed\n", valid, r.validations.size());
  if (!r.ground)
    fmt::print("  ground              none in view: estimated around the MAV\n");
  else if (r.ground->inliers == 0)
    fmt::print("  ground              given, z = {:.3f} m\n", r.ground->height);
  else
    fmt::print("  ground              estimated, z = {:.3f} m under the sensor, tilt {:.2f} deg ({} returns)\n",
               r.ground->height, r.ground->tilt_deg(), r.ground->inliers);
  const ReturnBound& b = r.return_bound;
  fmt::print("  returns on the MAV  {}  (longest gap {:.2f} s; constant-velocity oracle persistence {:.3f})\n",
             b.returns, b.longest_gap_s, b.oracle_persistence);
  fmt::print("  points processed    {}  in {:.2f} s of tracker time ({:.1f} M points/s)\n", r.stats.points_processed,
             r.stats.processing_s,
             r.stats.processing_s > 0 ? 1e-6 * r.stats.points_processed / r.stats.processing_s : 0.0);
}

}  // namespace mavtrack::cli
