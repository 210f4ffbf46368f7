// Synthetic place-map descriptions of office floors, for tests and benchmarks of the semantic
// model: corridors in a chain, each with rooms off it, every room explored with a number of
// places whose soft evidence is drawn from the knowledge's property distributions around the
// room's true category, a landmark detection per room, partly searched target labels, and
// placeholders (in corridors, with a low door probability, and behind likely doors in
// rooms). With `internal_doors`, neighbouring rooms off a corridor are also connected, which
// makes the graph loopy. Deterministic given the seed.
#pragma once

#include <cstdint>
#include <vector>

#include "offboard/knowledge/knowledge.h"
#include "offboard/semantics/place_map_description.h"

namespace avs::offboard::semantics {

struct SyntheticFloorOptions {
  int rooms = 15;               // total, corridors included (>= 2)
  int rooms_per_corridor = 14;  // side rooms per corridor
  int places_per_room = 8;      // corridors get three times as many
  double evidence_peak = 0.6;   // classifier confidence in the drawn class
  int placeholders_per_corridor = 3;
  int rooms_per_room_placeholder = 5;  // one placeholder in every n-th side room
  bool internal_doors = false;
  uint64_t seed = 1;
};

struct SyntheticFloor {
  PlaceMapDescription description;
  std::vector<int> true_category;  // per description.rooms entry, knowledge category index
};

// Room ids are 1.., place ids 1000.., placeholder ids 1000000.. .
SyntheticFloor MakeSyntheticFloor(const knowledge::Knowledge& knowledge, const SyntheticFloorOptions& options);

}  // namespace avs::offboard::semantics
