// Occupancy grids as ROS map_server files: a YAML description (image,
// resolution, origin, negate, occupied_thresh, free_thresh, mode) and a binary
// PGM (P5) image, top row = largest y — the format of map_server / map_saver
// (ROS 1 wiki "map_server", ROS 2 nav2_map_server), so maps open in RViz and
// the usual tools, and a map from another robot can seed the "known map" runs.
//
// Saving writes the trinary encoding map_saver uses: occupied 0 (black), free
// 254, unknown 205, with occupied_thresh 0.65 and free_thresh 0.196, by the
// grid's own cell states. Loading reads p = (255 − v)/255 per pixel (v/255 with
// negate: 1), scaled for maxval < 255; p > occupied_thresh → occupied, p <
// free_thresh → free, else unknown (mode trinary) or observed with probability p
// (mode scale). The loaded grid's lattice origin is the file's origin.
//
// Errors name the file: YAML problems as "file:line:col: key: what" (unknown
// keys are errors), image problems as "image-file: what".
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::offboard::mapping {

// An 8-bit greyscale image, row-major from the top row.
struct PgmImage {
  int width = 0;
  int height = 0;
  int max_value = 255;
  std::vector<uint8_t> pixels;
};

std::string EncodePgm(const PgmImage& image);
// `name` stands for the file in messages.
absl::StatusOr<PgmImage> DecodePgm(std::string_view bytes, const std::string& name);

// Writes `yaml_path` and, beside it, the image named like it with .pgm.
// FailedPrecondition for an empty grid; Internal if a file cannot be written.
absl::Status SaveMapServerFiles(const OccupancyGrid& grid, const std::string& yaml_path);

// Reads a map_server YAML and its image into a grid with `options` (the
// resolution comes from the file).
absl::StatusOr<OccupancyGrid> LoadMapServerFiles(const std::string& yaml_path, const GridOptions& options);

// Writes `bytes` to `path` (truncating); Internal naming the path if it cannot.
absl::Status WriteFileBytes(const std::string& path, const std::string& bytes);

}  // namespace avs::offboard::mapping
