// Frontiers: the boundary between explored free space and unexplored space
// (Yamauchi, "A frontier-based approach for autonomous exploration", CIRA
// 1997), where the place map puts its placeholders (paper §VI-A) and the
// `frontier` baseline drives to.
//
// A frontier cell is a free cell with a never-observed 4-neighbour (a cell seen with
// mixed evidence, neither free nor occupied, is not unexplored). Frontier cells are
// clustered by 8-connectivity; a cluster narrower than min_width_m (its extent
// along its principal axis, plus one cell) is dropped — a robot cannot look
// through a gap narrower than that. So is a cluster whose never-observed side is
// a pocket enclosed by observed cells and smaller than min_unseen_area_m2 (the
// corner behind a plant, the shadow of a cabinet): no room can lie behind it, and
// a placeholder there (paper §VI-A) would send the robot to stand in front of it
// and find nothing. The pocket is flood-filled through 4-connected unseen cells
// and counts as open once it leaves the grid's bounds or outgrows the area, so
// this costs at most min_unseen_area_m2 / resolution² cells per cluster. For each
// cluster: the centroid, the cell
// count, the width, and an approach point: the free, traversable cell nearest
// (through free space, at most approach_max_distance_m) to the cluster cell
// closest to the centroid — where a robot would stand to look past the
// frontier — reachable from the robot when its ReachableCells are given.
//
// Pure; results sorted by decreasing size.
#pragma once

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/geometry.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/mapping/path_planner.h"

namespace avs::offboard::mapping {

struct FrontierOptions {
  double min_width_m = 0.4;
  double approach_max_distance_m = 1.5;
  // A smaller enclosed pocket of unseen space behind a frontier is no frontier; 0: keep all.
  double min_unseen_area_m2 = 1.0;
};

absl::Status ValidateFrontierOptions(const FrontierOptions& options);

struct Frontier {
  Vec2 centroid;  // map frame
  int cell_count = 0;
  double width_m = 0.0;
  std::vector<CellIndex> cells;
  // False if no traversable (and, with a cost map, reachable) free cell lies
  // within approach_max_distance_m; then approach_point is the centroid.
  bool has_approach = false;
  Vec2 approach_point;
};

// `costmap` must be built from `grid` (same revision); `reach` may be null.
absl::StatusOr<std::vector<Frontier>> FindFrontiers(const OccupancyGrid& grid, const Costmap& costmap,
                                                    const ReachableCells* reach, const FrontierOptions& options);

}  // namespace avs::offboard::mapping
