// The place map as an SVG picture, like the paper's Fig. 2: each place a disk
// drawn as a pie of its room's category probabilities (with a round pin at its
// centre), each placeholder a disk of its new-room categories with the
// no-new-room share in grey (with a square pin), doors as small disks, paths as
// lines; a legend names the category colours. Map frame, metres; y up.
//
// With the robot's path (PlaceMap.robot_path) and its occupancy grid, it is also
// the paper's Fig. 11: the grid as the floor plan (free cells light, occupied
// dark, unknown white), the path as a dark line from a white start disk to a black end disk, and
// the places along it coloured by their room's estimated category.
#pragma once

#include <string>

#include "avs/v1/map.pb.h"
#include "avs/v1/search.pb.h"

namespace avs::offboard::world_model {

struct SvgOptions {
  double pixels_per_m = 40;
  double place_radius_m = 0.35;
  double margin_m = 1.0;
};

// `floor` (may be null): the occupancy grid drawn under the place map.
std::string PlaceMapToSvg(const avs::v1::PlaceMap& map, const SvgOptions& options = {},
                          const avs::v1::OccupancyGrid* floor = nullptr);

}  // namespace avs::offboard::world_model
