#include "offboard/world_model/octree_io.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::offboard::world_model {
namespace {

constexpr std::string_view kBinaryMagic = "# Octomap OcTree binary file";
constexpr std::string_view kFullMagic = "# Octomap OcTree file";
// octomap::OcTree's 16 key bits: the root is depth 0, the finest cells depth 16.
constexpr int kTreeDepth = 16;

struct Header {
  std::string id;
  uint64_t size = 0;
  double resolution_m = 0;
  size_t data_offset = 0;
};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// The header after the magic line, up to and including the `data` line.
absl::StatusOr<Header> ParseHeader(std::string_view bytes, const std::string& name) {
  Header h;
  bool have_id = false, have_size = false, have_res = false;
  size_t pos = bytes.find('\n');
  for (int line = 2; pos != std::string_view::npos; ++line) {
    const size_t start = pos + 1;
    const size_t end = bytes.find('\n', start);
    if (end == std::string_view::npos) break;
    pos = end;
    const std::string_view text = Trim(bytes.substr(start, end - start));
    auto bad = [&](std::string_view key, const std::string& what) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": line ", line, ": ", std::string(key), ": ", what));
    };
    if (text.empty() || text.front() == '#') continue;
    const size_t space = text.find_first_of(" \t");
    const std::string_view key = text.substr(0, space);
    const std::string value(space == std::string_view::npos ? std::string_view() : Trim(text.substr(space)));
    if (key == "data") {
      if (!have_id || !have_size || !have_res) {
        return bad("data", absl::StrCat("the header lacks ", !have_id ? "id" : !have_size ? "size" : "res"));
      }
      h.data_offset = end + 1;
      return h;
    }
    if (key == "id") {
      if (value != "OcTree") return bad(key, absl::StrCat("expected an OcTree, got '", value, "'"));
      h.id = value;
      have_id = true;
    } else if (key == "size") {
      char* rest = nullptr;
      errno = 0;
      const unsigned long long n = std::strtoull(value.c_str(), &rest, 10);
      if (value.empty() || value[0] == '-' || *rest != '\0' || errno != 0) {
        return bad(key, absl::StrCat("expected a node count, got '", value, "'"));
      }
      h.size = n;
      have_size = true;
    } else if (key == "res") {
      char* rest = nullptr;
      const double r = std::strtod(value.c_str(), &rest);
      if (value.empty() || *rest != '\0' || !std::isfinite(r) || !(r > 0)) {
        return bad(key, absl::StrCat("expected a resolution in metres > 0, got '", value, "'"));
      }
      h.resolution_m = r;
      have_res = true;
    } else {
      return bad(key, "unknown header keyword (expected id, size, res or data)");
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(name, ": truncated header: no 'data' line"));
}

// Walks the data of a .bt (binary) or .ot (full) tree without building it.
class DataWalker {
 public:
  DataWalker(std::string_view data, size_t offset, const std::string& name)
      : data_(data), offset_(offset), name_(name) {}

  absl::Status Walk(OcTreeFileFormat format, uint64_t expected_nodes) {
    if (expected_nodes == 0) return End(0);
    nodes_ = 1;  // the root
    absl::Status s = format == OcTreeFileFormat::kBinary ? BinaryNode(0) : FullNode(0);
    if (!s.ok()) return s;
    return End(expected_nodes);
  }

 private:
  absl::Status Bad(const std::string& what) const {
    return absl::InvalidArgumentError(absl::StrCat(name_, ": byte ", offset_ + pos_, ": ", what));
  }
  absl::Status Need(size_t n) const {
    if (data_.size() - pos_ < n) {
      return Bad(absl::StrFormat("truncated: the tree's data ends after %d nodes", nodes_));
    }
    return absl::OkStatus();
  }
  absl::Status End(uint64_t expected) const {
    if (nodes_ != expected) {
      return Bad(absl::StrFormat("the data holds %d nodes, the header says %d", nodes_, expected));
    }
    if (pos_ != data_.size()) return Bad(absl::StrFormat("%d bytes after the tree's data", data_.size() - pos_));
    return absl::OkStatus();
  }

