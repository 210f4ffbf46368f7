#include "offboard/place_map/place_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::place_map {
namespace {

using mapping::CellState;

double Dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

bool Finite(const Pose2& p) { return std::isfinite(p.p.x) && std::isfinite(p.p.y) && std::isfinite(p.yaw_rad); }

// Distance from `p` along `dir` to the first occupied cell, up to `max_m`
// (unknown space counts as open: it may be). The ray is `2 * half_band_m`
// thick across `dir` (along `band`): a wall mapped one cell thick (laser hits
// on its faces only) still stops a ray that runs beside it at a slant.
//
// With `clearance` (a costmap of the same grid revision), samples that cannot
// reach an occupied cell are skipped: at a sample whose cell centre is D from
// the nearest occupied cell centre, every band sample of the next
// D - half_band - one cell diagonal metres lies in a cell that is not occupied
// (its centre is within half a diagonal of the sample, the sample within that
// distance plus the band of this cell's centre). The samples that remain are
// the plain loop's, so the result is the same.
double FreeRun(const mapping::OccupancyGrid& grid, const mapping::Costmap* clearance, Vec2 p, Vec2 dir, Vec2 band,
               double half_band_m, double max_m) {
  const double step = 0.5 * grid.resolution_m();
  const double band_step = grid.resolution_m();
  const double diagonal = std::sqrt(2.0) * grid.resolution_m();
  const int k_max = static_cast<int>(std::floor(half_band_m / band_step + 1e-9));
  const int n_max = static_cast<int>(std::floor(max_m / step + 1e-9));
  for (int i = 0; i <= n_max; ++i) {
    const double s = i * step;
    if (clearance != nullptr) {
      const double skip = clearance->ClearanceM(clearance->CellAt({p.x + dir.x * s, p.y + dir.y * s})) -
                          k_max * band_step - diagonal - 1e-6;
      if (skip >= step) {
        // Samples i + 1 .. i + n are free, and so is i (skip > 0): continue at i + n.
        i += static_cast<int>(std::floor(skip / step)) - 1;
        continue;
      }
    }
    for (int k = -k_max; k <= k_max; ++k) {
      const Vec2 q{p.x + dir.x * s + band.x * k * band_step, p.y + dir.y * s + band.y * k * band_step};
      if (grid.State(grid.CellAt(q)) == CellState::kOccupied) return s;
    }
  }
  return max_m;
}

// A fingerprint of the occupied cells of `costmap` in the box around segment a-b grown by
// `margin_m`: equal sets give equal values, a changed set a different one but for a 2^-64-ish
// chance (cells hashed by their grid coordinates, so the value survives the grid growing).
// Never 0 (0 means "not probed yet").
uint64_t OccupiedSignature(const mapping::Costmap& costmap, Vec2 a, Vec2 b, double margin_m) {
  const mapping::CellIndex lo = costmap.CellAt({std::min(a.x, b.x) - margin_m, std::min(a.y, b.y) - margin_m});
  const mapping::CellIndex hi = costmap.CellAt({std::max(a.x, b.x) + margin_m, std::max(a.y, b.y) + margin_m});
  const mapping::CellBox& box = costmap.bounds();
  const std::vector<CellState>& states = costmap.states();
  uint64_t sum = 0, count = 0;
  for (int y = std::max(lo.y, box.min.y); y <= std::min(hi.y, box.max.y - 1); ++y) {
    for (int x = std::max(lo.x, box.min.x); x <= std::min(hi.x, box.max.x - 1); ++x) {
      if (states[static_cast<size_t>(costmap.Index({x, y}))] != CellState::kOccupied) continue;
      // splitmix64 of the packed coordinates.
      uint64_t z = (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32 | static_cast<uint32_t>(y)) +
                   0x9e3779b97f4a7c15ULL;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      sum += z ^ (z >> 31);
      ++count;
    }
  }
  return (sum ^ (count * 0xd6e8feb86659fd93ULL)) | 1;
}

// Int ids sorted ascending in a vector.
void SortUnique(std::vector<int64_t>* v) {
  std::sort(v->begin(), v->end());
  v->erase(std::unique(v->begin(), v->end()), v->end());
}

}  // namespace

