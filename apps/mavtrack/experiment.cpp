// mavtrack experiment NAME --out DIR: the paper's experiments, reproduced in the simulator, and the
// real-flight replays; tables as CSV and Markdown, figures as SVG, and DIR/report.html.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <tuple>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/eval/density_study.hpp"
#include "mavtrack/eval/validation_study.hpp"
#include "mavtrack/io/scan_table.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/svg_plot.hpp"
#include "mavtrack/io/track_output.hpp"
#include "mavtrack/sim/revisit.hpp"
#include "mavtrack/sim/trajectory.hpp"
#include "options.hpp"
#include "report.hpp"

namespace mavtrack::cli {
namespace {

namespace fs = std::filesystem;

const char* kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

struct Context {
  fs::path out, scenarios;
  TrackerConfig config;
  std::string mode;
  int threads = 1;
  bool quick = false;                 ///< small grids (smoke tests of the report)
  std::optional<SensorModel> sensor;  ///< patterns: only this sensor
  std::string pattern_file;           ///< patterns: this Livox scan table drives `sensor`
};

/// One evaluation: a scenario file, optionally with another sensor, in one tracker mode.
struct Job {
  fs::path scenario;
  std::string flight, mode;
  std::optional<SensorModel> sensor;
  bool auto_init = false;  ///< search for the MAV instead of starting at the true start state
  /// Closed loop (eval --fov-control): the robot turns to keep the MAV in view, as the node does.
  bool fov_control = false;
};

struct Row {
  std::string flight, sensor, mode;
  Metrics metrics;
  Metrics smoothed;  ///< of the offline-smoothed track
  double validated = 0;
  ReturnBound bound;
  std::vector<double> t, error;  ///< position error over time (NaN while lost)
};

std::vector<fs::path> scenario_files(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) throw InputError(fmt::format("{}: no such directory", dir.string()));
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(fmt::format("{}: no scenario files", dir.string()));
  return files;
}

/// Evaluates every job in parallel (each simulates and tracks one scenario).
std::vector<Row> run_jobs(const std::vector<Job>& jobs, const Context& ctx) {
  std::vector<Row> rows(jobs.size());
  std::atomic<int> done{0};
  std::mutex print;
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
    Scenario sc = load_scenario(jobs[i].scenario);
    if (jobs[i].sensor) sc.sensor.model = *jobs[i].sensor;
    EvalOptions opt;
    opt.auto_init = jobs[i].auto_init;
    opt.keep_in_fov = jobs[i].fov_control;
    const EvalResult r = evaluate(sc, make_config_mode(ctx.config, jobs[i].mode), opt);
    Row& row = rows[i];
    row.sensor = std::string(to_string(sc.sensor.model));
    row.flight = jobs[i].flight;
    row.mode = jobs[i].mode;
    row.metrics = r.metrics;
    row.smoothed = r.smoothed_metrics;
    row.validated = r.validated_fraction;
    row.bound = r.return_bound;
    double next = 0;
    for (const Estimate& e : r.estimates) {
      const double t = ns_to_s(e.t);
      if (t < next) continue;
      next = t + 0.05;
      row.t.push_back(t);
      const bool ok = e.status != TrackStatus::lost && sc.target.trajectory.available(t);
      row.error.push_back(ok ? 100 * (e.p - sc.target.trajectory.position(t)).norm() : NAN);
    }
    std::lock_guard lock(print);
    fmt::print("[{}/{}] {:<16} {:<8} {:<10} RMSE {:.3f} m  persistence {:.3f}\n", ++done, jobs.size(), row.flight,
               row.sensor, row.mode, r.metrics.ate_rmse_m, r.metrics.persistence);
    std::fflush(stdout);
  });
  return rows;
}

/// The metrics table of evaluation rows, also written as NAME.csv; `smoothed` adds the ATE RMSE
/// and persistence of the offline-smoothed track.
Table metrics_table(const std::vector<Row>& rows, const fs::path& csv_path, bool smoothed = false) {
  std::ofstream csv(csv_path);
  csv << "flight,sensor,mode,ate_rmse_m,max_error_m,persistence,track_losses,validated_fraction,gt_duration_s,"
         "oracle_persistence,longest_return_gap_s,smoothed_ate_rmse_m,smoothed_persistence\n";
  Table t{{"flight", "sensor", "mode", "ATE RMSE (cm)", "max error (cm)", "persistence", "losses", "validated",
           "oracle persistence", "longest gap (s)"},
          {}};
  if (smoothed) t.header.insert(t.header.end(), {"smoothed ATE RMSE (cm)", "smoothed persistence"});
  for (const Row& r : rows) {
    const Metrics& m = r.metrics;
    csv << fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{},{:.3f},{:.2f},{:.4f},{:.2f},{:.4f},{:.4f}\n", r.flight,
                       r.sensor, r.mode, m.ate_rmse_m, m.max_error_m, m.persistence, m.track_losses, r.validated,
                       m.gt_duration_s, r.bound.oracle_persistence, r.bound.longest_gap_s, r.smoothed.ate_rmse_m,
                       r.smoothed.persistence);
    t.rows.push_back({r.flight, r.sensor, r.mode, fmt::format("{:.1f}", 100 * m.ate_rmse_m),
                      fmt::format("{:.1f}", 100 * m.max_error_m), fmt::format("{:.3f}", m.persistence),
                      std::to_string(m.track_losses), fmt::format("{:.2f}", r.validated),
                      fmt::format("{:.3f}", r.bound.oracle_persistence), fmt::format("{:.2f}", r.bound.longest_gap_s)});
    if (smoothed)
      t.rows.back().insert(t.rows.back().end(), {fmt::format("{:.1f}", 100 * r.smoothed.ate_rmse_m),
                                                 fmt::format("{:.3f}", r.smoothed.persistence)});
  }
  if (!csv.flush()) throw InputError(fmt::format("{}: cannot write", csv_path.string()));
  return t;
}

