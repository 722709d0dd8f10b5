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
#include "mavtrack/io/scenario_yaml.hpp"
#include "mavtrack/io/track_output.hpp"
#include "options.hpp"

namespace mavtrack::cli {
namespace {

struct Row {
  std::string flight, sensor;
  Metrics metrics;
  double validated = 0, points_per_s = 0;
};

/// Replays every real flight of `dir` (one scenario per flight and sensor) in parallel.
std::vector<Row> run_real_flights(const std::filesystem::path& dir, const TrackerConfig& cfg, int jobs) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(dir)) throw InputError(fmt::format("{}: no such directory", dir.string()));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(fmt::format("{}: no scenario files", dir.string()));
  std::vector<Row> rows(files.size());
  std::atomic<int> done{0};
  std::mutex print;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::max(1, jobs));
  tbb::parallel_for(std::size_t{0}, files.size(), [&](std::size_t i) {
    const Scenario sc = load_scenario(files[i]);
    EvalOptions opt;
    const EvalResult r = evaluate(sc, cfg, opt);
    Row& row = rows[i];
    row.sensor = std::string(to_string(sc.sensor.model));
    row.flight = files[i].stem().string();
    if (const auto pos = row.flight.find('_'); row.flight.rfind(row.sensor + "_", 0) == 0)
      row.flight = row.flight.substr(pos + 1);
    row.metrics = r.metrics;
    row.validated = r.validated_fraction;
    row.points_per_s = r.stats.processing_s > 0 ? r.stats.points_processed / r.stats.processing_s : 0;
    std::lock_guard lock(print);
    fmt::print("[{}/{}] {:<16} {:<8} RMSE {:.3f} m  persistence {:.3f}\n", ++done, files.size(), row.flight,
               row.sensor, r.metrics.ate_rmse_m, r.metrics.persistence);
    std::fflush(stdout);
  });
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.sensor, a.flight) < std::tie(b.sensor, b.flight);
  });
  return rows;
}

}  // namespace

void add_experiment(CLI::App& app) {
  struct Args {
    std::string name, out, config, mode = "adaptive", scenarios = "config/scenarios/real";
    int jobs = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("experiment", "Run an experiment and write its tables");
  cmd->add_option("name", args->name, "real-flights: every replay of a real flight, per sensor")
      ->required()
      ->check(CLI::IsMember({"real-flights"}));
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--config", args->config, "Tracker configuration (YAML)");
  cmd->add_option("--mode", args->mode, "adaptive | fixed:HZ");
  cmd->add_option("--scenarios", args->scenarios, "Folder of real-flight scenarios (default config/scenarios/real)");
  cmd->add_option("--jobs", args->jobs, "Parallel runs (default: all cores)");
  cmd->callback([args] {
    const TrackerConfig cfg = make_config(args->config, args->mode);
    const std::filesystem::path out(args->out);
    make_output_dir(out);
    const int jobs = args->jobs > 0 ? args->jobs : static_cast<int>(std::thread::hardware_concurrency());
    const std::vector<Row> rows = run_real_flights(args->scenarios, cfg, jobs);

    std::ofstream csv(out / "real_flights.csv"), md(out / "real_flights.md");
    csv << "flight,sensor,ate_rmse_m,max_error_m,persistence,track_losses,validated_fraction,gt_duration_s\n";
    md << "| flight | sensor | ATE RMSE (cm) | max error (cm) | persistence | losses | validated |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
      const Metrics& m = r.metrics;
      csv << fmt::format("{},{},{:.4f},{:.4f},{:.4f},{},{:.3f},{:.2f}\n", r.flight, r.sensor, m.ate_rmse_m,
                         m.max_error_m, m.persistence, m.track_losses, r.validated, m.gt_duration_s);
      md << fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.3f} | {} | {:.2f} |\n", r.flight, r.sensor,
                        100 * m.ate_rmse_m, 100 * m.max_error_m, m.persistence, m.track_losses, r.validated);
    }
    csv.flush();
    md.flush();
    std::ifstream in(out / "real_flights.md");
    fmt::print("\n{}", std::string(std::istreambuf_iterator<char>(in), {}));
  });
}

}  // namespace mavtrack::cli
