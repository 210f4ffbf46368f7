// CALCULATEVIEWS for one room (paper §VII-A; DESIGN.md §3 step 5): sample candidate views in
// reachable free space, score their coverage of the room's object distribution by ray casting
// with occlusion, and pick an ordered set greedily (eq. 4) up to the coverage threshold.
//
// Typical use by the server, per room and target label:
//   1. tree = the room's OcTree (room_octree.h); bounds = the room's polygon and heights;
//   2. dist = SpreadObjectProbability(tree, bounds, p(O) from the chain graph);
//   3. plan = PlanViews(tree, dist, bounds, robot pose, reachable, travel_cost, options);
//   4. after each processed view without a detection: ApplyMissedView(tree, view, camera,
//      sensor, &dist) (sensor_update.h) -> β to the chain graph; replan with the updated dist.
//      After p(O) changes: dist.SetRoomProbability(new p(O)).
//
// Pure: no threads, no clock, no I/O; the callbacks are called on the caller's thread.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "octomap/OcTree.h"
#include "offboard/views/candidates.h"
#include "offboard/views/coverage.h"
#include "offboard/views/greedy_selection.h"
#include "offboard/views/target_distribution.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

struct ViewPlannerOptions {
  CameraModel camera;
  CandidateOptions candidates;
  GreedyOptions greedy;
  CoverageMethod coverage_method = CoverageMethod::kDenseGrid;
};

struct ViewPlanResult {
  ViewPlan plan;
  int num_candidates = 0;
  CoverageStats coverage_stats;
};

absl::StatusOr<ViewPlanResult> PlanViews(const octomap::OcTree& tree, const TargetDistribution& distribution,
                                         const RoomBounds& bounds, const Pose2& robot_pose,
                                         const ReachableFn& reachable, const TravelCostFn& travel_cost,
                                         const ViewPlannerOptions& options = {});

}  // namespace avs::offboard::views