/// The paper's density figure per sensor: points on a Tello vs distance for each integration time,
/// with the 4-point (HF) and 20-point (MF) thresholds and the distance up to which each is met.
Section density(const Context& ctx) {
  const std::vector<SensorModel> sensors = all_sensor_models();
  DensityStudyOptions opt;
  for (int d = 1; d <= 30; ++d) opt.distances.push_back(d);
  opt.integration_s = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5};
  std::vector<std::vector<DensitySample>> results(sensors.size());
  tbb::parallel_for(std::size_t{0}, sensors.size(), [&](std::size_t i) {
    results[i] = measure_density(sensors[i], opt);
    fmt::print("density: {} done\n", to_string(sensors[i]));
    std::fflush(stdout);
  });
  Section s{"density", "Points on the MAV vs distance and integration time", "", {}, {}, {}};
  s.text =
      "Five Tellos (reflectivity 10 %) hover across the field of view at each distance; the returns inside each "
      "MAV's box (grown by 3 sigma of range noise) are counted per integration window (mean and +-1 standard "
      "deviation band) and compared with the tracker's analytic density model (dashed). The table gives the "
      "largest distance at which the mean count reaches the paper's HF minimum (4 points) / MF minimum (20 points).";
  Table t{{"sensor", "10 ms", "20 ms", "50 ms", "100 ms", "200 ms", "500 ms"}, {}};
  std::ofstream csv(ctx.out / "density.csv");
  csv << "sensor,distance_m,integration_ms,mean_points,std_points,model_points,windows\n";
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string name(to_string(sensors[i]));
    Plot plot;
    plot.title = fmt::format("Points on a Tello vs distance ({})", name);
    plot.x_label = "distance (m)";
    plot.y_label = "returns on the MAV per frame";
    plot.log_y = true;
    plot.y_min = 0.1;
    std::vector<std::string> row{name};
    for (std::size_t k = 0; k < opt.integration_s.size(); ++k) {
      const double I = opt.integration_s[k];
      PlotSeries measured, model;
      measured.label = fmt::format("{:.0f} ms (dashed: model)", 1000 * I);
      measured.color = model.color = kColors[k % std::size(kColors)];
      model.dashed = true;
      model.width = 1.0;
      for (const DensitySample& d : results[i]) {
        if (std::abs(d.integration_s - I) > 1e-9) continue;
        csv << fmt::format("{},{:.0f},{:.0f},{:.3f},{:.3f},{:.3f},{}\n", name, d.distance, 1000 * I, d.mean, d.stddev,
                           d.model, d.windows);
        measured.x.push_back(d.distance);
        measured.y.push_back(d.mean > 0 ? d.mean : NAN);
        measured.y_low.push_back(std::max(0.1, d.mean - d.stddev));
        measured.y_high.push_back(std::max(0.1, d.mean + d.stddev));
        model.x.push_back(d.distance);
        model.y.push_back(d.model);
      }
      plot.series.push_back(measured);
      plot.series.push_back(model);
      row.push_back(fmt::format("{:.0f} / {:.0f} m", max_distance(results[i], I, 4), max_distance(results[i], I, 20)));
    }
    t.rows.push_back(row);
    plot.lines.push_back({"HF minimum: 4 points", 4, false, "#333"});
    plot.lines.push_back({"MF minimum: 20 points", 20, false, "#333"});
    const std::string file = fmt::format("density_{}.svg", name);
    write_svg(plot, ctx.out / file);
    s.figures.push_back(file);
  }
  s.tables.push_back(t);
  return s;
}

/// The paper's speed figure: distance between consecutive detections vs MAV speed for each fixed
/// frame rate, against the ideal speed / rate; a Horizon watches a Tello crossing 12 m at 8 m.
Section speed(const Context& ctx) {
  const std::vector<double> rates{1, 2, 5, 10, 20, 50, 100};
  const std::vector<double> speeds{0.2, 0.5, 1, 1.5, 2, 3, 4, 5, 6};
  struct Cell {
    double rate, speed, spacing = NAN, persistence = 0;
    int detections = 0;
  };
  std::vector<Cell> cells;
  for (double r : rates)
    for (double v : speeds) cells.push_back({r, v});
  tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t i) {
    Cell& c = cells[i];
    Scenario sc;
    sc.seed = 1;
    sc.sensor.model = SensorModel::horizon;
    sc.sensor.pose.position = {0, 0, 1.0};
    sc.scene.ground_z = 0.0;
    sc.target.shape = make_tello_shape(0.1);
    sc.target.trajectory = make_line({8, -6, 1.2}, {8, 6, 1.2}, c.speed, 0.0, 8.0);
    sc.duration = sc.target.trajectory.duration();
    const EvalResult r = evaluate(sc, make_config_mode(ctx.config, fmt::format("fixed:{}", c.rate)));
    std::vector<Eigen::Vector3d> det;  // frames that measured the MAV
    for (const Estimate& e : r.estimates)
      if (e.points > 0 && e.status != TrackStatus::lost) det.push_back(e.p);
    double sum = 0;
    for (std::size_t k = 1; k < det.size(); ++k) sum += (det[k] - det[k - 1]).norm();
    c.detections = static_cast<int>(det.size());
    if (det.size() > 1) c.spacing = sum / static_cast<double>(det.size() - 1);
    c.persistence = r.metrics.persistence;
  });
  fmt::print("speed: {} runs done\n", cells.size());
  std::ofstream csv(ctx.out / "speed.csv");
  csv << "rate_hz,speed_mps,mean_spacing_m,ideal_spacing_m,detections,persistence\n";
  Plot plot;
  plot.title = "Distance between consecutive detections (Horizon, Tello crossing at 8 m)";
  plot.x_label = "MAV speed (m/s)";
  plot.y_label = "distance between detections (m)";
  plot.log_y = true;
  plot.y_min = 0.001;
  Table t{{"rate"}, {}};
  for (double v : speeds) t.header.push_back(fmt::format("{:g} m/s", v));
  for (std::size_t k = 0; k < rates.size(); ++k) {
    PlotSeries measured, ideal;
    measured.label = fmt::format("{:g} Hz (dashed: speed / rate)", rates[k]);
    measured.color = ideal.color = kColors[k];
    ideal.dashed = true;
    ideal.width = 1.0;
    std::vector<std::string> row{fmt::format("{:g} Hz", rates[k])};
    for (const Cell& c : cells) {
      if (c.rate != rates[k]) continue;
      csv << fmt::format("{:g},{:g},{:.4f},{:.4f},{},{:.3f}\n", c.rate, c.speed, c.spacing, c.speed / c.rate,
                         c.detections, c.persistence);
      // A run that lost the track for most of the flight has no meaningful spacing.
      const bool tracked = c.persistence >= 0.5;
      measured.x.push_back(c.speed);
      measured.y.push_back(tracked ? c.spacing : NAN);
      ideal.x.push_back(c.speed);
      ideal.y.push_back(c.speed / c.rate);
      row.push_back(tracked ? fmt::format("{:.3f} m ({:.2f})", c.spacing, c.persistence)
                            : fmt::format("lost ({:.2f})", c.persistence));
    }
    t.rows.push_back(row);
    plot.series.push_back(measured);
    plot.series.push_back(ideal);
  }
  write_svg(plot, ctx.out / "speed.svg");
  Section s{"speed", "Distance between consecutive detections vs speed", "", {t}, {"speed.svg"}, {}};
  s.text =
      "A Tello crosses the Horizon's field of view at 8 m at constant speed; the tracker runs at a fixed frame rate. "
      "Cells give the mean distance between consecutive detections and, in brackets, the persistence; 'lost' "
      "marks runs that lost the track for most of the flight. Below the ideal line's speed the spacing is set by "
      "the measurement noise; where it falls below the ideal, frames are missed.";
  return s;
}

