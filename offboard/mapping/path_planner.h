// Global paths on the inflated costmap (costmap.h): A* from a start to one goal
// (Hart, Nilsson & Raphael 1968) and Dijkstra from a start to every cell (the
// "cost map from start" the planner reads costs to many targets from; Dijkstra
// 1959), both over 8-connected cells without corner cutting; and the cells a
// start can reach at all (ReachableCells), by a flood over the same moves.
//
// Search cost: moving between neighbouring cells a and b costs
// ℓ·(factor(a) + factor(b))/2 / max_speed_mps seconds, ℓ the distance between
// their centres (r or r√2) and factor = 1 + inflation/unknown penalty; the
// octile distance / max_speed_mps is an admissible, consistent heuristic.
//
// Paths: the cheapest cell path is simplified to waypoints by string pulling —
// a corner is dropped when the straight leg that replaces it crosses only
// traversable cells and costs (by the same factors) at most simplify_cost_slack
// more than the cells it replaces — and its time is
//     time_s = length_m / max_speed_mps + turning_rad / max_turn_rate_radps,
// with turning_rad the sum of heading changes at the waypoints (and from the
// start heading to the first leg, when given). This is the figure planners
// compare; search_cost_s (the penalised search objective) is reported too.
//
// Start and goal: outside the map → OutOfRange; in an occupied cell →
// FailedPrecondition; in a lethal cell (within the robot radius of an obstacle,
// or unknown) → the nearest traversable cell within start/goal_tolerance_m is
// used, else FailedPrecondition; no path → NotFound. Non-finite input →
// InvalidArgument. Pure and thread-compatible.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/geometry.h"

namespace avs::offboard::mapping {

struct PlannerOptions {
  double max_speed_mps = 0.5;
  double max_turn_rate_radps = 1.0;
  double start_tolerance_m = 0.3;
  double goal_tolerance_m = 0.0;
  bool simplify = true;
  double simplify_cost_slack = 0.02;
};

absl::Status ValidatePlannerOptions(const PlannerOptions& options);

struct Path {
  // Map frame: the start, the corners, the goal (the requested points, or the
  // centres of the cells they were moved to).
  std::vector<Vec2> waypoints;
  // The 8-connected cell path from the start cell to the goal cell.
  std::vector<CellIndex> cells;
  double length_m = 0.0;  // along the waypoints
  double turning_rad = 0.0;
  double time_s = 0.0;  // length / max speed + turning / max turn rate
  double search_cost_s = 0.0;
};

// A* from start to goal. `start_yaw_rad`, if given, counts the first turn.
absl::StatusOr<Path> PlanPath(const Costmap& costmap, Vec2 start_map, std::optional<double> start_yaw_rad,
                              Vec2 goal_map, const PlannerOptions& options);

// Dijkstra from one start to every reachable cell (up to max_cost_s).
class TravelCostMap {
 public:
  // `costmap` must outlive the result.
  static absl::StatusOr<TravelCostMap> Compute(const Costmap& costmap, Vec2 start_map,
                                               std::optional<double> start_yaw_rad, const PlannerOptions& options,
                                               double max_cost_s = std::numeric_limits<double>::infinity());

  // Search cost (s) from the start to the cell at p_map; +inf if unreachable.
  double CostS(Vec2 p_map) const;
  double CostS(CellIndex c) const;
  bool Reachable(CellIndex c) const { return CostS(c) < std::numeric_limits<double>::infinity(); }
  // The path to `goal_map` (same rules as PlanPath for the goal).
  absl::StatusOr<Path> PathTo(Vec2 goal_map) const;
  int reached_cells() const { return reached_; }
  const Costmap& costmap() const { return *costmap_; }

 private:
  TravelCostMap() = default;

  const Costmap* costmap_ = nullptr;
  PlannerOptions options_;
  Vec2 start_map_;
  std::optional<double> start_yaw_rad_;
  int start_index_ = -1;
  std::vector<double> cost_s_;
  std::vector<int32_t> parent_;
  int reached_ = 0;
};

// The cells a robot at the start can drive to: the traversable cells joined to the
// start's cell by the moves the searches above make (8-connected, no corner cutting
// past a lethal cell; the start resolved as theirs is). Exactly the cells
// TravelCostMap::Compute reaches without a cost bound, found by a breadth-first
// flood: no costs, no priority queue, a few times cheaper on a whole floor. For
// callers that ask only whether a cell is reachable (frontiers, placeholders).
class ReachableCells {
 public:
  // `costmap` must outlive the result.
  static absl::StatusOr<ReachableCells> Compute(const Costmap& costmap, Vec2 start_map, const PlannerOptions& options);

  bool Reachable(CellIndex c) const {
    return costmap_->bounds().Contains(c) && reached_[static_cast<size_t>(costmap_->Index(c))] != 0;
  }
  bool Reachable(Vec2 p_map) const { return IsFinite(p_map) && Reachable(costmap_->CellAt(p_map)); }
  int reached_cells() const { return reached_count_; }
  const Costmap& costmap() const { return *costmap_; }

 private:
  ReachableCells() = default;

  const Costmap* costmap_ = nullptr;
  std::vector<uint8_t> reached_;
  int reached_count_ = 0;
};

}  // namespace avs::offboard::mapping
