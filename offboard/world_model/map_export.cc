#include "offboard/world_model/map_export.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "offboard/mapping/map_io.h"
#include "offboard/world_model/octree_io.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::world_model {
namespace {

constexpr uint32_t kMaxSide = 65536;


}  // namespace

absl::StatusOr<avs::v1::OccupancyGrid> OccupancyGridToProto(const mapping::OccupancyGrid& grid,
                                                            const google::protobuf::Timestamp& stamp) {
  const mapping::CellBox& b = grid.bounds();
  const std::vector<uint8_t>& observed = grid.observed();
  // The observed cells' bounding box: the stored rectangle is padded with unknown cells.
  mapping::CellBox tight{{b.max.x, b.max.y}, {b.min.x, b.min.y}};
  for (int y = b.min.y; y < b.max.y; ++y) {
    for (int x = b.min.x; x < b.max.x; ++x) {
      if (!observed[grid.Index({x, y})]) continue;
      tight.min = {std::min(tight.min.x, x), std::min(tight.min.y, y)};
      tight.max = {std::max(tight.max.x, x + 1), std::max(tight.max.y, y + 1)};
    }
  }
  if (tight.empty()) return absl::FailedPreconditionError("the occupancy grid has no observed cell yet");
  avs::v1::OccupancyGrid out;
  *out.mutable_header()->mutable_stamp() = stamp;
  out.mutable_header()->set_frame_id("map");
  out.set_resolution_m(grid.resolution_m());
  out.set_width(static_cast<uint32_t>(tight.width()));
  out.set_height(static_cast<uint32_t>(tight.height()));
  const mapping::Vec2 corner =
      grid.CellCenter(tight.min) - mapping::Vec2{0.5 * grid.resolution_m(), 0.5 * grid.resolution_m()};
  out.mutable_origin()->set_x(corner.x);
  out.mutable_origin()->set_y(corner.y);
  std::string* cells = out.mutable_cells();
  cells->reserve(static_cast<size_t>(tight.width()) * tight.height());
  for (int y = tight.min.y; y < tight.max.y; ++y) {
    for (int x = tight.min.x; x < tight.max.x; ++x) {
      uint8_t v = kGridUnknown;
      switch (grid.State({x, y})) {
        case mapping::CellState::kFree:
          v = kGridFree;
          break;
        case mapping::CellState::kOccupied:
          v = kGridOccupied;
          break;
        case mapping::CellState::kUnknown:
          break;
      }
      cells->push_back(static_cast<char>(v));
    }
  }
  return out;
}

absl::Status ValidateOccupancyGrid(const avs::v1::OccupancyGrid& g) {
  if (!std::isfinite(g.resolution_m()) || g.resolution_m() <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("occupancy grid: resolution_m must be > 0, got ", g.resolution_m()));
  }
  if (!std::isfinite(g.origin().x()) || !std::isfinite(g.origin().y()) || g.origin().yaw() != 0.0) {
    return absl::InvalidArgumentError("occupancy grid: origin must be finite with yaw 0");
  }
  if (g.width() < 1 || g.height() < 1 || g.width() > kMaxSide || g.height() > kMaxSide) {
    return absl::InvalidArgumentError(
        absl::StrFormat("occupancy grid: %d x %d cells: need 1 to %d per side", g.width(), g.height(), kMaxSide));
  }
  const uint64_t expected = uint64_t{g.width()} * g.height();
  if (g.cells().size() != expected) {
    return absl::InvalidArgumentError(absl::StrFormat("occupancy grid: %d x %d cells need %d bytes, got %d", g.width(),
                                                      g.height(), expected, g.cells().size()));
  }
  for (size_t i = 0; i < g.cells().size(); ++i) {
    const auto v = static_cast<uint8_t>(g.cells()[i]);
    if (v != kGridFree && v != kGridOccupied && v != kGridUnknown) {
      return absl::InvalidArgumentError(
          absl::StrFormat("occupancy grid: cell %d has value %d (expected 0, 100 or 255)", i, v));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<MapServerFiles> ToMapServerFiles(const avs::v1::OccupancyGrid& grid, const std::string& image_name) {
  AVS_RETURN_IF_ERROR(ValidateOccupancyGrid(grid));
  mapping::PgmImage image;
  image.width = static_cast<int>(grid.width());
  image.height = static_cast<int>(grid.height());
  image.pixels.resize(static_cast<size_t>(image.width) * image.height);
  // map_server's pixel values for the trinary encoding (map_io.h).
  for (int row = 0; row < image.height; ++row) {
    const size_t src_row = static_cast<size_t>(image.height - 1 - row) * image.width;  // top row = largest y
    for (int x = 0; x < image.width; ++x) {
      const auto v = static_cast<uint8_t>(grid.cells()[src_row + x]);
      image.pixels[static_cast<size_t>(row) * image.width + x] = v == kGridFree ? 254 : v == kGridOccupied ? 0 : 205;
    }
  }
  MapServerFiles files;
  files.pgm = mapping::EncodePgm(image);
  files.yaml = absl::StrFormat(
      "image: %s\nmode: trinary\nresolution: %.17g\norigin: [%.17g, %.17g, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
      image_name, grid.resolution_m(), grid.origin().x(), grid.origin().y());
  return files;
}

absl::Status WriteMapServerFiles(const avs::v1::OccupancyGrid& grid, const std::string& prefix) {
  const std::string pgm_path = prefix + ".pgm";
  AVS_ASSIGN_OR_RETURN(MapServerFiles files,
                       ToMapServerFiles(grid, std::filesystem::path(pgm_path).filename().string()));
  AVS_RETURN_IF_ERROR(mapping::WriteFileBytes(pgm_path, files.pgm));
  return mapping::WriteFileBytes(prefix + ".yaml", files.yaml);
}

absl::StatusOr<std::string> OcTreeToBinary(const octomap::OcTree& tree) {
  std::ostringstream out(std::ios::binary);
  if (!tree.writeBinaryConst(out) || !out) return absl::InternalError("octomap: writeBinary failed");
  return std::move(out).str();
}

absl::StatusOr<std::unique_ptr<octomap::OcTree>> OcTreeFromBinary(const std::string& bytes) {
  // The file's resolution replaces this one; a stream octomap would misread is refused first.
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  absl::StatusOr<OcTreeFileFormat> format = ReadOcTreeFile(bytes, "octomap", tree.get());
  if (!format.ok()) return format.status();
  if (*format != OcTreeFileFormat::kBinary) return absl::InvalidArgumentError("octomap: a .ot stream, not a .bt");
  return tree;
}

OcTreeCellCounts CountOcTreeCells(const octomap::OcTree& tree) {
  OcTreeCellCounts counts;
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const uint64_t cells = uint64_t{1} << (3 * (depth - it.getDepth()));
    (tree.isNodeOccupied(*it) ? counts.occupied : counts.free) += cells;
  }
  return counts;
}

}  // namespace avs::offboard::world_model
