#include "offboard/world_model/room_regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::world_model {
namespace {

using mapping::CellBox;
using mapping::CellIndex;
using mapping::CellState;
using mapping::Vec2;

// Directions on the cell lattice: +x, +y, -x, -y (counter-clockwise order).
constexpr int kDx[4] = {1, 0, -1, 0};
constexpr int kDy[4] = {0, 1, 0, -1};

// A door's cut: the segment across its opening.
struct DoorCut {
  Vec2 center;
  Vec2 normal;  // direction of travel through it
  Vec2 a, b;    // segment ends
};

// A doorway is an opening in a wall: beyond both edges of the opening, along the
// door line, the wall goes on (occupied cells, within 0.15 m of the line, over most
// of the next 0.3 m). A gap between furniture and a wall, or at a room's corner
// into unmapped space, is not.
bool WallFlanksOpening(const mapping::OccupancyGrid& grid, Vec2 center, double crossing_yaw_rad, double width_m) {
  const double res = grid.resolution_m();
  const Vec2 n{std::cos(crossing_yaw_rad), std::sin(crossing_yaw_rad)};
  const Vec2 along{-n.y, n.x};
  for (double side : {-1.0, 1.0}) {
    int samples = 0, wall = 0;
    for (double s = 0.5 * width_m + 0.05; s <= 0.5 * width_m + 0.35; s += res) {
      ++samples;
      bool hit = false;
      // ±3 cells across the line: EstimateDoor places the opening to 0.1 m along n.
      for (int k = -3; k <= 3 && !hit; ++k) {
        const Vec2 q = center + (side * s) * along + (k * res) * n;
        hit = grid.State(grid.CellAt(q)) == CellState::kOccupied;
      }
      wall += hit;
    }
    if (wall < 0.6 * samples) return false;
  }
  return true;
}

// A binary mask with a ring of empty cells around it, in local cell coordinates.
struct Mask {
  int w = 0, h = 0;
  std::vector<uint8_t> m;
  bool In(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h && m[static_cast<size_t>(y) * w + x]; }
};

// The outer boundary of the 4-connected component of `mask` that holds its first
// cell (row-major from the bottom), traced along cell edges with the region on the
// left; vertices in local lattice coordinates (vertex (i, j) is the lower-left corner
// of cell (i, j)). See the header for the corner rule.
std::vector<Vec2> TraceOutline(const Mask& mask) {
  const int vw = mask.w + 1;
  std::vector<uint8_t> out(static_cast<size_t>(vw) * (mask.h + 1), 0);
  auto vertex = [&](int x, int y) { return static_cast<size_t>(y) * vw + x; };
  int x0 = -1, y0 = -1;
  size_t edges = 0;
  for (int y = 0; y < mask.h; ++y) {
    for (int x = 0; x < mask.w; ++x) {
      if (!mask.In(x, y)) continue;
      if (x0 < 0) {
        x0 = x;
        y0 = y;
      }
      // The cell's sides without a neighbour in the mask, counter-clockwise.
      if (!mask.In(x, y - 1)) out[vertex(x, y)] |= 1 << 0, ++edges;
      if (!mask.In(x + 1, y)) out[vertex(x + 1, y)] |= 1 << 1, ++edges;
      if (!mask.In(x, y + 1)) out[vertex(x + 1, y + 1)] |= 1 << 2, ++edges;
      if (!mask.In(x - 1, y)) out[vertex(x, y + 1)] |= 1 << 3, ++edges;
    }
  }
  std::vector<Vec2> polygon;
  if (x0 < 0) return polygon;
  // Two cells of the region meeting only at this corner.
  auto saddle = [&](int x, int y) {
    const bool ll = mask.In(x - 1, y - 1), lr = mask.In(x, y - 1), ul = mask.In(x - 1, y), ur = mask.In(x, y);
    return ll == ur && lr == ul && ll != lr;
  };
  constexpr double kPull = 0.01;  // of a cell
  int x = x0, y = y0, prev = 3;   // the start cell's left side arrives going -y
  for (size_t step = 0; step < edges; ++step) {
    const uint8_t options = out[vertex(x, y)];
    int d = (prev + 1) % 4;  // at a saddle: turn left, around the same cell
    if (!(options & (1 << d))) {
      d = 0;
      while (d < 4 && !(options & (1 << d))) ++d;
      if (d == 4) break;  // cannot happen for a closed boundary
    }
    out[vertex(x, y)] &= static_cast<uint8_t>(~(1 << d));
    if (d != prev) {
      Vec2 corner{static_cast<double>(x), static_cast<double>(y)};
      if (saddle(x, y)) corner = corner + kPull * Vec2{double(kDx[d] - kDx[prev]), double(kDy[d] - kDy[prev])};
      polygon.push_back(corner);
    }
    x += kDx[d];
    y += kDy[d];
    prev = d;
    if (x == x0 && y == y0) break;
  }
  return polygon;
}

// Keeps only the largest 4-connected component of `mask`.
void KeepLargestComponent(Mask* mask) {
  std::vector<int32_t> component(mask->m.size(), -1);
  std::vector<int> queue;
  int best = -1;
  size_t best_size = 0;
  int next = 0;
  for (size_t i = 0; i < mask->m.size(); ++i) {
    if (!mask->m[i] || component[i] >= 0) continue;
    const int id = next++;
    queue.assign(1, static_cast<int>(i));
    component[i] = id;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int x = queue[q] % mask->w, y = queue[q] / mask->w;
      for (int d = 0; d < 4; ++d) {
        const int nx = x + kDx[d], ny = y + kDy[d];
        if (!mask->In(nx, ny)) continue;
        const size_t n = static_cast<size_t>(ny) * mask->w + nx;
        if (component[n] >= 0) continue;
        component[n] = id;
        queue.push_back(static_cast<int>(n));
      }
    }
    if (queue.size() > best_size) best_size = queue.size(), best = id;
  }
  for (size_t i = 0; i < mask->m.size(); ++i) mask->m[i] = component[i] == best && best >= 0;
}

}  // namespace

