// avs-bench's figures (DESIGN.md §7, §8), as SVG and PNG through tools/bench/plot:
//   - bars: mean trajectory length and mean search time per method and map
//     mode with their 95 % t-intervals, over the successful trials (the
//     summary's convention and the paper's Fig. 9);
//   - trajectories: the true paths of one episode's trials, one per method, over
//     the world's floor plan with the start, the target and where each method
//     reported it (the paper's Fig. 10).
// Every method has one colour in both figures (MethodColor).
//
// The *Chart / *Figure functions build the plot model (testable without files);
// Write* draw it and write `stem`.svg and `stem`.png. Pure but for the files.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/bench/plot/charts.h"
#include "tools/bench/plot/floor_plan.h"
#include "tools/bench/search/summary.h"
#include "tools/bench/search/trial.h"

namespace avs::bench {

plot::Color MethodColor(Method method);

// Methods (in summary order) × map modes (in order of first appearance);
// lengths in metres, times in minutes. InvalidArgument for an empty summary and
// for a group whose method is not one of MethodNames() (naming it).
absl::StatusOr<plot::BarChart> SummaryBarChart(const std::vector<GroupSummary>& groups, const std::string& title);

// The trials of the episode of results[first] (same world, target, start,
// placement and map mode), one layer per method in result order, over that
// world. InvalidArgument if `first` is out of range or its trial has no world.
absl::StatusOr<plot::FloorPlanFigure> EpisodeTrajectoryFigure(const std::vector<TrialResult>& results, size_t first);

absl::Status WriteSummaryBars(const std::vector<GroupSummary>& groups, const std::string& title,
                              const std::string& stem);
absl::Status WriteEpisodeTrajectories(const std::vector<TrialResult>& results, size_t first, const std::string& stem);

}  // namespace avs::bench
