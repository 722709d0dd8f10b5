#include "mavtrack/io/scenario_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/scan_table.hpp"
#include "mavtrack/io/trajectory_csv.hpp"
#include "mavtrack/io/yaml_reader.hpp"

namespace mavtrack {
namespace {

namespace fs = std::filesystem;

/// Walks the document; every accessor validates and reports errors with file, line and key path.
class Parser : public YamlReader {
 public:
  Parser(std::string source, fs::path base_dir) : YamlReader(std::move(source)), base_(std::move(base_dir)) {}

  double reflectivity(const YAML::Node& n, const std::string& path) const {
    return in_range(n, path, 0.0, 1.0, "reflectivity");
  }

  Scenario scenario(const YAML::Node& root) const {
    map(root, "(document)");
    check_keys(root, "", {"description", "seed", "duration", "sensor", "scene", "target", "trajectory", "distractors"});
    Scenario sc;
    if (const auto n = get(root, "description", "", false); n.IsDefined()) string(n, "description");
    if (const auto n = get(root, "seed", "", false); n.IsDefined()) sc.seed = unsigned_integer(n, "seed");
    sc.sensor = sensor(get(root, "sensor", "", true), "sensor");
    if (const auto n = get(root, "scene", "", false); n.IsDefined()) {
      sc.scene = scene(n, "scene");
      // The ground plane is opaque from both sides: a sensor under it would see nothing.
      if (sc.scene.ground_z && sc.sensor.pose.position.z() <= *sc.scene.ground_z)
        fail(get(root, "sensor", "", true), "sensor.position",
             fmt::format("the sensor (z = {}) must be above the ground (scene.ground_z = {})",
                         sc.sensor.pose.position.z(), *sc.scene.ground_z));
    }
    sc.target = object(get(root, "target", "", true), "target", {"tello", "box"}, nullptr);
    sc.target.trajectory = trajectory(get(root, "trajectory", "", true), "trajectory");
    if (const auto n = get(root, "distractors", "", false); n.IsDefined()) {
      if (!n.IsSequence()) fail(n, "distractors", fmt::format("expected a list, got {}", type_name(n)));
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string p = fmt::format("distractors[{}]", i);
        const YAML::Node traj = get(map(n[i], p), "trajectory", p, true);
        MovingObject d = object(n[i], p, {"person", "box", "tello"}, &traj);
        d.trajectory = trajectory(traj, join(p, "trajectory"));
        sc.distractors.push_back(std::move(d));
      }
    }
    if (const auto n = get(root, "duration", "", false); n.IsDefined()) {
      sc.duration = positive(n, "duration");
      // As long as a trajectory may be: an hour of a Livox sensor is a recording of ~25 GB.
      if (sc.duration > 3600.0) fail(n, "duration", fmt::format("longer than one hour (3600 s): {}", sc.duration));
    } else
      sc.duration = sc.target.trajectory.end();
    // Every object hovers at its first point before its flight starts and at its last point after
    // it ends, so that its ground truth is defined over the whole recording.
    sc.target.trajectory = hover_extend(sc.target.trajectory, sc.duration);
    for (auto& d : sc.distractors) d.trajectory = hover_extend(d.trajectory, sc.duration);
    return sc;
  }

