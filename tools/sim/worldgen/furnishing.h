// Furnishing of generated rooms by category: which furniture suits which room
// category, where each landmark may stand, and a furnisher that fills one
// rectangular room with furniture and landmark objects.
//
// The vocabulary (tools/sim/world/vocabulary.h) names categories, furniture types
// and labels but does not say which go together; the two tables here do, and
// the generator places nothing that breaks them (worldgen_test checks every
// generated world against them):
//
//   category      furniture                                   landmarks
//   corridor      sofa (lobbies)                              plant, trash_bin
//   office        desk, chair, bookcase, shelf, cabinet,      monitor, keyboard, telephone, laptop,
//                 table                                       book, binder, plant, trash_bin
//   kitchen       counter, cabinet, table, chair              sink, coffee_machine, microwave, kettle,
//                                                             fridge, plant, trash_bin
//   meeting_room  table, chair, cabinet                       whiteboard, projector, laptop, telephone,
//                                                             plant, trash_bin
//   printer_room  cabinet, table, shelf                       printer, binder, cardboard_box, trash_bin
//   restroom      counter                                     toilet, sink, trash_bin
//   storage       shelf, cabinet                              cardboard_box, binder
//
// Guarantee of FurnishRoom: everything lies inside the room, clear of the
// walls by 1 cm, and no two footprints overlap; nothing stands in front of a
// doorway (the opening plus 0.25 m each side, 1.1 m deep); and the floor left
// free for a disc of radius kFreeSpaceRadiusM (the robot's 0.25 m plus a 0.10 m
// margin) is one connected region that touches every doorway, so a robot can
// drive from any door to any other and to every free part of the room. Objects
// on furniture fit their support surface and clearance and do not overlap.
//
// Frames and units: map frame, metres; furniture yaws are multiples of 90°
// (written as 0, 1.570796, 3.141593, -1.570796). Deterministic given the Rng.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/sim/world/world.h"
#include "tools/sim/worldgen/random.h"

namespace avs::sim::worldgen {

inline constexpr double kFreeSpaceRadiusM = 0.35;

// Furniture types the generator puts in rooms of `category`.
std::span<const FurnitureType> SuitableFurniture(RoomCategory category);
bool Suits(RoomCategory category, FurnitureType type);

// Where a landmark label may appear.
struct LandmarkRule {
  ObjectLabel label;
  std::vector<RoomCategory> rooms;  // room categories it appears in
  std::vector<FurnitureType> on;    // furniture it may stand on
  bool floor = false;               // may stand on the floor (free position, z = 0)
  bool wall = false;                // wall-mounted (free position, z > 0)
};
std::span<const LandmarkRule> LandmarkRules();
// nullptr for labels the generator never places (the search targets).
const LandmarkRule* FindLandmarkRule(ObjectLabel label);

// A doorway in a wall of the room being furnished.
struct Doorway {
  Vec2 center;      // on the wall
  double width_m = 0.9;
  Vec2 inward;      // unit normal of the wall pointing into the room
};

struct FurnishedRoom {
  std::vector<FurnitureSpec> furniture;
  std::vector<ObjectSpec> objects;
  // Map-frame footprints of everything on the floor (with the clear space kept
  // in front of it), e.g. to keep the robot's start clear.
  std::vector<Box2> footprints;
};

// How to fill the room: by its category, except that a lobby (a circulation
// space of category corridor with seating) gets sofas.
enum class RoomStyle : uint8_t { kByCategory, kLobby };

// Furnishes the axis-aligned rectangular room `room` (id `room_id`) whose
// doorways are `doorways`. Ids of what it places are "<room_id>_<type or
// label>_<n>". Every room of a category gets that category's essentials —
// office: a desk with chair, monitor and keyboard, and a bookcase or shelf;
// kitchen: a counter with a sink and a coffee machine, and a fridge;
// meeting_room: a table with at least four chairs and a projector, and a
// whiteboard; printer_room: a printer on a cabinet or table; restroom: a
// toilet; storage: a shelf — and optional pieces as space and the Rng allow.
// FailedPrecondition if the room is too small for its essentials.
absl::StatusOr<FurnishedRoom> FurnishRoom(const std::string& room_id, RoomCategory category, RoomStyle style,
                                          const Box2& room, const std::vector<Doorway>& doorways, Rng& rng);

}  // namespace avs::sim::worldgen
