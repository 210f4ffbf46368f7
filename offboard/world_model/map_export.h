// The server's maps in standard formats (issue 5 item 7, DESIGN.md §3 step 2):
//
//  - the 2-D occupancy grid as avs.v1.OccupancyGrid (nav_msgs/OccupancyGrid layout:
//    row-major from the bottom row, 0 free / 100 occupied / 255 unknown) and, from
//    that message, as the ROS map_server pair: a binary PGM (P5, top row = largest y;
//    occupied 0, free 254, unknown 205) and its YAML (image, resolution, origin,
//    negate 0, occupied_thresh 0.65, free_thresh 0.196, mode trinary) — the same
//    encoding offboard/mapping/map_io.h writes, so LoadMapServerFiles, map_server,
//    RViz and nav2 read it;
//  - an OctoMap as the content of a .bt file (octomap::OcTree::writeBinary: the
//    max-likelihood tree, each leaf free or occupied), which octomap's readBinary and
//    its tools (octovis, bt2vrml, ...) read.
//
// Pure functions and thread-compatible; only WriteMapServerFiles touches files.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/search.pb.h"
#include "octomap/OcTree.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::offboard::world_model {

inline constexpr uint8_t kGridFree = 0;
inline constexpr uint8_t kGridOccupied = 100;
inline constexpr uint8_t kGridUnknown = 255;

// The grid cropped to the bounding box of its observed cells, with `stamp` (robot
// time) in the header. FailedPrecondition if no cell has been observed.
absl::StatusOr<avs::v1::OccupancyGrid> OccupancyGridToProto(const mapping::OccupancyGrid& grid,
                                                            const google::protobuf::Timestamp& stamp);

// OK if the message is a well-formed grid: positive finite resolution, finite
// origin with yaw 0, width and height in [1, 65536], width * height cell bytes,
// each 0, 100 or 255. InvalidArgument naming the problem otherwise.
absl::Status ValidateOccupancyGrid(const avs::v1::OccupancyGrid& grid);

struct MapServerFiles {
  std::string pgm;   // P5 image bytes
  std::string yaml;  // map_server YAML text; its `image:` is the name given
};

// The map_server encoding of `grid` with `image_name` as the YAML's image entry
// (a file name relative to the YAML). Errors as ValidateOccupancyGrid.
absl::StatusOr<MapServerFiles> ToMapServerFiles(const avs::v1::OccupancyGrid& grid, const std::string& image_name);

// Writes `prefix`.pgm and `prefix`.yaml (the YAML naming the PGM by its file name).
// Errors as ValidateOccupancyGrid; Internal naming the file that cannot be written.
absl::Status WriteMapServerFiles(const avs::v1::OccupancyGrid& grid, const std::string& prefix);

// octomap::OcTree::writeBinaryConst into a string: the bytes of a .bt file.
// Internal if octomap reports a failure.
absl::StatusOr<std::string> OcTreeToBinary(const octomap::OcTree& tree);
// The reverse (octomap::OcTree::readBinaryData after octree_io.h's checks).
// InvalidArgument naming the problem if the bytes are not a well-formed binary OcTree.
absl::StatusOr<std::unique_ptr<octomap::OcTree>> OcTreeFromBinary(const std::string& bytes);

// Leaves at the finest resolution (pruned leaves counted as the cells they cover).
struct OcTreeCellCounts {
  uint64_t occupied = 0;
  uint64_t free = 0;
};
OcTreeCellCounts CountOcTreeCells(const octomap::OcTree& tree);

}  // namespace avs::offboard::world_model