absl::Status ValidatePlaceMapOptions(const PlaceMapOptions& o) {
  auto bad = [](const std::string& what) { return absl::InvalidArgumentError("place map options: " + what); };
  if (!(o.place_spacing_m > 0.1 && o.place_spacing_m < 20)) return bad("place_spacing_m must be in (0.1, 20)");
  if (!(o.door_min_width_m > 0 && o.door_max_width_m > o.door_min_width_m && o.door_max_width_m < 5)) {
    return bad("door widths must satisfy 0 < door_min_width_m < door_max_width_m < 5");
  }
  if (!(o.door_merge_distance_m > 0) || !(o.door_probe_radius_m > 0) || !(o.placeholder_match_m > 0) ||
      !(o.open_space_radius_m > 0)) {
    return bad("door_merge_distance_m, door_probe_radius_m, placeholder_match_m and open_space_radius_m must be > 0");
  }
  if (!(o.door_room_threshold > 0 && o.door_room_threshold <= 1)) return bad("door_room_threshold must be in (0, 1]");
  return mapping::ValidateFrontierOptions(o.frontiers);
}

std::optional<DoorEstimate> EstimateDoor(const mapping::OccupancyGrid& grid, Vec2 p, double yaw_rad,
                                         const PlaceMapOptions& options, const mapping::Costmap* costmap) {
  if (costmap != nullptr && costmap->grid_revision() != grid.revision()) costmap = nullptr;
  // Free width across the direction of travel at offsets s along it.
  const Vec2 along{std::cos(yaw_rad), std::sin(yaw_rad)};
  const Vec2 left{-along.y, along.x}, right{along.y, -along.x};
  constexpr int kSteps = 12;  // ±0.6 m in 0.1 m steps
  constexpr double kStep = 0.1;
  const double max_side = options.door_max_width_m + 0.6;
  double width[2 * kSteps + 1];
  double offset[2 * kSteps + 1];  // centre of the opening, along `left`
  for (int i = -kSteps; i <= kSteps; ++i) {
    const Vec2 q{p.x + along.x * i * kStep, p.y + along.y * i * kStep};
    if (grid.State(grid.CellAt(q)) == CellState::kOccupied) {
      width[i + kSteps] = 0;
      offset[i + kSteps] = 0;
      continue;
    }
    // Rays across the crossing direction, thickened along it by the probe
    // step: a sample near a thin wall sees it even when the rays drift off
    // the wall line because the crossing direction is off by up to ~0.2 rad.
    const double l = FreeRun(grid, costmap, q, left, along, kStep, max_side);
    const double r = FreeRun(grid, costmap, q, right, along, kStep, max_side);
    width[i + kSteps] = l + r;
    offset[i + kSteps] = 0.5 * (l - r);
  }
  // The narrowest free section near p (within ±0.3 m).
  int best = -1;
  for (int i = kSteps - 3; i <= kSteps + 3; ++i) {
    if (width[i] > 0 && (best < 0 || width[i] < width[best])) best = i;
  }
  if (best < 0) return std::nullopt;
  const double w0 = width[best];
  if (w0 < options.door_min_width_m || w0 > options.door_max_width_m) return std::nullopt;
  // How long the narrow section is, and whether it widens on each side.
  int lo = best, hi = best;
  while (lo > 0 && width[lo - 1] > 0 && width[lo - 1] <= w0 + 0.15) --lo;
  while (hi < 2 * kSteps && width[hi + 1] > 0 && width[hi + 1] <= w0 + 0.15) ++hi;
  const double length = (hi - lo) * kStep;
  auto widens = [&](int from, int to, int dir) {
    for (int i = from; i != to; i += dir) {
      if (width[i] >= w0 + 0.4) return true;
    }
    return false;
  };
  const bool before = widens(lo, -1, -1), after = widens(hi, 2 * kSteps + 1, 1);
  double probability;
  if (length > 0.5) {
    probability = 0.1;  // a passage, not a doorway in a wall
  } else if (before && after) {
    probability = 0.9;
  } else if (before || after) {
    probability = 0.5;
  } else {
    probability = 0.2;
  }
  const double s = (best - kSteps) * kStep;
  DoorEstimate e;
  e.center = {p.x + along.x * s + left.x * offset[best], p.y + along.y * s + left.y * offset[best]};
  e.width_m = w0;
  e.probability = probability;
  return e;
}

