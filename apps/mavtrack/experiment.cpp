#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"
#include "mavtrack/eval/density_study.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/svg_plot.hpp"
#include "mavtrack/sim/trajectory.hpp"
#include "mavtrack/io/track_output.hpp"
#include "options.hpp"

namespace mavtrack::cli {
namespace {

struct Job {
  std::filesystem::path scenario;
  std::string flight, mode;
};

struct Row {
  std::string flight, sensor, mode;
  Metrics metrics;
  double validated = 0;
};

std::vector<std::filesystem::path> scenario_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(dir)) throw InputError(fmt::format("{}: no such directory", dir.string()));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(fmt::format("{}: no scenario files", dir.string()));
  return files;
}

/// Evaluates every job in parallel (each simulates and tracks one scenario in one mode).
std::vector<Row> run_jobs(const std::vector<Job>& jobs, const TrackerConfig& base, int threads) {
  std::vector<Row> rows(jobs.size());
  std::atomic<int> done{0};
  std::mutex print;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::max(1, threads));
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
    const Scenario sc = load_scenario(jobs[i].scenario);
    const EvalResult r = evaluate(sc, make_config_mode(base, jobs[i].mode));
    Row& row = rows[i];
    row.sensor = std::string(to_string(sc.sensor.model));
    row.flight = jobs[i].flight;
    row.mode = jobs[i].mode;
    row.metrics = r.metrics;
    row.validated = r.validated_fraction;
    std::lock_guard lock(print);
    fmt::print("[{}/{}] {:<18} {:<8} {:<10} RMSE {:.3f} m  persistence {:.3f}\n", ++done, jobs.size(), row.flight,
               row.sensor, row.mode, r.metrics.ate_rmse_m, r.metrics.persistence);
    std::fflush(stdout);
  });
  return rows;
}

/// Writes DIR/NAME.csv and DIR/NAME.md (a Markdown table) and prints the table.
void write_tables(const std::vector<Row>& rows, const std::filesystem::path& out, const std::string& name) {
  std::ofstream csv(out / (name + ".csv")), md(out / (name + ".md"));
  csv << "flight,sensor,mode,ate_rmse_m,max_error_m,persistence,track_losses,validated_fraction,gt_duration_s\n";
  md << "| flight | sensor | mode | ATE RMSE (cm) | max error (cm) | persistence | losses | validated |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const Metrics& m = r.metrics;
    csv << fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{},{:.3f},{:.2f}\n", r.flight, r.sensor, r.mode, m.ate_rmse_m,
                       m.max_error_m, m.persistence, m.track_losses, r.validated, m.gt_duration_s);
    md << fmt::format("| {} | {} | {} | {:.1f} | {:.1f} | {:.3f} | {} | {:.2f} |\n", r.flight, r.sensor, r.mode,
                      100 * m.ate_rmse_m, 100 * m.max_error_m, m.persistence, m.track_losses, r.validated);
  }
  if (!csv.flush() || !md.flush()) throw InputError(fmt::format("{}: cannot write the tables", out.string()));
  std::ifstream in(out / (name + ".md"));
  fmt::print("\n{}", std::string(std::istreambuf_iterator<char>(in), {}));
}

