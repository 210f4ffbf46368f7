// The place map (paper §VI-A, Fig. 2; DESIGN.md §3 step 3): the search space on
// the scale of a floor, built incrementally from the occupancy grid as the
// robot drives.
//
//  - Places: a place wherever the robot is more than `place_spacing_m` from
//    every existing place (so none lies within that distance of another);
//    paths join the places the robot drives between.
//  - Doors from laser geometry (the grid is built from the laser): an opening
//    of door_min_width_m..door_max_width_m between occupied cells, short in
//    the direction of travel (a wall is thin) and opening into wider space on
//    both sides, gets a high p(d); a long narrow passage (a corridor) a low one.
//    Checked where the robot drives and where each placeholder looks.
//  - Rooms: places grouped by doors — the connected components of the place
//    graph once paths through a door (p(d) >= door_room_threshold) are cut.
//    A room keeps its id when the grouping changes: each new group takes the id
//    of the room it shares the most places with (each id once); a group that
//    shares none takes its smallest place id not in use. So a room that loses a
//    place to its neighbour (a door re-estimated beside the place at its
//    doorway) is the same room, with what was learnt and searched in it; rooms
//    that merge keep the id of the one with the most of their places.
//  - Placeholders: one per frontier cluster (offboard/mapping/frontiers.h) with
//    an approach point, hanging off the nearest place (and so its room), with
//    p(d) — a door between the approach point and the frontier — and an
//    open-space estimate p(h): the unknown fraction of a disc beyond the
//    frontier (paper §VI-C: "estimated from the amount of open space in the
//    direction of the placeholder"), mapped to [0.05, 0.95]. Matched to the
//    previous update's placeholders by position, so ids persist.
//
// Incremental: Update() adds places, doors and placeholders as they appear and
// regroups rooms; nothing is rebuilt from the trajectory. Pure: no clock, no
// threads, no I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/frontiers.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/mapping/path_planner.h"

namespace avs::offboard::place_map {

using mapping::Pose2;
using mapping::Vec2;

struct PlaceMapOptions {
  double place_spacing_m = 1.0;
  double door_min_width_m = 0.7;
  double door_max_width_m = 1.2;
  double door_merge_distance_m = 0.6;  // door estimates closer than this are one door
  double door_room_threshold = 0.5;    // doors at least this likely split rooms
  double door_probe_radius_m = 6.0;    // paths re-probed for doors: an end within this of the robot
  double placeholder_match_m = 1.0;    // a frontier this close to a placeholder keeps its id
  double open_space_radius_m = 1.5;    // disc beyond the frontier for p(h)
  mapping::FrontierOptions frontiers;
};
absl::Status ValidatePlaceMapOptions(const PlaceMapOptions& options);

struct Place {
  int64_t id = 0;
  Vec2 position;
  int64_t room_id = 0;
};

struct PlacePath {
  int64_t a = 0, b = 0;  // place ids, a < b
  double length_m = 0;
  bool through_door = false;
};

struct Door {
  int64_t id = 0;
  Vec2 center;
  double width_m = 0;
  double crossing_yaw_rad = 0;  // direction of travel through it (normal to the wall)
  double probability = 0;       // p(d)
  int observations = 0;
};

struct Placeholder {
  int64_t id = 0;
  Vec2 position;           // where the robot would stand (the frontier's approach point)
  Vec2 frontier_centroid;  // what it looks at
  double frontier_width_m = 0;
  int64_t place_id = 0;  // the place it hangs off
  int64_t room_id = 0;
  double door_probability = 0;        // p(d)
  double open_space_probability = 0;  // p(h)
};

struct Room {
  int64_t id = 0;
  std::vector<int64_t> place_ids;
};

// What one Update changed.
struct PlaceMapChanges {
  int places_added = 0;
  int paths_added = 0;
  int doors_added = 0;
  int placeholders_added = 0;
  int placeholders_removed = 0;
  bool rooms_changed = false;
  bool any() const {
    return places_added + paths_added + doors_added + placeholders_added + placeholders_removed > 0 || rooms_changed;
  }
};

// A door hypothesis for an opening at `p` crossed in direction `yaw` (see the
// header comment); nullopt if there is no opening of door width there.
// `costmap`, if given and built from the grid's current revision, only makes it
// faster (its clearances let free stretches be skipped); the result is the same.
struct DoorEstimate {
  Vec2 center;
  double width_m = 0;
  double probability = 0;
};
std::optional<DoorEstimate> EstimateDoor(const mapping::OccupancyGrid& grid, Vec2 p, double yaw_rad,
                                         const PlaceMapOptions& options, const mapping::Costmap* costmap = nullptr);

class PlaceMap {
 public:
  static absl::StatusOr<PlaceMap> Create(const PlaceMapOptions& options);
  // A place map restored from a saved one (the "known map" condition, paper §VIII):
  // its places, paths and doors as given; rooms regrouped from them by `options`
  // (Place::room_id and PlacePath::through_door are recomputed, ignored on input);
  // no placeholders until the next Update finds them on the grid's frontiers; new
  // ids continue after the largest given. `rooms`, if given (the saved map's),
  // lend the regrouped rooms their ids as a regrouping does. InvalidArgument naming the element
  // ("paths[3]: ...") for non-positive or duplicate ids, non-finite values, a
  // path between unknown places or from a place to itself, two paths between the
  // same places, or a door with width <= 0, p(d) outside [0, 1] or no observation.
  // `dead_ends` as AddDeadEnd (InvalidArgument "dead_ends[i]: non-finite" otherwise).
  static absl::StatusOr<PlaceMap> Restore(const PlaceMapOptions& options, std::vector<Place> places,
                                          std::vector<PlacePath> paths, std::vector<Door> doors,
                                          std::vector<Vec2> dead_ends = {}, const std::vector<Room>& rooms = {});

