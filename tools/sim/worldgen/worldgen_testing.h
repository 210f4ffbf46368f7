// Test helpers (tests only), independent of the generator's own code paths so
// tests can hold the generator to them:
//   - FloodFill: which rooms a robot of a given radius can drive into from a
//     point — a 4-connected flood fill over collision-free disc centres on a
//     square grid, with the world's solid geometry (ObstacleMap: walls, closed
//     doors, furniture and objects over the robot's height);
//   - FurnishingProblems: what a built world breaks of the furnishing contract
//     (furnishing.h: suitable furniture, landmark rules, per-category essentials).
#pragma once

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tools/sim/world/diff_drive.h"
#include "tools/sim/world/world.h"
#include "tools/sim/worldgen/furnishing.h"

namespace avs::sim::worldgen::testing {

struct DrivableArea {
  std::set<int> rooms;             // rooms with at least one reached cell
  std::vector<int> reached_cells;  // per room
  std::vector<int> free_cells;     // per room: cells whose disc is collision-free
};

inline DrivableArea FloodFill(const World& world, Vec2 from, double radius_m = DiffDriveOptions{}.body_radius_m,
                              double cell_m = 0.05) {
  const HeightBand body{0.0, DiffDriveOptions{}.body_height_m};
  const Box2& b = world.bounds();
  const int nx = static_cast<int>((b.max.x - b.min.x) / cell_m) + 1;
  const int ny = static_cast<int>((b.max.y - b.min.y) / cell_m) + 1;
  auto center = [&](int ix, int iy) { return Vec2{b.min.x + (ix + 0.5) * cell_m, b.min.y + (iy + 0.5) * cell_m}; };
  // -1 unknown, 0 blocked, 1 free (room index cached separately).
  std::vector<signed char> state(static_cast<size_t>(nx) * ny, -1);
  std::vector<int> room_of(static_cast<size_t>(nx) * ny, -1);
  auto classify = [&](int ix, int iy) {
    const size_t i = static_cast<size_t>(iy) * nx + ix;
    if (state[i] < 0) {
      const Vec2 p = center(ix, iy);
      room_of[i] = world.RoomAt(p);
      state[i] = room_of[i] >= 0 && !world.obstacles().CircleCollision(p, radius_m, body);
    }
    return i;
  };
  DrivableArea out;
  out.reached_cells.assign(world.rooms().size(), 0);
  out.free_cells.assign(world.rooms().size(), 0);
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const size_t i = classify(ix, iy);
      if (state[i] == 1) ++out.free_cells[static_cast<size_t>(room_of[i])];
    }
  }
  const int sx = static_cast<int>((from.x - b.min.x) / cell_m), sy = static_cast<int>((from.y - b.min.y) / cell_m);
  if (sx < 0 || sy < 0 || sx >= nx || sy >= ny || state[classify(sx, sy)] != 1) return out;
  std::vector<char> seen(state.size(), 0);
  std::vector<std::pair<int, int>> queue = {{sx, sy}};
  seen[static_cast<size_t>(sy) * nx + sx] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const auto [ix, iy] = queue[head];
    const size_t i = static_cast<size_t>(iy) * nx + ix;
    out.rooms.insert(room_of[i]);
    ++out.reached_cells[static_cast<size_t>(room_of[i])];
    for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int jx = ix + dx, jy = iy + dy;
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      const size_t j = static_cast<size_t>(jy) * nx + jx;
      if (seen[j] || state[j] != 1) continue;
      seen[j] = 1;
      queue.emplace_back(jx, jy);
    }
  }
  return out;
}

