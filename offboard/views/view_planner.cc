#include "offboard/views/view_planner.h"

#include "onboard/common/status_macros.h"

namespace avs::offboard::views {

absl::StatusOr<ViewPlanResult> PlanViews(const octomap::OcTree& tree, const TargetDistribution& distribution,
                                         const RoomBounds& bounds, const Pose2& robot_pose,
                                         const ReachableFn& reachable, const TravelCostFn& travel_cost,
                                         const ViewPlannerOptions& options) {
  AVS_RETURN_IF_ERROR(ValidatePose(robot_pose, "robot pose"));
  AVS_RETURN_IF_ERROR(ValidateCameraModel(options.camera));
  AVS_RETURN_IF_ERROR(ValidateGreedyOptions(options.greedy));
  AVS_ASSIGN_OR_RETURN(const std::vector<View> candidates, SampleCandidateViews(bounds, reachable, options.candidates));
  ViewPlanResult result;
  result.num_candidates = static_cast<int>(candidates.size());
  AVS_ASSIGN_OR_RETURN(
      const std::vector<ViewCoverage> coverage,
      ScoreViews(tree, distribution, candidates, options.camera, options.coverage_method, &result.coverage_stats));
  AVS_ASSIGN_OR_RETURN(result.plan,
                       SelectViewsGreedy(candidates, coverage, distribution, robot_pose, travel_cost, options.greedy));
  return result;
}

}  // namespace avs::offboard::views