 private:
  SensorSetup sensor(const YAML::Node& n, const std::string& path) const {
    map(n, path);
    check_keys(n, path, {"model", "pattern", "position", "rpy", "range_noise", "emit_no_returns", "return_mode"});
    SensorSetup s;
    const YAML::Node m = get(n, "model", path, true);
    const std::string name = string(m, join(path, "model"));
    const auto model = parse_sensor_model(name);
    if (!model) {
      std::vector<std::string> names;
      for (SensorModel sm : all_sensor_models()) names.emplace_back(to_string(sm));
      fail(m, join(path, "model"), fmt::format("unknown sensor model '{}' (known: {})", name, fmt::join(names, ", ")));
    }
    s.model = *model;
    if (const auto v = get(n, "pattern", path, false); v.IsDefined()) {
      // A Livox scan table replaces the model's built-in pattern.
      const fs::path file = base_ / string(v, join(path, "pattern"));
      if (!fs::is_regular_file(file)) fail(v, join(path, "pattern"), fmt::format("file not found: {}", file.string()));
      try {
        s.pattern_table = load_scan_table(file);
      } catch (const InputError& e) {
        fail(v, join(path, "pattern"), e.what());
      }
      s.pattern_file = file.string();
    }
    if (const auto v = get(n, "position", path, false); v.IsDefined())
      s.pose.position = vec3(v, join(path, "position"));
    if (const auto v = get(n, "rpy", path, false); v.IsDefined()) {
      const Eigen::Vector3d rpy = vec3(v, join(path, "rpy"));
      s.pose.roll = deg_to_rad(rpy[0]);
      s.pose.pitch = deg_to_rad(rpy[1]);
      s.pose.yaw = deg_to_rad(rpy[2]);
    }
    if (const auto v = get(n, "range_noise", path, false); v.IsDefined())
      s.range_noise = non_negative(v, join(path, "range_noise"));
    if (const auto v = get(n, "emit_no_returns", path, false); v.IsDefined())
      s.emit_no_returns = boolean(v, join(path, "emit_no_returns"));
    if (const auto v = get(n, "return_mode", path, false); v.IsDefined()) {
      const std::string mode = string(v, join(path, "return_mode"));
      if (mode == "first")
        s.return_mode = ReturnMode::first;
      else if (mode == "strongest")
        s.return_mode = ReturnMode::strongest;
      else
        fail(v, join(path, "return_mode"), fmt::format("unknown return mode '{}' (known: first, strongest)", mode));
    }
    return s;
  }

  Box box(const YAML::Node& n, const std::string& path) const {
    map(n, path);
    check_keys(n, path, {"center", "size", "yaw", "reflectivity"});
    Box b;
    b.center = vec3(get(n, "center", path, true), join(path, "center"));
    const YAML::Node sn = get(n, "size", path, true);
    b.size = vec3(sn, join(path, "size"));
    if (!(b.size.array() > 0).all()) fail(sn, join(path, "size"), "every size must be positive");
    if (const auto v = get(n, "yaw", path, false); v.IsDefined()) b.yaw = deg_to_rad(number(v, join(path, "yaw")));
    if (const auto v = get(n, "reflectivity", path, false); v.IsDefined())
      b.reflectivity = reflectivity(v, join(path, "reflectivity"));
    return b;
  }

  Scene scene(const YAML::Node& n, const std::string& path) const {
    map(n, path);
    check_keys(n, path, {"ground_z", "ground_reflectivity", "boxes"});
    Scene s;
    if (const auto v = get(n, "ground_z", path, false); v.IsDefined()) s.ground_z = number(v, join(path, "ground_z"));
    if (const auto v = get(n, "ground_reflectivity", path, false); v.IsDefined())
      s.ground_reflectivity = reflectivity(v, join(path, "ground_reflectivity"));
    if (const auto v = get(n, "boxes", path, false); v.IsDefined()) {
      const std::string bp = join(path, "boxes");
      if (!v.IsSequence()) fail(v, bp, fmt::format("expected a list, got {}", type_name(v)));
      for (std::size_t i = 0; i < v.size(); ++i) s.boxes.push_back(box(v[i], fmt::format("{}[{}]", bp, i)));
    }
    return s;
  }