/// Error over time of every mode on one scenario.
std::string error_figure(const std::vector<Row>& rows, const std::string& flight, const fs::path& out) {
  Plot plot;
  plot.title = fmt::format("Position error over time ({})", flight);
  plot.x_label = "time (s)";
  plot.y_label = "error (cm), gaps: track lost";
  plot.y_min = 0;
  plot.y_max = 50;
  std::size_t k = 0;
  for (const Row& r : rows) {
    if (r.flight != flight) continue;
    PlotSeries s;
    s.label = r.mode;
    s.color = kColors[k++ % std::size(kColors)];
    s.width = 1.0;
    s.x = r.t;
    s.y = r.error;
    plot.series.push_back(s);
  }
  const std::string file = fmt::format("error_{}.svg", flight);
  write_svg(plot, out / file);
  return file;
}

/// The paper's trajectory experiments: the 4-revolution circle near a wall and the open-area
/// flight from 2 to 17 m, at every fixed frame rate and adaptive.
Section trajectories(const Context& ctx) {
  std::vector<Job> jobs;
  for (const char* name : {"arena_circle", "hall_open_area"})
    for (const char* mode :
         {"fixed:1", "fixed:2", "fixed:5", "fixed:10", "fixed:20", "fixed:50", "fixed:100", "adaptive"})
      jobs.push_back({ctx.scenarios / (std::string(name) + ".yaml"), name, mode, std::nullopt});
  const std::vector<Row> rows = run_jobs(jobs, ctx);
  Section s{"trajectories", "Fixed frame rates vs adaptive integration", "", {}, {}, {}};
  s.text =
      "The paper's two flights with a Livox Horizon: four revolutions of a 1.5 m circle near the arena wall "
      "(config/scenarios/arena_circle.yaml) and the open-area flight from 2 to 17 m with speed changes "
      "(config/scenarios/hall_open_area.yaml), tracked with the same extraction at fixed frame rates and with "
      "adaptive integration. Persistence is the fraction of time with a non-lost estimate within 0.3 m.";
  s.tables.push_back(metrics_table(rows, ctx.out / "trajectories.csv"));
  s.figures = {error_figure(rows, "arena_circle", ctx.out), error_figure(rows, "hall_open_area", ctx.out)};
  return s;
}

/// The same two flights with other sensors (adaptive).
Section sensors(const Context& ctx) {
  std::vector<Job> jobs;
  for (const char* name : {"arena_circle", "hall_open_area"})
    for (SensorModel m : {SensorModel::horizon, SensorModel::avia, SensorModel::mid40, SensorModel::mid360})
      jobs.push_back({ctx.scenarios / (std::string(name) + ".yaml"), name, ctx.mode, m});
  const std::vector<Row> rows = run_jobs(jobs, ctx);
  Section s{"sensors", "The same flights with other sensors", "", {}, {}, {}};
  s.text =
      "The circle and open-area flights with the Horizon replaced by an Avia, a Mid-40 and a Mid-360 at the same "
      "pose (adaptive integration).";
  s.tables.push_back(metrics_table(rows, ctx.out / "sensors.csv"));
  return s;
}