  // A frontier the robot stood at and found leads nowhere (it stayed open after the
  // robot looked around there: a corner behind furniture, glass, a gap the laser
  // cannot see through), given by its centroid. From the next Update on, no frontier
  // whose centroid lies within placeholder_match_m of a dead end is a placeholder, so
  // neither this run nor one starting from a saved map
  // (known_map.h) sends the robot there again. InvalidArgument for a non-finite point.
  absl::Status AddDeadEnd(Vec2 frontier_centroid);
  const std::vector<Vec2>& dead_ends() const { return dead_ends_; }

  // After the grid changed: the robot's pose in the map frame, the grid and a
  // costmap built from it, and optionally the cells the robot can reach (a
  // placeholder stands on one). InvalidArgument for a non-finite pose.
  absl::StatusOr<PlaceMapChanges> Update(const Pose2& X_map_base, const mapping::OccupancyGrid& grid,
                                         const mapping::Costmap& costmap, const mapping::ReachableCells* reach);

  const std::vector<Place>& places() const { return places_; }
  const std::vector<PlacePath>& paths() const { return paths_; }
  const std::vector<Door>& doors() const { return doors_; }
  const std::vector<Placeholder>& placeholders() const { return placeholders_; }
  const std::vector<Room>& rooms() const { return rooms_; }
  // Unordered pairs of rooms joined by a path (through a door).
  std::vector<std::pair<int64_t, int64_t>> RoomAdjacency() const;
  // The place the robot is at (nearest within the spacing), if any.
  std::optional<int64_t> current_place() const { return current_place_; }
  const Place* FindPlace(int64_t id) const;
  const PlaceMapOptions& options() const { return options_; }

 private:
  explicit PlaceMap(const PlaceMapOptions& options) : options_(options) {}
  int AddOrUpdateDoor(const DoorEstimate& estimate, double yaw_rad);
  bool PathCrossesDoor(const Vec2& a, const Vec2& b) const;
  bool NearDeadEnd(Vec2 frontier_centroid) const;
  bool RegroupRooms();
  void UpdatePlaceholders(const mapping::OccupancyGrid& grid, const mapping::Costmap& costmap,
                          const mapping::ReachableCells* reach, PlaceMapChanges* changes);
  double OpenSpace(const mapping::OccupancyGrid& grid, Vec2 from, Vec2 centroid) const;

  PlaceMapOptions options_;
  std::vector<Place> places_;
  std::vector<PlacePath> paths_;
  // Per path: the occupied cells around it when it was last probed for doors (see Update).
  std::vector<uint64_t> path_probe_signatures_;
  std::vector<Door> doors_;
  std::vector<Placeholder> placeholders_;
  std::vector<Vec2> dead_ends_;
  std::vector<Room> rooms_;
  std::optional<int64_t> current_place_;
  int64_t next_place_id_ = 1, next_door_id_ = 1, next_placeholder_id_ = 1;
};

}  // namespace avs::offboard::place_map