/// The paper's density figure per sensor: points on a Tello vs distance for each integration time,
/// with the 4-point (HF) and 20-point (MF) thresholds and the distance up to which each is met.
void run_density(const std::filesystem::path& out, int threads) {
  const std::vector<SensorModel> sensors{SensorModel::horizon, SensorModel::avia, SensorModel::mid40,
                                         SensorModel::mid70, SensorModel::mid360, SensorModel::tele15};
  DensityStudyOptions opt;
  for (int d = 1; d <= 30; ++d) opt.distances.push_back(d);
  opt.integration_s = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5};
  std::vector<std::vector<DensitySample>> results(sensors.size());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::max(1, threads));
  tbb::parallel_for(std::size_t{0}, sensors.size(), [&](std::size_t i) {
    results[i] = measure_density(sensors[i], opt);
    fmt::print("density: {} done\n", to_string(sensors[i]));
    std::fflush(stdout);
  });
  std::ofstream csv(out / "density.csv"), md(out / "density.md");
  csv << "sensor,distance_m,integration_ms,mean_points,std_points,model_points,windows\n";
  md << "Largest distance (m) at which the mean count on a Tello reaches the HF (4) / MF (20) minimum:\n\n"
        "| sensor | 10 ms | 20 ms | 50 ms | 100 ms | 200 ms | 500 ms |\n|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string name(to_string(sensors[i]));
    Plot plot;
    plot.title = fmt::format("Points on a Tello vs distance ({})", name);
    plot.x_label = "distance (m)";
    plot.y_label = "returns on the MAV per frame";
    plot.log_y = true;
    plot.y_min = 0.1;
    md << "| " << name;
    const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
    for (std::size_t k = 0; k < opt.integration_s.size(); ++k) {
      const double I = opt.integration_s[k];
      PlotSeries measured, model;
      measured.label = fmt::format("{:.0f} ms (dashed: model)", 1000 * I);
      measured.color = model.color = colors[k % std::size(colors)];
      model.dashed = true;
      model.width = 1.0;
      for (const DensitySample& s : results[i]) {
        if (std::abs(s.integration_s - I) > 1e-9) continue;
        csv << fmt::format("{},{:.0f},{:.0f},{:.3f},{:.3f},{:.3f},{}\n", name, s.distance, 1000 * I, s.mean, s.stddev,
                           s.model, s.windows);
        measured.x.push_back(s.distance);
        measured.y.push_back(s.mean > 0 ? s.mean : NAN);
        measured.y_low.push_back(std::max(0.1, s.mean - s.stddev));
        measured.y_high.push_back(std::max(0.1, s.mean + s.stddev));
        model.x.push_back(s.distance);
        model.y.push_back(s.model);
      }
      plot.series.push_back(measured);
      plot.series.push_back(model);
      md << fmt::format(" | {:.0f} / {:.0f}", max_distance(results[i], I, 4), max_distance(results[i], I, 20));
    }
    md << " |\n";
    plot.lines.push_back({"HF minimum: 4 points", 4, false, "#333"});
    plot.lines.push_back({"MF minimum: 20 points", 20, false, "#333"});
    write_svg(plot, out / fmt::format("density_{}.svg", name));
  }
  md << "\nMeasured in the simulator: five hovering Tellos across the field of view, returns inside the MAV's box "
        "(grown by 3 sigma of range noise) per window.\n";
  if (!csv.flush() || !md.flush()) throw InputError(fmt::format("{}: cannot write the tables", out.string()));
  std::ifstream in(out / "density.md");
  fmt::print("\n{}", std::string(std::istreambuf_iterator<char>(in), {}));
}

/// The paper's speed figure: distance between consecutive detections vs MAV speed for each fixed
/// frame rate, against the ideal speed / rate; a Horizon watches a Tello crossing 12 m at 8 m.
void run_speed(const std::filesystem::path& out, int threads) {
  const std::vector<double> rates{1, 2, 5, 10, 20, 50, 100};
  const std::vector<double> speeds{0.2, 0.5, 1, 1.5, 2, 3, 4, 5, 6};
  struct Cell {
    double rate, speed, spacing = NAN, persistence = 0;
    int detections = 0;
  };
  std::vector<Cell> cells;
  for (double r : rates)
    for (double v : speeds) cells.push_back({r, v});
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::max(1, threads));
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
    const EvalResult r = evaluate(sc, make_config_mode(TrackerConfig{}, fmt::format("fixed:{}", c.rate)));
    // Spacing of consecutive detections (frames that measured the MAV) while the flight cruises.
    std::vector<Eigen::Vector3d> det;
    for (const Estimate& e : r.estimates)
      if (e.points > 0 && e.status != TrackStatus::lost) det.push_back(e.p);
    double sum = 0;
    for (std::size_t k = 1; k < det.size(); ++k) sum += (det[k] - det[k - 1]).norm();
    c.detections = static_cast<int>(det.size());
    if (det.size() > 1) c.spacing = sum / static_cast<double>(det.size() - 1);
    c.persistence = r.metrics.persistence;
  });
  std::ofstream csv(out / "speed.csv");
  csv << "rate_hz,speed_mps,mean_spacing_m,ideal_spacing_m,detections,persistence\n";
  Plot plot;
  plot.title = "Distance between consecutive detections (Horizon, Tello crossing at 8 m)";
  plot.x_label = "MAV speed (m/s)";
  plot.y_label = "distance between detections (m)";
  plot.log_y = true;
  plot.y_min = 0.001;
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"};
  for (std::size_t k = 0; k < rates.size(); ++k) {
    PlotSeries measured, ideal;
    measured.label = fmt::format("{:g} Hz (dashed: speed / rate)", rates[k]);
    measured.color = ideal.color = colors[k];
    ideal.dashed = true;
    ideal.width = 1.0;
    for (const Cell& c : cells) {
      if (c.rate != rates[k]) continue;
      csv << fmt::format("{:g},{:g},{:.4f},{:.4f},{},{:.3f}\n", c.rate, c.speed, c.spacing, c.speed / c.rate,
                         c.detections, c.persistence);
      // A run that lost the track (persistence < 0.5) has no meaningful spacing.
      measured.x.push_back(c.speed);
      measured.y.push_back(c.persistence >= 0.5 ? c.spacing : NAN);
      ideal.x.push_back(c.speed);
      ideal.y.push_back(c.speed / c.rate);
    }
    plot.series.push_back(measured);
    plot.series.push_back(ideal);
  }
  write_svg(plot, out / "speed.svg");
  if (!csv.flush()) throw InputError(fmt::format("{}: cannot write speed.csv", out.string()));
  std::ifstream in(out / "speed.csv");
  fmt::print("\n{}", std::string(std::istreambuf_iterator<char>(in), {}));
}

}  // namespace

