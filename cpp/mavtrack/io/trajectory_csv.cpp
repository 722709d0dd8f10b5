#include "mavtrack/io/trajectory_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
namespace {

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

/// Splits one CSV record; quoted cells may contain commas and doubled quotes ("""world""").
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

template <typename T>
std::optional<T> parse_number(const std::string& s) {
  T v{};
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || first == last) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

MocapSamples parse_trajectory_csv(std::istream& in, const std::string& source_name) {
  MocapSamples out;
  std::string line;
  int line_no = 0;
  // Header: the first line that is neither empty nor a '#' comment.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    header = split_csv(t);
    break;
  }
  if (header.empty()) throw InputError(fmt::format("{}: empty file (no header line)", source_name));
  const int header_line = line_no;
  auto column = [&](std::initializer_list<const char*> names) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < header.size(); ++i)
      for (const char* n : names)
        if (lower(header[i]) == n) return i;
    return std::nullopt;
  };
  std::optional<std::size_t> ct = column({"rosbagtimestamp"});
  if (ct) {
    out.format = TrajectoryCsvFormat::rosbag_ns;
  } else {
    ct = column({"t", "time", "timestamp"});
    out.format = TrajectoryCsvFormat::plain_s;
  }
  // Sequence numbers restore the publication times of batched stamps (restore_sequence_times).
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  const std::size_t cseq = out.format == TrajectoryCsvFormat::rosbag_ns ? column({"seq"}).value_or(kNone) : kNone;
  const auto cx = column({"x"}), cy = column({"y"}), cz = column({"z"});
  std::vector<std::string> missing;
  if (!ct) missing.emplace_back("rosbagTimestamp or t");
  if (!cx) missing.emplace_back("x");
  if (!cy) missing.emplace_back("y");
  if (!cz) missing.emplace_back("z");
  if (!missing.empty())
    throw InputError(fmt::format("{}:{}: header lacks column(s) {} (expected 'rosbagTimestamp,...,x,y,z' or 't,x,y,z')",
                                 source_name, header_line, fmt::join(missing, ", ")));
  // Every row must hold the seq column too: the error message quotes the bad cell.
  const std::size_t need = std::max({*ct, *cx, *cy, *cz, cseq == kNone ? 0 : cseq}) + 1;

  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string trimmed = trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> cells = split_csv(trimmed);
    if (cells.size() < need)
      throw InputError(
          fmt::format("{}:{}: expected at least {} cells, got {}", source_name, line_no, need, cells.size()));
    auto bad = [&](std::size_t c) {
      return InputError(
          fmt::format("{}:{}: column '{}': not a number: '{}'", source_name, line_no, header[c], cells[c]));
    };
    double t;
    if (out.format == TrajectoryCsvFormat::rosbag_ns) {
      // Integer nanoseconds (~1.7e18) do not fit a double exactly: keep them relative to the first.
      const auto ns = parse_number<std::int64_t>(cells[*ct]);
      if (!ns) throw bad(*ct);
      if (first) out.time_base_ns = *ns;
      t = ns_to_s(*ns - out.time_base_ns);
    } else {
      const auto s = parse_number<double>(cells[*ct]);
      if (!s) throw bad(*ct);
      t = *s;
    }
    Eigen::Vector3d p;
    const std::size_t cols[3] = {*cx, *cy, *cz};
    for (int k = 0; k < 3; ++k) {
      const auto v = parse_number<double>(cells[cols[k]]);
      if (!v) throw bad(cols[k]);
      p[k] = *v;
    }
    if (cseq != kNone) {
      const auto q = cells.size() > cseq ? parse_number<std::int64_t>(cells[cseq]) : std::nullopt;
      if (!q) throw bad(cseq);
      out.seq.push_back(*q);
    }
    out.t.push_back(t);
    out.p.push_back(p);
    first = false;
  }
  if (out.t.empty()) throw InputError(fmt::format("{}: no samples after the header", source_name));
  return out;
}

MocapSamples read_trajectory_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  return parse_trajectory_csv(in, path.string());
}

MocapSamples restore_sequence_times(MocapSamples s) {
  const std::size_t n = s.t.size();
  if (s.seq.size() != n || n < 3) return s;
  for (std::size_t i = 1; i < n; ++i)
    if (s.seq[i] <= s.seq[i - 1] || s.t[i] < s.t[i - 1]) return s;  // not one publisher's stream
  std::vector<double> dt;
  for (std::size_t i = 1; i < n; ++i)
    if (s.seq[i] == s.seq[i - 1] + 1 && s.t[i] > s.t[i - 1]) dt.push_back(s.t[i] - s.t[i - 1]);
  if (dt.empty()) return s;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  const double period = 0.97 * dt[dt.size() / 2];
  for (std::size_t i = n - 1; i-- > 0;)
    s.t[i] = std::min(s.t[i], s.t[i + 1] - static_cast<double>(s.seq[i + 1] - s.seq[i]) * period);
  return s;
}

Trajectory load_mocap_trajectory(const std::filesystem::path& path, const MocapCleaning& cleaning) {
  const MocapSamples s = restore_sequence_times(read_trajectory_csv(path));
  try {
    return make_from_mocap(s.t, s.p, cleaning);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: {}", path.string(), e.what()));
  }
}

}  // namespace mavtrack