/// Every replay of a real motion-capture flight (SCENARIOS/real), per sensor, with a summary.
Section real_flights(const Context& ctx) {
  std::vector<Job> jobs;
  for (const auto& f : scenario_files(ctx.scenarios / "real")) {
    std::string flight = f.stem().string();
    for (const char* prefix : {"avia_", "horizon_", "mid360_"})
      if (flight.rfind(prefix, 0) == 0) flight = flight.substr(std::string(prefix).size());
    // The replays' robots turn to keep the MAV in view (config/scenarios/real): closed loop.
    jobs.push_back({f, flight, ctx.mode, std::nullopt, false, true});
  }
  std::vector<Row> rows = run_jobs(jobs, ctx);
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.sensor, a.flight) < std::tie(b.sensor, b.flight);
  });
  Section s{"real-flights", "Real motion-capture flights replayed", "", {}, {}, {}};
  s.text =
      "The eight motion-capture flights of the shared data (DJI Tello, Autel EVO-class and Holybro X500-class "
      "drones) replayed in the simulator for a Livox Avia at the dataset's lidar position, a Horizon beside the "
      "flight area (turning to keep the MAV in view) and a Mid-360 inside it (config/scenarios/real). Ground-truth "
      "gaps of the motion capture are excluded from the metrics. The oracle persistence is what the scan pattern "
      "allows: an oracle that knows the true position and velocity at every return on the MAV and extrapolates them "
      "at constant velocity until the next one (the longest gap is the longest time without such a return). The "
      "smoothed columns score the same track smoothed offline over the whole flight (trajectory_smoothed.tum), where "
      "a lost stretch that the smoother pins from both sides counts as coasting.";
  std::map<std::string, std::vector<const Row*>> by_sensor;
  for (const Row& r : rows) by_sensor[r.sensor].push_back(&r);
  Table summary{{"sensor", "flights", "mean ATE RMSE (cm)", "worst ATE RMSE (cm)", "worst persistence",
                 "flights with persistence >= 0.99 and RMSE <= 5 cm", "flights with oracle persistence >= 0.99",
                 "mean smoothed ATE RMSE (cm)", "flights meeting the goal smoothed"},
                {}};
  for (const auto& [sensor, list] : by_sensor) {
    double sum = 0, worst = 0, worst_p = 1, smoothed = 0;
    int good = 0, reachable = 0, good_smoothed = 0;
    for (const Row* r : list) {
      sum += r->metrics.ate_rmse_m;
      smoothed += r->smoothed.ate_rmse_m;
      good_smoothed += r->smoothed.persistence >= 0.99 && r->smoothed.ate_rmse_m <= 0.05;
      worst = std::max(worst, r->metrics.ate_rmse_m);
      worst_p = std::min(worst_p, r->metrics.persistence);
      good += r->metrics.persistence >= 0.99 && r->metrics.ate_rmse_m <= 0.05;
      reachable += r->bound.oracle_persistence >= 0.99;
    }
    summary.rows.push_back({sensor, std::to_string(list.size()), fmt::format("{:.1f}", 100 * sum / list.size()),
                            fmt::format("{:.1f}", 100 * worst), fmt::format("{:.3f}", worst_p),
                            fmt::format("{} of {}", good, list.size()), fmt::format("{} of {}", reachable, list.size()),
                            fmt::format("{:.1f}", 100 * smoothed / list.size()),
                            fmt::format("{} of {}", good_smoothed, list.size())});
  }
  s.tables = {summary, metrics_table(rows, ctx.out / "real_flights.csv", true)};
  return s;
}

/// The adversity scenarios (SCENARIOS/adversity): walls, occlusion, distractors, take-off.
Section adversity(const Context& ctx) {
  std::vector<Job> jobs;
  for (const auto& f : scenario_files(ctx.scenarios / "adversity"))
    for (const bool automatic : {false, true}) jobs.push_back({f, f.stem().string(), ctx.mode, {}, automatic});
  const std::vector<Row> rows = run_jobs(jobs, ctx);
  Section s{"adversity", "Walls, occlusion, distractors and take-off", "", {}, {}, {}};
  s.text =
      "Scenarios built to break a tracker (config/scenarios/adversity): a Tello 0.3 m from a wall and brushing past a "
      "column (with variants: 0.18 m and 0.4 m from the wall, a dark wall, an Avia), hidden behind a column for ~2.5 "
      "s, walking people and a larger drone crossing near it, and a take-off "
      "from the ground. Each is run from the true start state (given) and with the automatic start (auto: no "
      "position given, the MAV searched for). False track: ground-truth time during which a fresh, non-lost track "
      "claimed a position more than 0.3 m from the MAV. First lock: the first time on target.";
  Table t{{"scenario", "start", "ATE RMSE (cm)", "max error (cm)", "persistence", "losses", "false track (s)",
           "first lock (s)"},
          {}};
  std::ofstream csv(ctx.out / "adversity.csv");
  csv << "scenario,start,ate_rmse_m,max_error_m,persistence,track_losses,false_track_s,first_lock_s\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const Metrics& m = r.metrics;
    const char* start = jobs[i].auto_init ? "auto" : "given";
    csv << fmt::format("{},{},{:.4f},{:.4f},{:.4f},{},{:.2f},{:.2f}\n", r.flight, start, m.ate_rmse_m, m.max_error_m,
                       m.persistence, m.track_losses, m.false_track_s, m.first_lock_s);
    t.rows.push_back({r.flight, start, fmt::format("{:.1f}", 100 * m.ate_rmse_m),
                      fmt::format("{:.1f}", 100 * m.max_error_m), fmt::format("{:.3f}", m.persistence),
                      std::to_string(m.track_losses), fmt::format("{:.2f}", m.false_track_s),
                      !jobs[i].auto_init   ? std::string("given")
                      : m.first_lock_s < 0 ? std::string("never")
                                           : fmt::format("{:.2f}", m.first_lock_s)});
  }
  s.tables.push_back(t);
  return s;
}