absl::StatusOr<PlaceMap> PlaceMap::Create(const PlaceMapOptions& options) {
  AVS_RETURN_IF_ERROR(ValidatePlaceMapOptions(options));
  return PlaceMap(options);
}

const Place* PlaceMap::FindPlace(int64_t id) const {
  for (const Place& p : places_) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

int PlaceMap::AddOrUpdateDoor(const DoorEstimate& e, double yaw_rad) {
  for (Door& d : doors_) {
    if (Dist(d.center, e.center) < options_.door_merge_distance_m) {
      // Keep the most confident view of it; average the geometry.
      const double n = static_cast<double>(d.observations);
      d.center = {(d.center.x * n + e.center.x) / (n + 1), (d.center.y * n + e.center.y) / (n + 1)};
      d.width_m = (d.width_m * n + e.width_m) / (n + 1);
      d.probability = std::max(d.probability, e.probability);
      ++d.observations;
      return 0;
    }
  }
  doors_.push_back({next_door_id_++, e.center, e.width_m, yaw_rad, e.probability, 1});
  return 1;
}

bool PlaceMap::PathCrossesDoor(const Vec2& a, const Vec2& b) const {
  for (const Door& d : doors_) {
    if (d.probability < options_.door_room_threshold) continue;
    const Vec2 n{std::cos(d.crossing_yaw_rad), std::sin(d.crossing_yaw_rad)};
    const double sa = n.x * (a.x - d.center.x) + n.y * (a.y - d.center.y);
    const double sb = n.x * (b.x - d.center.x) + n.y * (b.y - d.center.y);
    if ((sa > 0) == (sb > 0)) continue;
    // Where the segment crosses the door's wall line: near the door?
    const double t = sa / (sa - sb);
    const Vec2 x{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    if (Dist(x, d.center) <= 0.5 * d.width_m + 0.35) return true;
  }
  return false;
}

bool PlaceMap::RegroupRooms() {
  // Union-find over places joined by paths that do not pass a door.
  std::map<int64_t, int64_t> parent;
  for (const Place& p : places_) parent[p.id] = p.id;
  std::function<int64_t(int64_t)> find = [&](int64_t x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (PlacePath& path : paths_) {
    const Place* a = FindPlace(path.a);
    const Place* b = FindPlace(path.b);
    path.through_door = PathCrossesDoor(a->position, b->position);
    if (path.through_door) continue;
    const int64_t ra = find(path.a), rb = find(path.b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  std::map<int64_t, std::vector<int64_t>> groups;
  for (const Place& p : places_) groups[find(p.id)].push_back(p.id);
  std::vector<Room> rooms;
  for (auto& [root, ids] : groups) {
    SortUnique(&ids);
    rooms.push_back({0, ids});
  }
  // Ids: the earlier room each group shares the most places with, greedily by the
  // number shared (then the smaller earlier id, then the group's smallest place).
  struct Share {
    size_t shared;
    int64_t earlier_id;
    size_t group;
  };
  std::map<int64_t, int64_t> earlier_room;  // place id -> the room it was in
  for (const Room& earlier : rooms_) {
    for (int64_t id : earlier.place_ids) earlier_room[id] = earlier.id;
  }
  std::vector<Share> shares;
  for (size_t g = 0; g < rooms.size(); ++g) {
    std::map<int64_t, size_t> shared;
    for (int64_t id : rooms[g].place_ids) {
      if (auto it = earlier_room.find(id); it != earlier_room.end()) ++shared[it->second];
    }
    for (const auto& [earlier_id, n] : shared) shares.push_back({n, earlier_id, g});
  }
  std::sort(shares.begin(), shares.end(), [](const Share& a, const Share& b) {
    if (a.shared != b.shared) return a.shared > b.shared;
    return a.earlier_id != b.earlier_id ? a.earlier_id < b.earlier_id : a.group < b.group;
  });
  std::set<int64_t> used;
  for (const Share& s : shares) {
    if (rooms[s.group].id != 0 || used.contains(s.earlier_id)) continue;
    rooms[s.group].id = s.earlier_id;
    used.insert(s.earlier_id);
  }
  for (Room& room : rooms) {
    if (room.id != 0) continue;
    for (int64_t id : room.place_ids) {
      if (!used.contains(id)) {
        room.id = id;
        break;
      }
    }
    if (room.id == 0) room.id = next_place_id_++;  // every place id taken: a number no place will have
    used.insert(room.id);
  }
  std::sort(rooms.begin(), rooms.end(), [](const Room& a, const Room& b) { return a.id < b.id; });
  bool changed = rooms.size() != rooms_.size();
  for (size_t i = 0; !changed && i < rooms.size(); ++i) {
    changed = rooms[i].id != rooms_[i].id || rooms[i].place_ids != rooms_[i].place_ids;
  }
  rooms_ = std::move(rooms);
  for (const Room& r : rooms_) {
    for (int64_t id : r.place_ids) {
      for (Place& p : places_) {
        if (p.id == id) p.room_id = r.id;
      }
    }
  }
  return changed;
}

double PlaceMap::OpenSpace(const mapping::OccupancyGrid& grid, Vec2 from, Vec2 centroid) const {
  Vec2 dir{centroid.x - from.x, centroid.y - from.y};
  const double n = std::hypot(dir.x, dir.y);
  if (n > 1e-6) dir = {dir.x / n, dir.y / n};
  const double r = options_.open_space_radius_m;
  const Vec2 c{centroid.x + dir.x * r, centroid.y + dir.y * r};
  const double step = grid.resolution_m() * 2;
  int unknown = 0, total = 0;
  for (double y = -r; y <= r; y += step) {
    for (double x = -r; x <= r; x += step) {
      if (x * x + y * y > r * r) continue;
      ++total;
      if (grid.State(grid.CellAt({c.x + x, c.y + y})) == CellState::kUnknown) ++unknown;
    }
  }
  const double fraction = total > 0 ? static_cast<double>(unknown) / total : 0.0;
  return std::clamp(0.05 + 0.9 * fraction, 0.05, 0.95);
}

void PlaceMap::UpdatePlaceholders(const mapping::OccupancyGrid& grid, const mapping::Costmap& costmap,
                                  const mapping::ReachableCells* reach, PlaceMapChanges* changes) {
  absl::StatusOr<std::vector<mapping::Frontier>> frontiers =
      mapping::FindFrontiers(grid, costmap, reach, options_.frontiers);
  std::vector<Placeholder> next;
  std::vector<bool> kept(placeholders_.size(), false);
  if (frontiers.ok() && !places_.empty()) {
    for (const mapping::Frontier& f : *frontiers) {
      if (!f.has_approach || NearDeadEnd(f.centroid)) continue;
      Placeholder h;
      h.position = f.approach_point;
      h.frontier_centroid = f.centroid;
      h.frontier_width_m = f.width_m;
      // The place it hangs off: the nearest one.
      const Place* nearest = &places_.front();
      for (const Place& p : places_) {
        if (Dist(p.position, h.position) < Dist(nearest->position, h.position)) nearest = &p;
      }
      h.place_id = nearest->id;
      h.room_id = nearest->room_id;
      // Same placeholder as before?
      int match = -1;
      for (size_t i = 0; i < placeholders_.size(); ++i) {
        if (!kept[i] && Dist(placeholders_[i].frontier_centroid, h.frontier_centroid) < options_.placeholder_match_m &&
            (match < 0 || Dist(placeholders_[i].frontier_centroid, h.frontier_centroid) <
                              Dist(placeholders_[match].frontier_centroid, h.frontier_centroid))) {
          match = static_cast<int>(i);
        }
      }
      if (match >= 0) {
        kept[match] = true;
        h.id = placeholders_[match].id;
      } else {
        h.id = next_placeholder_id_++;
        ++changes->placeholders_added;
      }
      // A door between the explored place it hangs off and what it looks at:
      // sampled along that line, each sample tried at a few crossing angles
      // (an opening crossed obliquely looks wider than it is).
      const Vec2 from = nearest->position;
      const Vec2 d{f.centroid.x - from.x, f.centroid.y - from.y};
      const double len = std::hypot(d.x, d.y);
      const double yaw = std::atan2(d.y, d.x);
      const bool reuse = match >= 0 && Dist(placeholders_[match].frontier_centroid, h.frontier_centroid) < 0.3 &&
                         placeholders_[match].place_id == h.place_id;
      if (reuse) h.door_probability = placeholders_[match].door_probability;
      for (double s = 0; !reuse && s <= len; s += 0.2) {
        const double t = len > 1e-6 ? s / len : 0;
        const Vec2 q{from.x + d.x * t, from.y + d.y * t};
        for (double dyaw : {0.0, 0.35, -0.35, 0.7, -0.7}) {
          if (auto e = EstimateDoor(grid, q, yaw + dyaw, options_, &costmap)) {
            h.door_probability = std::max(h.door_probability, e->probability);
          }
        }
      }
      h.open_space_probability = OpenSpace(grid, f.approach_point, f.centroid);
      next.push_back(h);
    }
  }
  for (bool k : kept) {
    if (!k) ++changes->placeholders_removed;
  }
  placeholders_ = std::move(next);
}

bool PlaceMap::NearDeadEnd(Vec2 frontier_centroid) const {
  return std::any_of(dead_ends_.begin(), dead_ends_.end(),
                     [&](const Vec2& d) { return Dist(d, frontier_centroid) < options_.placeholder_match_m; });
}

absl::Status PlaceMap::AddDeadEnd(Vec2 frontier_centroid) {
  if (!std::isfinite(frontier_centroid.x) || !std::isfinite(frontier_centroid.y)) {
    return absl::InvalidArgumentError("place map: non-finite dead end");
  }
  dead_ends_.push_back(frontier_centroid);
  return absl::OkStatus();
}

absl::StatusOr<PlaceMapChanges> PlaceMap::Update(const Pose2& X_map_base, const mapping::OccupancyGrid& grid,
                                                 const mapping::Costmap& costmap, const mapping::ReachableCells* reach) {
  if (!Finite(X_map_base)) return absl::InvalidArgumentError("place map: non-finite robot pose");
  PlaceMapChanges changes;
  const Vec2 here = X_map_base.p;
  // The nearest place, and a new one when the robot is beyond the spacing of all.
  const Place* nearest = nullptr;
  for (const Place& p : places_) {
    if (nearest == nullptr || Dist(p.position, here) < Dist(nearest->position, here)) nearest = &p;
  }
  std::optional<int64_t> at;
  if (nearest == nullptr || Dist(nearest->position, here) > options_.place_spacing_m) {
    if (grid.State(grid.CellAt(here)) != CellState::kOccupied) {
      places_.push_back({next_place_id_++, here, 0});
      at = places_.back().id;
      ++changes.places_added;
    }
  } else if (Dist(nearest->position, here) < 0.5 * options_.place_spacing_m) {
    at = nearest->id;
  }
  // A path between the place the robot came from and the one it is at.
  if (at && current_place_ && *at != *current_place_) {
    const int64_t a = std::min(*at, *current_place_), b = std::max(*at, *current_place_);
    const bool known = std::any_of(paths_.begin(), paths_.end(), [&](const PlacePath& p) { return p.a == a && p.b == b; });
    if (!known) {
      paths_.push_back({a, b, Dist(FindPlace(a)->position, FindPlace(b)->position), false});
      ++changes.paths_added;
    }
  }
  // A new place is joined to the places near it that the robot could drive to in a straight
  // line (every cell on the way traversable): a robot that comes back into a corridor away
  // from the place it left by must not leave the corridor in two pieces.
  if (changes.places_added > 0) {
    const Place added = places_.back();
    for (const Place& p : places_) {
      if (p.id == added.id || Dist(p.position, added.position) > 1.6 * options_.place_spacing_m) continue;
      const int64_t a = std::min(p.id, added.id), b = std::max(p.id, added.id);
      if (std::any_of(paths_.begin(), paths_.end(), [&](const PlacePath& q) { return q.a == a && q.b == b; })) {
        continue;
      }
      const double len = Dist(p.position, added.position);
      const double step = 0.5 * costmap.resolution_m();
      bool clear = true;
      for (double s = 0; clear && s <= len; s += step) {
        const double t = len > 0 ? s / len : 0;
        clear = costmap.Traversable(costmap.CellAt({added.position.x + (p.position.x - added.position.x) * t,
                                                    added.position.y + (p.position.y - added.position.y) * t}));
      }
      if (!clear) continue;
      paths_.push_back({a, b, len, false});
      ++changes.paths_added;
    }
  }
  if (at) current_place_ = at;
  // Doors where the robot drives, and along the paths it drove (a door's
  // jambs are often mapped only once the robot has seen both sides of the wall).
  if (auto e = EstimateDoor(grid, here, X_map_base.yaw_rad, options_, &costmap)) {
    changes.doors_added += AddOrUpdateDoor(*e, X_map_base.yaw_rad);
  }
  path_probe_signatures_.resize(paths_.size(), 0);
  for (size_t i = 0; i < paths_.size(); ++i) {
    const PlacePath& path = paths_[i];
    if (path.through_door) continue;
    const Vec2 a = FindPlace(path.a)->position, b = FindPlace(path.b)->position;
    // The grid changes only within the laser's reach of the robot...
    if (std::min(Dist(a, here), Dist(b, here)) > options_.door_probe_radius_m) continue;
    // ... and the probes below see only occupied cells within reach of the path: when those
    // are the ones of the last probe, so are the answers.
    // Reach: EstimateDoor's ±0.6 m window, its rays of door_max_width_m + 0.6 m, their band, a cell.
    const uint64_t signature = OccupiedSignature(costmap, a, b, 0.6 + options_.door_max_width_m + 0.6 + 0.2);
    if (signature == path_probe_signatures_[i]) continue;
    path_probe_signatures_[i] = signature;
    const double yaw = std::atan2(b.y - a.y, b.x - a.x);
    for (double s = 0.1; s < path.length_m; s += 0.1) {
      const double t = s / path.length_m;
      const Vec2 q{a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
      for (double dyaw : {0.0, 0.35, -0.35, 0.7, -0.7}) {
        auto e = EstimateDoor(grid, q, yaw + dyaw, options_, &costmap);
        if (e && e->probability >= options_.door_room_threshold) {
          changes.doors_added += AddOrUpdateDoor(*e, yaw + dyaw);
        }
      }
    }
  }
  changes.rooms_changed = RegroupRooms();
  UpdatePlaceholders(grid, costmap, reach, &changes);
  return changes;
}

std::vector<std::pair<int64_t, int64_t>> PlaceMap::RoomAdjacency() const {
  std::vector<std::pair<int64_t, int64_t>> out;
  for (const PlacePath& path : paths_) {
    const int64_t ra = FindPlace(path.a)->room_id, rb = FindPlace(path.b)->room_id;
    if (ra == rb) continue;
    std::pair<int64_t, int64_t> e{std::min(ra, rb), std::max(ra, rb)};
    if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
  }
  return out;
}

}  // namespace avs::offboard::place_map

namespace avs::offboard::place_map {

absl::StatusOr<PlaceMap> PlaceMap::Restore(const PlaceMapOptions& options, std::vector<Place> places,
                                           std::vector<PlacePath> paths, std::vector<Door> doors,
                                           std::vector<Vec2> dead_ends, const std::vector<Room>& rooms) {
  AVS_RETURN_IF_ERROR(ValidatePlaceMapOptions(options));
  auto bad = [](const char* list, size_t i, const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat("place map: ", list, "[", i, "]: ", what));
  };
  PlaceMap map(options);
  std::map<int64_t, Vec2> position;
  for (size_t i = 0; i < places.size(); ++i) {
    const Place& p = places[i];
    if (p.id <= 0) return bad("places", i, absl::StrCat("id must be > 0, got ", p.id));
    if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y)) return bad("places", i, "non-finite position");
    if (!position.emplace(p.id, p.position).second) return bad("places", i, absl::StrCat("duplicate id ", p.id));
    map.next_place_id_ = std::max(map.next_place_id_, p.id + 1);
  }
  std::vector<std::pair<int64_t, int64_t>> joined;
  for (size_t i = 0; i < paths.size(); ++i) {
    PlacePath& path = paths[i];
    if (!position.count(path.a) || !position.count(path.b)) {
      return bad("paths", i, absl::StrCat("joins places ", path.a, " and ", path.b, ", not both known"));
    }
    if (path.a == path.b) return bad("paths", i, absl::StrCat("joins place ", path.a, " to itself"));
    if (!std::isfinite(path.length_m) || path.length_m < 0) return bad("paths", i, "length_m must be finite, >= 0");
    if (path.a > path.b) std::swap(path.a, path.b);
    if (std::find(joined.begin(), joined.end(), std::pair{path.a, path.b}) != joined.end()) {
      return bad("paths", i, absl::StrCat("a second path between places ", path.a, " and ", path.b));
    }
    joined.emplace_back(path.a, path.b);
  }
  std::vector<int64_t> door_ids;
  for (size_t i = 0; i < doors.size(); ++i) {
    const Door& d = doors[i];
    if (d.id <= 0) return bad("doors", i, absl::StrCat("id must be > 0, got ", d.id));
    if (std::find(door_ids.begin(), door_ids.end(), d.id) != door_ids.end()) {
      return bad("doors", i, absl::StrCat("duplicate id ", d.id));
    }
    door_ids.push_back(d.id);
    if (!std::isfinite(d.center.x) || !std::isfinite(d.center.y) || !std::isfinite(d.crossing_yaw_rad)) {
      return bad("doors", i, "non-finite center or crossing_yaw_rad");
    }
    if (!(d.width_m > 0) || !std::isfinite(d.width_m)) return bad("doors", i, "width_m must be finite and > 0");
    if (!(d.probability >= 0 && d.probability <= 1)) return bad("doors", i, "probability must be in [0, 1]");
    if (d.observations < 1) return bad("doors", i, "observations must be >= 1");
    map.next_door_id_ = std::max(map.next_door_id_, d.id + 1);
  }
  for (size_t i = 0; i < dead_ends.size(); ++i) {
    if (!std::isfinite(dead_ends[i].x) || !std::isfinite(dead_ends[i].y)) return bad("dead_ends", i, "non-finite");
  }
  map.places_ = std::move(places);
  map.paths_ = std::move(paths);
  map.doors_ = std::move(doors);
  map.dead_ends_ = std::move(dead_ends);
  std::vector<int64_t> room_ids;
  for (size_t i = 0; i < rooms.size(); ++i) {
    const int64_t id = rooms[i].id;
    if (id <= 0) return bad("rooms", i, absl::StrCat("id must be > 0, got ", id));
    if (std::find(room_ids.begin(), room_ids.end(), id) != room_ids.end()) {
      return bad("rooms", i, absl::StrCat("duplicate id ", id));
    }
    room_ids.push_back(id);
    map.next_place_id_ = std::max(map.next_place_id_, id + 1);  // a fresh room id is a number no place has
  }
  map.rooms_ = rooms;
  for (Room& room : map.rooms_) SortUnique(&room.place_ids);
  map.RegroupRooms();
  return map;
}

}  // namespace avs::offboard::place_map
