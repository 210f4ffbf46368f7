// Greedy view selection (paper §VII-A, eq. 4, with the coverage threshold of [25]): from the
// scored candidates, repeatedly pick the view that adds the most not-yet-covered probability
// per unit of cost, where cost = travel time from the previously picked view (the robot's pose
// for the first) + the time to process a view; stop when the covered share of the room's
// distribution reaches the threshold, at the view cap, or when no candidate adds more than
// min_gain. Eq. (4) is the special case of a zero travel cost (argmax of the covered sum).
//
// The travel-cost callback comes from the 2-D path planner (seconds; +inf when unreachable).
// It is called only for candidates that could still win a round: once a candidate's gain over
// processing_time_s alone cannot beat the best ratio found, the rest are skipped.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "offboard/views/coverage.h"
#include "offboard/views/target_distribution.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

// Time to drive from `from` to `to`, seconds, >= 0; +inf if `to` cannot be reached.
using TravelCostFn = std::function<double(const Pose2& from, const Pose2& to)>;

struct GreedyOptions {
  double coverage_threshold = 0.9;  // (0, 1]: covered share of the distribution to reach
  int max_views = 30;
  double processing_time_s = 2.0;  // settle, capture and detect at a view (> 0 keeps costs positive)
  double min_gain = 1e-3;          // a view must add at least this share to be picked
};

absl::Status ValidateGreedyOptions(const GreedyOptions& options);

struct PlannedView {
  View view;
  int candidate = -1;             // index into the candidates
  double gain = 0.0;              // share of the distribution this view newly covers
  double view_weight = 0.0;       // share it covers in all (eq. 4's sum, including overlap)
  double travel_cost_s = 0.0;     // from the previous view (or the start pose)
  double cost_s = 0.0;            // travel + processing
  double covered_fraction = 0.0;  // cumulative share covered by this and the earlier views
};

enum class StopReason { kThresholdReached, kViewCap, kNoGain };
const char* StopReasonName(StopReason reason);

struct ViewPlan {
  std::vector<PlannedView> views;  // in the order to process them
  double covered_fraction = 0.0;   // share of the distribution the views cover together
  double total_cost_s = 0.0;
  StopReason stop_reason = StopReason::kNoGain;
  bool reached_threshold() const { return stop_reason == StopReason::kThresholdReached; }
};

// `coverage[j]` is the coverage of `candidates[j]` under `distribution` (ScoreViews).
// InvalidArgument: no candidates, sizes that differ, a non-finite start, a null callback, bad
// options, a callback result that is NaN or negative (naming the candidate), or target indices
// outside the distribution; FailedPrecondition if the distribution has no mass left.
absl::StatusOr<ViewPlan> SelectViewsGreedy(std::span<const View> candidates, std::span<const ViewCoverage> coverage,
                                           const TargetDistribution& distribution, const Pose2& start,
                                           const TravelCostFn& travel_cost, const GreedyOptions& options = {});

}  // namespace avs::offboard::views
