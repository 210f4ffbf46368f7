#include "offboard/mapping/map_io.h"

#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "onboard/common/config.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::mapping {
namespace {

constexpr uint8_t kOccupiedPixel = 0;
constexpr uint8_t kFreePixel = 254;
constexpr uint8_t kUnknownPixel = 205;
constexpr int kMaxImageSide = 65536;

enum class Mode { kTrinary, kScale };

struct MapYaml {
  std::string image;
  double resolution_m = 0.0;
  std::array<double, 3> origin{};
  int negate = 0;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  Mode mode = Mode::kTrinary;
};

}  // namespace

absl::Status WriteFileBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write file"));
  return absl::OkStatus();
}

std::string EncodePgm(const PgmImage& image) {
  std::string out = absl::StrFormat("P5\n%d %d\n%d\n", image.width, image.height, image.max_value);
  out.append(reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size());
  return out;
}

absl::StatusOr<PgmImage> DecodePgm(std::string_view bytes, const std::string& name) {
  auto bad = [&](const std::string& what) { return absl::InvalidArgumentError(absl::StrCat(name, ": ", what)); };
  if (bytes.size() < 2 || bytes[0] != 'P') return bad("not a PGM image (no 'P' magic number)");
  if (bytes[1] != '5') {
    return bad(
        absl::StrCat("magic number 'P", std::string(1, bytes[1]), "': only binary greyscale PGM (P5) is supported"));
  }
  size_t pos = 2;
  // Header fields are separated by whitespace; '#' starts a comment to the end of the line.
  auto next_int = [&](const char* field, int* out) -> absl::Status {
    while (pos < bytes.size()) {
      if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
        ++pos;
      } else if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
    int64_t value = 0;
    size_t digits = 0;
    while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos]))) {
      value = value * 10 + (bytes[pos] - '0');
      ++pos;
      if (++digits > 9) return bad(absl::StrCat("header: ", field, " is too large"));
    }
    if (digits == 0) return bad(absl::StrCat("header: expected ", field, " (a positive integer)"));
    *out = static_cast<int>(value);
    return absl::OkStatus();
  };
  PgmImage image;
  AVS_RETURN_IF_ERROR(next_int("width", &image.width));
  AVS_RETURN_IF_ERROR(next_int("height", &image.height));
  AVS_RETURN_IF_ERROR(next_int("maxval", &image.max_value));
  if (image.width < 1 || image.height < 1 || image.width > kMaxImageSide || image.height > kMaxImageSide) {
    return bad(absl::StrFormat("header: size %d x %d: expected 1 to %d pixels per side", image.width, image.height,
                               kMaxImageSide));
  }
  if (image.max_value < 1 || image.max_value > 255) {
    return bad(absl::StrFormat("header: maxval %d: only 8-bit images (maxval 1..255) are supported", image.max_value));
  }
  if (pos >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[pos]))) {
    return bad("header: expected one whitespace character after maxval");
  }
  ++pos;
  const size_t expected = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  if (bytes.size() - pos < expected) {
    return bad(absl::StrFormat("truncated: %d x %d pixels need %d bytes, found %d", image.width, image.height, expected,
                               bytes.size() - pos));
  }
  image.pixels.assign(reinterpret_cast<const uint8_t*>(bytes.data()) + pos,
                      reinterpret_cast<const uint8_t*>(bytes.data()) + pos + expected);
  for (uint8_t v : image.pixels) {
    if (v > image.max_value) return bad(absl::StrFormat("pixel value %d exceeds maxval %d", v, image.max_value));
  }
  return image;
}

absl::Status SaveMapServerFiles(const OccupancyGrid& grid, const std::string& yaml_path) {
  const CellBox& b = grid.bounds();
  if (b.empty()) return absl::FailedPreconditionError("the occupancy grid is empty: nothing to save");
  PgmImage image;
  image.width = b.width();
  image.height = b.height();
  image.pixels.resize(static_cast<size_t>(image.width) * image.height);
  for (int row = 0; row < image.height; ++row) {
    const int y = b.max.y - 1 - row;
    for (int x = b.min.x; x < b.max.x; ++x) {
      uint8_t v = kUnknownPixel;
      switch (grid.State({x, y})) {
        case CellState::kOccupied:
          v = kOccupiedPixel;
          break;
        case CellState::kFree:
          v = kFreePixel;
          break;
        case CellState::kUnknown:
          break;
      }
      image.pixels[static_cast<size_t>(row) * image.width + (x - b.min.x)] = v;
    }
  }
  const std::filesystem::path yaml(yaml_path);
  std::filesystem::path pgm = yaml;
  pgm.replace_extension(".pgm");
  const Vec2 corner = grid.CellCenter(b.min) - Vec2{0.5 * grid.resolution_m(), 0.5 * grid.resolution_m()};
  const std::string text = absl::StrFormat(
      "image: %s\nmode: trinary\nresolution: %.17g\norigin: [%.17g, %.17g, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
      pgm.filename().string(), grid.resolution_m(), corner.x, corner.y);
  AVS_RETURN_IF_ERROR(WriteFileBytes(pgm.string(), EncodePgm(image)));
  return WriteFileBytes(yaml_path, text);
}

