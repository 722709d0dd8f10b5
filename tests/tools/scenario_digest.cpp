// Prints one digest line per evaluation of every scenario under the given folders, in several
// configurations (open and closed loop, automatic start, the fixed-rate baseline):
// scripts/check-identical.sh compares the lines before and after a change that must not change
// behaviour.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/io/scenario_yaml.hpp"
#include "support/output_digest.hpp"

namespace fs = std::filesystem;
using namespace mavtrack;

namespace {
struct Run {
  fs::path scenario;
  std::string variant;
};

std::string evaluate_one(const Run& run) {
  try {
    const Scenario sc = load_scenario(run.scenario);
    TrackerConfig base;
    EvalOptions options;
    if (run.variant == "closed") options.keep_in_fov = true;
    if (run.variant == "auto") options.auto_init = true;
    if (run.variant == "fixed10") {
      base.mode = TrackerMode::fixed;
      base.fixed_hz = 10.0;
    }
    const EvalResult r = evaluate(sc, config_for_scenario(sc, base), options);
    char line[512];
    std::snprintf(line, sizeof line, "%s %s %zu %016llx %zu\n", run.scenario.string().c_str(), run.variant.c_str(),
                  r.estimates.size(),
                  static_cast<unsigned long long>(test::digest_of(r.estimates, r.decisions, r.validations)),
                  r.demotions.size());
    return line;
  } catch (const std::exception& e) {
    return run.scenario.string() + " " + run.variant + " skipped: " + e.what() + "\n";
  }
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<Run> runs;
  for (int i = 1; i < argc; ++i) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(argv[i]))
      if (entry.path().extension() == ".yaml") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files)
      for (const char* variant : {"open", "closed", "auto", "fixed10"}) runs.push_back({f, variant});
  }
  const unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::string> lines(runs.size());
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (std::size_t k; (k = next++) < runs.size();) lines[k] = evaluate_one(runs[k]);
    });
  for (std::thread& t : pool) t.join();
  for (const std::string& l : lines) std::fputs(l.c_str(), stdout);
  return 0;
}
