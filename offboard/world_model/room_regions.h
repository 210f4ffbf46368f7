// Where each room of the place map is on the occupancy grid (paper §VI-D: the 3-D
// grid "per room" needs the room's extent; DESIGN.md §3 steps 2-3, issue 5 item 4).
//
// A room's region is a set of grid cells:
//  1. Free space: every free grid cell reachable from the room's places without
//     crossing a door (p(d) >= the place map's door_room_threshold) is given to the
//     room of the nearest place, nearest by a 4-connected flood from all rooms'
//     places at once (a geodesic Voronoi partition of the known free space; the
//     doors are cut as rectangles across the opening: door width plus a jamb margin
//     on each side, 0.3 m thick, so no flood step passes them).
//     Doors into rooms not entered yet are not in the place map (it probes doors
//     where the robot drives and on the straight line to each placeholder): the
//     flood's route from each placeholder's frontier back to the place that reached
//     it is probed with place_map::EstimateDoor every 0.2 m, and the likeliest
//     opening on it with p(d) >= the threshold whose edges continue as walls along
//     the door line (not a gap between furniture and a wall) is cut too, then the
//     flood is rerun.
//     So the space seen through a door into a room with no place yet belongs to no
//     room (it is the placeholder's hypothesised room, paper §VI-C) rather than to
//     the room the robot looked from. An opening that looks like no door (wider
//     than door_max_width_m, or a long passage) does not stop the flood.
//  2. Surfaces: from the room's free cells the region grows up to
//     surface_margin_m (Chebyshev distance, so corners stay square) into cells that are not free (occupied: walls and the faces of
//     furniture the laser sees; unknown: the inside and the back of furniture, what
//     the laser cannot see), the nearest room's free cells winning, doors still cut.
//     So a counter or cabinet against a wall, whose top the depth camera maps but
//     whose footprint the laser only sees from the front, is inside its room; a
//     wall between two rooms is split between them.
//  3. Holes: cells of no room enclosed by the room's cells (8-connected complement
//     components that do not reach the outside, e.g. an island counter deeper than
//     twice the margin) are the room's too.
// The region's outline is the boundary of its largest 4-connected component traced
// along cell edges: a simple polygon (counter-clockwise, map frame, one vertex per
// corner; where two cells of the region touch only at a corner the two passes
// through that corner are pulled 1 % of a cell apart, into their own cells, so the
// polygon never touches itself). The outline is exact at cell resolution — an
// L-shaped room has an L-shaped outline — so point-in-polygon (views::RoomBounds)
// and the cell-membership test (RoomAt) agree except at those corners and for
// regions in several pieces (the outline covers the largest).
//
// Computed from scratch from the current grid and place map (milliseconds for a
// floor: up to three breadth-first floods, door probes along the placeholders'
// routes and a trace per room; world_model_benchmark), so merging and
// splitting rooms, growing maps and moved doors need no bookkeeping. Pure,
// thread-compatible value type.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/place_map/place_map.h"

namespace avs::offboard::world_model {

struct RoomRegionOptions {
  // How far a room reaches from its free space into occupied and unknown cells.
  double surface_margin_m = 0.7;
  // A door's cut extends this far beyond each side of its opening (into the jambs)...
  double door_jamb_margin_m = 0.25;
  // ... and this far to either side of the door line (door positions are estimated to
  // about 0.1 m across the wall); the cut cells belong to no room.
  double door_cut_half_thickness_m = 0.15;
  // A place whose own cell is not free seeds the nearest free cell within this.
  double seed_search_m = 0.3;
};
absl::Status ValidateRoomRegionOptions(const RoomRegionOptions& options);

struct RoomRegion {
  int64_t room_id = 0;
  int64_t cell_count = 0;
  double area_m2 = 0.0;
  // Bounding box of the region's cells (empty if it has none), and its corners in
  // the map frame.
  mapping::CellBox cells;
  mapping::Vec2 min_m, max_m;
  // The outline (see the header); empty if the region has no cells.
  std::vector<mapping::Vec2> outline;
};

class RoomRegions {
 public:
  // No rooms: RoomAt is nullopt everywhere.
  RoomRegions() = default;

  // Regions of every room of `places` on `grid`. A room none of whose places is
  // near a free cell gets an empty region. InvalidArgument for bad options.
  // `costmap`, if built from the grid's current revision, only speeds up the door
  // probes (place_map::EstimateDoor); the regions are the same.
  static absl::StatusOr<RoomRegions> Compute(const mapping::OccupancyGrid& grid, const place_map::PlaceMap& places,
                                             const RoomRegionOptions& options = {},
                                             const mapping::Costmap* costmap = nullptr);

  // One entry per room of the place map, in its order.
  const std::vector<RoomRegion>& regions() const { return regions_; }
  const RoomRegion* Find(int64_t room_id) const;
  // The room whose region holds the grid cell containing p_map; nullopt if none.
  std::optional<int64_t> RoomAt(mapping::Vec2 p_map) const;
  bool Contains(int64_t room_id, mapping::Vec2 p_map) const;
  double resolution_m() const { return resolution_m_; }

 private:
  // Index into regions_ of the cell at (x, y), or -1.
  int32_t LabelAt(mapping::CellIndex c) const;

  std::vector<RoomRegion> regions_;
  mapping::CellBox box_;  // the grid's stored cells when computed
  mapping::Vec2 lattice_origin_m_;
  double resolution_m_ = 0.05;
  std::vector<int32_t> labels_;  // row-major over box_
};

}  // namespace avs::offboard::world_model
