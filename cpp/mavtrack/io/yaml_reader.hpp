// Strict, validating access to YAML documents for mavtrack's configuration files: every accessor
// checks the type and range of a value and reports errors as "file:line: key.path: problem".
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace mavtrack {

class YamlReader {
 public:
  using Keys = std::initializer_list<std::string_view>;

  /// `source` names the document in error messages (a file path).
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  /// Parses `text`; a syntax error is reported with the document's name and line.
  YAML::Node load(const std::string& text) const;

  /// Throws InputError "source:line: path: problem".
  [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& problem) const;

  /// "a mapping", "a list", ... for messages.
  static const char* type_name(const YAML::Node& n);
  /// `parent.key`, the way error messages spell key paths.
  static std::string join(const std::string& parent, std::string_view key);

  /// Fails unless `n` is a mapping.
  const YAML::Node& map(const YAML::Node& n, const std::string& path) const;
  /// Rejects keys outside `allowed` (naming them) and duplicate keys.
  void check_keys(const YAML::Node& map, const std::string& path, Keys allowed, std::string_view what = "") const;
  /// Checks the keys of mapping `n`, then calls `handle(key, value, key_path)` for each entry.
  void for_each(const YAML::Node& n, const std::string& path, Keys allowed,
                const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& handle) const;
  /// The value of `key` in `parent`; fails when it is absent and `required`.
  YAML::Node get(const YAML::Node& parent, std::string_view key, const std::string& path, bool required) const;

  double number(const YAML::Node& n, const std::string& path) const;
  double positive(const YAML::Node& n, const std::string& path) const;
  double non_negative(const YAML::Node& n, const std::string& path) const;
  /// A number in [lo, hi] (`what` describes the range in the message, e.g. "reflectivity").
  double in_range(const YAML::Node& n, const std::string& path, double lo, double hi,
                  std::string_view what = "value") const;
  /// A whole number in [1, 10^6].
  int count(const YAML::Node& n, const std::string& path) const;
  std::uint64_t unsigned_integer(const YAML::Node& n, const std::string& path) const;
  bool boolean(const YAML::Node& n, const std::string& path) const;
  std::string string(const YAML::Node& n, const std::string& path) const;
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& path) const;
  /// null -> none, else a number.
  std::optional<double> optional_number(const YAML::Node& n, const std::string& path) const;

 private:
  std::string source_;
};

}  // namespace mavtrack
