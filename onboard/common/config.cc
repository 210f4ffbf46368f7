#include "onboard/common/config.h"

#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace avs::common {

std::string FormatMark(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return file;
  return absl::StrCat(file, ":", mark.line + 1, ":", mark.column + 1);
}

absl::StatusOr<ConfigDocument> ParseConfigString(std::string_view text, std::string name) {
  ConfigDocument doc;
  doc.file = std::make_shared<const std::string>(std::move(name));
  try {
    doc.root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(FormatMark(*doc.file, e.mark), ": YAML syntax error: ", e.msg));
  }
  return doc;
}

absl::StatusOr<ConfigDocument> LoadConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open file"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat(path, ": read error"));
  return ParseConfigString(text.str(), path);
}

namespace internal {

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined value";
  }
}

std::string FormatRange(const Range& r) {
  auto fmt = [](double v) {
    if (std::isinf(v)) return std::string(v < 0 ? "-inf" : "inf");
    std::ostringstream s;
    s << v;
    return s.str();
  };
  return "[" + fmt(r.min) + ", " + fmt(r.max) + "]";
}

namespace {
bool IsScalar(const YAML::Node& node, YAML::Mark* where) {
  *where = node.Mark();
  return node.IsScalar();
}
}  // namespace

std::string Convert(const YAML::Node& node, bool* out, YAML::Mark* where) {
  if (IsScalar(node, where)) {
    if (node.Scalar() == "true") return (*out = true), "";
    if (node.Scalar() == "false") return (*out = false), "";
  }
  return "expected true or false";
}

std::string Convert(const YAML::Node& node, double* out, YAML::Mark* where) {
  double v = 0;
  if (!IsScalar(node, where) || !absl::SimpleAtod(node.Scalar(), &v) || !std::isfinite(v)) {
    return "expected a finite number";
  }
  *out = v;
  return {};
}

std::string Convert(const YAML::Node& node, int64_t* out, YAML::Mark* where) {
  int64_t v = 0;
  if (!IsScalar(node, where) || !absl::SimpleAtoi(node.Scalar(), &v)) return "expected an integer";
  *out = v;
  return {};
}

std::string Convert(const YAML::Node& node, int* out, YAML::Mark* where) {
  int v = 0;
  if (!IsScalar(node, where) || !absl::SimpleAtoi(node.Scalar(), &v)) return "expected an integer";
  *out = v;
  return {};
}

std::string Convert(const YAML::Node& node, uint32_t* out, YAML::Mark* where) {
  uint32_t v = 0;
  if (!IsScalar(node, where) || !absl::SimpleAtoi(node.Scalar(), &v)) {
    return "expected a non-negative integer";
  }
  *out = v;
  return {};
}

std::string Convert(const YAML::Node& node, std::string* out, YAML::Mark* where) {
  if (!IsScalar(node, where)) return "expected a string";
  *out = node.Scalar();
  return {};
}

}  // namespace internal

ConfigReader::ConfigReader(const ConfigDocument& doc) : ConfigReader(doc.file, doc.root, "") {}

ConfigReader::ConfigReader(std::shared_ptr<const std::string> file, YAML::Node node, std::string path)
    : file_(std::move(file)),
      node_(std::move(node)),
      path_(std::move(path)),
      status_(std::make_shared<absl::Status>()) {
  if (!node_.IsMap()) {
    Fail(node_.Mark(), "", "expected a mapping of keys, got " + internal::Describe(node_));
  }
}

ConfigReader::ConfigReader(const ConfigReader& parent, YAML::Node node, std::string path)
    : file_(parent.file_), node_(std::move(node)), path_(std::move(path)), status_(parent.status_) {
  if (!node_.IsMap()) {
    Fail(node_.Mark(), "", "expected a mapping of keys, got " + internal::Describe(node_));
  }
}

std::string ConfigReader::KeyPath(std::string_view key) const {
  if (key.empty()) return path_.empty() ? "(top level)" : path_;
  return path_.empty() ? std::string(key) : absl::StrCat(path_, ".", std::string(key));
}

void ConfigReader::Fail(const YAML::Mark& mark, std::string_view key, std::string_view message) {
  if (!status_->ok()) return;
  *status_ = absl::InvalidArgumentError(
      absl::StrCat(FormatMark(*file_, mark), ": ", KeyPath(key), ": ", std::string(message)));
}

bool ConfigReader::Lookup(std::string_view key, bool required, YAML::Node* node) {
  known_.emplace(key);
  if (!status_->ok() || !node_.IsMap()) return false;
  YAML::Node found = std::as_const(node_)[std::string(key)];
  if (!found.IsDefined()) {
    if (required) Fail(node_.Mark(), key, "missing required key");
    return false;
  }
  *node = found;
  return true;
}

bool ConfigReader::Has(std::string_view key) {
  known_.emplace(key);
  return node_.IsMap() && std::as_const(node_)[std::string(key)].IsDefined();
}

ConfigReader& ConfigReader::Section(std::string_view key, bool required,
                                    const std::function<void(ConfigReader&)>& parse) {
  YAML::Node node;
  if (!Lookup(key, required, &node)) return *this;
  ConfigReader child(*this, node, KeyPath(key));
  if (!ok()) return *this;
  parse(child);
  if (ok()) {
    absl::Status s = child.Finish();
    (void)s;  // shared status already holds it
  }
  return *this;
}

ConfigReader& ConfigReader::List(std::string_view key, bool required,
                                 const std::function<void(ConfigReader&, size_t)>& parse) {
  YAML::Node node;
  if (!Lookup(key, required, &node)) return *this;
  if (!node.IsSequence()) {
    Fail(node.Mark(), key, "expected a list, got " + internal::Describe(node));
    return *this;
  }
  for (size_t i = 0; i < node.size() && ok(); ++i) {
    ConfigReader child(*this, node[i], absl::StrCat(KeyPath(key), "[", i, "]"));
    if (!ok()) break;
    parse(child, i);
    if (ok()) (void)child.Finish();
  }
  return *this;
}

void ConfigReader::Error(std::string_view key, std::string_view message) {
  YAML::Mark mark = node_.Mark();
  if (!key.empty() && node_.IsMap()) {
    YAML::Node found = std::as_const(node_)[std::string(key)];
    if (found.IsDefined()) mark = found.Mark();
  }
  Fail(mark, key, message);
}

std::string ConfigReader::Where(std::string_view key) const {
  YAML::Mark mark = node_.Mark();
  if (!key.empty() && node_.IsMap()) {
    YAML::Node found = std::as_const(node_)[std::string(key)];
    if (found.IsDefined()) mark = found.Mark();
  }
  return FormatMark(*file_, mark);
}

absl::Status ConfigReader::Finish() {
  if (status_->ok() && node_.IsMap()) {
    std::set<std::string, std::less<>> seen;
    for (const auto& kv : node_) {
      YAML::Mark mark = kv.first.Mark();
      if (!kv.first.IsScalar()) {
        Fail(mark, "", "keys must be plain strings");
        break;
      }
      const std::string& key = kv.first.Scalar();
      if (!seen.insert(key).second) {
        Fail(mark, key, "duplicate key");
        break;
      }
      if (!known_.contains(key)) {
        std::string known;
        for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
        Fail(mark, key, "unknown key (known keys: " + known + ")");
        break;
      }
    }
  }
  return *status_;
}

}  // namespace avs::common