/// Scan-pattern statistics of every sensor (or of --sensor, optionally driven by a --pattern scan
/// table): FoV coverage vs integration time, and the revisit statistics of small targets.
Section patterns(const Context& ctx) {
  const std::vector<double> times = {0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 4.0};
  const std::vector<double> cells = {0.28, 0.5};
  std::vector<SensorModel> sensors = ctx.sensor ? std::vector<SensorModel>{*ctx.sensor} : all_sensor_models();
  std::shared_ptr<const ScanPattern::Table> table;
  if (!ctx.pattern_file.empty()) table = load_scan_table(ctx.pattern_file);
  const RevisitOptions opt;
  struct Result {
    std::vector<std::vector<double>> coverage;  // per cell size, per time
    std::vector<TargetRevisit> revisit;
  };
  std::vector<Result> results(sensors.size());
  tbb::parallel_for(std::size_t{0}, sensors.size(), [&](std::size_t i) {
    const ScanPattern p = table ? ScanPattern(sensors[i], table) : ScanPattern(sensors[i], opt.seed);
    for (double c : cells) results[i].coverage.push_back(fov_coverage_curve(p, times, c));
    results[i].revisit = revisit_statistics(p, opt);
    fmt::print("patterns: {} done\n", to_string(sensors[i]));
    std::fflush(stdout);
  });
  const std::string source = table ? fmt::format("scan table {}", ctx.pattern_file) : "built-in pattern, seed 1";
  Section s{"patterns", "Scan patterns: coverage and revisits", "", {}, {}, {}};
  s.text = fmt::format(
      "Scan-pattern statistics ({}). Coverage: fraction of equal-area cells of the FoV that a beam centre fell into "
      "(beams as points). Revisits: {} targets at random directions in the FoV (seed {}), {:g} s of scanning; a beam "
      "hits a target when it falls within its radius. A pass is a run of hits less than {:g} ms apart; the "
      "intervals between consecutive hits (one wrapping around the window) tile the time, and the time-weighted "
      "gap is the interval a tracker sits in at a random moment (median, 95th percentile over all directions); the "
      "worst gap is the longest interval per direction (median, 95th percentile over the directions); empty frames: "
      "the fraction of {:g} ms frames without a hit (docs/SIMULATOR.md, \"Revisit statistics\").",
      source, opt.directions, opt.seed, opt.duration_s, 1000 * opt.pass_gap_s, 1000 * opt.frame_s);
  Table cov{{"sensor", "cell"}, {}};
  for (double t : times) cov.header.push_back(fmt::format("{:g} s", t));
  Table rev{{"sensor", "target", "hits/s", "passes/s", "gap median (ms)", "gap p95 (ms)", "worst gap median (ms)",
             "worst gap p95 (ms)", "empty 100 ms frames"},
            {}};
  std::ofstream cov_csv(ctx.out / "coverage.csv"), rev_csv(ctx.out / "revisit.csv");
  cov_csv << "sensor,cell_deg,duration_s,coverage\n";
  rev_csv << "sensor,target_deg,hits_per_s,passes_per_s,gap_median_s,gap_p95_s,worst_gap_median_s,worst_gap_p95_s,"
             "empty_frame_fraction\n";
  nlohmann::json json = {{"source", source},
                         {"directions", opt.directions},
                         {"seed", opt.seed},
                         {"duration_s", opt.duration_s},
                         {"pass_gap_s", opt.pass_gap_s},
                         {"frame_s", opt.frame_s},
                         {"sensors", nlohmann::json::array()}};
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string name(to_string(sensors[i]));
    nlohmann::json js = {{"sensor", name}, {"coverage", nlohmann::json::array()}, {"revisit", nlohmann::json::array()}};
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::vector<std::string> row{name, fmt::format("{:g} deg", cells[c])};
      for (std::size_t k = 0; k < times.size(); ++k) {
        const double v = results[i].coverage[c][k];
        row.push_back(fmt::format("{:.1f} %", 100 * v));
        cov_csv << fmt::format("{},{:g},{:g},{:.4f}\n", name, cells[c], times[k], v);
        js["coverage"].push_back({{"cell_deg", cells[c]}, {"duration_s", times[k]}, {"coverage", v}});
      }
      cov.rows.push_back(row);
    }
    for (const TargetRevisit& r : results[i].revisit) {
      rev.rows.push_back({name, fmt::format("{:g} deg", r.target_deg), fmt::format("{:.0f}", r.hits_per_s),
                          fmt::format("{:.1f}", r.passes_per_s), fmt::format("{:.0f}", 1000 * r.gap_median_s),
                          fmt::format("{:.0f}", 1000 * r.gap_p95_s), fmt::format("{:.0f}", 1000 * r.worst_gap_median_s),
                          fmt::format("{:.0f}", 1000 * r.worst_gap_p95_s),
                          fmt::format("{:.1f} %", 100 * r.empty_frame_fraction)});
      rev_csv << fmt::format("{},{:g},{:.2f},{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", name, r.target_deg,
                             r.hits_per_s, r.passes_per_s, r.gap_median_s, r.gap_p95_s, r.worst_gap_median_s,
                             r.worst_gap_p95_s, r.empty_frame_fraction);
      js["revisit"].push_back({{"target_deg", r.target_deg},
                               {"hits_per_s", r.hits_per_s},
                               {"passes_per_s", r.passes_per_s},
                               {"gap_median_s", r.gap_median_s},
                               {"gap_p95_s", r.gap_p95_s},
                               {"worst_gap_median_s", r.worst_gap_median_s},
                               {"worst_gap_p95_s", r.worst_gap_p95_s},
                               {"empty_frame_fraction", r.empty_frame_fraction}});
    }
    json["sensors"].push_back(js);
  }
  std::ofstream(ctx.out / "patterns.json") << json.dump(2) << "\n";
  if (!cov_csv.flush() || !rev_csv.flush())
    throw InputError(fmt::format("{}: cannot write the pattern tables", ctx.out.string()));
  s.tables = {cov, rev};
  return s;
}

/// Fraction of `v` satisfying `pred` (0 for an empty sample).
template <class T, class Pred>
double fraction(const std::vector<T>& v, Pred pred) {
  return v.empty() ? 0.0 : static_cast<double>(std::count_if(v.begin(), v.end(), pred)) / static_cast<double>(v.size());
}

/// Nearest-rank quantile of a sorted sample.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const auto i = static_cast<std::size_t>(std::floor(q * static_cast<double>(sorted.size() - 1) + 0.5));
  return sorted[std::min(i, sorted.size() - 1)];
}

