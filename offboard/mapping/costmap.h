// Traversability for global planning: the occupancy grid with every occupied
// cell inflated by the robot's radius, and a cost ramp beyond it (as ROS
// costmap_2d's inflation layer, Lu, Hershberger & Smart, IROS 2014 §III-C).
//
// Per cell, from the distance d to the nearest occupied cell centre (exact
// Euclidean distance transform):
//   d < robot_radius_m                 lethal (the robot's centre cannot be there)
//   robot_radius_m ≤ d < inflation_radius_m
//                                       penalty = max_penalty · ((R − d)/(R − r))²
//   otherwise                           penalty 0
// and, with keep_clear_m > robot_radius_m, narrow_penalty more where
// d < keep_clear_m: the band the robot's own avoidance keeps free of laser
// returns (its radius plus safety margin, onboard control), where the robot
// stops rather than drives. A path detours some metres (about narrow_penalty
// times the length it would run in the band) rather than squeeze through a gap
// between furniture a little narrower than the robot passes, and still crosses
// the band where there is no way around (a doorway the map shows a cell or two
// narrower than it is).
// Unknown cells are not inflated (they are not obstacles); they are either
// untraversable or traversable with an extra penalty (unknown_traversable,
// unknown_penalty). Cells outside the grid are untraversable.
//
// Obstacles the grid does not hold (table tops and chair seats above the laser's
// plane, seen by the depth camera: world_model.h overhead obstacles) may be given
// as extra cells: they are inflated as occupied cells are, and lethal, while
// states() stays the grid's.
//
// The penalty is a slowdown: crossing a cell of length ℓ costs ℓ·(1 + penalty)
// seconds at max speed (path_planner.h). A snapshot: rebuild it when the grid's
// revision() changes. Immutable once built; thread-safe to share.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::offboard::mapping {

struct CostmapOptions {
  double robot_radius_m = 0.25;
  // The penalty ramps down to 0 at this distance from obstacles.
  double inflation_radius_m = 0.6;
  double max_penalty = 3.0;
  bool unknown_traversable = false;
  double unknown_penalty = 1.0;
  // 0 (no band) or in [robot_radius_m, inflation_radius_m]; see the header comment.
  double keep_clear_m = 0.0;
  double narrow_penalty = 20.0;
};

absl::Status ValidateCostmapOptions(const CostmapOptions& options);

class Costmap {
 public:
  static constexpr float kLethal = std::numeric_limits<float>::infinity();

  // Built over the grid's stored cells. With `previous` (a costmap of the same
  // grid, e.g. the last one built) whose options, lattice, stored cells and
  // every cell's state are those of `grid` now, its derived maps are copied
  // instead of recomputed: the costmap depends on the grid only through the
  // states, so the result is the same (grid_revision() is the grid's now).
  // A grid whose log-odds changed without any cell changing state, as while
  // the robot stands still, needs no new distance transform.
  // `extra_obstacles`: cells of the grid's lattice that are obstacles too (those
  // outside the grid's stored cells are left out; repeats are fine). `previous`
  // is reused only if it had the same ones.
  static absl::StatusOr<Costmap> Build(const OccupancyGrid& grid, const CostmapOptions& options,
                                       const Costmap* previous = nullptr,
                                       std::span<const CellIndex> extra_obstacles = {});

  const CostmapOptions& options() const { return options_; }
  const CellBox& bounds() const { return bounds_; }
  double resolution_m() const { return resolution_m_; }
  uint64_t grid_revision() const { return grid_revision_; }

  CellIndex CellAt(Vec2 p_map) const;
  Vec2 CellCenter(CellIndex c) const;
  int Index(CellIndex c) const { return (c.y - bounds_.min.y) * bounds_.width() + (c.x - bounds_.min.x); }
  CellIndex CellOf(int index) const {
    return {bounds_.min.x + index % bounds_.width(), bounds_.min.y + index / bounds_.width()};
  }

  // Time factor of crossing the cell: 1 + penalty, or kLethal.
  float Factor(CellIndex c) const { return bounds_.Contains(c) ? factor_[static_cast<size_t>(Index(c))] : kLethal; }
  bool Traversable(CellIndex c) const { return Factor(c) < kLethal; }
  // Distance to the nearest occupied cell centre (the extra obstacles' too) in metres, capped at
  // inflation_radius_m plus one cell; 0 outside the grid.
  double ClearanceM(CellIndex c) const;
  CellState State(CellIndex c) const {
    return bounds_.Contains(c) ? states_[static_cast<size_t>(Index(c))] : CellState::kUnknown;
  }
  const std::vector<float>& factors() const { return factor_; }
  const std::vector<CellState>& states() const { return states_; }
  // The extra obstacles inside the bounds, as indices (Index()), ascending, once each.
  const std::vector<int>& extra_obstacles() const { return extra_; }

  // The traversable cell whose centre is nearest to p_map within
  // max_distance_m (p's own cell if it is traversable); false if there is none.
  bool NearestTraversable(Vec2 p_map, double max_distance_m, CellIndex* out) const;

 private:
  Costmap() = default;

  CostmapOptions options_;
  CellBox bounds_;
  double resolution_m_ = 0.05;
  Vec2 lattice_origin_;
  uint64_t grid_revision_ = 0;
  std::vector<float> factor_;
  std::vector<float> clearance_m_;
  std::vector<CellState> states_;
  std::vector<int> extra_;
};

}  // namespace avs::offboard::mapping
