// The geometry of a generated office floor: corridors, rooms and doors, before
// furnishing. Three layouts:
//
//   double_loaded        one straight corridor (x from west to east) with a row
//                        of rooms on each side;
//   l_shaped             an L-shaped corridor (one polygon): an arm along x, then
//                        an arm along y at its east end, rooms on both sides of
//                        both arms (the inner corner is left to the rooms of the
//                        first arm);
//   two_corridors_lobby  two parallel corridors joined at their west ends by a
//                        lobby, rooms on both sides of each corridor (the middle
//                        rows back to back) and along the lobby's west wall.
//
// Rooms stand in rows along corridor walls; each row is filled from the corridor
// end at the origin with rooms of category-dependent width (office 3.0–4.6 m,
// kitchen 4.5–6.0, meeting room 5.0–6.6, printer room 2.6–3.4, restroom 2.6–3.6,
// storage 2.4–3.2) and one depth per row (4.2–5.6 m); rows are balanced
// (longest-first greedy) and the shorter rows stretched by up to 25 % to line up
// with the corridor's length. Corridors are 1.8–2.6 m wide and may run up to
// 2.5 m past the last rooms.
//
// A room that opens onto another room (RoomRequest::host) stands next to its
// host in the same row and has one door, in the wall they share, and none to the
// corridor; every other room has a door to its corridor (meeting rooms of 5.5 m
// or more sometimes two). Doors are 0.9 or 1.0 m wide. Circulation spaces are
// joined by openings (doors with `circulation` set) as wide as the corridor
// less 0.2 m.
//
// All rooms but the L-shaped corridor are axis-aligned rectangles; polygons are
// counter-clockwise; coordinates are in metres, map frame, rounded to 1 mm.
// Deterministic given the Rng.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/sim/world/geometry2d.h"
#include "tools/sim/world/vocabulary.h"
#include "tools/sim/worldgen/random.h"

namespace avs::sim::worldgen {

enum class Layout : uint8_t { kDoubleLoaded, kLShaped, kTwoCorridorsLobby };

std::string_view LayoutName(Layout layout);  // "double_loaded", "l_shaped", "two_corridors_lobby"
std::optional<Layout> ParseLayout(std::string_view name);
std::string_view LayoutDescription(Layout layout);

// A room the floor must hold.
struct RoomRequest {
  RoomCategory category = RoomCategory::kOffice;
  // Index of the request whose room this one opens onto (its only door), or -1
  // for a room with a door to a corridor. A host has at most two such rooms.
  int host = -1;
};

struct PlannedRoom {
  std::string id;
  RoomCategory category = RoomCategory::kOffice;
  Polygon polygon;  // counter-clockwise
  Box2 box;         // bounding box (the room itself unless it is the L corridor)
  bool rectangular = true;
  bool circulation = false;  // a corridor or the lobby
  bool lobby = false;
  int request = -1;  // index into the requests; -1 for circulation spaces
  int host = -1;     // index into FloorPlan::rooms of the room it opens onto, or -1
};

struct PlannedDoor {
  std::string id;
  std::array<int, 2> rooms{};  // indices into FloorPlan::rooms
  Vec2 center;
  double width_m = 0.9;
  bool circulation = false;  // joins two circulation spaces
};

// A corridor centre line the robot may start on.
struct StartSegment {
  int room = -1;
  Vec2 a;
  Vec2 b;
};

struct FloorPlan {
  Layout layout = Layout::kDoubleLoaded;
  double corridor_width_m = 2.0;
  // Circulation spaces first, then the requested rooms row by row, in order
  // along each row. Room ids: "corridor" (or "corridor_a", "corridor_b",
  // "lobby"); a category's only room is named after it ("kitchen"), several
  // are numbered ("office_01", "office_02", ...).
  std::vector<PlannedRoom> rooms;
  // Door ids: "door_<room>" (its door to a corridor, or for a room that opens
  // onto another room the door between them), "door_<room>_2" (a second one),
  // "door_lobby_a", "door_lobby_b".
  std::vector<PlannedDoor> doors;
  std::vector<StartSegment> start_segments;
};

// InvalidArgument for an empty request list, a host index out of range, a host
// that itself opens onto another room, or more than two rooms on one host.
absl::StatusOr<FloorPlan> PlanFloor(Layout layout, const std::vector<RoomRequest>& requests, Rng& rng);

}  // namespace avs::sim::worldgen
