// Runs `mavtrack track` on faulted copies of a clean recording and sorts each outcome into the
// fault-class table of docs/RELIABILITY.md: a clean error (exit 2 naming the input), handled
// (exit 0; every rejection and clock reset counted and announced; the track over the part the
// fault leaves alone equals the clean run's within 1 cm; the track reaches the end of the data),
// or a silent wrong result (anything else that exits 0). Crashes (another exit code) are a
// column of their own.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../cli_run.hpp"

namespace mavtrack::test {

struct TrackRow {
  double t = 0;
  std::string stream, status;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

inline std::vector<TrackRow> read_estimates(const std::filesystem::path& dir) {
  std::ifstream in(dir / "estimates.csv");
  std::vector<TrackRow> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (c.size() != 14) continue;
    rows.push_back({std::stod(c[0]), c[8], c[11], {std::stod(c[1]), std::stod(c[2]), std::stod(c[3])}});
  }
  return rows;
}

/// One faulted input and what of the clean track it leaves alone.
struct FaultCase {
  std::string fault_class, name;
  std::filesystem::path input;
  /// The clean track over [from, to] s must appear unchanged, `shift_s` later.
  double from = 0, to = 1e9, shift_s = 0;
  /// The faulted run's last estimate must reach this time (the end of the data it holds).
  double end_t = 0;
  /// Compare the clean track with the faulted run's first segment only (up to a clock reset), and
  /// require a track after it.
  bool first_segment = false;
};

/// A case of `fault_class` whose fault leaves the whole clean track alone, or only [from, to].
inline FaultCase fault(std::string fault_class, std::string name, double from = 0, double to = 1e9, double shift_s = 0,
                       bool first_segment = false) {
  FaultCase c;
  c.fault_class = std::move(fault_class);
  c.name = std::move(name);
  c.from = from;
  c.to = to;
  c.shift_s = shift_s;
  c.first_segment = first_segment;
  return c;
}

struct FaultOutcome {
  enum Kind { clean_error, handled, silent, crash } kind = silent;
  std::string why;
};

/// Classifies one run of `mavtrack track` on `c.input` (outputs in `out`) against the clean run
/// in `clean`.
inline FaultOutcome classify(const FaultCase& c, const cli_run::Result& r, const std::filesystem::path& out,
                             const std::filesystem::path& clean) {
  if (r.code != 0 && r.code != 2) return {FaultOutcome::crash, "exit " + std::to_string(r.code) + ": " + r.output};
  if (r.code == 2) {
    if (r.output.find("error: " + c.input.string()) != std::string::npos) return {FaultOutcome::clean_error, ""};
    return {FaultOutcome::silent, "exit 2 without naming the input: " + r.output};
  }
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  // MAVTRACK_FAULTS_TRACK_ONLY=1 judges the track alone (for a build that counts nothing).
  if (std::getenv("MAVTRACK_FAULTS_TRACK_ONLY")) {
  } else if (!s.contains("points_read") || !s.contains("points_rejected")) {
    return {FaultOutcome::silent, "summary.json does not account for the points"};
  } else {
    std::int64_t rejected = 0;
    for (const auto& [reason, n] : s["points_rejected"].items()) rejected += n.get<std::int64_t>();
    if (s["points_processed"].get<std::int64_t>() + rejected != s["points_read"].get<std::int64_t>())
      return {FaultOutcome::silent, "counts do not add up"};
    if ((rejected > 0 || s.value("clock_resets", 0) > 0) &&
        r.output.find("warning: " + c.input.string()) == std::string::npos)
      return {FaultOutcome::silent, "rejections or resets without a warning"};
  }
  // Per stream, the faulted run's estimates by time (its first segment only, when asked).
  std::map<std::string, std::map<double, Eigen::Vector3d>> got;
  const std::vector<TrackRow> rows = read_estimates(out);
  bool reset_seen = false;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (c.first_segment && i > 0 && rows[i].t < rows[i - 1].t - 0.3) {
      reset_seen = true;  // the track goes on after the clock reset
      break;
    }
    got[rows[i].stream][rows[i].t - c.shift_s] = rows[i].p;
  }
  if (c.first_segment && !reset_seen) return {FaultOutcome::silent, "no track after the clock reset"};
  const double last = rows.empty() ? -1e18 : rows.back().t;
  int matched = 0;
  // Each clean estimate in [from, to] has one of the same stream within 1 ms (a track that starts
  // a point later has its frames a point later) and 1 cm.
  for (const TrackRow& row : read_estimates(clean)) {
    if (row.t < c.from || row.t > c.to) continue;
    const std::map<double, Eigen::Vector3d>& s = got[row.stream];
    auto it = s.lower_bound(row.t - 0.001);
    if (it == s.end() || it->first > row.t + 0.001)
      return {FaultOutcome::silent, "no estimate at " + std::to_string(row.t)};
    if ((it->second - row.p).norm() > 0.01)
      return {FaultOutcome::silent, "estimate at " + std::to_string(row.t) + " moved by " +
                                        std::to_string((it->second - row.p).norm()) + " m"};
    ++matched;
  }
  if (matched == 0 && c.to > c.from) return {FaultOutcome::silent, "nothing to compare"};
  if (last < c.end_t) return {FaultOutcome::silent, "the track ends at " + std::to_string(last)};
  return {FaultOutcome::handled, ""};
}

/// The table rows: per fault class, cases tried, clean errors, handled, silent wrong results and
/// crashes; printed, and every silent result or crash a test failure.
class FaultTable {
 public:
  void add(const FaultCase& c, const FaultOutcome& o) {
    Counts& n = classes_[c.fault_class];
    if (n.tried == 0) order_.push_back(c.fault_class);
    ++n.tried;
    ++n.by[o.kind];
    if (o.kind == FaultOutcome::silent || o.kind == FaultOutcome::crash)
      ADD_FAILURE() << c.fault_class << " / " << c.name << ": " << o.why;
  }
  void print() const {
    std::printf("| fault class | cases tried | clean errors | handled | silent wrong results | crashes |\n");
    std::printf("|---|---|---|---|---|---|\n");
    Counts total;
    for (const std::string& k : order_) {
      const Counts& n = classes_.at(k);
      std::printf("| %s | %d | %d | %d | %d | %d |\n", k.c_str(), n.tried, n.by[0], n.by[1], n.by[2], n.by[3]);
      total.tried += n.tried;
      for (int i = 0; i < 4; ++i) total.by[i] += n.by[i];
    }
    std::printf("| all | %d | %d | %d | %d | %d |\n", total.tried, total.by[0], total.by[1], total.by[2], total.by[3]);
  }

 private:
  struct Counts {
    int tried = 0;
    int by[4] = {};
  };
  std::map<std::string, Counts> classes_;
  std::vector<std::string> order_;
};

}  // namespace mavtrack::test
