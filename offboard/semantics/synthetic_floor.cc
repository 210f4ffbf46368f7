#include "offboard/semantics/synthetic_floor.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace avs::offboard::semantics {
namespace {

using knowledge::Knowledge;
using knowledge::kNumProperties;

int Draw(const std::vector<double>& p, std::mt19937_64& rng) {
  const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  double acc = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    acc += p[i];
    if (u < acc) return static_cast<int>(i);
  }
  return static_cast<int>(p.size()) - 1;
}

// Category of the i-th side room of corridor `corridor`, by name where the knowledge has it.
int SideRoomCategory(const Knowledge& k, int corridor, int i, std::mt19937_64& rng) {
  static const char* const kFirst[] = {"kitchen", "meeting_room"};
  static const char* const kMore[] = {"kitchen", "meeting_room", "restroom", "printer_room", "storage"};
  const char* name = "office";
  if (corridor == 0 && i < 2) name = kFirst[i];
  if (corridor > 0 && i < 5) name = kMore[i];
  const int c = k.FindCategory(name);
  return c >= 0 ? c : Draw(k.category_prior, rng);
}

std::vector<double> SoftEvidence(int classes, int drawn, double peak) {
  std::vector<double> e(classes, classes > 1 ? (1.0 - peak) / (classes - 1) : 1.0);
  e[drawn] = classes > 1 ? peak : 1.0;
  return e;
}

}  // namespace

SyntheticFloor MakeSyntheticFloor(const Knowledge& k, const SyntheticFloorOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SyntheticFloor floor;
  PlaceMapDescription& d = floor.description;
  const int corridor_category = std::max(0, k.FindCategory("corridor"));
  const int total = std::max(2, o.rooms);
  const int per_corridor = std::max(1, o.rooms_per_corridor);
  int64_t next_place = 1000;
  int64_t next_placeholder = 1000000;
  std::vector<int> landmark_of(k.num_categories(), 0);
  for (int c = 0; c < k.num_categories(); ++c) {
    // The non-target label most typical of the category (highest presence).
    double best = -1.0;
    for (int obj = 0; obj < k.num_objects(); ++obj) {
      if (!k.objects[obj].target && k.objects[obj].presence[c] > best) best = k.objects[obj].presence[c], landmark_of[c] = obj;
    }
  }
  auto add_room = [&](int category, int places) {
    RoomDescription room;
    room.id = static_cast<int64_t>(d.rooms.size()) + 1;
    for (int j = 0; j < places; ++j) {
      PlaceEvidence e;
      e.place_id = next_place++;
      std::array<std::vector<double>*, kNumProperties> out = {&e.shape, &e.size, &e.appearance};
      for (int p = 0; p < kNumProperties; ++p) {
        const auto& cpd = k.properties[p].given_category[category];
        *out[p] = SoftEvidence(static_cast<int>(cpd.size()), Draw(cpd, rng), o.evidence_peak);
      }
      room.places.push_back(std::move(e));
    }
    const double beta = 0.2 + 0.5 * unit(rng);
    room.objects.push_back({k.objects[landmark_of[category]].name, 1, beta});
    for (const std::string& label : k.TargetLabels()) room.objects.push_back({label, 0, 0.5 * unit(rng)});
    d.rooms.push_back(std::move(room));
    floor.true_category.push_back(category);
    return d.rooms.back().id;
  };
  auto add_placeholder = [&](int64_t room, double door, double open) {
    d.placeholders.push_back({next_placeholder++, room, door, open});
  };

  int64_t previous_corridor = -1;
  for (int corridor = 0; static_cast<int>(d.rooms.size()) < total; ++corridor) {
    const int64_t cid = add_room(corridor_category, 3 * o.places_per_room);
    if (previous_corridor >= 0) d.adjacency.emplace_back(previous_corridor, cid);
    previous_corridor = cid;
    for (int j = 0; j < o.placeholders_per_corridor; ++j) add_placeholder(cid, 0.3 * unit(rng), 0.3 + 0.6 * unit(rng));
    int64_t previous_side = -1;
    for (int i = 0; i < per_corridor && static_cast<int>(d.rooms.size()) < total; ++i) {
      const int64_t rid = add_room(SideRoomCategory(k, corridor, i, rng), o.places_per_room);
      d.adjacency.emplace_back(cid, rid);
      if (o.internal_doors && previous_side >= 0 && i % 2 == 1) d.adjacency.emplace_back(previous_side, rid);
      previous_side = rid;
      if (o.rooms_per_room_placeholder > 0 && i % o.rooms_per_room_placeholder == 0) {
        add_placeholder(rid, 0.6 + 0.4 * unit(rng), 0.2 * unit(rng));
      }
    }
  }
  return floor;
}

}  // namespace avs::offboard::semantics