// Every problem found, as "room: what" lines; empty if the world keeps the contract.
inline std::vector<std::string> FurnishingProblems(const World& w) {
  std::vector<std::string> problems;
  const size_t n = w.rooms().size();
  auto add = [&](size_t room, const std::string& what) { problems.push_back(w.rooms()[room].id + ": " + what); };
  // Per room: furniture counts by type, object counts by label, labels on each piece of furniture.
  std::vector<std::map<FurnitureType, int>> furniture(n);
  std::vector<std::map<ObjectLabel, int>> objects(n);
  std::vector<std::multiset<ObjectLabel>> on(w.furniture().size());
  for (const Furniture& f : w.furniture()) {
    const size_t r = static_cast<size_t>(f.room);
    ++furniture[r][f.type];
    if (!Suits(w.rooms()[r].category, f.type)) add(r, absl::StrCat(f.id, " is a ", std::string(Name(f.type)), ", unsuitable here"));
  }
  for (const Object& o : w.objects()) {
    const size_t r = static_cast<size_t>(o.room);
    ++objects[r][o.label];
    const LandmarkRule* rule = FindLandmarkRule(o.label);
    if (rule == nullptr) {
      add(r, absl::StrCat(o.id, ": the generator must not place a ", std::string(Name(o.label))));
      continue;
    }
    bool room_ok = false;
    for (RoomCategory c : rule->rooms) room_ok |= c == w.rooms()[r].category;
    if (!room_ok) add(r, absl::StrCat(o.id, ": no ", std::string(Name(o.label)), " in a ", std::string(Name(w.rooms()[r].category))));
    if (o.furniture >= 0) {
      const FurnitureType t = w.furniture()[static_cast<size_t>(o.furniture)].type;
      on[static_cast<size_t>(o.furniture)].insert(o.label);
      bool ok = false;
      for (FurnitureType allowed : rule->on) ok |= allowed == t;
      if (!ok) add(r, absl::StrCat(o.id, ": a ", std::string(Name(o.label)), " does not go on a ", std::string(Name(t))));
    } else if (o.z_m > 0 ? !rule->wall : !rule->floor) {
      add(r, absl::StrCat(o.id, ": a ", std::string(Name(o.label)), o.z_m > 0 ? " is not wall-mounted" : " does not stand on the floor"));
    }
  }
  auto count = [&](size_t r, FurnitureType t) { return furniture[r].contains(t) ? furniture[r].at(t) : 0; };
  auto has = [&](size_t r, ObjectLabel l) { return objects[r].contains(l); };
  // Some furniture of `types` in room r carrying every label of `labels`.
  auto carrying = [&](size_t r, std::vector<FurnitureType> types, std::vector<ObjectLabel> labels) {
    for (size_t f = 0; f < w.furniture().size(); ++f) {
      const Furniture& piece = w.furniture()[f];
      if (static_cast<size_t>(piece.room) != r) continue;
      if (std::find(types.begin(), types.end(), piece.type) == types.end()) continue;
      bool all = true;
      for (ObjectLabel l : labels) all &= on[f].contains(l);
      if (all) return true;
    }
    return false;
  };
  for (size_t r = 0; r < n; ++r) {
    switch (w.rooms()[r].category) {
      case RoomCategory::kOffice:
        if (count(r, FurnitureType::kDesk) < 1) add(r, "no desk");
        if (count(r, FurnitureType::kChair) < count(r, FurnitureType::kDesk)) add(r, "fewer chairs than desks");
        for (size_t f = 0; f < w.furniture().size(); ++f) {
          const Furniture& d = w.furniture()[f];
          if (static_cast<size_t>(d.room) == r && d.type == FurnitureType::kDesk &&
              !(on[f].contains(ObjectLabel::kMonitor) && on[f].contains(ObjectLabel::kKeyboard))) {
            add(r, d.id + " lacks a monitor or keyboard");
          }
        }
        if (count(r, FurnitureType::kBookcase) + count(r, FurnitureType::kShelf) < 1) add(r, "no bookcase or shelf");
        break;
      case RoomCategory::kKitchen:
        if (!carrying(r, {FurnitureType::kCounter}, {ObjectLabel::kSink, ObjectLabel::kCoffeeMachine})) {
          add(r, "no counter with a sink and a coffee machine");
        }
        if (!has(r, ObjectLabel::kFridge)) add(r, "no fridge");
        break;
      case RoomCategory::kMeetingRoom:
        if (!carrying(r, {FurnitureType::kTable}, {ObjectLabel::kProjector})) add(r, "no table with a projector");
        if (count(r, FurnitureType::kChair) < 4) add(r, "fewer than 4 chairs");
        if (!has(r, ObjectLabel::kWhiteboard)) add(r, "no whiteboard");
        break;
      case RoomCategory::kPrinterRoom:
        if (!carrying(r, {FurnitureType::kCabinet, FurnitureType::kTable}, {ObjectLabel::kPrinter})) add(r, "no printer");
        break;
      case RoomCategory::kRestroom:
        if (!has(r, ObjectLabel::kToilet)) add(r, "no toilet");
        break;
      case RoomCategory::kStorage:
        if (count(r, FurnitureType::kShelf) < 1) add(r, "no shelf");
        break;
      case RoomCategory::kCorridor:
        break;
    }
  }
  return problems;
}

}  // namespace avs::sim::worldgen::testing