absl::StatusOr<OccupancyGrid> LoadMapServerFiles(const std::string& yaml_path, const GridOptions& options) {
  AVS_ASSIGN_OR_RETURN(common::ConfigDocument doc, common::LoadConfigFile(yaml_path));
  MapYaml m;
  common::ConfigReader r(doc);
  r.Required("image", &m.image)
      .Required("resolution", &m.resolution_m, common::Range{0.005, 1.0})
      .Required("origin", &m.origin)
      .Required("negate", &m.negate, common::Range{0, 1})
      .Required("occupied_thresh", &m.occupied_thresh, common::Range{0.0, 1.0})
      .Required("free_thresh", &m.free_thresh, common::Range{0.0, 1.0})
      .Enum("mode", &m.mode, {{"trinary", Mode::kTrinary}, {"scale", Mode::kScale}}, /*required=*/false);
  if (r.ok() && m.image.empty()) r.Error("image", "must name an image file");
  if (r.ok() && m.origin[2] != 0.0) {
    r.Error("origin", absl::StrFormat("rotated maps are not supported (yaw must be 0, got %g)", m.origin[2]));
  }
  if (r.ok() && !(m.free_thresh < m.occupied_thresh)) {
    r.Error("free_thresh",
            absl::StrFormat("must be below occupied_thresh (%g), got %g", m.occupied_thresh, m.free_thresh));
  }
  std::filesystem::path image_path(m.image);
  if (r.ok() && image_path.is_relative()) image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  std::string bytes;
  if (r.ok()) {
    std::ifstream in(image_path, std::ios::binary);
    if (!in) {
      r.Error("image", absl::StrCat("cannot open '", image_path.string(), "'"));
    } else {
      std::ostringstream s;
      s << in.rdbuf();
      bytes = s.str();
    }
  }
  AVS_RETURN_IF_ERROR(r.Finish());
  AVS_ASSIGN_OR_RETURN(PgmImage image, DecodePgm(bytes, image_path.string()));

  GridOptions o = options;
  o.resolution_m = m.resolution_m;
  if (absl::Status s = ValidateGridOptions(o); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(r.Where("resolution"), ": resolution: ", s.message()));
  }
  if (std::max(image.width, image.height) * m.resolution_m > o.max_extent_m) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: %d x %d pixels at %g m exceed max_extent_m = %g m",
                                                      image_path.string(), image.width, image.height, m.resolution_m,
                                                      o.max_extent_m));
  }
  AVS_ASSIGN_OR_RETURN(OccupancyGrid grid, OccupancyGrid::Create(o, Vec2{m.origin[0], m.origin[1]}));
  AVS_RETURN_IF_ERROR(grid.GrowToContain({{0, 0}, {image.width, image.height}}));
  const double scale = 255.0 / image.max_value;
  for (int row = 0; row < image.height; ++row) {
    const int y = image.height - 1 - row;
    for (int x = 0; x < image.width; ++x) {
      const double v = image.pixels[static_cast<size_t>(row) * image.width + x] * scale;
      const double p = m.negate ? v / 255.0 : (255.0 - v) / 255.0;
      if (p > m.occupied_thresh) {
        AVS_RETURN_IF_ERROR(grid.SetProbability({x, y}, o.max_probability));
      } else if (p < m.free_thresh) {
        AVS_RETURN_IF_ERROR(grid.SetProbability({x, y}, o.min_probability));
      } else if (m.mode == Mode::kScale) {
        AVS_RETURN_IF_ERROR(grid.SetProbability({x, y}, p));
      }
    }
  }
  return grid;
}

}  // namespace avs::offboard::mapping
