#include "mavtrack/io/tracker_config_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/yaml_reader.hpp"

namespace mavtrack {
namespace {

/// The shared reader, remembering the line of every key for the errors validate() finds.
class Reader : public YamlReader {
 public:
  using YamlReader::map;
  using YamlReader::YamlReader;
  using Handler = std::function<void(const std::string&, const YAML::Node&, const std::string&)>;

  /// Calls `handle(key, value, path)` for each entry of mapping `n`, rejecting keys not in `allowed`.
  void map(const YAML::Node& n, const std::string& path, Keys allowed, const Handler& handle) const {
    for_each(n, path, allowed, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
      lines_[p] = v.Mark().line;
      handle(k, v, p);
    });
  }
  /// Throws every violation in one error, each with the line of its key where the file has it.
  void check(const TrackerConfig& c) const {
    std::string message;
    for (const ConfigViolation& v : validate(c)) {
      const auto line = lines_.find(v.key);
      if (!message.empty()) message += "\n";
      message += line != lines_.end() && line->second >= 0
                     ? fmt::format("{}:{}: {}: {}", source(), line->second + 1, v.key, v.problem)
                     : fmt::format("{}: {}: {}", source(), v.key, v.problem);
    }
    if (!message.empty()) throw InputError(message);
  }

 private:
  mutable std::map<std::string, int> lines_;
};

void read_stream(const Reader& r, const YAML::Node& n, const std::string& path, StreamLimits& s) {
  r.map(n, path, {"min_integration_s", "max_integration_s", "min_points"},
        [&](const std::string& k, const YAML::Node& v, const std::string& p) {
          if (k == "min_integration_s") s.min_integration_s = r.number(v, p);
          if (k == "max_integration_s") s.max_integration_s = r.number(v, p);
          if (k == "min_points") s.min_points = r.count(v, p);
        });
}

}  // namespace

