#include "offboard/mapping/costmap.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "offboard/mapping/distance_transform.h"

namespace avs::offboard::mapping {

absl::Status ValidateCostmapOptions(const CostmapOptions& o) {
  auto bad = [](const char* field, double v, const char* expected) {
    return absl::InvalidArgumentError(absl::StrFormat("costmap options: %s: expected %s, got %g", field, expected, v));
  };
  if (!std::isfinite(o.robot_radius_m) || o.robot_radius_m < 0 || o.robot_radius_m > 5) {
    return bad("robot_radius_m", o.robot_radius_m, "a number in [0, 5]");
  }
  if (!std::isfinite(o.inflation_radius_m) || o.inflation_radius_m < o.robot_radius_m || o.inflation_radius_m > 10) {
    return bad("inflation_radius_m", o.inflation_radius_m, "a number in [robot_radius_m, 10]");
  }
  if (!std::isfinite(o.max_penalty) || o.max_penalty < 0) return bad("max_penalty", o.max_penalty, ">= 0");
  if (!std::isfinite(o.unknown_penalty) || o.unknown_penalty < 0)
    return bad("unknown_penalty", o.unknown_penalty, ">= 0");
  if (!std::isfinite(o.keep_clear_m) ||
      (o.keep_clear_m != 0 && (o.keep_clear_m < o.robot_radius_m || o.keep_clear_m > o.inflation_radius_m))) {
    return bad("keep_clear_m", o.keep_clear_m, "0 or a number in [robot_radius_m, inflation_radius_m]");
  }
  if (!std::isfinite(o.narrow_penalty) || o.narrow_penalty < 0) return bad("narrow_penalty", o.narrow_penalty, ">= 0");
  return absl::OkStatus();
}

namespace {

bool SameOptions(const CostmapOptions& a, const CostmapOptions& b) {
  return a.robot_radius_m == b.robot_radius_m && a.inflation_radius_m == b.inflation_radius_m &&
         a.max_penalty == b.max_penalty && a.unknown_traversable == b.unknown_traversable &&
         a.unknown_penalty == b.unknown_penalty && a.keep_clear_m == b.keep_clear_m &&
         a.narrow_penalty == b.narrow_penalty;
}

}  // namespace

absl::StatusOr<Costmap> Costmap::Build(const OccupancyGrid& grid, const CostmapOptions& options,
                                       const Costmap* previous, std::span<const CellIndex> extra_obstacles) {
  if (absl::Status s = ValidateCostmapOptions(options); !s.ok()) return s;
  Costmap map;
  map.options_ = options;
  map.bounds_ = grid.bounds();
  map.resolution_m_ = grid.resolution_m();
  map.lattice_origin_ = grid.lattice_origin_m();
  map.grid_revision_ = grid.revision();
  map.states_ = grid.StateArray();
  const int w = map.bounds_.width(), h = map.bounds_.height();
  const size_t n = map.states_.size();
  for (const CellIndex& c : extra_obstacles) {
    if (map.bounds_.Contains(c)) map.extra_.push_back(map.Index(c));
  }
  std::sort(map.extra_.begin(), map.extra_.end());
  map.extra_.erase(std::unique(map.extra_.begin(), map.extra_.end()), map.extra_.end());
  if (previous != nullptr && SameOptions(previous->options_, options) && previous->bounds_.min == map.bounds_.min &&
      previous->bounds_.max == map.bounds_.max && previous->resolution_m_ == map.resolution_m_ &&
      previous->lattice_origin_.x == map.lattice_origin_.x && previous->lattice_origin_.y == map.lattice_origin_.y &&
      previous->states_ == map.states_ && previous->extra_ == map.extra_) {
    map.clearance_m_ = previous->clearance_m_;
    map.factor_ = previous->factor_;
    return map;
  }

  std::vector<uint8_t> occupied(n);
  for (size_t i = 0; i < n; ++i) occupied[i] = map.states_[i] == CellState::kOccupied;
  for (int i : map.extra_) occupied[static_cast<size_t>(i)] = 1;
  const double r = map.resolution_m_;
  const double cap_cells = options.inflation_radius_m / r + 1.0;
  std::vector<float> squared;
  DistanceTransform().Compute(w, h, occupied, static_cast<float>(cap_cells * cap_cells), &squared);

  map.clearance_m_.resize(n);
  map.factor_.resize(n);
  const double ramp = options.inflation_radius_m - options.robot_radius_m;
  for (size_t i = 0; i < n; ++i) {
    const double d = std::sqrt(static_cast<double>(squared[i])) * r;
    map.clearance_m_[i] = static_cast<float>(d);
    const CellState s = map.states_[i];
    if (occupied[i] || d < options.robot_radius_m ||
        (s == CellState::kUnknown && !options.unknown_traversable)) {
      map.factor_[i] = kLethal;
      continue;
    }
    double penalty = 0.0;
    if (d < options.inflation_radius_m && ramp > 0) {
      const double x = (options.inflation_radius_m - d) / ramp;
      penalty = options.max_penalty * x * x;
    }
    if (d < options.keep_clear_m) penalty += options.narrow_penalty;
    if (s == CellState::kUnknown) penalty += options.unknown_penalty;
    map.factor_[i] = static_cast<float>(1.0 + penalty);
  }
  return map;
}

CellIndex Costmap::CellAt(Vec2 p) const {
  return {static_cast<int>(std::floor((p.x - lattice_origin_.x) / resolution_m_)),
          static_cast<int>(std::floor((p.y - lattice_origin_.y) / resolution_m_))};
}

Vec2 Costmap::CellCenter(CellIndex c) const {
  return {lattice_origin_.x + (c.x + 0.5) * resolution_m_, lattice_origin_.y + (c.y + 0.5) * resolution_m_};
}

double Costmap::ClearanceM(CellIndex c) const {
  return bounds_.Contains(c) ? clearance_m_[static_cast<size_t>(Index(c))] : 0.0;
}

bool Costmap::NearestTraversable(Vec2 p, double max_distance_m, CellIndex* out) const {
  if (!IsFinite(p)) return false;
  const CellIndex c0 = CellAt(p);
  if (Traversable(c0)) {
    *out = c0;
    return true;
  }
  const int reach = static_cast<int>(std::ceil(max_distance_m / resolution_m_));
  double best = max_distance_m;
  bool found = false;
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const CellIndex c{c0.x + dx, c0.y + dy};
      if (!Traversable(c)) continue;
      const double d = Norm(CellCenter(c) - p);
      if (d <= best) {
        best = d;
        *out = c;
        found = true;
      }
    }
  }
  return found;
}

}  // namespace avs::offboard::mapping
