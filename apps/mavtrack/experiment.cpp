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
                  "fixed-vs-adaptive: the paper's circle and open-area flights at every fixed frequency and adaptive")
      ->required()
      ->check(CLI::IsMember({"real-flights", "fixed-vs-adaptive"}));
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
    const int threads = args->jobs > 0 ? args->jobs : static_cast<int>(std::thread::hardware_concurrency());
    std::vector<Row> rows = run_jobs(jobs, cfg, threads);
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
      return std::tie(a.sensor, a.flight) < std::tie(b.sensor, b.flight);
    });
    write_tables(rows, out, args->name == "real-flights" ? "real_flights" : "fixed_vs_adaptive");
  });
}

}  // namespace mavtrack::cli