  /// A target or distractor body (its trajectory is parsed separately).
  MovingObject object(const YAML::Node& n, const std::string& path, std::vector<std::string> models,
                      const YAML::Node* has_trajectory) const {
    map(n, path);
    if (has_trajectory)
      check_keys(n, path, {"model", "size", "height", "reflectivity", "yaw", "trajectory"});
    else
      check_keys(n, path, {"model", "size", "reflectivity", "yaw"});
    MovingObject o;
    const YAML::Node m = get(n, "model", path, true);
    o.model = string(m, join(path, "model"));
    if (std::find(models.begin(), models.end(), o.model) == models.end())
      fail(m, join(path, "model"), fmt::format("unknown model '{}' (known: {})", o.model, fmt::join(models, ", ")));
    double refl = o.model == "tello" ? 0.1 : o.model == "person" ? 0.4 : 0.5;
    if (const auto v = get(n, "reflectivity", path, false); v.IsDefined())
      refl = reflectivity(v, join(path, "reflectivity"));
    const YAML::Node size = get(n, "size", path, o.model == "box");
    if (size.IsDefined() && o.model != "box") fail(size, join(path, "size"), "only a box model takes a size");
    const YAML::Node height = get(n, "height", path, false);
    if (height.IsDefined() && o.model != "person")
      fail(height, join(path, "height"), "only a person model takes a height");
    if (o.model == "tello") {
      o.shape = make_tello_shape(refl);
    } else if (o.model == "box") {
      const Eigen::Vector3d s = vec3(size, join(path, "size"));
      if (!(s.array() > 0).all()) fail(size, join(path, "size"), "every size must be positive");
      o.shape = make_box_shape(s, refl);
    } else {
      o.shape = make_person_shape(height.IsDefined() ? positive(height, join(path, "height")) : 1.7, refl);
    }
    if (const auto v = get(n, "yaw", path, false); v.IsDefined())
      o.fixed_yaw = deg_to_rad(number(v, join(path, "yaw")));
    return o;
  }

  Trajectory trajectory(const YAML::Node& n, const std::string& path) const {
    map(n, path);
    const YAML::Node tn = get(n, "type", path, true);
    const std::string type = string(tn, join(path, "type"));
    const std::string what = "type " + type;
    if (type == "line")
      check_keys(n, path, {"type", "offset", "start_time", "from", "to", "speed", "accel"}, what);
    else if (type == "circle" || type == "figure8")
      check_keys(n, path, {"type", "offset", "start_time", "center", "radius", "speed", "revolutions"}, what);
    else if (type == "waypoints")
      check_keys(n, path, {"type", "offset", "start_time", "points", "speed", "accel"}, what);
    else if (type == "csv")
      check_keys(n, path, {"type", "offset", "start_time", "file", "cleaning"}, what);
    else
      fail(tn, join(path, "type"),
           fmt::format("unknown trajectory type '{}' (known: line, circle, figure8, waypoints, csv)", type));
    auto key = [&](std::string_view k) { return join(path, k); };
    auto req = [&](std::string_view k) { return get(n, k, path, true); };
    auto opt = [&](std::string_view k) { return get(n, k, path, false); };

    Trajectory traj;
    // The builders check their arguments again; report what they reject at the trajectory key.
    try {
      if (type == "line") {
        const Eigen::Vector3d from = vec3(req("from"), key("from")), to = vec3(req("to"), key("to"));
        const double speed = positive(req("speed"), key("speed"));
        const double accel = opt("accel").IsDefined() ? positive(opt("accel"), key("accel")) : 2.0;
        traj = make_line(from, to, speed, 0.0, accel);
      } else if (type == "circle" || type == "figure8") {
        const Eigen::Vector3d c = vec3(req("center"), key("center"));
        const double r = positive(req("radius"), key("radius"));
        const double speed = positive(req("speed"), key("speed"));
        const double rev = positive(req("revolutions"), key("revolutions"));
        traj = type == "circle" ? make_circle(c, r, speed, rev) : make_figure8(c, r, speed, rev);
      } else if (type == "waypoints") {
        const YAML::Node pn = req("points");
        if (!pn.IsSequence() || pn.size() < 2)
          fail(pn, key("points"),
               fmt::format("expected a list of at least 2 points, got {}",
                           pn.IsSequence() ? fmt::format("{} point(s)", pn.size()) : type_name(pn)));
        std::vector<Eigen::Vector3d> pts;
        for (std::size_t i = 0; i < pn.size(); ++i) {
          pts.push_back(vec3(pn[i], fmt::format("{}[{}]", key("points"), i)));
          if (i > 0 && pts[i] == pts[i - 1])
            fail(pn[i], fmt::format("{}[{}]", key("points"), i), "repeats the previous point");
        }
        const YAML::Node sn = req("speed");
        std::vector<double> speeds;
        if (sn.IsSequence()) {
          if (sn.size() != pts.size() - 1)
            fail(sn, key("speed"),
                 fmt::format("expected one speed per segment ({}), got {}", pts.size() - 1, sn.size()));
          for (std::size_t i = 0; i < sn.size(); ++i)
            speeds.push_back(positive(sn[i], fmt::format("{}[{}]", key("speed"), i)));
        } else {
          speeds.push_back(positive(sn, key("speed")));
        }
        const double accel = opt("accel").IsDefined() ? positive(opt("accel"), key("accel")) : 2.0;
        traj = make_waypoints(pts, speeds, accel);
      } else {
        const YAML::Node fn = req("file");
        const fs::path file = base_ / string(fn, key("file"));
        if (!fs::is_regular_file(file)) fail(fn, key("file"), fmt::format("file not found: {}", file.string()));
        MocapCleaning cleaning;
        if (const auto cn = opt("cleaning"); cn.IsDefined()) {
          const std::string cp = key("cleaning");
          map(cn, cp);
          check_keys(cn, cp, {"max_speed", "max_gap", "smoothing"});
          if (const auto v = cn["max_speed"]; v.IsDefined()) cleaning.max_speed = positive(v, join(cp, "max_speed"));
          if (const auto v = cn["max_gap"]; v.IsDefined()) cleaning.max_gap = positive(v, join(cp, "max_gap"));
          if (const auto v = cn["smoothing"]; v.IsDefined()) cleaning.smoothing = positive(v, join(cp, "smoothing"));
        }
        try {
          traj = load_mocap_trajectory(file, cleaning);
        } catch (const InputError& e) {
          fail(fn, key("file"), e.what());
        }
      }
    } catch (const std::invalid_argument& e) {
      fail(n, path, e.what());
    }
    if (const auto v = opt("offset"); v.IsDefined()) traj.translate(vec3(v, key("offset")));
    traj.retime(opt("start_time").IsDefined() ? non_negative(opt("start_time"), key("start_time")) : 0.0);
    return traj;
  }

