#include "mavtrack/io/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <vector>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
const char* YamlReader::type_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return n.Tag() == "!" ? "a quoted string" : "a scalar";
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Undefined: return "nothing";
  }
  return "?";
}

YAML::Node YamlReader::load(const std::string& text) const {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}: YAML syntax error: {}", source_, e.mark.line + 1, e.msg));
  }
}

void YamlReader::fail(const YAML::Node& at, const std::string& path, const std::string& problem) const {
  const int line = at.IsDefined() ? at.Mark().line : -1;
  const std::string where = path.empty() ? "(document)" : path;
  if (line >= 0) throw InputError(fmt::format("{}:{}: {}: {}", source_, line + 1, where, problem));
  throw InputError(fmt::format("{}: {}: {}", source_, where, problem));
}

std::string YamlReader::join(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : fmt::format("{}.{}", parent, key);
}

const YAML::Node& YamlReader::map(const YAML::Node& n, const std::string& path) const {
  if (!n.IsMap()) fail(n, path, fmt::format("expected a mapping, got {}", type_name(n)));
  return n;
}

void YamlReader::check_keys(const YAML::Node& m, const std::string& path, Keys allowed, std::string_view what) const {
  std::set<std::string> seen;
  for (const auto& kv : m) {
    if (!kv.first.IsScalar()) fail(kv.first, path, "keys must be plain names");
    const std::string key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::vector<std::string_view> names(allowed.begin(), allowed.end());
      fail(kv.first, join(path, key),
           fmt::format("unknown key{} (allowed: {})", what.empty() ? "" : fmt::format(" for {}", what),
                       fmt::join(names, ", ")));
    }
    if (!seen.insert(key).second) fail(kv.first, join(path, key), "duplicate key");
  }
}

void YamlReader::for_each(
    const YAML::Node& n, const std::string& path, Keys allowed,
    const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& handle) const {
  map(n, path);
  check_keys(n, path, allowed);
  for (const auto& kv : n) handle(kv.first.Scalar(), kv.second, join(path, kv.first.Scalar()));
}

YAML::Node YamlReader::get(const YAML::Node& parent, std::string_view key, const std::string& path,
                           bool required) const {
  const YAML::Node n = parent[std::string(key)];
  if (required && !n.IsDefined()) fail(parent, join(path, key), "required key is missing");
  return n;
}

double YamlReader::number(const YAML::Node& n, const std::string& path) const {
  if (!n.IsScalar() || n.Tag() == "!") fail(n, path, fmt::format("expected a number, got {}", type_name(n)));
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(n, path, fmt::format("expected a number, got '{}'", n.Scalar()));
  }
  if (!std::isfinite(v)) fail(n, path, fmt::format("expected a finite number, got '{}'", n.Scalar()));
  return v;
}

double YamlReader::positive(const YAML::Node& n, const std::string& path) const {
  const double v = number(n, path);
  if (!(v > 0)) fail(n, path, fmt::format("must be positive, got {}", v));
  return v;
}

double YamlReader::non_negative(const YAML::Node& n, const std::string& path) const {
  const double v = number(n, path);
  if (v < 0) fail(n, path, fmt::format("must not be negative, got {}", v));
  return v;
}

double YamlReader::in_range(const YAML::Node& n, const std::string& path, double lo, double hi,
                            std::string_view what) const {
  const double v = number(n, path);
  if (v < lo || v > hi) fail(n, path, fmt::format("{} must lie in {}..{}, got {}", what, lo, hi, v));
  return v;
}

int YamlReader::count(const YAML::Node& n, const std::string& path) const {
  const double v = number(n, path);
  if (v < 1 || v != std::floor(v) || v > 1e6)
    fail(n, path, fmt::format("expected a positive integer, got '{}'", n.Scalar()));
  return static_cast<int>(v);
}

std::uint64_t YamlReader::unsigned_integer(const YAML::Node& n, const std::string& path) const {
  if (!n.IsScalar() || n.Tag() == "!") fail(n, path, fmt::format("expected an integer, got {}", type_name(n)));
  const std::string& s = n.Scalar();
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty())
    fail(n, path, fmt::format("expected a non-negative integer, got '{}'", s));
  return v;
}

bool YamlReader::boolean(const YAML::Node& n, const std::string& path) const {
  bool b = false;
  if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<bool>::decode(n, b))
    fail(n, path, fmt::format("expected true or false, got {}", n.IsScalar() ? "'" + n.Scalar() + "'" : type_name(n)));
  return b;
}

std::string YamlReader::string(const YAML::Node& n, const std::string& path) const {
  if (!n.IsScalar()) fail(n, path, fmt::format("expected a string, got {}", type_name(n)));
  return n.Scalar();
}

Eigen::Vector3d YamlReader::vec3(const YAML::Node& n, const std::string& path) const {
  if (!n.IsSequence()) fail(n, path, fmt::format("expected a list of 3 numbers, got {}", type_name(n)));
  if (n.size() != 3) fail(n, path, fmt::format("expected a list of 3 numbers, got {} element(s)", n.size()));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const std::string at = fmt::format("{}[{}]", path, i);
    v[i] = number(n[i], at);
    // Positions and sizes of a lidar scene: anything beyond 1000 km is a typo, and would overflow
    // the simulator's and tracker's grids.
    if (std::abs(v[i]) > 1e6) fail(n[i], at, fmt::format("{} is beyond 1e6 m", v[i]));
  }
  return v;
}

std::optional<double> YamlReader::optional_number(const YAML::Node& n, const std::string& path) const {
  if (n.IsNull()) return std::nullopt;
  return number(n, path);
}

}  // namespace mavtrack
