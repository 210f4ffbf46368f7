// The world generator (DESIGN.md §6, "a generator of varied office floors"):
// from a seed and a few options it makes a complete world file — corridors,
// rooms by category, doors (some closed), furniture by category and landmark
// objects on suitable furniture, the robot's start in a corridor — that passes
// the simulator's own validation (ParseWorld / LoadWorld).
//
// Contract:
//   - Reproducible: the same options give byte-identical YAML (randomness from
//     worldgen/random.h, not from the standard library's distributions, which
//     differ between implementations; geometry in whole millimetres; numbers
//     written exactly). Parts use
//     independent random streams, so changing only closed_door_fraction changes
//     only door states, and changing only vary_appearance only appearances.
//   - Every room has a door. Rooms that open onto rooms: round(inner_room_fraction
//     × rooms) rooms (fewer if the mix has too few eligible rooms: inner rooms are
//     offices, printer rooms or storage; hosts are any room but a restroom or
//     another inner room, each hosting one) have their only door into a
//     neighbouring room, none to a corridor.
//   - Closed doors: round(closed_door_fraction × N) of the N doors of rooms
//     (openings between corridors and the lobby are never closed) are closed,
//     chosen at random — except that if that would leave no room reachable from
//     the start, the first closed corridor door in the draw is reopened. Rooms
//     behind closed doors are unreachable (as the kitchen of Fig. 11(c)); use
//     RoomsReachableFromStart to know which, or World::SetDoorOpen to open them.
//   - With the doors open, every room can be driven into from the start by a robot
//     of radius 0.25 m (furniture keeps doorways clear and leaves the free floor
//     of each room connected, see furnishing.h).
//   - The world holds no search targets; the benchmark places them per trial.
//
// Pure: no clock, no files, thread-safe (no shared state).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/sim/world/world.h"
#include "tools/sim/worldgen/floor_plan.h"

namespace avs::sim::worldgen {

inline constexpr int kMaxRooms = 200;

// How many rooms of each category besides offices; unset = automatic
// (DefaultCategoryCounts). Offices fill up the rest.
struct CategoryMix {
  std::optional<int> kitchens;
  std::optional<int> meeting_rooms;
  std::optional<int> printer_rooms;
  std::optional<int> restrooms;
  std::optional<int> storage_rooms;
};

struct CategoryCounts {
  int offices = 0;
  int kitchens = 0;
  int meeting_rooms = 0;
  int printer_rooms = 0;
  int restrooms = 0;
  int storage_rooms = 0;
  int Of(RoomCategory category) const;
  friend bool operator==(const CategoryCounts&, const CategoryCounts&) = default;
};

struct WorldGenOptions {
  uint64_t seed = 1;
  int rooms = 12;  // rooms besides corridors and the lobby, 1..kMaxRooms
  Layout layout = Layout::kDoubleLoaded;
  double closed_door_fraction = 0.0;  // [0, 1]
  double inner_room_fraction = 0.15;  // [0, 0.5]: share of rooms that open only onto another room
  CategoryMix mix;
  bool vary_appearance = true;  // jitter each room's colours (±10 per channel), some offices wood-floored
  std::string name;             // world name; empty: DefaultWorldName
};

// Office-heavy, scaled with the number of rooms K: a kitchen per 15 rooms (from
// K = 2), a meeting room per 10 (from K = 4), a printer room per 20 (from K = 6),
// a restroom per 15 (from K = 8), a storage room per 20 (from K = 10), at least
// one of each from those sizes; the rest offices. K = 12 gives 7 offices and one
// of each other category.
CategoryCounts DefaultCategoryCounts(int rooms);
// Explicit counts from `mix`, automatic ones for the rest, reduced (storage
// first, then restrooms, printer rooms, meeting rooms, kitchens) so that the
// total fits. InvalidArgument if explicit counts are negative or exceed `rooms`.
absl::StatusOr<CategoryCounts> ResolveCategoryMix(int rooms, const CategoryMix& mix);

// InvalidArgument naming the option if any is out of range.
absl::Status ValidateOptions(const WorldGenOptions& options);
// "gen_<layout>_k<rooms>_s<seed>".
std::string DefaultWorldName(const WorldGenOptions& options);
// The avs-worldgen command line that regenerates the world (written into its header).
std::string RegenerateCommand(const WorldGenOptions& options, const CategoryCounts& counts);

struct GeneratedWorld {
  WorldSpec spec;
  std::string yaml;  // the world file
  World world;       // ParseWorld(yaml): exactly what the file says
  CategoryCounts counts;
  std::vector<std::string> inner_rooms;   // rooms that open only onto another room
  std::vector<std::string> closed_doors;  // doors generated closed
};

absl::StatusOr<GeneratedWorld> GenerateWorld(const WorldGenOptions& options);

// For each room of `world`, whether it can be reached from the room the robot
// starts in through open doors (the door graph; geometry is not consulted).
std::vector<bool> RoomsReachableFromStart(const World& world);

}  // namespace avs::sim::worldgen