  /// Adds hover samples (zero velocity) so that `traj` covers [0, t_end].
  static Trajectory hover_extend(const Trajectory& traj, double t_end) {
    constexpr double kStep = 0.01;  // the start/stop acceleration happens within one sample period
    const std::vector<double>& ts = traj.sample_times();
    std::vector<double> t;
    std::vector<Eigen::Vector3d> p, v;
    auto hover = [&](double at, const Eigen::Vector3d& pos) {
      t.push_back(at);
      p.push_back(pos);
      v.push_back(Eigen::Vector3d::Zero());
    };
    if (traj.start() > kStep) hover(0.0, traj.position(traj.start()));
    if (traj.start() > 2 * kStep) hover(traj.start() - kStep, traj.position(traj.start()));
    for (double s : ts) {
      t.push_back(s);
      p.push_back(traj.position(s));
      v.push_back(traj.velocity(s));  // exact at sample times: the Hermite end conditions
    }
    if (t_end > traj.end() + 2 * kStep) hover(traj.end() + kStep, traj.position(traj.end()));
    if (t_end > traj.end() + kStep) hover(t_end, traj.position(traj.end()));
    Trajectory out(std::move(t), std::move(p), std::move(v));
    for (const auto& g : traj.gaps()) out.add_gap(g.first, g.second);
    return out;
  }

  fs::path base_;
};

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const fs::path& base_dir, const std::string& source_name) {
  const Parser parser(source_name, base_dir);
  return parser.scenario(parser.load(yaml_text));
}

Scenario load_scenario(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open scenario file", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path.parent_path(), path.string());
}

}  // namespace mavtrack
