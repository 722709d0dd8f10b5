#include "mavtrack/io/scan_table.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string_view>
#include <vector>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/pose.hpp"

namespace mavtrack {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = s.find(',', start);
    cells.push_back(trim(s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::optional<double> number(std::string_view s) {
  double v = 0;
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || b == e || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

ScanPattern::Table parse_scan_table(std::istream& in, const std::string& source_name) {
  std::string line;
  int line_no = 0;
  bool header = false;
  ScanPattern::Table out;
  static const char* kColumns[] = {"Time/s", "Azimuth/deg", "Zenith/deg"};
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    const std::vector<std::string_view> cells = split(t);
    if (!header) {
      if (cells.size() != 3 || cells[0] != kColumns[0] || cells[1] != kColumns[1] || cells[2] != kColumns[2])
        throw InputError(fmt::format("{}:{}: not a Livox scan table: expected the header '{}', got '{}'", source_name,
                                     line_no, kScanTableHeader, t));
      header = true;
      continue;
    }
    if (cells.size() != 3)
      throw InputError(
          fmt::format("{}:{}: expected 3 values (index, azimuth, zenith), got {}", source_name, line_no, cells.size()));
    double v[3];
    for (int k = 0; k < 3; ++k) {
      const auto x = number(cells[static_cast<std::size_t>(k)]);
      if (!x)
        throw InputError(fmt::format("{}:{}: column '{}': not a number: '{}'", source_name, line_no, kColumns[k],
                                     cells[static_cast<std::size_t>(k)]));
      v[k] = *x;
    }
    if (v[1] < 0.0 || v[1] > 360.0)
      throw InputError(fmt::format("{}:{}: azimuth {} deg out of range (0..360)", source_name, line_no, v[1]));
    if (v[2] < 0.0 || v[2] > 180.0)
      throw InputError(fmt::format("{}:{}: zenith {} deg out of range (0..180)", source_name, line_no, v[2]));
    const double az = deg_to_rad(v[1]), zen = deg_to_rad(v[2]);
    out.emplace_back(std::sin(zen) * std::cos(az), std::sin(zen) * std::sin(az), std::cos(zen));
  }
  if (!header)
    throw InputError(fmt::format("{}: empty file (expected the header '{}')", source_name, kScanTableHeader));
  if (out.empty())
    throw InputError(fmt::format("{}: scan table without shots (no rows after the header)", source_name));
  return out;
}

std::shared_ptr<const ScanPattern::Table> load_scan_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open scan table", path.string()));
  return std::make_shared<const ScanPattern::Table>(parse_scan_table(in, path.string()));
}

}  // namespace mavtrack