  // One inner node of a .bt at `depth`: 2 bits per child, then the inner children's bytes.
  absl::Status BinaryNode(int depth) {
    if (absl::Status s = Need(2); !s.ok()) return s;
    const auto lo = static_cast<uint8_t>(data_[pos_]), hi = static_cast<uint8_t>(data_[pos_ + 1]);
    const uint16_t bits = static_cast<uint16_t>(lo | hi << 8);
    // The inner children's records follow in child order; only their number matters here.
    int n_inner = 0;
    for (int child = 0; child < 8; ++child) {
      const int code = bits >> (2 * child) & 3;
      if (code == 0) continue;
      ++nodes_;
      if (code == 3) ++n_inner;
    }
    if (n_inner > 0 && depth + 1 >= kTreeDepth) return Bad("an inner node below the finest level (depth 16)");
    pos_ += 2;
    for (int i = 0; i < n_inner; ++i) {
      if (absl::Status s = BinaryNode(depth + 1); !s.ok()) return s;
    }
    return absl::OkStatus();
  }

  // One node of a .ot at `depth`: float32 log-odds, a child mask, the children.
  absl::Status FullNode(int depth) {
    if (absl::Status s = Need(5); !s.ok()) return s;
    float log_odds;
    std::memcpy(&log_odds, data_.data() + pos_, sizeof(float));
    if (!std::isfinite(log_odds)) return Bad("a node's log-odds is not finite");
    const auto mask = static_cast<uint8_t>(data_[pos_ + 4]);
    if (mask != 0 && depth >= kTreeDepth) return Bad("a node below the finest level (depth 16) has children");
    pos_ += 5;
    for (int child = 0; child < 8; ++child) {
      if ((mask >> child & 1) == 0) continue;
      ++nodes_;
      if (absl::Status s = FullNode(depth + 1); !s.ok()) return s;
    }
    return absl::OkStatus();
  }

  std::string_view data_;
  size_t offset_;
  const std::string& name_;
  size_t pos_ = 0;
  uint64_t nodes_ = 0;
};

}  // namespace

absl::StatusOr<OcTreeFileFormat> ReadOcTreeFile(std::string_view bytes, const std::string& name,
                                                octomap::OcTree* into) {
  OcTreeFileFormat format;
  const std::string_view first = Trim(bytes.substr(0, bytes.find('\n')));
  if (first.substr(0, kBinaryMagic.size()) == kBinaryMagic) {
    format = OcTreeFileFormat::kBinary;
  } else if (first.substr(0, kFullMagic.size()) == kFullMagic) {
    format = OcTreeFileFormat::kFull;
  } else {
    return absl::InvalidArgumentError(absl::StrCat(name, ": line 1: not an OctoMap file (expected '",
                                                   std::string(kBinaryMagic), "' or '", std::string(kFullMagic),
                                                   "')"));
  }
  if (into == nullptr || into->size() != 0) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": the receiving tree must be empty"));
  }
  absl::StatusOr<Header> header = ParseHeader(bytes, name);
  if (!header.ok()) return header.status();
  const std::string_view data = bytes.substr(header->data_offset);
  DataWalker walker(data, header->data_offset, name);
  if (absl::Status s = walker.Walk(format, header->size); !s.ok()) return s;
  into->setResolution(header->resolution_m);
  if (header->size == 0) return format;
  std::istringstream in(std::string(data), std::ios::binary);
  if (format == OcTreeFileFormat::kBinary) {
    into->readBinaryData(in);
  } else {
    into->readData(in);
  }
  if (into->size() != header->size) {
    return absl::InternalError(absl::StrFormat("%s: octomap read %d nodes of %d", name, into->size(), header->size));
  }
  return format;
}

absl::StatusOr<std::string> OcTreeToFullFile(const octomap::OcTree& tree) {
  std::ostringstream out(std::ios::binary);
  if (!tree.write(out) || !out) return absl::InternalError("octomap: writing the .ot stream failed");
  return std::move(out).str();
}

}  // namespace avs::offboard::world_model