absl::Status ValidateRoomRegionOptions(const RoomRegionOptions& o) {
  for (const auto& [v, name] : {std::pair{o.surface_margin_m, "surface_margin_m"},
                                std::pair{o.door_jamb_margin_m, "door_jamb_margin_m"},
                                std::pair{o.seed_search_m, "seed_search_m"},
                                std::pair{o.door_cut_half_thickness_m, "door_cut_half_thickness_m"}}) {
    if (!std::isfinite(v) || v < 0 || v > 10) {
      return absl::InvalidArgumentError(absl::StrCat("room regions: ", name, " must be in [0, 10] m, got ", v));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<RoomRegions> RoomRegions::Compute(const mapping::OccupancyGrid& grid,
                                                 const place_map::PlaceMap& places, const RoomRegionOptions& options,
                                                 const mapping::Costmap* costmap) {
  AVS_RETURN_IF_ERROR(ValidateRoomRegionOptions(options));
  RoomRegions out;
  out.resolution_m_ = grid.resolution_m();
  out.lattice_origin_m_ = grid.lattice_origin_m();
  out.box_ = grid.bounds();
  for (const place_map::Room& room : places.rooms()) {
    RoomRegion region;
    region.room_id = room.id;
    out.regions_.push_back(std::move(region));
  }
  const CellBox& box = out.box_;
  if (box.empty() || out.regions_.empty()) return out;
  const int w = box.width(), h = box.height();
  const double res = grid.resolution_m();
  const std::vector<CellState> state = grid.StateArray();
  auto index = [&](int x, int y) { return static_cast<size_t>(y) * w + x; };  // local coordinates
  auto centre = [&](int x, int y) { return grid.CellCenter({box.min.x + x, box.min.y + y}); };

  // Doors cut the floods (and the surface growth).
  const double threshold = places.options().door_room_threshold;
  std::vector<DoorCut> cuts;
  auto add_cut = [&](Vec2 center, double width_m, double crossing_yaw_rad) {
    const Vec2 n{std::cos(crossing_yaw_rad), std::sin(crossing_yaw_rad)};
    const Vec2 along{-n.y, n.x};
    const double half = 0.5 * width_m + options.door_jamb_margin_m;
    cuts.push_back({center, n, center - half * along, center + half * along});
  };
  for (const place_map::Door& d : places.doors()) {
    if (d.probability >= threshold) add_cut(d.center, d.width_m, d.crossing_yaw_rad);
  }
  std::vector<uint8_t> blocked(state.size(), 0);
  // A cut is a rectangle of cells: the segment, door_cut_half_thickness_m to either
  // side of it (a door's position across its wall is known to a cell or two only).
  const double half_thickness = std::max(options.door_cut_half_thickness_m, res);
  auto rasterise = [&](const DoorCut& cut) {
    const double m = half_thickness + res;
    const CellIndex lo = grid.CellAt({std::min(cut.a.x, cut.b.x) - m, std::min(cut.a.y, cut.b.y) - m});
    const CellIndex hi = grid.CellAt({std::max(cut.a.x, cut.b.x) + m, std::max(cut.a.y, cut.b.y) + m});
    const double half_length = 0.5 * mapping::Norm(cut.b - cut.a);
    const Vec2 along = (1.0 / std::max(2 * half_length, 1e-9)) * (cut.b - cut.a);
    for (int gy = std::max(lo.y, box.min.y); gy <= std::min(hi.y, box.max.y - 1); ++gy) {
      for (int gx = std::max(lo.x, box.min.x); gx <= std::min(hi.x, box.max.x - 1); ++gx) {
        const Vec2 d = grid.CellCenter({gx, gy}) - cut.center;
        if (std::abs(mapping::Dot(d, along)) <= half_length && std::abs(mapping::Dot(d, cut.normal)) <= half_thickness) {
          blocked[index(gx - box.min.x, gy - box.min.y)] = 1;
        }
      }
    }
  };
  for (const DoorCut& cut : cuts) rasterise(cut);
  auto open_free = [&](size_t i) { return state[i] == CellState::kFree && !blocked[i]; };
  // Same side of every nearby door as p (a seed must not jump through a door).
  auto same_side = [&](Vec2 p, Vec2 q) {
    for (const DoorCut& cut : cuts) {
      if (mapping::Norm(p - cut.center) > mapping::Norm(cut.b - cut.center) + 1.0) continue;
      if ((mapping::Dot(cut.normal, p - cut.center) > 0) != (mapping::Dot(cut.normal, q - cut.center) > 0)) {
        return false;
      }
    }
    return true;
  };

  // 1. Free space: a flood from every room's places at once, remembering where each
  // cell was reached from.
  std::vector<int32_t>& labels = out.labels_;
  std::vector<int32_t> parent(state.size(), -1);
  std::vector<int> queue;
  const int seed_r = static_cast<int>(std::ceil(options.seed_search_m / res));
  auto flood = [&] {
    labels.assign(state.size(), -1);
    queue.clear();
    for (size_t r = 0; r < places.rooms().size(); ++r) {
      for (int64_t place_id : places.rooms()[r].place_ids) {
        const place_map::Place* place = places.FindPlace(place_id);
        if (place == nullptr) continue;
        const CellIndex c = grid.CellAt(place->position);
        int best = -1;
        int best_d2 = std::numeric_limits<int>::max();
        for (int dy = -seed_r; dy <= seed_r; ++dy) {
          for (int dx = -seed_r; dx <= seed_r; ++dx) {
            const int x = c.x + dx - box.min.x, y = c.y + dy - box.min.y;
            const int d2 = dx * dx + dy * dy;
            if (x < 0 || y < 0 || x >= w || y >= h || d2 > seed_r * seed_r || d2 >= best_d2) continue;
            if (!open_free(index(x, y)) || !same_side(place->position, centre(x, y))) continue;
            best = static_cast<int>(index(x, y));
            best_d2 = d2;
          }
        }
        if (best >= 0 && labels[best] < 0) {
          labels[best] = static_cast<int32_t>(r);
          parent[best] = best;
          queue.push_back(best);
        }
      }
    }
    for (size_t q = 0; q < queue.size(); ++q) {
      const int x = queue[q] % w, y = queue[q] / w;
      for (int d = 0; d < 4; ++d) {
        const int nx = x + kDx[d], ny = y + kDy[d];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const size_t n = index(nx, ny);
        if (labels[n] >= 0 || !open_free(n)) continue;
        labels[n] = labels[queue[q]];
        parent[n] = queue[q];
        queue.push_back(static_cast<int>(n));
      }
    }
  };
  flood();
  // Doors into rooms not entered yet (see the header): probed along the flood's route
  // from each placeholder's frontier back to the place that reached it.
  const size_t known_cuts = cuts.size();
  // Openings are looked for only where the route is door-narrow across its direction
  // (a cheap test per cell; EstimateDoor is costly), once per cell: routes from
  // neighbouring frontiers share most of their cells.
  const double narrow_min = places.options().door_min_width_m - 0.15;
  const double narrow_max = places.options().door_max_width_m + 0.15;
  // Distance along `dir` to the first occupied cell, the ray thickened to ±2 cells
  // across it so a wall mapped one cell thick is not missed beside the ray.
  const Vec2 origin = grid.lattice_origin_m();
  auto occupied_at = [&](Vec2 p) {  // on the state array: no grid lookups
    const int x = static_cast<int>(std::floor((p.x - origin.x) / res)) - box.min.x;
    const int y = static_cast<int>(std::floor((p.y - origin.y) / res)) - box.min.y;
    return x >= 0 && y >= 0 && x < w && y < h && state[index(x, y)] == CellState::kOccupied;
  };
  auto free_run = [&](Vec2 p, Vec2 dir) {
    const Vec2 side{-dir.y, dir.x};
    for (double s = 0; s <= narrow_max; s += res) {
      for (int k = -2; k <= 2; ++k) {
        if (occupied_at(p + s * dir + (k * res) * side)) return s;
      }
    }
    return narrow_max + res;
  };
  struct Probe {
    std::optional<place_map::DoorEstimate> door;
    double yaw = 0;
  };
  std::unordered_map<int, Probe> probes;
  for (const place_map::Placeholder& ph : places.placeholders()) {
    // The flood's cell nearest the frontier (its centroid may lie just inside unknown space).
    int start = -1;
    double start_d = options.seed_search_m + 0.2;
    const CellIndex fc = grid.CellAt(ph.frontier_centroid);
    const int r_cells = static_cast<int>(std::ceil(start_d / res));
    for (int dy = -r_cells; dy <= r_cells; ++dy) {
      for (int dx = -r_cells; dx <= r_cells; ++dx) {
        const int x = fc.x + dx - box.min.x, y = fc.y + dy - box.min.y;
        if (x < 0 || y < 0 || x >= w || y >= h || labels[index(x, y)] < 0) continue;
        const double dist = std::hypot(dx, dy) * res;
        if (dist < start_d) {
          start_d = dist;
          start = static_cast<int>(index(x, y));
        }
      }
    }
    if (start < 0) continue;
    std::vector<int> route{start};
    while (parent[route.back()] != route.back() && route.size() < state.size()) route.push_back(parent[route.back()]);
    std::optional<place_map::DoorEstimate> best;
    double best_yaw = 0;
    // EstimateDoor looks for the narrowest section within ±0.3 m itself: along a narrow
    // stretch of the route, one call per 0.2 m is enough.
    const size_t estimate_every = static_cast<size_t>(std::max(1L, std::lround(0.2 / res)));
    size_t last_estimate = std::numeric_limits<size_t>::max();
    for (size_t i = 0; i < route.size(); ++i) {
      auto [it, fresh] = probes.try_emplace(route[i]);
      Probe& probe = it->second;
      if (fresh && (last_estimate == std::numeric_limits<size_t>::max() || i >= last_estimate + estimate_every)) {
        // The narrowest free width through the cell over four directions 45° apart: a
        // doorway measures about its width along the wall, whatever the route's direction.
        // Every other cell (the rays' ±2-cell band covers the ones between).
        if (i % 2 == 1) continue;
        const Vec2 q = centre(route[i] % w, route[i] / w);
        double width = std::numeric_limits<double>::infinity(), across_yaw = 0;
        for (int k = 0; k < 4; ++k) {
          const double a = k * std::numbers::pi / 4;
          const Vec2 u{std::cos(a), std::sin(a)};
          const double wk = free_run(q, u) + free_run(q, -u);
          if (wk < width) {
            width = wk;
            across_yaw = a;
          }
        }
        if (width < narrow_min || width > narrow_max) continue;
        const double yaw = across_yaw + 0.5 * std::numbers::pi;  // crossing the opening
        last_estimate = i;
        for (double dyaw : {0.0, 0.4, -0.4}) {
          if (probe.door) break;  // found crossing straight: the oblique tries add nothing
          std::optional<place_map::DoorEstimate> e = place_map::EstimateDoor(grid, q, yaw + dyaw, places.options(), costmap);
          if (e && e->probability >= threshold && (!probe.door || e->probability > probe.door->probability) &&
              WallFlanksOpening(grid, e->center, yaw + dyaw, e->width_m)) {
            probe.door = e;
            probe.yaw = yaw + dyaw;
          }
            }
      }
      if (probe.door && (!best || probe.door->probability > best->probability)) {
        best = probe.door;
        best_yaw = probe.yaw;
      }
    }
    if (!best) continue;
    bool known = false;
    for (const DoorCut& cut : cuts) {
      known |= mapping::Norm(cut.center - best->center) < places.options().door_merge_distance_m;
    }
    if (known) continue;
    add_cut(best->center, best->width_m, best_yaw);
    rasterise(cuts.back());
  }
  if (cuts.size() > known_cuts) flood();

  // 2. Surfaces: layer by layer (8-connected: a square margin; the door cuts, six
  // cells thick, still stop it) into cells that are not free.
  const int margin_cells = static_cast<int>(std::floor(options.surface_margin_m / res + 1e-9));
  std::vector<int> layer = std::move(queue), next;
  for (int step = 0; step < margin_cells && !layer.empty(); ++step) {
    next.clear();
    for (int i : layer) {
      const int x = i % w, y = i / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const size_t n = index(nx, ny);
          if (labels[n] >= 0 || blocked[n] || state[n] == CellState::kFree) continue;
          labels[n] = labels[i];
          next.push_back(static_cast<int>(n));
        }
      }
    }
    std::swap(layer, next);
  }

  // 3. Holes, counts and outlines, room by room over its bounding box (plus a ring).
  std::vector<CellBox> local(out.regions_.size(), CellBox{{w, h}, {0, 0}});
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int32_t r = labels[index(x, y)];
      if (r < 0) continue;
      CellBox& b = local[r];
      b.min = {std::min(b.min.x, x), std::min(b.min.y, y)};
      b.max = {std::max(b.max.x, x + 1), std::max(b.max.y, y + 1)};
    }
  }
  for (size_t r = 0; r < out.regions_.size(); ++r) {
    const CellBox& b = local[r];
    if (b.empty()) continue;
    Mask mask;
    mask.w = b.width() + 2;
    mask.h = b.height() + 2;
    mask.m.assign(static_cast<size_t>(mask.w) * mask.h, 0);
    auto grid_index = [&](int mx, int my) { return index(b.min.x + mx - 1, b.min.y + my - 1); };
    for (int my = 1; my + 1 < mask.h; ++my) {
      for (int mx = 1; mx + 1 < mask.w; ++mx) mask.m[static_cast<size_t>(my) * mask.w + mx] = labels[grid_index(mx, my)] == int32_t(r);
    }
    // The outside: an 8-connected flood of the complement from the ring.
    std::vector<uint8_t> outside(mask.m.size(), 0);
    std::vector<int> flood{0};
    outside[0] = 1;
    for (size_t q = 0; q < flood.size(); ++q) {
      const int x = flood[q] % mask.w, y = flood[q] / mask.w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= mask.w || ny >= mask.h) continue;
          const size_t n = static_cast<size_t>(ny) * mask.w + nx;
          if (outside[n] || mask.m[n]) continue;
          outside[n] = 1;
          flood.push_back(static_cast<int>(n));
        }
      }
    }
    RoomRegion& region = out.regions_[r];
    for (int my = 1; my + 1 < mask.h; ++my) {
      for (int mx = 1; mx + 1 < mask.w; ++mx) {
        const size_t m = static_cast<size_t>(my) * mask.w + mx;
        if (!mask.m[m] && !outside[m] && labels[grid_index(mx, my)] < 0) {
          labels[grid_index(mx, my)] = static_cast<int32_t>(r);
          mask.m[m] = 1;
        }
        if (mask.m[m]) ++region.cell_count;
      }
    }
    region.area_m2 = static_cast<double>(region.cell_count) * res * res;
    region.cells = {{box.min.x + b.min.x, box.min.y + b.min.y}, {box.min.x + b.max.x, box.min.y + b.max.y}};
    region.min_m = grid.CellCenter(region.cells.min) - Vec2{0.5 * res, 0.5 * res};
    region.max_m = grid.CellCenter({region.cells.max.x - 1, region.cells.max.y - 1}) + Vec2{0.5 * res, 0.5 * res};
    KeepLargestComponent(&mask);
    // Local lattice vertex (i, j) is the lower-left corner of grid cell (b.min + (i, j) - 1).
    const Vec2 corner0 = grid.CellCenter({box.min.x + b.min.x - 1, box.min.y + b.min.y - 1}) - Vec2{0.5 * res, 0.5 * res};
    for (const Vec2& v : TraceOutline(mask)) region.outline.push_back(corner0 + res * v);
  }
  return out;
}