TrackerConfig parse_tracker_config(const std::string& yaml_text, const std::string& source_name,
                                   const TrackerConfig& base) {
  TrackerConfig c = base;
  const Reader r(source_name);
  const YAML::Node root = r.load(yaml_text);
  if (root.IsNull()) return c;
  r.map(root, "",
        {"target", "sensor", "mode", "fixed_hz", "streams", "extraction", "fusion", "track", "validator", "fov",
         "background", "acquisition", "input"},
        [&](const std::string& key, const YAML::Node& n, const std::string& path) {
          if (key == "target") {
            r.map(n, path, {"size", "reflectivity", "fill"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "size") {
                      c.target.size = r.vec3(v, p);
                    }
                    if (k == "reflectivity") c.target.reflectivity = r.number(v, p);
                    if (k == "fill") c.target.fill = r.number(v, p);
                  });
          } else if (key == "sensor") {
            r.map(
                n, path,
                {"model", "position", "roll_deg", "pitch_deg", "yaw_deg", "range_noise", "ground_z", "ground_survey_s"},
                [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                  if (k == "model") {
                    const auto m = parse_sensor_model(r.string(v, p));
                    if (!m) r.fail(v, p, fmt::format("unknown sensor model '{}'", v.Scalar()));
                    c.sensor.model = *m;
                  }
                  if (k == "position") c.sensor.pose.position = r.vec3(v, p);
                  if (k == "roll_deg") c.sensor.pose.roll = deg_to_rad(r.number(v, p));
                  if (k == "pitch_deg") c.sensor.pose.pitch = deg_to_rad(r.number(v, p));
                  if (k == "yaw_deg") c.sensor.pose.yaw = deg_to_rad(r.number(v, p));
                  if (k == "range_noise") {
                    c.sensor.range_noise = r.optional_number(v, p);
                  }
                  if (k == "ground_z") c.sensor.ground_z = r.optional_number(v, p);
                  if (k == "ground_survey_s") c.sensor.ground_survey_s = r.number(v, p);
                });
          } else if (key == "mode") {
            const std::string m = r.string(n, path);
            if (m == "adaptive")
              c.mode = TrackerMode::adaptive;
            else if (m == "fixed")
              c.mode = TrackerMode::fixed;
            else
              r.fail(n, path, fmt::format("expected adaptive or fixed, got '{}'", m));
          } else if (key == "fixed_hz") {
            c.fixed_hz = r.number(n, path);
          } else if (key == "streams") {
            r.map(n, path, {"hf", "mf", "lf_window_s", "lf_period_s", "density_safety", "blur_fraction"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "hf") read_stream(r, v, p, c.streams.hf);
                    if (k == "mf") read_stream(r, v, p, c.streams.mf);
                    if (k == "lf_window_s") c.streams.lf_window_s = r.number(v, p);
                    if (k == "lf_period_s") c.streams.lf_period_s = r.number(v, p);
                    if (k == "density_safety") c.streams.density_safety = r.number(v, p);
                    if (k == "blur_fraction") c.streams.blur_fraction = r.number(v, p);
                  });
          } else if (key == "extraction") {
            r.map(n, path,
                  {"gate_sigma", "gate_margin", "gate_max_radius", "min_cluster_points", "nis_gate",
                   "motion_compensation", "surface_bias_correction", "ground_margin_sigma"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "gate_sigma") c.extraction.gate_sigma = r.number(v, p);
                    if (k == "gate_margin") c.extraction.gate_margin = r.number(v, p);
                    if (k == "gate_max_radius") c.extraction.gate_max_radius = r.number(v, p);
                    if (k == "min_cluster_points") c.extraction.min_cluster_points = r.count(v, p);
                    if (k == "nis_gate") c.extraction.nis_gate = r.number(v, p);
                    if (k == "motion_compensation") c.extraction.motion_compensation = r.boolean(v, p);
                    if (k == "surface_bias_correction") c.extraction.surface_bias_correction = r.boolean(v, p);
                    if (k == "ground_margin_sigma") c.extraction.ground_margin_sigma = r.number(v, p);
                  });
          } else if (key == "fusion") {
            r.map(n, path,
                  {"accel_psd", "measurement_floor", "flat_coverage", "fixed_lag_s", "initial_pos_sigma",
                   "initial_vel_sigma"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "accel_psd") c.fusion.accel_psd = r.number(v, p);
                    if (k == "measurement_floor") c.fusion.measurement_floor = r.number(v, p);
                    if (k == "flat_coverage") c.fusion.flat_coverage = r.boolean(v, p);
                    if (k == "fixed_lag_s") c.fusion.fixed_lag_s = r.number(v, p);
                    if (k == "initial_pos_sigma") c.fusion.initial_pos_sigma = r.number(v, p);
                    if (k == "initial_vel_sigma") c.fusion.initial_vel_sigma = r.number(v, p);
                  });
          } else if (key == "track") {
            r.map(n, path, {"coast_after_s", "lost_after_s", "lost_pos_sigma", "max_speed", "max_accel"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "coast_after_s") c.track.coast_after_s = r.number(v, p);
                    if (k == "lost_after_s") c.track.lost_after_s = r.number(v, p);
                    if (k == "lost_pos_sigma") c.track.lost_pos_sigma = r.number(v, p);
                    if (k == "max_speed") c.track.max_speed = r.number(v, p);
                    if (k == "max_accel") c.track.max_accel = r.number(v, p);
                  });
          } else if (key == "validator") {
            r.map(n, path,
                  {"voxel_size", "corridor_margin", "iou_threshold", "dimension_tolerance", "min_states",
                   "min_expected", "min_dimension_points", "demote_after"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "voxel_size") c.validator.voxel_size = r.number(v, p);
                    if (k == "corridor_margin") c.validator.corridor_margin = r.number(v, p);
                    if (k == "iou_threshold") c.validator.iou_threshold = r.number(v, p);
                    if (k == "dimension_tolerance") c.validator.dimension_tolerance = r.number(v, p);
                    if (k == "min_states") c.validator.min_states = r.count(v, p);
                    if (k == "min_expected") c.validator.min_expected = r.number(v, p);
                    if (k == "min_dimension_points") c.validator.min_dimension_points = r.count(v, p);
                    if (k == "demote_after") {
                      const double d = r.in_range(v, p, 0, 1e6, "count (0: never)");
                      if (d != std::floor(d)) r.fail(v, p, "must be a whole number");
                      c.validator.demote_after = static_cast<int>(d);
                    }
                  });
          } else if (key == "fov") {
            r.map(n, path, {"enabled", "max_rate", "max_accel", "margin_deg", "gain", "lookahead_s", "deadband_deg"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    if (k == "enabled") c.fov.enabled = r.boolean(v, p);
                    if (k == "max_rate") c.fov.max_rate = r.number(v, p);
                    if (k == "max_accel") c.fov.max_accel = r.number(v, p);
                    if (k == "margin_deg") c.fov.margin_deg = r.number(v, p);
                    if (k == "gain") c.fov.gain = r.number(v, p);
                    if (k == "lookahead_s") c.fov.lookahead_s = r.number(v, p);
                    if (k == "deadband_deg") c.fov.deadband_deg = r.number(v, p);
                  });
          } else if (key == "background") {
            r.map(n, path,
                  {"enabled", "cell_deg", "min_el_deg", "max_el_deg", "learn_margin", "exclusion", "forget_s",
                   "min_static_s", "range_tolerance", "mixed_depth", "mixed_correction"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    auto& b = c.background;
                    if (k == "enabled") b.enabled = r.boolean(v, p);
                    if (k == "cell_deg") b.cell_deg = r.number(v, p);
                    if (k == "min_el_deg") b.min_el_deg = r.number(v, p);
                    if (k == "max_el_deg") b.max_el_deg = r.number(v, p);
                    if (k == "learn_margin") b.learn_margin = r.number(v, p);
                    if (k == "exclusion") b.exclusion = r.number(v, p);
                    if (k == "forget_s") b.forget_s = r.number(v, p);
                    if (k == "min_static_s") b.min_static_s = r.number(v, p);
                    if (k == "range_tolerance") b.range_tolerance = r.number(v, p);
                    if (k == "mixed_depth") b.mixed_depth = r.number(v, p);
                    if (k == "mixed_correction") b.mixed_correction = r.boolean(v, p);
                  });
          } else if (key == "acquisition") {
            r.map(n, path,
                  {"window_s", "max_range", "min_points", "size_tolerance", "max_count_ratio", "confirm_detections",
                   "min_travel", "max_residual", "max_gap_s"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    auto& a = c.acquisition;
                    if (k == "window_s") a.window_s = r.number(v, p);
                    if (k == "max_range") a.max_range = r.number(v, p);
                    if (k == "min_points") a.min_points = r.count(v, p);
                    if (k == "size_tolerance") a.size_tolerance = r.number(v, p);
                    if (k == "max_count_ratio") a.max_count_ratio = r.number(v, p);
                    if (k == "confirm_detections") a.confirm_detections = r.count(v, p);
                    if (k == "min_travel") a.min_travel = r.number(v, p);
                    if (k == "max_residual") a.max_residual = r.number(v, p);
                    if (k == "max_gap_s") a.max_gap_s = r.number(v, p);
                  });
          } else if (key == "input") {
            r.map(n, path, {"reorder_window_s", "confirm_points", "max_rejected_fraction"},
                  [&](const std::string& k, const YAML::Node& v, const std::string& p) {
                    auto& in = c.input;
                    if (k == "reorder_window_s") in.reorder_window_s = r.number(v, p);
                    if (k == "confirm_points") in.confirm_points = r.count(v, p);
                    if (k == "max_rejected_fraction") in.max_rejected_fraction = r.number(v, p);
                  });
          }
        });
  r.check(c);
  return c;
}

TrackerConfig load_tracker_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open tracker configuration", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_tracker_config(ss.str(), path.string());
}

}  // namespace mavtrack
