#include "offboard/views/greedy_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::views {

const char* StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kThresholdReached:
      return "threshold_reached";
    case StopReason::kViewCap:
      return "view_cap";
    case StopReason::kNoGain:
      return "no_gain";
  }
  return "?";
}

absl::Status ValidateGreedyOptions(const GreedyOptions& o) {
  if (!std::isfinite(o.coverage_threshold) || o.coverage_threshold <= 0.0 || o.coverage_threshold > 1.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("greedy: coverage_threshold must be in (0, 1], got ", o.coverage_threshold));
  }
  if (o.max_views <= 0)
    return absl::InvalidArgumentError(absl::StrCat("greedy: max_views must be > 0, got ", o.max_views));
  if (!std::isfinite(o.processing_time_s) || o.processing_time_s < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("greedy: processing_time_s must be finite and >= 0, got ", o.processing_time_s));
  }
  if (!std::isfinite(o.min_gain) || o.min_gain < 0.0 || o.min_gain >= 1.0) {
    return absl::InvalidArgumentError(absl::StrCat("greedy: min_gain must be in [0, 1), got ", o.min_gain));
  }
  return absl::OkStatus();
}

absl::StatusOr<ViewPlan> SelectViewsGreedy(std::span<const View> candidates, std::span<const ViewCoverage> coverage,
                                           const TargetDistribution& distribution, const Pose2& start,
                                           const TravelCostFn& travel_cost, const GreedyOptions& options) {
  if (candidates.empty()) return absl::InvalidArgumentError("greedy: no candidate views");
  if (coverage.size() != candidates.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("greedy: ", candidates.size(), " candidates but ", coverage.size(), " coverages"));
  }
  AVS_RETURN_IF_ERROR(ValidatePose(start, "greedy: start pose"));
  if (!travel_cost) return absl::InvalidArgumentError("greedy: travel-cost callback is null");
  AVS_RETURN_IF_ERROR(ValidateGreedyOptions(options));
  for (size_t j = 0; j < candidates.size(); ++j) {
    AVS_RETURN_IF_ERROR(ValidateView(candidates[j], absl::StrCat("greedy: candidate ", j)));
  }
  const auto cells = distribution.cells();
  const double total = distribution.TotalWeight();
  if (!(total > 0.0)) return absl::FailedPreconditionError("greedy: the room's distribution has no mass left");

  // Gains from the current weights, and an inverted index cell -> candidates covering it.
  const size_t m = candidates.size();
  std::vector<double> gain(m, 0.0), view_weight(m, 0.0);
  std::vector<uint32_t> offsets(cells.size() + 1, 0);
  for (size_t j = 0; j < m; ++j) {
    for (uint32_t i : coverage[j].targets) {
      if (i >= cells.size()) {
        return absl::InvalidArgumentError(
            absl::StrCat("greedy: coverage of candidate ", j, " names cell ", i, " of ", cells.size()));
      }
      view_weight[j] += cells[i].weight;
      ++offsets[i + 1];
    }
    gain[j] = view_weight[j];
  }
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<uint32_t> covering(offsets.back());
  {
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (size_t j = 0; j < m; ++j) {
      for (uint32_t i : coverage[j].targets) covering[fill[i]++] = static_cast<uint32_t>(j);
    }
  }

  ViewPlan plan;
  std::vector<uint8_t> covered(cells.size(), 0);
  std::vector<uint8_t> picked(m, 0);
  std::vector<size_t> order(m);
  double covered_weight = 0.0;
  Pose2 here = start;
  const double min_gain = options.min_gain * total;
  while (true) {
    if (covered_weight >= options.coverage_threshold * total * (1.0 - 1e-12)) {
      plan.stop_reason = StopReason::kThresholdReached;
      break;
    }
    if (static_cast<int>(plan.views.size()) >= options.max_views) {
      plan.stop_reason = StopReason::kViewCap;
      break;
    }
    std::iota(order.begin(), order.end(), size_t{0});
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return gain[a] > gain[b] || (gain[a] == gain[b] && a < b); });
    int best = -1;
    double best_ratio = -1.0, best_travel = 0.0;
    for (size_t j : order) {
      if (picked[j]) continue;
      if (gain[j] <= 0.0 || gain[j] < min_gain) break;
      // No travel is free: gain / processing time bounds the ratio of this and every later one.
      if (best >= 0 && options.processing_time_s > 0.0 && gain[j] / options.processing_time_s <= best_ratio) break;
      const double travel = travel_cost(here, RobotPoseForView(candidates[j]));
      if (std::isnan(travel) || travel < 0.0) {
        return absl::InvalidArgumentError(
            absl::StrCat("greedy: travel cost to candidate ", j, " is ", travel, " (need >= 0 or +inf)"));
      }
      if (std::isinf(travel)) continue;
      const double cost = travel + options.processing_time_s;
      const double ratio = cost > 0.0 ? gain[j] / cost : std::numeric_limits<double>::infinity();
      if (ratio > best_ratio) {
        best = static_cast<int>(j);
        best_ratio = ratio;
        best_travel = travel;
      }
    }
    if (best < 0) {
      plan.stop_reason = StopReason::kNoGain;
      break;
    }
    PlannedView pv;
    pv.view = candidates[best];
    pv.candidate = best;
    pv.gain = gain[best] / total;
    pv.view_weight = view_weight[best] / total;
    pv.travel_cost_s = best_travel;
    pv.cost_s = best_travel + options.processing_time_s;
    picked[best] = 1;
    for (uint32_t i : coverage[best].targets) {
      if (covered[i]) continue;
      covered[i] = 1;
      covered_weight += cells[i].weight;
      for (uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
        gain[covering[k]] = std::max(0.0, gain[covering[k]] - cells[i].weight);
      }
    }
    pv.covered_fraction = std::min(1.0, covered_weight / total);
    plan.total_cost_s += pv.cost_s;
    plan.views.push_back(pv);
    here = RobotPoseForView(pv.view);
  }
  plan.covered_fraction = std::min(1.0, covered_weight / total);
  return plan;
}

}  // namespace avs::offboard::views