const RoomRegion* RoomRegions::Find(int64_t room_id) const {
  for (const RoomRegion& r : regions_) {
    if (r.room_id == room_id) return &r;
  }
  return nullptr;
}

int32_t RoomRegions::LabelAt(CellIndex c) const {
  if (!box_.Contains(c) || labels_.empty()) return -1;
  return labels_[static_cast<size_t>(c.y - box_.min.y) * box_.width() + (c.x - box_.min.x)];
}

std::optional<int64_t> RoomRegions::RoomAt(Vec2 p) const {
  if (!mapping::IsFinite(p)) return std::nullopt;
  const double ux = std::floor((p.x - lattice_origin_m_.x) / resolution_m_);
  const double uy = std::floor((p.y - lattice_origin_m_.y) / resolution_m_);
  if (std::abs(ux) > 1e9 || std::abs(uy) > 1e9) return std::nullopt;
  const int32_t label = LabelAt({static_cast<int>(ux), static_cast<int>(uy)});
  if (label < 0) return std::nullopt;
  return regions_[label].room_id;
}

bool RoomRegions::Contains(int64_t room_id, Vec2 p) const {
  const std::optional<int64_t> r = RoomAt(p);
  return r.has_value() && *r == room_id;
}

}  // namespace avs::offboard::world_model
