// Typed YAML configuration with precise errors (STYLE.md "Configuration").
//
// Every config file has a typed home: a struct whose fields carry units in their
// names and documented defaults. A parse function walks the YAML with a
// ConfigReader, which checks types, ranges and required keys, rejects unknown and
// duplicate keys, and reports the first problem as
//
//   firmware_config/robot.yaml:12:3: link.heartbeat_period_s: expected a number in [0.01, 10], got 0
//
// i.e. file, 1-based line and column, and the full key path. Loading is meant to
// happen once at start-up; programs print the status message and exit with code 2.
//
// Invariants: non-finite numbers (.nan, .inf) are always rejected; booleans are
// exactly `true` or `false`; integers must be written without a fraction.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "yaml-cpp/yaml.h"

namespace avs::common {

// Inclusive numeric bounds for a config value.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  static Range AtLeast(double v) { return {v, std::numeric_limits<double>::infinity()}; }
  static Range Positive() { return {std::nextafter(0.0, 1.0), std::numeric_limits<double>::infinity()}; }
};

// A parsed YAML document and the name of the file it came from.
struct ConfigDocument {
  std::shared_ptr<const std::string> file;
  YAML::Node root;
};

// Reads and parses `path`. Syntax errors come back as InvalidArgument naming file,
// line and column; an unreadable file as NotFound.
absl::StatusOr<ConfigDocument> LoadConfigFile(const std::string& path);
// Parses YAML text; `name` stands for the file in messages.
absl::StatusOr<ConfigDocument> ParseConfigString(std::string_view text, std::string name);

class ConfigReader;

namespace internal {
// Scalar and sequence conversions. Each returns an empty string on success, or a
// description of what was expected; `where` is set to the offending node's mark.
std::string Convert(const YAML::Node& node, bool* out, YAML::Mark* where);
std::string Convert(const YAML::Node& node, double* out, YAML::Mark* where);
std::string Convert(const YAML::Node& node, int64_t* out, YAML::Mark* where);
std::string Convert(const YAML::Node& node, int* out, YAML::Mark* where);
std::string Convert(const YAML::Node& node, uint32_t* out, YAML::Mark* where);
std::string Convert(const YAML::Node& node, std::string* out, YAML::Mark* where);

// Declared first so that lists of lists (e.g. polygons) resolve either way round.
template <typename T, size_t N>
std::string Convert(const YAML::Node& node, std::array<T, N>* out, YAML::Mark* where);
template <typename T>
std::string Convert(const YAML::Node& node, std::vector<T>* out, YAML::Mark* where);

template <typename T>
std::string Convert(const YAML::Node& node, std::vector<T>* out, YAML::Mark* where) {
  if (!node.IsSequence()) {
    *where = node.Mark();
    return "expected a list";
  }
  std::vector<T> values;
  values.reserve(node.size());
  for (const YAML::Node& item : node) {
    T value{};
    std::string err = Convert(item, &value, where);
    if (!err.empty()) return err;
    values.push_back(std::move(value));
  }
  *out = std::move(values);
  return {};
}

template <typename T, size_t N>
std::string Convert(const YAML::Node& node, std::array<T, N>* out, YAML::Mark* where) {
  if (!node.IsSequence() || node.size() != N) {
    *where = node.Mark();
    return "expected a list of " + std::to_string(N) + " values";
  }
  for (size_t i = 0; i < N; ++i) {
    std::string err = Convert(node[i], &(*out)[i], where);
    if (!err.empty()) return err;
  }
  return {};
}

template <typename T>
constexpr bool kIsNumber = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

std::string FormatRange(const Range& r);
std::string Describe(const YAML::Node& node);
}  // namespace internal

// Walks one YAML mapping. Collects the first error; later calls become no-ops so a
// parse function can be written straight through and end with `return r.Finish();`.
class ConfigReader {
 public:
  // Reads the document's root, which must be a mapping.
  explicit ConfigReader(const ConfigDocument& doc);
  ConfigReader(std::shared_ptr<const std::string> file, YAML::Node node, std::string path);

  // Reads a required key into `*out`.
  template <typename T>
  ConfigReader& Required(std::string_view key, T* out, std::optional<Range> range = std::nullopt) {
    Read(key, out, range, /*required=*/true);
    return *this;
  }
  // Reads an optional key; `*out` keeps its default when the key is absent.
  template <typename T>
  ConfigReader& Optional(std::string_view key, T* out, std::optional<Range> range = std::nullopt) {
    Read(key, out, range, /*required=*/false);
    return *this;
  }
  // Reads a string that must be one of `choices`, mapping it to a value.
  template <typename E>
  ConfigReader& Enum(std::string_view key, E* out,
                     const std::vector<std::pair<std::string_view, E>>& choices, bool required) {
    std::string name;
    YAML::Node node;
    if (!Lookup(key, required, &node)) return *this;
    YAML::Mark where;
    if (std::string err = internal::Convert(node, &name, &where); !err.empty()) {
      Fail(where, key, err + ", got " + internal::Describe(node));
      return *this;
    }
    std::string options;
    for (const auto& [n, v] : choices) {
      if (n == name) {
        *out = v;
        return *this;
      }
      options += (options.empty() ? "" : ", ") + std::string(n);
    }
    Fail(node.Mark(), key, "expected one of {" + options + "}, got '" + name + "'");
    return *this;
  }
  // Descends into a nested mapping. `parse` runs only when the key is present.
  ConfigReader& Section(std::string_view key, bool required,
                        const std::function<void(ConfigReader&)>& parse);
  // Reads a list of mappings; `parse` runs once per item with its index.
  ConfigReader& List(std::string_view key, bool required,
                     const std::function<void(ConfigReader&, size_t)>& parse);
  // True if `key` is present (and marks it as known).
  bool Has(std::string_view key);

  // Records a semantic error found by the caller (e.g. two fields that disagree),
  // pointing at `key`'s value, or at this mapping when the key is absent.
  void Error(std::string_view key, std::string_view message);
  // "file:line:col" of `key`'s value (or of this mapping).
  std::string Where(std::string_view key) const;

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  bool ok() const { return status_->ok(); }

  // Checks for unknown and duplicate keys, then returns the first error, if any.
  absl::Status Finish();

 private:
  template <typename T>
  void Read(std::string_view key, T* out, const std::optional<Range>& range, bool required) {
    YAML::Node node;
    if (!Lookup(key, required, &node)) return;
    YAML::Mark where;
    T value{};
    if (std::string err = internal::Convert(node, &value, &where); !err.empty()) {
      Fail(where, key, err + ", got " + internal::Describe(node));
      return;
    }
    if constexpr (internal::kIsNumber<T>) {
      if (range && (static_cast<double>(value) < range->min || static_cast<double>(value) > range->max)) {
        Fail(node.Mark(), key,
             "expected a number in " + internal::FormatRange(*range) + ", got " + node.Scalar());
        return;
      }
    }
    *out = std::move(value);
  }
  ConfigReader(const ConfigReader& parent, YAML::Node node, std::string path);
  bool Lookup(std::string_view key, bool required, YAML::Node* node);
  void Fail(const YAML::Mark& mark, std::string_view key, std::string_view message);
  std::string KeyPath(std::string_view key) const;

  std::shared_ptr<const std::string> file_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
  // Shared by a reader and the readers it spawns, so the first error wins.
  std::shared_ptr<absl::Status> status_;
};

// "file:line:col" for a node.
std::string FormatMark(const std::string& file, const YAML::Mark& mark);

}  // namespace avs::common