void add_experiment(CLI::App& app) {
  struct Args {
    std::string name, out, config, mode = "adaptive", scenarios = "config/scenarios";
    int jobs = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("experiment", "Run an experiment and write its tables");
  cmd->add_option("name", args->name,
                  "real-flights: every replay of a real flight (SCENARIOS/real), per sensor; "
                  "fixed-vs-adaptive: the paper's circle and open-area flights at every fixed frequency and adaptive; "
                  "density: points on the MAV vs distance and integration time, per sensor; "
                  "speed: distance between consecutive detections vs MAV speed per fixed frame rate")
      ->required()
      ->check(CLI::IsMember({"real-flights", "fixed-vs-adaptive", "density", "speed"}));
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--config", args->config, "Tracker configuration (YAML)");
  cmd->add_option("--mode", args->mode, "adaptive | fixed:HZ (real-flights)");
  cmd->add_option("--scenarios", args->scenarios, "Scenario folder (default config/scenarios)");
  cmd->add_option("--jobs", args->jobs, "Parallel runs (default: all cores)");
  cmd->callback([args] {
    const TrackerConfig cfg = make_config(args->config, "");
    make_config(args->config, args->mode);  // validates --mode early
    const std::filesystem::path out(args->out), dir(args->scenarios);
    make_output_dir(out);
    const int threads = args->jobs > 0 ? args->jobs : static_cast<int>(std::thread::hardware_concurrency());
    if (args->name == "density") return run_density(out, threads);
    if (args->name == "speed") return run_speed(out, threads);
    std::vector<Job> jobs;
    if (args->name == "real-flights") {
      for (const auto& f : scenario_files(dir / "real")) {
        std::string flight = f.stem().string();
        for (const char* prefix : {"horizon_", "mid360_"})
          if (flight.rfind(prefix, 0) == 0) flight = flight.substr(std::string(prefix).size());
        jobs.push_back({f, flight, args->mode});
      }
    } else {
      for (const char* name : {"arena_circle", "hall_open_area"})
        for (const char* mode : {"fixed:1", "fixed:2", "fixed:5", "fixed:10", "fixed:20", "fixed:50", "fixed:100", "adaptive"})
          jobs.push_back({dir / (std::string(name) + ".yaml"), name, mode});
    }
    std::vector<Row> rows = run_jobs(jobs, cfg, threads);
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
      return std::tie(a.sensor, a.flight) < std::tie(b.sensor, b.flight);
    });
    write_tables(rows, out, args->name == "real-flights" ? "real_flights" : "fixed_vs_adaptive");
  });
}

}  // namespace mavtrack::cli