/// The low-frequency validator (the paper's Algorithm 2) on the real Tello and on objects a track
/// may follow by mistake: IoU distributions per class, the ROC of the IoU alone and with the
/// dimension check, and the verdict's pass rate vs distance.
Section validation(const Context& ctx) {
  ValidationStudyOptions opt;
  opt.sensors = {SensorModel::horizon, SensorModel::avia};
  opt.seeds = 3;
  if (ctx.quick) {
    opt.sensors = {SensorModel::horizon};
    opt.distances = {4, 10};
    opt.speeds = {1.5};
    opt.seeds = 1;
  }
  opt.window_s = ctx.config.streams.lf_window_s;
  opt.target_size = ctx.config.target.size;
  opt.target_reflectivity = ctx.config.target.reflectivity;
  opt.target_fill = ctx.config.target.fill;
  const ValidatorConfig& vc = ctx.config.validator;
  const std::vector<ValidationCase> cases = validation_cases(opt);
  std::vector<ValidationSample> samples(cases.size());
  tbb::parallel_for(std::size_t{0}, cases.size(),
                    [&](std::size_t i) { samples[i] = run_validation_case(cases[i], opt, vc); });
  fmt::print("validation: {} windows done\n", cases.size());

  std::ofstream csv(ctx.out / "validation.csv");
  csv << "sensor,class,distance_m,speed_mps,seed,in_view,iou,dimensions_ok,valid,observed_points,expected_points,"
         "observed_voxels,expected_voxels,extent_h_m,extent_v_m,allowed_h_m,allowed_v_m\n";
  for (const ValidationSample& s : samples) {
    const ValidationResult& r = s.result;
    csv << fmt::format("{},{},{:g},{:g},{},{:d},{:.4f},{:d},{:d},{},{:.1f},{},{},{:.3f},{:.3f},{:.3f},{:.3f}\n",
                       to_string(s.c.sensor), to_string(s.c.cls), s.c.distance, s.c.speed, s.c.seed, s.in_view, r.iou,
                       r.dimensions_ok, r.valid, r.observed_points, r.expected_points, r.observed_voxels,
                       r.expected_voxels, r.observed_extent.x(), r.observed_extent.y(), r.allowed_extent.x(),
                       r.allowed_extent.y());
  }
  if (!csv.flush()) throw InputError(fmt::format("{}: cannot write", (ctx.out / "validation.csv").string()));

  Section sec{"validation", "Low-frequency validation: the real MAV vs objects followed by mistake", "", {}, {}, {}};
  sec.text = fmt::format(
      "Validation windows of {:g} s (the tracker's LF window) with states at {:g} Hz that follow a Tello (the real "
      "MAV: reflectivity 0.1-0.6), a wall corner (concave or convex), a column (0.2-0.5 m), a walking 1.7 m person "
      "or a 0.5 x 0.5 x 0.2 m drone, each placed at random in the field of view (azimuth, 0.5-2.5 m above "
      "the floor with the sensor 1 m above it, heading) at {} distances from {:g} to {:g} m, speeds {} m/s (static "
      "objects: as many more seeds) and "
      "{} seed(s) each; states are the followed object's true path. Windows whose path leaves the field of view are "
      "not run. "
      "A window is valid when IoU > {:g} (ValidatorConfig::iou_threshold) and its dimensions match the Tello's. "
      "TPR: fraction of Tello windows valid; FPR: fraction of distractor windows valid.",
      opt.window_s, opt.state_rate_hz, opt.distances.size(), opt.distances.front(), opt.distances.back(),
      fmt::join(opt.speeds, ", "), opt.seeds, vc.iou_threshold);

  std::vector<double> thresholds;
  for (int i = 0; i <= 100; ++i) thresholds.push_back(0.01 * i);
  Table per_class{{"sensor", "class", "windows", "IoU median", "IoU 5-95 %", "IoU > threshold", "dimensions ok",
                   "valid", "no voxel expects enough returns", "too few points for the dimension check"},
                  {}};
  Table roc_table{{"sensor", "TPR (IoU alone)", "FPR (IoU alone)", "TPR (IoU + dimensions)", "FPR (IoU + dimensions)",
                   "AUC (IoU alone)", "AUC (IoU + dimensions)", "TPR (dimensions alone)", "FPR (dimensions alone)",
                   "distractors over the threshold rejected by dimensions"},
                  {}};
  Table by_distance{{"sensor", "class"}, {}};
  for (double d : opt.distances) by_distance.header.push_back(fmt::format("{:g} m", d));
  Plot roc;
  roc.title = "ROC of the LF validator (Tello vs distractors)";
  roc.x_label = "false positive rate (distractor windows valid)";
  roc.y_label = "true positive rate (Tello windows valid)";
  roc.x_min = roc.y_min = 0;
  roc.x_max = roc.y_max = 1;
  std::size_t color = 0;
  for (SensorModel sensor : opt.sensors) {
    const std::string name(to_string(sensor));
    std::vector<ValidationSample> mine;
    for (const ValidationSample& s : samples)
      if (s.c.sensor == sensor && s.in_view) mine.push_back(s);

    Plot hist;
    hist.title = fmt::format("IoU of validation windows per followed object ({})", name);
    hist.x_label = "IoU of observed and expected LF cloud";
    hist.y_label = "fraction of the class's windows";
    hist.x_min = 0;
    hist.x_max = 1;
    hist.y_min = 0;
    hist.lines.push_back({fmt::format("threshold {:g}", vc.iou_threshold), vc.iou_threshold, true, "#333"});
    Plot dist;
    dist.title = fmt::format("Windows judged valid vs distance ({})", name);
    dist.x_label = "distance (m)";
    dist.y_label = "fraction valid";
    dist.y_min = 0;
    dist.y_max = 1.05;
    constexpr int kBins = 20;
    for (std::size_t k = 0; k < all_validation_classes().size(); ++k) {
      const ValidationClass cls = all_validation_classes()[k];
      std::vector<ValidationSample> of;
      for (const ValidationSample& s : mine)
        if (s.c.cls == cls) of.push_back(s);
      std::vector<double> ious;
      for (const ValidationSample& s : of) ious.push_back(s.result.iou);
      std::sort(ious.begin(), ious.end());
      per_class.rows.push_back(
          {name, std::string(to_string(cls)), std::to_string(of.size()), fmt::format("{:.3f}", quantile(ious, 0.5)),
           fmt::format("{:.3f}-{:.3f}", quantile(ious, 0.05), quantile(ious, 0.95)),
           fmt::format("{:.2f}",
                       fraction(of, [&](const ValidationSample& s) { return s.result.iou > vc.iou_threshold; })),
           fmt::format("{:.2f}", fraction(of, [](const ValidationSample& s) { return s.result.dimensions_ok; })),
           fmt::format("{:.2f}", fraction(of, [](const ValidationSample& s) { return s.result.valid; })),
           fmt::format("{:.2f}", fraction(of, [](const ValidationSample& s) { return s.result.expected_voxels == 0; })),
           fmt::format("{:.2f}", fraction(of, [&](const ValidationSample& s) {
                         return s.result.observed_points < vc.min_dimension_points;
                       }))});
      // Histogram as a step line over kBins bins of IoU.
      PlotSeries h;
      h.label = std::string(to_string(cls));
      h.color = kColors[k];
      h.width = cls == ValidationClass::tello ? 2.5 : 1.5;
      std::vector<int> count(kBins, 0);
      for (double x : ious) ++count[std::min(kBins - 1, static_cast<int>(x * kBins))];
      for (int b = 0; b < kBins; ++b) {
        const double f = ious.empty() ? 0.0 : static_cast<double>(count[b]) / static_cast<double>(ious.size());
        h.x.insert(h.x.end(), {static_cast<double>(b) / kBins, static_cast<double>(b + 1) / kBins});
        h.y.insert(h.y.end(), {f, f});
      }
      hist.series.push_back(h);
      PlotSeries pd;
      pd.label = h.label;
      pd.color = h.color;
      pd.width = h.width;
      std::vector<std::string> row{name, h.label};
      for (double d : opt.distances) {
        std::vector<ValidationSample> at;
        for (const ValidationSample& s : of)
          if (s.c.distance == d) at.push_back(s);
        const double f = fraction(at, [](const ValidationSample& s) { return s.result.valid; });
        pd.x.push_back(d);
        pd.y.push_back(at.empty() ? NAN : f);
        row.push_back(at.empty() ? "-" : fmt::format("{:.2f}", f));
      }
      dist.series.push_back(pd);
      by_distance.rows.push_back(row);
    }
    const std::string hist_file = fmt::format("validation_iou_{}.svg", name);
    const std::string dist_file = fmt::format("validation_distance_{}.svg", name);
    write_svg(hist, ctx.out / hist_file);
    write_svg(dist, ctx.out / dist_file);
    sec.figures.push_back(hist_file);
    sec.figures.push_back(dist_file);

    const std::vector<RocPoint> iou_only = roc_curve(mine, thresholds, false);
    const std::vector<RocPoint> with_dims = roc_curve(mine, thresholds, true);
    const RocPoint a = roc_point(mine, vc.iou_threshold, false), b = roc_point(mine, vc.iou_threshold, true);
    const RocPoint dims = roc_point(mine, -1.0, true);  // every IoU passes: the dimension check alone
    std::vector<ValidationSample> negatives;
    for (const ValidationSample& s : mine)
      if (s.c.cls != ValidationClass::tello) negatives.push_back(s);
    const double dims_only = fraction(negatives, [&](const ValidationSample& s) {
      return s.result.iou > vc.iou_threshold && !s.result.dimensions_ok;
    });
    roc_table.rows.push_back({name, fmt::format("{:.3f}", a.tpr), fmt::format("{:.3f}", a.fpr),
                              fmt::format("{:.3f}", b.tpr), fmt::format("{:.3f}", b.fpr),
                              fmt::format("{:.3f}", roc_auc(iou_only)), fmt::format("{:.3f}", roc_auc(with_dims)),
                              fmt::format("{:.3f}", dims.tpr), fmt::format("{:.3f}", dims.fpr),
                              fmt::format("{:.3f}", dims_only)});
    fmt::print(
        "validation {}: threshold {:g}: IoU alone TPR {:.3f} FPR {:.3f}; with dimension check TPR {:.3f} FPR {:.3f}\n",
        name, vc.iou_threshold, a.tpr, a.fpr, b.tpr, b.fpr);
    for (const auto& [curve, dashed, label] :
         {std::tuple{&iou_only, true, "IoU alone"}, std::tuple{&with_dims, false, "IoU + dimensions"}}) {
      PlotSeries c;
      c.label = fmt::format("{}, {}", name, label);
      c.color = kColors[color];
      c.dashed = dashed;
      for (const RocPoint& p : *curve) {
        c.x.push_back(p.fpr);
        c.y.push_back(p.tpr);
      }
      roc.series.push_back(c);
    }
    PlotSeries op;
    op.label = fmt::format("{}: threshold {:g}", name, vc.iou_threshold);
    op.color = kColors[color];
    op.points = true;
    op.width = 5;
    op.x = {a.fpr, b.fpr};
    op.y = {a.tpr, b.tpr};
    roc.series.push_back(op);
    ++color;
  }
  // Interactive views of three windows: what the validator compares (the cloud near the track).
  const auto closest = [](const std::vector<double>& v, double x) {
    return *std::min_element(v.begin(), v.end(), [&](double a, double b) { return std::abs(a - x) < std::abs(b - x); });
  };
  for (ValidationClass cls : {ValidationClass::tello, ValidationClass::person, ValidationClass::corner}) {
    ValidationCase c;
    c.cls = cls;
    c.sensor = opt.sensors.front();
    c.distance = closest(opt.distances, 8.0);
    c.speed = is_static(cls) ? 0.0 : closest(opt.speeds, 1.5);
    const ValidationWindow w = simulate_validation_window(c, opt);
    if (!w.in_view) continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const StateSample& st : w.states) centre += st.p;
    centre /= static_cast<double>(w.states.size());
    std::string points, track;
    // At most ~5000 points per view keep the page light (a near wall returns tens of thousands).
    const std::size_t stride = w.points.size() / 5000 + 1;
    for (std::size_t i = 0; i < w.points.size(); i += stride) {
      const WorldPoint& p = w.points[i];
      const Eigen::Vector3d q = p.p.cast<double>() - centre;
      const bool near = std::any_of(w.states.begin(), w.states.end(),
                                    [&](const StateSample& st) { return (p.p.cast<double>() - st.p).norm() < 1.0; });
      if (near) points += fmt::format("{}[{:.3f},{:.3f},{:.3f}]", points.empty() ? "" : ",", q.x(), q.y(), q.z());
    }
    for (const StateSample& st : w.states) {
      const Eigen::Vector3d q = st.p - centre;
      track += fmt::format("{}[{:.3f},{:.3f},{:.3f}]", track.empty() ? "" : ",", q.x(), q.y(), q.z());
    }
    const ValidationResult r = run_validation_case(c, opt, vc).result;
    sec.views.push_back(view_markup(
        "[" + points + "]", "[" + track + "]",
        fmt::format("{} at {:g} m, {:g} m/s ({}): the {:g} s LF cloud within 1 m of the validated track (red; "
                    "the object's true path), IoU {:.3f}, dimensions {}, {}.",
                    to_string(cls), c.distance, c.speed, to_string(c.sensor), opt.window_s, r.iou,
                    r.dimensions_ok ? "ok" : "too large", r.valid ? "valid" : "rejected")));
  }
  write_svg(roc, ctx.out / "validation_roc.svg");
  sec.figures.insert(sec.figures.begin(), "validation_roc.svg");
  sec.tables = {roc_table, per_class, by_distance};
  return sec;
}
}  // namespace

