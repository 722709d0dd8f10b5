#include "mavtrack/tracker/tracker_config.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace mavtrack {
namespace {

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Checks {
 public:
  std::vector<ConfigViolation> out;

  void add(std::string key, std::string problem) { out.push_back({std::move(key), std::move(problem)}); }
  void positive(const std::string& key, double v) {
    if (!(v > 0 && std::isfinite(v))) add(key, "must be positive, got " + str(v));
  }
  void non_negative(const std::string& key, double v) {
    if (!(v >= 0)) add(key, "must not be negative, got " + str(v));
  }
  void fraction(const std::string& key, double v) {
    if (!(v > 0 && v <= 1)) add(key, "must lie in (0, 1], got " + str(v));
  }
  void in_range(const std::string& key, double v, double lo, double hi, const std::string& what) {
    if (!(v >= lo && v <= hi)) add(key, what + " must lie in " + str(lo) + ".." + str(hi) + ", got " + str(v));
  }
  void count(const std::string& key, int v) {
    if (v < 1) add(key, "expected a positive integer, got " + std::to_string(v));
  }
  void finite(const std::string& key, double v) {
    if (!std::isfinite(v)) add(key, "expected a finite number, got " + str(v));
  }
};

void check_stream(Checks& c, const std::string& key, const StreamLimits& s) {
  c.positive(key + ".min_integration_s", s.min_integration_s);
  c.positive(key + ".max_integration_s", s.max_integration_s);
  c.count(key + ".min_points", s.min_points);
  if (s.min_integration_s > s.max_integration_s)
    c.add(key, "min_integration_s (" + str(s.min_integration_s) + ") exceeds max_integration_s (" +
                   str(s.max_integration_s) + ")");
}

void check_target_and_sensor(Checks& c, const TrackerConfig& t) {
  if (!t.target.size.allFinite() || (t.target.size.array() <= 0).any())
    c.add("target.size", "all sizes must be positive");
  // The density model, gates and voxel grids assume a MAV, not a building.
  else if ((t.target.size.array() > 10.0).any())
    c.add("target.size", "a MAV larger than 10 m");
  c.fraction("target.reflectivity", t.target.reflectivity);
  c.fraction("target.fill", t.target.fill);
  if (!t.sensor.pose.position.allFinite()) c.add("sensor.position", "expected finite numbers");
  c.finite("sensor.roll_deg", t.sensor.pose.roll);
  c.finite("sensor.pitch_deg", t.sensor.pose.pitch);
  c.finite("sensor.yaw_deg", t.sensor.pose.yaw);
  if (t.sensor.range_noise) c.positive("sensor.range_noise", *t.sensor.range_noise);
  if (t.sensor.ground_z) c.finite("sensor.ground_z", *t.sensor.ground_z);
  c.in_range("sensor.ground_survey_s", t.sensor.ground_survey_s, 0.0, 10.0, "survey time (s)");
}

void check_streams(Checks& c, const TrackerConfig& t) {
  c.positive("fixed_hz", t.fixed_hz);
  const StreamsConfig& s = t.streams;
  check_stream(c, "streams.hf", s.hf);
  check_stream(c, "streams.mf", s.mf);
  c.in_range("streams.lf_window_s", s.lf_window_s, 1.0, 5.0, "LF window (s)");
  c.positive("streams.lf_period_s", s.lf_period_s);
  if (!(s.density_safety >= 1)) c.add("streams.density_safety", "must be at least 1, got " + str(s.density_safety));
  c.positive("streams.blur_fraction", s.blur_fraction);
  if (s.hf.max_integration_s > s.mf.max_integration_s)
    c.add("streams", "hf.max_integration_s exceeds mf.max_integration_s");
}

void check_extraction_fusion_track(Checks& c, const TrackerConfig& t) {
  const ExtractionConfig& e = t.extraction;
  c.positive("extraction.gate_sigma", e.gate_sigma);
  c.non_negative("extraction.gate_margin", e.gate_margin);
  c.positive("extraction.gate_max_radius", e.gate_max_radius);
  c.count("extraction.min_cluster_points", e.min_cluster_points);
  c.positive("extraction.nis_gate", e.nis_gate);
  c.non_negative("extraction.ground_margin_sigma", e.ground_margin_sigma);
  const FusionConfig& f = t.fusion;
  c.positive("fusion.accel_psd", f.accel_psd);
  c.non_negative("fusion.measurement_floor", f.measurement_floor);
  c.non_negative("fusion.fixed_lag_s", f.fixed_lag_s);
  c.positive("fusion.initial_pos_sigma", f.initial_pos_sigma);
  c.positive("fusion.initial_vel_sigma", f.initial_vel_sigma);
  const TrackConfig& k = t.track;
  c.positive("track.coast_after_s", k.coast_after_s);
  c.positive("track.lost_after_s", k.lost_after_s);
  c.positive("track.lost_pos_sigma", k.lost_pos_sigma);
  c.positive("track.max_speed", k.max_speed);
  c.positive("track.max_accel", k.max_accel);
  if (k.coast_after_s > k.lost_after_s) c.add("track", "coast_after_s exceeds lost_after_s");
}

void check_validator_and_fov(Checks& c, const TrackerConfig& t) {
  const ValidatorConfig& v = t.validator;
  c.positive("validator.voxel_size", v.voxel_size);
  c.non_negative("validator.corridor_margin", v.corridor_margin);
  c.fraction("validator.iou_threshold", v.iou_threshold);
  c.positive("validator.dimension_tolerance", v.dimension_tolerance);
  c.count("validator.min_states", v.min_states);
  c.non_negative("validator.min_expected", v.min_expected);
  c.count("validator.min_dimension_points", v.min_dimension_points);
  c.in_range("validator.demote_after", v.demote_after, 0, 1e6, "count (0: never)");
  const FovControllerConfig& f = t.fov;
  c.positive("fov.max_rate", f.max_rate);
  c.positive("fov.max_accel", f.max_accel);
  c.non_negative("fov.margin_deg", f.margin_deg);
  c.positive("fov.gain", f.gain);
  c.non_negative("fov.lookahead_s", f.lookahead_s);
  c.non_negative("fov.deadband_deg", f.deadband_deg);
}

void check_background_and_acquisition(Checks& c, const TrackerConfig& t) {
  const BackgroundConfig& b = t.background;
  c.positive("background.cell_deg", b.cell_deg);
  c.finite("background.min_el_deg", b.min_el_deg);
  c.finite("background.max_el_deg", b.max_el_deg);
  if (!(b.min_el_deg < b.max_el_deg)) c.add("background", "min_el_deg must be below max_el_deg");
  c.non_negative("background.learn_margin", b.learn_margin);
  c.non_negative("background.exclusion", b.exclusion);
  c.positive("background.forget_s", b.forget_s);
  c.non_negative("background.min_static_s", b.min_static_s);
  c.non_negative("background.range_tolerance", b.range_tolerance);
  c.non_negative("background.mixed_depth", b.mixed_depth);
  const AcquisitionConfig& a = t.acquisition;
  c.positive("acquisition.window_s", a.window_s);
  c.positive("acquisition.max_range", a.max_range);
  c.count("acquisition.min_points", a.min_points);
  c.non_negative("acquisition.size_tolerance", a.size_tolerance);
  c.positive("acquisition.max_count_ratio", a.max_count_ratio);
  c.count("acquisition.confirm_detections", a.confirm_detections);
  c.non_negative("acquisition.min_travel", a.min_travel);
  c.positive("acquisition.max_residual", a.max_residual);
  c.positive("acquisition.max_gap_s", a.max_gap_s);
  const InputConfig& i = t.input;
  c.in_range("input.reorder_window_s", i.reorder_window_s, 0.0, 1.0, "window (s)");
  c.count("input.confirm_points", i.confirm_points);
  c.in_range("input.max_rejected_fraction", i.max_rejected_fraction, 0.0, 1.0, "fraction");
}

}  // namespace

std::vector<ConfigViolation> validate(const TrackerConfig& config) {
  Checks c;
  check_target_and_sensor(c, config);
  check_streams(c, config);
  check_extraction_fusion_track(c, config);
  check_validator_and_fov(c, config);
  check_background_and_acquisition(c, config);
  return std::move(c.out);
}

std::string describe(const std::vector<ConfigViolation>& violations) {
  std::string out;
  for (const ConfigViolation& v : violations) out += (out.empty() ? "" : "; ") + v.key + ": " + v.problem;
  return out;
}

std::optional<std::pair<TrackerMode, double>> parse_mode(std::string_view text) {
  if (text == "adaptive") return std::pair{TrackerMode::adaptive, TrackerConfig{}.fixed_hz};
  constexpr std::string_view prefix = "fixed:";
  if (!text.starts_with(prefix)) return std::nullopt;
  const std::string_view rate = text.substr(prefix.size());
  double hz = 0;
  const auto [end, ec] = std::from_chars(rate.data(), rate.data() + rate.size(), hz);
  if (ec != std::errc() || end != rate.data() + rate.size() || !(hz > 0 && hz <= 1000)) return std::nullopt;
  return std::pair{TrackerMode::fixed, hz};
}

}  // namespace mavtrack
