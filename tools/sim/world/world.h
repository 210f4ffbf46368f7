// The simulated floor: rooms, doors, walls, furniture and objects, validated and
// turned into solid geometry (ObstacleMap) that the laser, the depth camera and
// the robot body interact with. DESIGN.md §6.
//
// A world is described by a WorldSpec (what a world file says, see world_file.h
// and tools/sim/README.md) and built once by BuildWorld(), which checks
// everything and derives the rest:
//   - walls stand on every room edge except door openings; a stretch of wall two
//     rooms share is one wall (zero thickness, wall_height_m tall);
//   - a closed door is a leaf across its opening (door_height_m tall); an open
//     door is nothing (the leaf's swing is not modelled);
//   - furniture is an oriented box with a height, solid where its body model
//     says (vocabulary.h FurnitureBody: desks and tables only by their legs and
//     top, so a laser below the top sees legs);
//   - every object is a solid box of its label's size.
//
// Frames: everything is in the map frame (REP-105 `map`), metres and radians,
// z up from the floor. Invariants of a built World: room polygons are simple,
// counter-clockwise and do not overlap; every door sits inside a wall its two
// rooms share; furniture lies inside its room; objects lie on a support surface
// or inside a room; ids are unique across rooms, doors, furniture and objects;
// the robot starts inside a room and clear of every obstacle.
//
// Thread-safety: const methods may be called concurrently. SetDoorOpen mutates
// the geometry; give each concurrent simulation its own World copy if doors
// change during a run.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/sim/world/geometry2d.h"
#include "tools/sim/world/obstacle_map.h"
#include "tools/sim/world/vocabulary.h"