void add_experiment(CLI::App& app) {
  struct Args {
    std::string name, out, config, mode = "adaptive", scenarios = "config/scenarios", sensor, pattern;
    std::optional<int> jobs;
    bool quick = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("experiment", "Run the experiments; tables, figures and DIR/report.html");
  cmd->add_option(
         "name", args->name,
         "density | speed | trajectories | sensors | real-flights | validation | adversity | patterns | all (see "
         "docs/RESULTS.md; patterns: docs/SIMULATOR.md)")
      ->required()
      ->check(CLI::IsMember({"density", "speed", "trajectories", "sensors", "real-flights", "validation", "adversity",
                             "patterns", "all"}));
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--config", args->config, "Tracker configuration (YAML)");
  cmd->add_option("--mode", args->mode, "adaptive | fixed:HZ (sensors, real-flights)");
  cmd->add_option("--scenarios", args->scenarios, "Scenario folder (default config/scenarios)");
  cmd->add_option("--jobs", args->jobs, "Parallel runs (default: all cores)");
  cmd->add_flag("--quick", args->quick, "Small grids for a quick check of the report (validation)");
  cmd->add_option("--sensor", args->sensor, "patterns: only this sensor model (horizon, avia, mid40, ...)");
  cmd->add_option(
      "--pattern", args->pattern,
      "patterns: a Livox scan table (docs/FORMATS.md) that drives --sensor instead of its built-in pattern");
  cmd->callback([args] {
    Context ctx;
    ctx.config = make_config(args->config, "");
    make_config(args->config, args->mode);  // validates --mode before anything runs
    ctx.mode = args->mode;
    ctx.out = args->out;
    ctx.scenarios = args->scenarios;
    ctx.quick = args->quick;
    if (!args->sensor.empty()) {
      ctx.sensor = parse_sensor_model(args->sensor);
      if (!ctx.sensor) throw InputError(fmt::format("--sensor '{}': unknown sensor model", args->sensor));
    }
    if (!args->pattern.empty()) {
      if (!ctx.sensor)
        throw InputError("--pattern: needs --sensor (the model whose point rate and FoV the table uses)");
      if (!std::filesystem::is_regular_file(args->pattern))
        throw InputError(fmt::format("--pattern: file not found: {}", args->pattern));
      ctx.pattern_file = args->pattern;
    }
    if (args->jobs && *args->jobs < 1)
      throw InputError(fmt::format("--jobs {}: expected a positive number of parallel runs", *args->jobs));
    ctx.threads = args->jobs ? *args->jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    make_output_dir(ctx.out);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, ctx.threads);
    const std::vector<std::pair<std::string, Section (*)(const Context&)>> all{
        {"density", density},           {"speed", speed},
        {"trajectories", trajectories}, {"sensors", sensors},
        {"real-flights", real_flights}, {"validation", validation},
        {"adversity", adversity},       {"patterns", patterns}};
    std::vector<Section> sections;
    for (const auto& [name, run] : all) {
      if (args->name != "all" && args->name != name) continue;
      if (args->name == "all" && name == "patterns") continue;  // a simulator study, not part of docs/RESULTS.md
      sections.push_back(run(ctx));
      // Markdown tables next to the figures, for docs/RESULTS.md.
      std::ofstream md(ctx.out / (name + ".md"));
      for (const Table& t : sections.back().tables) md << t.markdown() << "\n";
      for (const Table& t : sections.back().tables) fmt::print("\n{}", t.markdown());
    }
    write_report(ctx.out, sections, fmt::format("mavtrack experiment {} --out {}", args->name, args->out));
    fmt::print("\nWrote {}/report.html\n", ctx.out.string());
  });
}

}  // namespace mavtrack::cli