namespace avs::sim {

// ---- What a world file says -----------------------------------------------

struct RoomSpec {
  std::string id;
  RoomCategory category = RoomCategory::kOffice;
  Polygon polygon;  // map frame, counter-clockwise
  // Per-key overrides of the category's default appearance.
  std::optional<std::array<int, 3>> wall_rgb;
  std::optional<std::array<int, 3>> floor_rgb;
  std::optional<FloorPattern> floor_pattern;
};

struct DoorSpec {
  std::string id;
  std::array<std::string, 2> rooms;  // room ids
  Vec2 center;                       // on the shared wall
  double width_m = 0.9;
  bool open = true;
};

struct FurnitureSpec {
  std::string id;
  std::string room;  // room id
  FurnitureType type = FurnitureType::kTable;
  Vec2 center;                         // footprint centre
  std::array<double, 3> size_m{};      // width (x), depth (y), height (z)
  double yaw_rad = 0.0;
};

// An object stands either on a support surface of a piece of furniture (`on`,
// `offset` in the furniture frame, optional `level` = index into that
// furniture's support surfaces, default the top-most) or at a free `position`
// (x, y and the height of its bottom above the floor) in the map frame.
struct ObjectSpec {
  std::string id;
  ObjectLabel label = ObjectLabel::kMug;
  std::optional<std::string> on;        // furniture id
  std::optional<int> level;             // support surface index, bottom to top
  Vec2 offset;                          // furniture frame, metres
  std::optional<std::array<double, 3>> position;  // map frame x, y; z of the bottom
  double yaw_rad = 0.0;                 // relative to the furniture, or in the map
};

struct WorldSpec {
  std::string name;
  double wall_height_m = 2.5;
  double door_height_m = 2.0;
  std::vector<RoomSpec> rooms;
  std::vector<DoorSpec> doors;
  std::vector<FurnitureSpec> furniture;
  std::vector<ObjectSpec> objects;
  Pose2 robot_start;  // X_map_base at the start
};

// Where each element of a WorldSpec was written, for error messages: key paths
// as in config errors ("doors[2].center", "rooms[0]") → "file:line:col".
// Paths not found fall back to `fallback` (e.g. the file name).
struct WorldSourceMap {
  std::string fallback;
  std::unordered_map<std::string, std::string> where;
  std::string Where(const std::string& path) const;
};

// ---- What a built world holds ------------------------------------------------

struct Room {
  std::string id;
  RoomCategory category;
  Polygon polygon;
  Appearance appearance;  // category default with the world's overrides applied
  double area_m2 = 0.0;
  Box2 bounds;
  std::vector<int> doors;  // indices into World::doors()
};

struct Door {
  std::string id;
  std::array<int, 2> rooms{};  // indices into World::rooms()
  Vec2 center;                 // on the wall (snapped onto it)
  double width_m = 0.0;
  // The ends of the opening (the jambs), along the wall.
  Vec2 jamb_a;
  Vec2 jamb_b;
};

struct Wall {
  Vec2 a;
  Vec2 b;
  // Room on the left of a→b (the room whose edge this is) and on the right
  // (-1: the outside of the floor).
  std::array<int, 2> rooms{-1, -1};
};

struct Furniture {
  std::string id;
  int room = -1;
  FurnitureType type = FurnitureType::kTable;
  Pose2 X_map_furniture;
  std::array<double, 3> size_m{};
};

struct Object {
  std::string id;
  ObjectLabel label = ObjectLabel::kMug;
  int room = -1;
  int furniture = -1;  // -1 for a free-standing object
  int level = -1;      // support surface index on `furniture`
  Pose2 X_map_object;  // footprint centre and heading
  double z_m = 0.0;    // height of the object's bottom above the floor
  std::array<double, 3> size_m{};
};

// A solid oriented box: footprint centre and heading, footprint extent and
// vertical extent.
struct Solid {
  Pose2 X_map_solid;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

// A horizontal surface objects can be placed on: furniture tops and shelf
// boards (vocabulary.h FurnitureTypeInfo). The usable rectangle is centred on
// X_map_surface with size_x_m × size_y_m (already inset by kSupportMarginM);
// clearance_m is the free height above it (+inf for a top).
struct SupportSurface {
  int furniture = -1;
  int level = 0;
  Pose2 X_map_surface;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  double z_m = 0.0;
  double clearance_m = 0.0;
};

// The solids of one piece of furniture, by its type's body model.
std::vector<Solid> FurnitureSolids(const Furniture& furniture);
// The support surfaces of one piece of furniture, bottom to top.
std::vector<SupportSurface> FurnitureSupportSurfaces(const Furniture& furniture, int furniture_index);

class World {
 public:
  const std::string& name() const { return spec_.name; }
  const WorldSpec& spec() const { return spec_; }
  const std::vector<Room>& rooms() const { return rooms_; }
  const std::vector<Door>& doors() const { return doors_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<Furniture>& furniture() const { return furniture_; }
  const std::vector<Object>& objects() const { return objects_; }
  const Pose2& robot_start() const { return spec_.robot_start; }
  double wall_height_m() const { return spec_.wall_height_m; }
  double door_height_m() const { return spec_.door_height_m; }
  // Union of the room bounding boxes.
  const Box2& bounds() const { return bounds_; }

  // Index of the entity with this id, or -1.
  int FindRoom(std::string_view id) const;
  int FindDoor(std::string_view id) const;
  int FindFurniture(std::string_view id) const;
  int FindObject(std::string_view id) const;

  // Index of the room containing p_map, or -1 outside every room. A point on a
  // wall two rooms share (e.g. in a doorway) belongs to the lower-indexed one.
  int RoomAt(Vec2 p_map) const;

  // All support surfaces of all furniture, in furniture order.
  const std::vector<SupportSurface>& support_surfaces() const { return support_surfaces_; }

  const ObstacleMap& obstacles() const { return obstacles_; }
  bool door_open(int door) const { return obstacles_.door_open(door); }
  absl::Status SetDoorOpen(std::string_view door_id, bool open);
  void SetDoorOpen(int door, bool open) { obstacles_.SetDoorOpen(door, open); }

 private:
  friend absl::StatusOr<World> BuildWorld(WorldSpec spec, const WorldSourceMap& source);
  WorldSpec spec_;
  std::vector<Room> rooms_;
  std::vector<Door> doors_;
  std::vector<Wall> walls_;
  std::vector<Furniture> furniture_;
  std::vector<Object> objects_;
  std::vector<SupportSurface> support_surfaces_;
  std::unordered_map<std::string, int> room_ids_, door_ids_, furniture_ids_, object_ids_;
  Box2 bounds_;
  ObstacleMap obstacles_;
};

// Validates `spec` and builds the world. Errors are InvalidArgument with a
// message "<where>: <key path>: <what is wrong>", where <where> comes from
// `source` (file:line:col for loaded files).
absl::StatusOr<World> BuildWorld(WorldSpec spec, const WorldSourceMap& source);
absl::StatusOr<World> BuildWorld(WorldSpec spec);

// A copy of `world` with `objects` added (e.g. the search target of a trial),
// validated like the rest. The added objects' key paths in errors are
// "objects[N]" with N counting on from the world's own objects.
absl::StatusOr<World> WithObjects(const World& world, std::vector<ObjectSpec> objects);

// Picks a place for an object of `label`: a support surface in a room accepted
// by `room_filter`, chosen with probability proportional to its usable area,
// then a uniformly random position and yaw on it where the object fits (inside
// the surface, under its clearance, not overlapping objects already on it).
// NotFound if no attempt out of `max_attempts` fits. Deterministic given `rng`.
absl::StatusOr<ObjectSpec> SampleObjectPlacement(const World& world, ObjectLabel label, std::string id,
                                                 const std::function<bool(const Room&)>& room_filter,
                                                 std::mt19937_64& rng, int max_attempts = 500);

// The rooms the paper places a search target in (§VIII-B, footnote 4): the cereal box in
// kitchens, the stapler in offices and meeting rooms, the mug (and any other label) in any
// room but a corridor. A room filter for SampleObjectPlacement.
std::function<bool(const Room&)> PaperTargetRooms(ObjectLabel target);

}  // namespace avs::sim
